# The operator squats (pelvis 10 cm down over 2 s, held, back up) with the
# exoskeleton at zero torque and the 11 kg payload attached.
plant:
  payload_attached: true
operator:
  keyframes:
    - {time: 0.0}
    - {time: 1.0}
    - {time: 3.0, pelvis_offset: [0.0, 0.0, -0.10]}
    - {time: 5.0, pelvis_offset: [0.0, 0.0, -0.10]}
    - {time: 7.0}
simulation:
  duration: 8.0
