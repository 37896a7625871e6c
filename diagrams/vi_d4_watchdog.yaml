# The vibration watchdog (paper Sec. VII-B) on VI-D.4: alpha0 = 3 with the
# payload (as vi_d4_shared_slow.yaml),
# but at the paper's lambda = 3.63 rad/s, about 1.3 x the largest bandwidth
# at which this loop settles in simulation (~2.8 rad/s). It starts to
# oscillate; the watchdog lowers the bandwidth until it subsides, then holds.
plant:
  payload_attached: true
controller:
  enabled: true
  alpha0: 3.0
  bandwidth: 3.6275987284684357
  amplified_axes: [ty, fx, fz]
  watchdog:
    enabled: true
simulation:
  duration: 12.0
