# A walk of four steps (the feet 0.15 m apart along x at each step; the
# last brings them together) with the Shared-Body Controller on (alpha0 =
# 1). For each step the operator shifts onto the stance foot in 0.3 s; the
# strap lifts the swing foot 5 cm (0.15 s), carries it forward to its new
# place (0.3 s), lowers it (0.1 s) and sets it down gently (the last 5 mm
# in 0.1 s); the pelvis follows the mean foot placement.
operator:
  keyframes:
    - {time: 0.00, left_share: 0.5, swing_height: [0, 0], foot_advance: [0, 0], pelvis_offset: [0, 0.0, 0.0]}
    - {time: 0.50, left_share: 0.5, swing_height: [0, 0], foot_advance: [0, 0], pelvis_offset: [0, 0.0, 0.0]}
    - {time: 0.80, left_share: 0, swing_height: [0, 0], foot_advance: [0, 0], pelvis_offset: [0, 0.0, 0.0]}
    - {time: 0.95, left_share: 0, swing_height: [0.05, 0], foot_advance: [0, 0], pelvis_offset: [0, 0.0, 0.0]}
    - {time: 1.25, left_share: 0, swing_height: [0.05, 0], foot_advance: [0.15, 0], pelvis_offset: [0.075, 0.0, 0.0]}
    - {time: 1.35, left_share: 0, swing_height: [0.005, 0], foot_advance: [0.15, 0], pelvis_offset: [0.075, 0.0, 0.0]}
    - {time: 1.45, left_share: 0, swing_height: [0, 0], foot_advance: [0.15, 0], pelvis_offset: [0.075, 0.0, 0.0]}
    - {time: 1.55, left_share: 0, swing_height: [0, 0], foot_advance: [0.15, 0], pelvis_offset: [0.075, 0.0, 0.0]}
    - {time: 1.85, left_share: 1, swing_height: [0, 0], foot_advance: [0.15, 0], pelvis_offset: [0.075, 0.0, 0.0]}
    - {time: 2.00, left_share: 1, swing_height: [0, 0.05], foot_advance: [0.15, 0], pelvis_offset: [0.075, 0.0, 0.0]}
    - {time: 2.30, left_share: 1, swing_height: [0, 0.05], foot_advance: [0.15, 0.3], pelvis_offset: [0.225, 0.0, 0.0]}
    - {time: 2.40, left_share: 1, swing_height: [0, 0.005], foot_advance: [0.15, 0.3], pelvis_offset: [0.225, 0.0, 0.0]}
    - {time: 2.50, left_share: 1, swing_height: [0, 0], foot_advance: [0.15, 0.3], pelvis_offset: [0.225, 0.0, 0.0]}
    - {time: 2.60, left_share: 1, swing_height: [0, 0], foot_advance: [0.15, 0.3], pelvis_offset: [0.225, 0.0, 0.0]}
    - {time: 2.90, left_share: 0, swing_height: [0, 0], foot_advance: [0.15, 0.3], pelvis_offset: [0.225, 0.0, 0.0]}
    - {time: 3.05, left_share: 0, swing_height: [0.05, 0], foot_advance: [0.15, 0.3], pelvis_offset: [0.225, 0.0, 0.0]}
    - {time: 3.35, left_share: 0, swing_height: [0.05, 0], foot_advance: [0.45, 0.3], pelvis_offset: [0.375, 0.0, 0.0]}
    - {time: 3.45, left_share: 0, swing_height: [0.005, 0], foot_advance: [0.45, 0.3], pelvis_offset: [0.375, 0.0, 0.0]}
    - {time: 3.55, left_share: 0, swing_height: [0, 0], foot_advance: [0.45, 0.3], pelvis_offset: [0.375, 0.0, 0.0]}
    - {time: 3.65, left_share: 0, swing_height: [0, 0], foot_advance: [0.45, 0.3], pelvis_offset: [0.375, 0.0, 0.0]}
    - {time: 3.95, left_share: 1, swing_height: [0, 0], foot_advance: [0.45, 0.3], pelvis_offset: [0.375, 0.0, 0.0]}
    - {time: 4.10, left_share: 1, swing_height: [0, 0.05], foot_advance: [0.45, 0.3], pelvis_offset: [0.375, 0.0, 0.0]}
    - {time: 4.40, left_share: 1, swing_height: [0, 0.05], foot_advance: [0.45, 0.45], pelvis_offset: [0.45, 0.0, 0.0]}
    - {time: 4.50, left_share: 1, swing_height: [0, 0.005], foot_advance: [0.45, 0.45], pelvis_offset: [0.45, 0.0, 0.0]}
    - {time: 4.60, left_share: 1, swing_height: [0, 0], foot_advance: [0.45, 0.45], pelvis_offset: [0.45, 0.0, 0.0]}
    - {time: 4.70, left_share: 1, swing_height: [0, 0], foot_advance: [0.45, 0.45], pelvis_offset: [0.45, 0.0, 0.0]}
    - {time: 5.00, left_share: 0.5, swing_height: [0, 0], foot_advance: [0.45, 0.45], pelvis_offset: [0.45, 0.0, 0.0]}
controller:
  enabled: true
  alpha0: 1.0
simulation:
  duration: 6.0
