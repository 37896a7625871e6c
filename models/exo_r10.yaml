# A third machine, written as a ROS export is (models/exo_r10.urdf, by
# models/make_exo_r10_urdf.py, which says where its numbers come from:
# Winter's segment ratios for a 1.80 m operator, Bell et al.'s hip joint
# centres; masses, effort limits and damping assumed): a floating
# base_link, 5 joints per leg (hip abduction, hip flexion, knee and ankle
# flexion actuated through URDF transmissions; ankle inversion passive),
# massless frame links (soles, toes, heels, a camera), 28.7 kg in all. Not
# calibrated to any backpack load.
model: exo_r10.urdf  # relative to this file
interface:
  body: base_link  # the floating root link the operator's backpack holds
  sensor_joint: ft_sensor_joint  # the F/T weld (child pelvis_link: the hip centre)
legs:
- side: left
  joints: [l_hip_aa_joint, l_hip_fe_joint, l_knee_joint, l_ankle_fe_joint, l_ankle_inv_joint]
  # No actuator at ankle inversion: the torque the operator is expected to
  # supply there (assumed, of exo_p5's 15 N m order), N m.
  passive: {l_ankle_inv_joint: 12.0}
  foot:
    body: l_foot_link
    sole_position: [0.058, 0.0, -0.07]  # sole centre in the foot frame, m (l_sole_link)
    sole: {source: description, half_length: 0.137, half_width: 0.05}
    # 12 insole sensors, 4 along x by 3 across, in the sole frame, m (exo_p5's
    # layout scaled to this sole).
    fsr_points:
      - [-0.095, -0.032]
      - [-0.095, 0.0]
      - [-0.095, 0.032]
      - [-0.032, -0.032]
      - [-0.032, 0.0]
      - [-0.032, 0.032]
      - [0.032, -0.032]
      - [0.032, 0.0]
      - [0.032, 0.032]
      - [0.095, -0.032]
      - [0.095, 0.0]
      - [0.095, 0.032]
- side: right
  joints: [r_hip_aa_joint, r_hip_fe_joint, r_knee_joint, r_ankle_fe_joint, r_ankle_inv_joint]
  passive: {r_ankle_inv_joint: 12.0}
  foot:
    body: r_foot_link
    sole_position: [0.058, 0.0, -0.07]
    sole: {source: description, half_length: 0.137, half_width: 0.05}
    fsr_points:
      - [-0.095, -0.032]
      - [-0.095, 0.0]
      - [-0.095, 0.032]
      - [-0.032, -0.032]
      - [-0.032, 0.0]
      - [-0.032, 0.032]
      - [0.032, -0.032]
      - [0.032, 0.0]
      - [0.032, 0.032]
      - [0.095, -0.032]
      - [0.095, 0.0]
      - [0.095, 0.032]
effort_limits: {}  # none: the URDF's <limit effort> of each transmission's joint
payload:
  # 11 kg behind the backpack, as exo_p5's and exo_s8's (Sec. VI-D.3).
  frame: pelvis_link
  offset: [-0.30, 0.0, -0.08]
  mass: 11.0
standing:
  knee_bend: 0.2
  bend: {l_hip_fe_joint: -0.5, l_knee_joint: 1.0, l_ankle_fe_joint: -0.5, r_hip_fe_joint: -0.5, r_knee_joint: 1.0, r_ankle_fe_joint: -0.5}
