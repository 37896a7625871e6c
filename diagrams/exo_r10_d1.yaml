# The third machine (models/exo_r10.yaml: a ROS-style URDF, 10 joints, 8
# actuated, passive ankle inversion) in the VI-D.1 setting: exoskeleton on,
# zero joint torque, no payload, the operator standing still with even
# weight. Drake's default contact solver (SAP).
plant:
  exoskeleton: package://exo_drake_models/exo_r10.yaml
simulation:
  duration: 5.0
