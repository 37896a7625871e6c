"""exo-drake contact-comparison: the linearization on each contact model.

Runs `exo-drake linearize` (the same options) once per discrete contact
approximation of Drake's MultibodyPlant (SAP, the scenario's default, then
lagged and similar: `plant.multibody.discrete_contact_approximation`) into
DIR/<approximation>/, and compares every other run with SAP's: per figure
group, the largest difference of the human phase margins (deg; every
point, axis and payload, against the scenario's operator), of the
linearized lambda_max (relative) and of the recommended bandwidths
(relative), and the points whose settle verdict or margin sign differs.
Writes DIR/contact_comparison.json; prints the figures.

The certification's claim is that the linearized loop does not depend on
the contact solver's internals (docs/linearization.md): margins within 2
deg and lambda_max within 5 % across the three, or a difference that is
the contact models' own physics.
"""

import json
import math
from dataclasses import asdict, dataclass, field
from pathlib import Path

from exo_drake.analysis import linearize
from exo_drake.analysis._common import (
    check_output_folder,
    print_figures,
    program_main,
    run_options,
)
from exo_drake.diagrams.scenario import ScenarioOverrides, scenario_texts

#: The approximations compared, the reference first (Drake's default).
APPROXIMATIONS = ("sap", "lagged", "similar")


@dataclass
class ContactDifference:
    """One approximation's figures against the reference's."""

    approximation: str
    margin_deg: float = 0.0  # the largest |margin difference|
    margin_where: str = ""
    lambda_max_rel: float = 0.0  # the largest relative lambda_max difference
    lambda_max_where: str = ""
    recommended_rel: float = 0.0
    recommended_where: str = ""
    sign_differs: list[str] = field(default_factory=list)  # margins of other signs
    settled_differs: list[str] = field(default_factory=list)


def _finite(*values):
    return all(isinstance(v, float | int) and math.isfinite(v) for v in values)


def _largest(current, where, difference, key):
    return (difference, key) if difference > current else (current, where)


def compare(reference, other, approximation):
    """ContactDifference of `other`'s linearize figures against the
    `reference` run's (dicts of linearize.json's "figures")."""
    out = ContactDifference(approximation)
    for key, ref in reference.items():
        value = other.get(key)
        if value is None:
            continue
        if key.startswith("settled_") and value != ref:
            out.settled_differs.append(key.removeprefix("settled_"))
        if not _finite(ref, value):
            continue
        if key.startswith("margin_deg_"):
            out.margin_deg, out.margin_where = _largest(
                out.margin_deg, out.margin_where, abs(value - ref), key
            )
            if (value > 0.0) != (ref > 0.0):
                out.sign_differs.append(key.removeprefix("margin_deg_"))
        relative = abs(value / ref - 1.0) if ref else abs(value)
        if key.startswith("linearized_lambda_max_"):
            out.lambda_max_rel, out.lambda_max_where = _largest(
                out.lambda_max_rel, out.lambda_max_where, relative, key
            )
        if key.startswith("recommended_bandwidth_"):
            out.recommended_rel, out.recommended_where = _largest(
                out.recommended_rel, out.recommended_where, relative, key
            )
    return out


def run(*, out_dir="out/contact_comparison", scenario_text=None, **options):
    """linearize.run per approximation (its options), then compare; returns
    {approximation: ContactDifference} of lagged and similar against SAP."""
    check_output_folder(out_dir)
    figures = {}
    for approximation in APPROXIMATIONS:
        contact = ScenarioOverrides(
            plant=dict(multibody=dict(discrete_contact_approximation=approximation))
        )
        figures[approximation], _ = linearize.run(
            out_dir=str(Path(out_dir) / approximation),
            scenario_text=[*scenario_texts(scenario_text), contact],
            **options,
        )
    reference = figures[APPROXIMATIONS[0]]
    differences = {a: compare(reference, figures[a], a) for a in APPROXIMATIONS[1:]}
    Path(out_dir, "contact_comparison.json").write_text(
        json.dumps({a: asdict(d) for a, d in differences.items()}, indent=1)
    )
    printed = {}
    for a, d in differences.items():
        printed[f"{a}_margin_max_diff_deg"] = d.margin_deg
        printed[f"{a}_lambda_max_max_rel_diff"] = d.lambda_max_rel
        printed[f"{a}_recommended_max_rel_diff"] = d.recommended_rel
        printed[f"{a}_margin_sign_differs"] = len(d.sign_differs)
        printed[f"{a}_settled_differs"] = len(d.settled_differs)
    print_figures(printed)
    return differences


def add_arguments(parser):
    """linearize's options, the output folder's default here."""
    linearize.add_arguments(parser)
    parser.set_defaults(out_dir="out/contact_comparison")
    return parser


def run_from_args(args):
    return run(**run_options(args))


def main(argv=None):
    return program_main(__doc__, add_arguments, run_from_args, argv)


if __name__ == "__main__":
    main()
