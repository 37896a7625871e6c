"""Strict priorities against Table V's weights in closed loop (beyond the
paper), for `exo-drake reproduce`.

The weight shifts, stepping in place and the VI-D.4 variant run twice:
with the paper's weighted LP (controller.check_priorities on, which solves
the lexicographic optimum of every tick's data beside it and counts the
ticks whose weighted optimum gave up a higher priority level for a lower
one) and with controller.priorities: lexicographic (DIR/<run>_lexicographic).
`priority_results(DIR)` compares the two from their logs: inversion events
per run, lexicographic fallbacks, LPs per tick, and how far the backpack
wrench and the foot loads of the two modes differ over the run.
"""

import json
from pathlib import Path

import numpy as np

from exo_drake.analysis.paper.reproduce_results import _load

#: Runs made in both modes.
PRIORITY_RUNS = (
    "weight_shift_fast",
    "weight_shift_slow",
    "stepping_in_place",
    "vi_d4_shared_slow",
)
LEXICOGRAPHIC_SUFFIX = "_lexicographic"
#: Merged onto the weighted runs' scenarios: the diagnostic only (the
#: command is the weighted LP's, unchanged).
CHECK_PRIORITIES = "{controller: {check_priorities: true}}"
LEXICOGRAPHIC = "{controller: {priorities: lexicographic}}"
#: Compared between the modes: the backpack wrench (measured, hip frame)
#: and the feet's ground normal forces (world z).
BACKPACK = ("backpack_fz", "backpack_ty", "backpack_fx")
FOOT_LOADS = ("grf_left_z", "grf_right_z")


def lexicographic_run(run):
    return run + LEXICOGRAPHIC_SUFFIX


def _rtf(out, run):
    path = out / run / "summary.json"
    if not path.exists():
        return float("nan")
    summary = json.loads(path.read_text())
    return summary["duration_s"] / summary["wall_time_s"]


def _difference(a, b):
    d = np.asarray(b) - np.asarray(a)
    return float(np.max(np.abs(d))), float(np.sqrt(np.mean(d**2)))


def compare_modes(weighted, strict, period):
    """The figures of one run in both modes, from their logs."""
    ticks = round(weighted.time[-1] / period)
    figures = {
        "ticks": float(ticks),
        "priority_inversions": float(weighted["sbc_priority_inversions"][-1]),
        "lexicographic_fallbacks": float(strict["sbc_lexicographic_fallbacks"][-1]),
        "lexicographic_lp_solves_mean": float(np.mean(strict["sbc_lp_solves"][1:])),
        "lexicographic_lp_solves_max": float(np.max(strict["sbc_lp_solves"][1:])),
    }
    figures["priority_inversion_share"] = figures["priority_inversions"] / ticks
    for name in BACKPACK + FOOT_LOADS:
        peak, rms = _difference(weighted[name], strict[name])
        figures[f"{name}_max_difference"] = peak
        figures[f"{name}_rms_difference"] = rms
    return figures


def priority_results(out_dir):
    """{run: figures} for each PRIORITY_RUNS run with both logs in DIR."""
    out = Path(out_dir)
    results = {}
    for run in PRIORITY_RUNS:
        strict_run = lexicographic_run(run)
        if not all((out / r / "log.npz").exists() for r in (run, strict_run)):
            continue
        (weighted, scenario), (strict, _) = _load(out, run), _load(out, strict_run)
        figures = compare_modes(weighted, strict, scenario.controller.period)
        figures["weighted_rtf"] = _rtf(out, run)
        figures["lexicographic_rtf"] = _rtf(out, strict_run)
        results[run] = figures
    return results


def report_lines(results):
    """The report.md section of `priority_results`."""
    lines = [
        "",
        "## Strict priorities (controller.priorities: lexicographic) against "
        "Table V's weights",
        "",
        "Each run in both modes. Inversions: ticks of the weighted run whose "
        "optimum gave up a higher priority level for a lower one (against the "
        "lexicographic optimum of the same tick's data). Differences: "
        "lexicographic minus weighted over the run, max |.| and RMS.",
        "",
        "| run | inversions (share of ticks) | lexicographic fallbacks | "
        "LPs per tick (mean, max) | backpack Fz (N) | backpack Ty (N m) | "
        "foot loads z (N) | real-time factor (weighted, lexicographic) |",
        "| --- | --- | --- | --- | --- | --- | --- | --- |",
    ]
    for run, f in results.items():
        feet = max(f[f"{n}_max_difference"] for n in FOOT_LOADS)
        feet_rms = max(f[f"{n}_rms_difference"] for n in FOOT_LOADS)
        lines.append(
            f"| {run} | {f['priority_inversions']:.0f} "
            f"({100 * f['priority_inversion_share']:.1f} %) | "
            f"{f['lexicographic_fallbacks']:.0f} | "
            f"{f['lexicographic_lp_solves_mean']:.1f}, "
            f"{f['lexicographic_lp_solves_max']:.0f} | "
            f"{f['backpack_fz_max_difference']:.3g}, "
            f"{f['backpack_fz_rms_difference']:.3g} | "
            f"{f['backpack_ty_max_difference']:.3g}, "
            f"{f['backpack_ty_rms_difference']:.3g} | "
            f"{feet:.3g}, {feet_rms:.3g} | "
            f"{f['weighted_rtf']:.2f}, {f['lexicographic_rtf']:.2f} |"
        )
    return lines
