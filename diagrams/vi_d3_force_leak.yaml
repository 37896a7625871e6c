# VI-D.3 with a force leak (paper Sec. VI-E): 90 % of the backpack's
# vertical load reaches the operator by a path the F/T sensor does not see
# (the paper suspects one: its 110 N payload did not show in the sensed Fz
# although the operator felt it). The true load is logged beside the reading
# (backpack_true_fz).
plant:
  payload_attached: true
sensors:
  force_leak: [0.0, 0.0, 0.0, 0.0, 0.0, 0.9]
controller:
  enabled: true
  alpha0: 1.0
simulation:
  duration: 6.0
