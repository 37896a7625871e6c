# exo_r10 (10 joints, 8 actuated) in the VI-D.2 setting: Shared-Body
# Controller on with alpha0 = 1 (gravity compensation), no payload.
plant:
  exoskeleton: package://exo_drake_models/exo_r10.yaml
controller:
  enabled: true
  alpha0: 1.0
simulation:
  duration: 5.0
