"""Programs that produce the paper's figures and tables.

Installed as the subpackage exo_drake.analysis. A program is a module with
`add_arguments(parser)`, `run_from_args(args)` and `main(argv=None)` (run
as `python -m exo_drake.analysis.<module>`); the `exo-drake` command
(cli.py's COMMANDS) reaches each with the same options.
"""
