# exo_s8 (8 joints) in the VI-D.4 setting: amplification alpha0 = 3 on the
# sagittal axes with the 11 kg payload, at the bandwidth exo_s8's own
# `exo-drake linearize --scenario exo_s8_d4.yaml` recommends: the largest on
# its grid at which every operator of the sweep keeps 30 deg of human phase
# margin at every operating point (SAP contact: ty 2.268, fx 1.286, fz 3.012
# rad/s, fx the smallest; the linearized loop with all three amplified is
# stable to 6.62 rad/s standing, the simulated onset between 6.5 and 6.7).
plant:
  exoskeleton: package://exo_drake_models/exo_s8.yaml
  payload_attached: true
controller:
  enabled: true
  alpha0: 3.0
  bandwidth: 1.2856372747686624
  amplified_axes: [ty, fx, fz]
simulation:
  duration: 8.0
