# Experiment VI-D.2 (paper Table VI): Shared-Body Controller on with
# alpha0 = 1 (gravity compensation, no amplification), no payload.
controller:
  enabled: true
  alpha0: 1.0
simulation:
  duration: 5.0
