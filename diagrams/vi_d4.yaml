# Experiment VI-D.4 (paper Table VI): amplification alpha0 = 3 with the zero
# pair at 1 Hz (lambda = 2 pi / sqrt(3) rad/s) on the sagittal axes (x-force,
# z-force, y-torque), 11 kg payload.
plant:
  payload_attached: true
controller:
  enabled: true
  alpha0: 3.0
  bandwidth: 3.6275987284684357
  amplified_axes: [ty, fx, fz]
  # As the paper ran it: no vibration watchdog (vi_d4_watchdog.yaml
  # has one).
  watchdog:
    enabled: false
operator:
  # Paper Fig. 8.D, time-compressed: stand (the ratio window), deepen the
  # squat, then a second, less extreme squat (the Ty-band windows).
  keyframes:
    - {time: 0.0}
    - {time: 6.0}
    - {time: 7.0, pelvis_offset: [0.0, 0.0, -0.08]}
    - {time: 9.0, pelvis_offset: [0.0, 0.0, -0.08]}
    - {time: 10.0, pelvis_offset: [0.0, 0.0, -0.04]}
simulation:
  duration: 12.0
