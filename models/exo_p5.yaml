# The paper's machine (Sec. VI-A): a Sagittarius-P5-like lower body, 12
# joints, 8 actuated; models/make_exo_sdf.py writes the model and says where
# its numbers come from. The passive joints' 15 N m is what the operator is
# expected to supply there (hip rotation, ankle roll).
model: exo_p5.sdf
interface:
  body: backpack_interface
  sensor_joint: backpack_sensor
  sensor_model: weld_reaction
legs:
- side: left
  joints: [left_hip_abduction, left_hip_flexion, left_hip_rotation, left_knee, left_ankle_flexion, left_ankle_roll]
  passive: {left_hip_rotation: 15.0, left_ankle_roll: 15.0}
  foot:
    body: left_foot
    sole_position: [0.04, 0.0, -0.07]
    sole: {source: description, half_length: 0.13, half_width: 0.055}
    fsr_points:
      - [-0.09, -0.035]
      - [-0.09, 0.0]
      - [-0.09, 0.035]
      - [-0.03, -0.035]
      - [-0.03, 0.0]
      - [-0.03, 0.035]
      - [0.03, -0.035]
      - [0.03, 0.0]
      - [0.03, 0.035]
      - [0.09, -0.035]
      - [0.09, 0.0]
      - [0.09, 0.035]
- side: right
  joints: [right_hip_abduction, right_hip_flexion, right_hip_rotation, right_knee, right_ankle_flexion, right_ankle_roll]
  passive: {right_hip_rotation: 15.0, right_ankle_roll: 15.0}
  foot:
    body: right_foot
    sole_position: [0.04, 0.0, -0.07]
    sole: {source: description, half_length: 0.13, half_width: 0.055}
    fsr_points:
      - [-0.09, -0.035]
      - [-0.09, 0.0]
      - [-0.09, 0.035]
      - [-0.03, -0.035]
      - [-0.03, 0.0]
      - [-0.03, 0.035]
      - [0.03, -0.035]
      - [0.03, 0.0]
      - [0.03, 0.035]
      - [0.09, -0.035]
      - [0.09, 0.0]
      - [0.09, 0.035]
effort_limits: {}
payload:
  # VI-D.3/4: 11 kg (110 N) behind the backpack (Fig. 7).
  frame: hip
  offset: [-0.30, 0.0, -0.10]
  mass: 11.0
standing:
  knee_bend: 0.2
  bend: {left_hip_flexion: -0.5, left_knee: 1.0, left_ankle_flexion: -0.5, right_hip_flexion: -0.5, right_knee: 1.0, right_ankle_flexion: -0.5}
calibration:
  # The backpack mass and centre of mass were fitted to this (Fig. 8.A).
  zero_torque_backpack_fz: 300.0
  zero_torque_backpack_ty: 35.0
  operator_mass: 75.0
  source: paper Fig. 8.A, VI-D.1 at 0.2 rad knee bend
