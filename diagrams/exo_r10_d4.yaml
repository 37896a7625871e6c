# exo_r10 (10 joints, 8 actuated) in the VI-D.4 setting: amplification
# alpha0 = 3 on the sagittal axes with the description's 11 kg payload.
# The bandwidth, 1.0 rad/s, is a placeholder below exo_s8's recommended
# 1.286 rad/s: `exo-drake linearize --scenario exo_r10_d4.yaml` has not yet
# been run on this machine, and its recommendation replaces it.
plant:
  exoskeleton: package://exo_drake_models/exo_r10.yaml
  payload_attached: true
controller:
  enabled: true
  alpha0: 3.0
  bandwidth: 1.0
  amplified_axes: [ty, fx, fz]
simulation:
  duration: 8.0
