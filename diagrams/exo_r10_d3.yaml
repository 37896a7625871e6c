# exo_r10 (10 joints, 8 actuated) in the VI-D.3 setting: gravity
# compensation (alpha0 = 1) with the description's 11 kg payload behind the
# pelvis.
plant:
  exoskeleton: package://exo_drake_models/exo_r10.yaml
  payload_attached: true
controller:
  enabled: true
  alpha0: 1.0
simulation:
  duration: 6.0
