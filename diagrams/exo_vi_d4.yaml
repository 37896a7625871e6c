# Experiment VI-D.4 (paper Table VI): amplification alpha0 = 3 with the zero
# pair at 1 Hz (lambda = 2 pi / sqrt(3) rad/s) on the sagittal axes (x-force,
# z-force, y-torque), 11 kg payload.
name: vi_d4_amplification
plant:
  payload_attached: true
controller:
  enabled: true
  alpha0: 3.0
  bandwidth: 3.6275987284684357
  amplified_axes: [ty, fx, fz]
simulation:
  duration: 6.0
