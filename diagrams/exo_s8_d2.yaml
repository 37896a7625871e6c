# exo_s8 (8 joints) in the VI-D.2 setting: Shared-Body Controller on with
# alpha0 = 1 (gravity compensation), no payload. TAMSI contact: see
# exo_s8_d1.yaml.
plant:
  exoskeleton: package://exo_drake_models/exo_s8.yaml
  multibody:
    discrete_contact_approximation: tamsi
controller:
  enabled: true
  alpha0: 1.0
simulation:
  duration: 5.0
