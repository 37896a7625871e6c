# Weight shift from the left foot to the right in 0.2 s (paper Fig. 10),
# then a lift of the unloaded left foot by its strap; zero torque.
operator:
  keyframes:
    - {time: 0.0, left_share: 1.0}
    - {time: 1.5, left_share: 1.0}
    - {time: 1.7, left_share: 0.0}
    - {time: 2.5, left_share: 0.0}
    - {time: 3.0, left_share: 0.0, swing_height: [0.05, 0.0]}
simulation:
  duration: 4.0
