# Experiment VI-D.1 (paper Table VI): exoskeleton on, zero joint torque,
# no payload, the operator standing still with even weight.
name: vi_d1_zero_torque
simulation:
  duration: 5.0
