# exo_r10 (10 joints, 8 actuated): the weight shift of
# weight_shift_slow.yaml with the Shared-Body Controller on (alpha0 = 1):
# even stance, onto the left foot, a pause at 70 % left, then onto the right
# foot, and the unloaded left foot lifted by its strap. Steady windows (0.5 s
# after each change): [0.5, 1.0] s even, [2.0, 3.0] s left, [4.0, 4.5] s
# 70/30, [5.5, 6.3] s right.
plant:
  exoskeleton: package://exo_drake_models/exo_r10.yaml
operator:
  keyframes:
    - {time: 0.0, left_share: 0.5}
    - {time: 1.0, left_share: 0.5}
    - {time: 1.5, left_share: 1.0}
    - {time: 3.0, left_share: 1.0}
    - {time: 3.5, left_share: 0.7}
    - {time: 4.5, left_share: 0.7}
    - {time: 5.0, left_share: 0.0}
    - {time: 6.3, left_share: 0.0}
    - {time: 6.8, left_share: 0.0, swing_height: [0.05, 0.0]}
controller:
  enabled: true
  alpha0: 1.0
simulation:
  duration: 7.8
