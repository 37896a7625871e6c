# VI-D.4 variant: alpha0 = 3 with the 11 kg payload, but (1) the
# Shared-Body Controller's optimistic contact model (the operator's weight on
# the plates counted in the COP and friction limits: without it the LP
# cannot add the y-torque, the COP limits bind) and (2) lambda = 0.8 rad/s,
# below the bandwidth at which the y-torque axis starts to oscillate on this
# model (between 0.8 and 1.5 rad/s; the x- and z-force axes alone are stable
# at the paper's 3.63).
name: vi_d4_shared_contact_slow
plant:
  payload_attached: true
controller:
  enabled: true
  alpha0: 3.0
  bandwidth: 0.8
  amplified_axes: [ty, fx, fz]
  limits:
    count_operator_weight: true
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
