# The second machine (models/exo_s8.yaml: 8 joints, all actuated, URDF) in
# the VI-D.1 setting: exoskeleton on, zero joint torque, no payload, the
# operator standing still with even weight.
plant:
  exoskeleton: package://exo_drake_models/exo_s8.yaml
simulation:
  duration: 5.0
