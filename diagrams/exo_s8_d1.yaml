# The second machine (models/exo_s8.yaml: 8 joints, all actuated, URDF) in
# the VI-D.1 setting: exoskeleton on, zero joint torque, no payload, the
# operator standing still with even weight. Its contact is solved by TAMSI:
# with both feet down its legs hold the hip rigidly in three directions, the
# settled loop is exactly at rest, and SAP accepts its warm start for the
# small perturbations a linearization differences (the step of the whole
# loop does not change below ~1e-2 N); TAMSI's Newton iterations resolve
# them (the machine's own scenarios all use it, so one model is simulated
# and linearized).
plant:
  exoskeleton: package://exo_drake_models/exo_s8.yaml
  multibody:
    discrete_contact_approximation: tamsi
simulation:
  duration: 5.0
