"""Frequency-domain analysis: the human phase margin (Definition 2) and
bandwidth limits, linearization of Drake diagrams into python-control
systems (by AutoDiff or by differences of a whole step), the exoskeleton
loop's C_H, robust bandwidth tuning, the multisine probe, and plots."""
