# Weight shift with the Shared-Body Controller on (alpha0 = 1): even stance,
# onto the left foot, then from the left foot to the right in 2 s (a slow
# version of the transfer of paper Fig. 10), and the unloaded left foot
# lifted by its strap.
# It pauses at an uneven stance (70 % left) from 3.5 to 4.5 s. Steady windows
# for the share checks (from the keyframes, 0.5 s after each change): [0.5,
# 1.0] s even, [2.0, 3.0] s left, [4.0, 4.5] s 70/30, [5.5, 6.3] s right (left
# unloaded, still down); the lift starts at 6.3 s.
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
