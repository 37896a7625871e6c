"""The human: the complex-stiffness operator of Definition 2 and its rational
realization, and the simulated operator who wears the machine (posture
schedule, backpack spring, foot loads). Depends on exo_drake.machine."""
