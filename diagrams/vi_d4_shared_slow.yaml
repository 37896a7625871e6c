# VI-D.4 variant: alpha0 = 3 with the 11 kg payload, but lambda = 0.8 rad/s,
# well below the bandwidth at which this loop starts to oscillate in
# simulation (between 2.8 and 3.1 rad/s: at 2.8 a start-up oscillation
# decays by ~1.5 %/s, at 3.1 it grows to a ~350 N Fz limit cycle; the y-torque
# axis is the unstable one, x- and z-force alone are stable at the paper's
# 3.63). vi_d4_watchdog.yaml runs 3.63 with the vibration watchdog.
plant:
  payload_attached: true
controller:
  enabled: true
  alpha0: 3.0
  bandwidth: 0.8
  amplified_axes: [ty, fx, fz]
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
