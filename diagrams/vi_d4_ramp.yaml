# Is the VI-D.4 oscillation a small-signal instability? The loop of
# vi_d4_shared_slow.yaml (payload, alpha0 = 3) runs
# at lambda = 3.63 x 0.28 = 1.0 rad/s until everything settles (Fz
# peak-to-peak < 1 N by 6 s), then the bandwidth steps to the paper's 3.63.
# Measured: the oscillation regrows from 0.5 N to 36 N peak-to-peak within
# 8 s (~0.55 /s; at 3.0 rad/s ~0.16 /s): the loop is linearly unstable there,
# not only excited by the start-up transient.
plant:
  payload_attached: true
controller:
  enabled: true
  alpha0: 3.0
  bandwidth: 3.6275987284684357
  amplified_axes: [ty, fx, fz]
  watchdog:
    enabled: false
  bandwidth_steps: [[0.0, 0.2757], [6.0, 1.0]]
simulation:
  duration: 14.0
