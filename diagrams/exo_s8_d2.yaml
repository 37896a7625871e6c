# exo_s8 (8 joints) in the VI-D.2 setting: Shared-Body Controller on with
# alpha0 = 1 (gravity compensation), no payload.
plant:
  exoskeleton: package://exo_drake_models/exo_s8.yaml
controller:
  enabled: true
  alpha0: 1.0
simulation:
  duration: 5.0
