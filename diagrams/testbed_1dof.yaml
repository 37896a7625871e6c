# The paper's one-DOF amplification testbed (Fig. 2.A-G), default scenario.
# Every field is optional (defaults and their sources: diagrams/testbed_1dof.py).
model_url: package://exo_drake_models/testbed_1dof.sdf
mass: 30.0                     # kg, exoskeleton inertia (Fig. 8.A: ~300 N)
amplification:
  alpha0: 3.0                  # VI-D.4
  bandwidth: 3.6275987284684357  # rad/s = 2 pi / sqrt(3): zeros at 1 Hz
  zeta: 0.7
actuator:
  torque_bandwidth: 125.66370614359172  # rad/s = 2 pi 20 Hz
  damping_ratio: 0.7
  delay: 0.003                 # s
  pade_order: 4
human:
  stiffness: [10000.0]         # N/m (one axis)
  phase_lag_deg: -20.0         # degrees
  realization_centre: 0.0      # rad/s; 0 = at the human crossover
  realization_sections: 4
  realization_fit_decades: 6.0
