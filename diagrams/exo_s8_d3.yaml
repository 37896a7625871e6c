# exo_s8 (8 joints) in the VI-D.3 setting: gravity compensation (alpha0 =
# 1) with the description's 11 kg payload behind the pelvis.
plant:
  exoskeleton: package://exo_drake_models/exo_s8.yaml
  payload_attached: true
controller:
  enabled: true
  alpha0: 1.0
simulation:
  duration: 6.0
