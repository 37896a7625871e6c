# Stepping in place with the Shared-Body Controller on (alpha0 = 1): the
# operator shifts onto one foot in 0.3 s, lifts the other 5 cm by its strap
# and sets it down, then the same on the other side; three steps a side.
operator:
  keyframes:
    - {time: 0.0, left_share: 0.5}
    - {time: 0.5, left_share: 0.5}
    - {time: 0.8, left_share: 0.0}
    - {time: 0.9, left_share: 0.0}
    - {time: 1.1, left_share: 0.0, swing_height: [0.05, 0.0]}
    - {time: 1.3, left_share: 0.0}
    - {time: 1.4, left_share: 0.0}
    - {time: 1.7, left_share: 1.0}
    - {time: 1.8, left_share: 1.0}
    - {time: 2.0, left_share: 1.0, swing_height: [0.0, 0.05]}
    - {time: 2.2, left_share: 1.0}
    - {time: 2.3, left_share: 1.0}
    - {time: 2.6, left_share: 0.0}
    - {time: 2.7, left_share: 0.0}
    - {time: 2.9, left_share: 0.0, swing_height: [0.05, 0.0]}
    - {time: 3.1, left_share: 0.0}
    - {time: 3.2, left_share: 0.0}
    - {time: 3.5, left_share: 1.0}
    - {time: 3.6, left_share: 1.0}
    - {time: 3.8, left_share: 1.0, swing_height: [0.0, 0.05]}
    - {time: 4.0, left_share: 1.0}
    - {time: 4.1, left_share: 1.0}
    - {time: 4.4, left_share: 0.0}
    - {time: 4.5, left_share: 0.0}
    - {time: 4.7, left_share: 0.0, swing_height: [0.05, 0.0]}
    - {time: 4.9, left_share: 0.0}
    - {time: 5.0, left_share: 0.0}
    - {time: 5.3, left_share: 1.0}
    - {time: 5.4, left_share: 1.0}
    - {time: 5.6, left_share: 1.0, swing_height: [0.0, 0.05]}
    - {time: 5.8, left_share: 1.0}
    - {time: 5.9, left_share: 1.0}
    - {time: 6.2, left_share: 0.5}
controller:
  enabled: true
  alpha0: 1.0
simulation:
  duration: 7.0
