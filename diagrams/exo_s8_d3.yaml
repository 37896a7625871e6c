# exo_s8 (8 joints) in the VI-D.3 setting: gravity compensation (alpha0 =
# 1) with the description's 11 kg payload behind the pelvis. TAMSI contact:
# see exo_s8_d1.yaml.
plant:
  exoskeleton: package://exo_drake_models/exo_s8.yaml
  multibody:
    discrete_contact_approximation: tamsi
  payload_attached: true
controller:
  enabled: true
  alpha0: 1.0
simulation:
  duration: 6.0
