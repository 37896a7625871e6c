"""Diagram definitions: typed scenario files (*.yaml) and their builders.

Installed as the subpackage exo_drake.diagrams.
"""
