# A generic lower-body powered exoskeleton, structurally unlike exo_p5: a
# URDF with 4 actuated joints per leg (hip abduction, hip flexion, knee,
# ankle) and no passive joints, sized for a 1.65 m operator, 22.6 kg in all.
# models/make_exo_urdf.py writes the model and says where its numbers come
# from (Winter's segment ratios; masses and effort limits assumed, of the
# order of published powered exoskeletons). Not calibrated to any backpack
# load.
model: exo_s8.urdf  # relative to this file
interface:
  body: torso_interface  # the floating body the operator's backpack holds
  sensor_joint: hip_ft_sensor  # the weld whose reaction is the F/T reading (child frame: the hip centre)
legs:
- side: left
  joints: [l_hip_abd, l_hip_flex, l_knee, l_ankle]  # torso down
  passive: {}  # none: every joint is actuated
  foot:
    body: l_foot
    sole_position: [0.05, 0.0, -0.064]  # sole centre in the foot frame, m
    sole: {source: description, half_length: 0.125, half_width: 0.045}
    # 12 insole sensors, 4 along x by 3 across, in the sole frame, m (exo_p5's
    # layout scaled to this sole).
    fsr_points:
      - [-0.087, -0.029]
      - [-0.087, 0.0]
      - [-0.087, 0.029]
      - [-0.029, -0.029]
      - [-0.029, 0.0]
      - [-0.029, 0.029]
      - [0.029, -0.029]
      - [0.029, 0.0]
      - [0.029, 0.029]
      - [0.087, -0.029]
      - [0.087, 0.0]
      - [0.087, 0.029]
- side: right
  joints: [r_hip_abd, r_hip_flex, r_knee, r_ankle]  # torso down
  passive: {}  # none: every joint is actuated
  foot:
    body: r_foot
    sole_position: [0.05, 0.0, -0.064]  # sole centre in the foot frame, m
    sole: {source: description, half_length: 0.125, half_width: 0.045}
    # 12 insole sensors, 4 along x by 3 across, in the sole frame, m (exo_p5's
    # layout scaled to this sole).
    fsr_points:
      - [-0.087, -0.029]
      - [-0.087, 0.0]
      - [-0.087, 0.029]
      - [-0.029, -0.029]
      - [-0.029, 0.0]
      - [-0.029, 0.029]
      - [0.029, -0.029]
      - [0.029, 0.0]
      - [0.029, 0.029]
      - [0.087, -0.029]
      - [0.087, 0.0]
      - [0.087, 0.029]
effort_limits: {}  # overrides of the model's limits, N m
payload:
  frame: pelvis
  offset: [-0.28, 0.0, -0.10]
  mass: 11.0
standing:
  knee_bend: 0.2
  bend: {l_hip_flex: -0.5, l_knee: 1.0, l_ankle: -0.5, r_hip_flex: -0.5, r_knee: 1.0, r_ankle: -0.5}
