"""exo_drake: strength-amplification control for exoskeletons on Drake.

An open implementation of the amplification shaping framework (Thomas et
al., "An Amplification Shaping Framework for Exoskeletal Human Strength
Augmentation"): the amplification filter K(s), the complex-stiffness human,
actuator imperfection eta(s), Drake diagrams that use them, and the human
phase margin analysis of their linearizations.
"""

__version__ = "0.1.0"
