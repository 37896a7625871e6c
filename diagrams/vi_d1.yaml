# Experiment VI-D.1 (paper Table VI): exoskeleton on, zero joint torque,
# no payload, the operator standing still with even weight.
simulation:
  duration: 5.0
