"""Programs that produce the paper's figures and tables.

Installed as the subpackage exo_drake.analysis; each module has a `main()`
and is reachable through the `exo-drake` command.
"""
