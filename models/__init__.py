"""Robot descriptions (SDFormat) with the package.xml of `exo_drake_models`.

A Python package only so that the files install with exo_drake and can be
located with importlib.resources; see exo_drake.resources.
"""
