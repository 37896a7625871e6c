"""Math shared by every block: spatial force transforms (float or AutoDiffXd),
state-space realization helpers, argument validation and geometric
bisection. Imports nothing else of exo_drake."""
