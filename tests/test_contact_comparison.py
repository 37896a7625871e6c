"""exo-drake contact-comparison: the figures of linearize on each contact
model against SAP's."""

import math

import pytest

from exo_drake.analysis import cli, contact_comparison


def test_the_comparison_finds_each_difference_where_it_is():
    """Hand-made linearize figures: the largest margin difference and where,
    a margin of the other sign, lambda_max's and the recommendation's
    relative differences, a settle verdict that differs; NaN margins (an
    unsettled point) and keys only one run has are left out."""
    sap = {
        "margin_deg_standing_no_payload_ty": 30.0,
        "margin_deg_standing_no_payload_fx": 20.0,
        "margin_deg_single_support_payload_fz": 2.0,
        "margin_deg_squat_payload_ty": math.nan,
        "linearized_lambda_max_standing_ty": 4.0,
        "linearized_lambda_max_standing_ty_fx_fz": 2.0,
        "recommended_bandwidth_standing_no_payload_fx": 1.286,
        "settled_squat_payload": 0.0,
        "only_in_sap": 1.0,
    }
    lagged = {
        "margin_deg_standing_no_payload_ty": 30.5,
        "margin_deg_standing_no_payload_fx": 18.0,
        "margin_deg_single_support_payload_fz": -1.0,
        "margin_deg_squat_payload_ty": 12.0,
        "linearized_lambda_max_standing_ty": 4.2,
        "linearized_lambda_max_standing_ty_fx_fz": 2.0,
        "recommended_bandwidth_standing_no_payload_fx": 1.286,
        "settled_squat_payload": 1.0,
    }
    d = contact_comparison.compare(sap, lagged, "lagged")
    assert d.margin_deg == pytest.approx(3.0)
    assert d.margin_where == "margin_deg_single_support_payload_fz"
    assert d.sign_differs == ["single_support_payload_fz"]
    assert d.lambda_max_rel == pytest.approx(0.05)
    assert d.lambda_max_where == "linearized_lambda_max_standing_ty"
    assert d.recommended_rel == 0.0
    assert d.settled_differs == ["squat_payload"]
    same = contact_comparison.compare(sap, sap, "sap")
    assert (same.margin_deg, same.lambda_max_rel, same.sign_differs) == (0.0, 0.0, [])


def test_the_command_takes_linearizes_options():
    parser = cli.build_parser()
    args = parser.parse_args(
        ["contact-comparison", "--scenario", "exo_s8_d4.yaml", "--points", "standing"]
    )
    assert args.points == ["standing"] and args.out_dir == "out/contact_comparison"
    assert contact_comparison.APPROXIMATIONS[0] == "sap"
