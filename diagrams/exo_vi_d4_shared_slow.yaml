# VI-D.4 variant: alpha0 = 3 with the 11 kg payload, but (1) the
# Shared-Body Controller's optimistic contact model (the operator's weight on
# the plates counted in the COP and friction limits) and (2) lambda = 0.8
# rad/s, below the bandwidth at which the coupled sagittal axes start to
# oscillate on this model (between 0.8 and 1.5 rad/s; the paper ran 3.63).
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
simulation:
  duration: 6.0
