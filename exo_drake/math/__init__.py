"""Math shared by every block: spatial force transforms (float or AutoDiffXd),
state-space realization helpers and argument validation. Imports nothing else
of exo_drake."""
