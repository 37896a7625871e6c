# exo_r10 (10 joints, 8 actuated) in the VI-D.4 setting: amplification
# alpha0 = 3 on the sagittal axes with the description's 11 kg payload.
# Its own linearization (`exo-drake machine-runs --prefix exo_r10`, SAP
# contact, the LP's active set held) recommends ty 1.286, fx 1.286, fz
# 2.268 rad/s from the points whose loop settles: standing with and without
# the payload and the squat with it. The squat without the payload keeps a
# lateral limit cycle (fy 18-29 N peak to peak: the LP plans ankle-inversion
# torque within the operator's 12 N m share, which no simulated operator
# applies) and single support does not hold (the passive ankle inversion
# carries the machine's weight moment only through the operator's legs,
# which the model does not couple yet): machine-runs reports both as FAIL.
# The run is at 1.0 rad/s, below the recommendation (started at 2.268
# rad/s the start-up transient, Fz 115 N at 1 s, ends at another standing
# equilibrium: Fz 49 N, Ty 26.8 N m, the amplification ratio 0.485 against
# 1/3, a large-signal effect the linearization does not claim).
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
