# exo_r10 (10 joints, 8 actuated) in the VI-D.4 setting: amplification
# alpha0 = 3 on the sagittal axes with the description's 11 kg payload, at
# the bandwidth its own linearization recommends (`exo-drake machine-runs
# --prefix exo_r10`, SAP contact): ty 1.286, fx 1.286, fz 2.268 rad/s, the
# same on lagged and similar, from the points whose loop settles: standing
# and the squat, with and without the payload. Single support does not hold
# (the passive ankle inversion carries the machine's weight moment only through
# the operator's legs, which the model does not couple yet): machine-runs
# reports it as FAIL. (On SAP's near-rigid contact the run at 2.268 rad/s
# ended at another standing equilibrium, ratio 0.485; on the soles' own
# compliance it gives 0.354 at 1.0, 1.286 and 2.268 rad/s.)
plant:
  exoskeleton: package://exo_drake_models/exo_r10.yaml
  payload_attached: true
controller:
  enabled: true
  alpha0: 3.0
  bandwidth: 1.2856372747686624
  amplified_axes: [ty, fx, fz]
simulation:
  duration: 8.0
