# exo_p5 (exo_p5.yaml) with its actuators unpowered: every actuated
# joint's limit 1 mN m, the operator's share at the passive joints as there.
# The fault campaign's infeasible LP (analysis/faults.py): with a minimum
# normal force of 100 N per foot no torque within these limits holds the
# soles' contact limits, so every tick's LP is infeasible.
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
effort_limits: {left_hip_abduction: 0.001, left_hip_flexion: 0.001, left_knee: 0.001, left_ankle_flexion: 0.001, right_hip_abduction: 0.001, right_hip_flexion: 0.001, right_knee: 0.001, right_ankle_flexion: 0.001}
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
