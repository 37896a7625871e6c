# Experiment VI-D.3 (paper Table VI): gravity compensation (alpha0 = 1)
# with the 11 kg payload hanging behind the backpack (Fig. 7).
plant:
  payload_attached: true
controller:
  enabled: true
  alpha0: 1.0
simulation:
  duration: 6.0
