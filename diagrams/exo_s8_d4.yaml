# exo_s8 (8 joints) in the VI-D.4 setting: amplification alpha0 = 3 on the
# sagittal axes with the 11 kg payload, at the bandwidth exo_s8's own
# `exo-drake linearize --scenario exo_s8_d4.yaml` recommends: the largest on
# its grid at which every operator of the sweep keeps 30 deg of human phase
# margin at every operating point (SAP contact: ty 1.286, fx 1.286, fz 2.268
# rad/s, the same on lagged and similar; the linearized loop with all three
# amplified is stable to 3.78 rad/s standing, ty alone to 4.50, the
# simulated onset of ty alone between 4.38 and 4.63).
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
