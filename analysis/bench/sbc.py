"""Benchmark: one Shared-Body Controller tick, measured side by side.

Samples standing and weight-shift states (knee bend 0.05-0.6 rad, every
joint perturbed by up to 0.05 rad, weight share single-support or uniform,
desired wrenches up to 50 N / 10 N m) and
prints `name: value` lines: the tick (reaction map + LP update + solve)
median and 99th percentile in ms, the same tick with priorities
"lexicographic" (Table V's six levels in sequence, LexicographicLP) and
its ratio to the weighted tick, the LPs it solves per tick and how often
it fell back to the weighted LP; the speed-up over building the program
every tick, over the lexicographic reference (one LP per priority level)
and over scipy's HiGHS (linprog) on the same LPs, and how often the
weighted LP reaches the lexicographic optimum at every level, with Table
V's weights and (a diagnostic of the weights, not of the solver) with the
same priority order at level ratios of 1e2 and 1e3.
"""

import time

import numpy as np
from pydrake.systems.framework import DiagramBuilder
from scipy.optimize import linprog

from exo_drake.analysis._common import print_figures, program_main
from exo_drake.control.interfoot import (
    InterFootConfig,
    MakeInterFootDecomposition,
    dead_zone_widths,
)
from exo_drake.control.sbc.lexicographic import (
    CompareWithLexicographic,
    SolveLexicographic,
    priority_levels,
    program_to_dense,
)
from exo_drake.control.sbc.lp import SbcWeights, SharedBodyLP
from exo_drake.control.sbc.model import ExoControllerModel
from exo_drake.machine.exoskeleton import AddExoskeleton, ExoPlantConfig


def sample_states(n, seed=0):
    """(q, G_inv, target, widths, loaded) for n sampled operating points."""
    rng = np.random.default_rng(seed)
    exo = AddExoskeleton(DiagramBuilder())
    model = ExoControllerModel(ExoPlantConfig())
    config = InterFootConfig()
    states = []
    for _ in range(n):
        q = exo.standing_positions(rng.uniform(0.05, 0.6))
        joints = exo.joint_position_indices()
        q[joints] += rng.uniform(-0.05, 0.05, len(joints))  # uneven, leaning
        poses = model.sole_poses(q)
        w1 = float(rng.choice([0.0, 1.0, rng.uniform()]))
        d = MakeInterFootDecomposition(*poses, w1, 1 - w1, config)
        target = rng.uniform(-1, 1, 6) * [10, 10, 10, 50, 50, 50]
        states.append(
            (
                q,
                d.G_inv,
                target,
                dead_zone_widths(w1, 1 - w1, config),
                [w1 > 0.02, w1 < 0.98],
            )
        )
    return model, states


def _lp(model, weights=None):
    machine = model.machine
    return SharedBodyLP(
        weights, sole=machine.sole, torque_limits=machine.torque_limits()
    )


def _linprog(lp):
    """Solve the LP currently held in `lp` with HiGHS (same rows and bounds)."""
    c, A_ub, b_ub, bounds = program_to_dense(lp.prog)
    return linprog(c, A_ub=A_ub, b_ub=b_ub, bounds=bounds, method="highs")


def _tick(model, lp, state):
    q, G_inv, target, widths, loaded = state
    lp.update(model.reaction_map(q), G_inv, target, widths, loaded)
    return lp.solve()


def _rebuild(model, lp, state):
    return _tick(model, _lp(model), state)


def _highs(model, lp, state):
    q, G_inv, target, widths, loaded = state
    lp.update(model.reaction_map(q), G_inv, target, widths, loaded)
    return _linprog(lp)


def _lexicographic(model, lp, state):
    q, G_inv, target, widths, loaded = state
    lp.update(model.reaction_map(q), G_inv, target, widths, loaded)
    return SolveLexicographic(lp)


def _strict_tick(model, lp, state):
    """The controller's tick with priorities "lexicographic"."""
    lp.priorities = "lexicographic"
    try:
        return _tick(model, lp, state)
    finally:
        lp.priorities = "weighted"


METHODS = dict(
    tick=_tick,
    rebuild=_rebuild,
    linprog=_highs,
    lexicographic=_lexicographic,
    strict_tick=_strict_tick,
)


def time_methods(model, states, *, rounds=2):
    """(seconds per call of each method over every state, the strict
    ticks' solutions). Each method runs over all states in turn (as a
    controller runs ticks back to back), and the passes alternate `rounds`
    times so drift hits all methods alike."""
    times = {name: [] for name in METHODS}
    strict = []
    lp = _lp(model)
    for k in range(rounds):
        for name, method in METHODS.items():
            for state in states:
                start = time.perf_counter()
                solution = method(model, lp, state)
                times[name].append(time.perf_counter() - start)
                if name == "strict_tick" and k == 0:
                    strict.append(solution)
    return {name: np.array(t) for name, t in times.items()}, strict


def agreement(model, states, weights=None):
    """(agreements, inversions, reference failures) over the states."""
    lp = _lp(model, weights)
    agree = inversions = failures = 0
    for state in states:
        solution = _tick(model, lp, state)
        try:
            comparison = CompareWithLexicographic(lp, solution)
        except RuntimeError:
            failures += 1
            continue
        agree += comparison.agree
        inversions += comparison.inversion
    return agree, inversions, failures


def separated_weights(ratio, base=None):
    """Table V's priority order with every level `ratio` times the next
    (the paper, Sec. V-C: the weighted LP tends to the lexicographic
    optimum as the ratios grow)."""
    w = (base or SbcWeights()).vector()
    levels = priority_levels(w)
    for k, level in enumerate(levels):
        w[level] = float(ratio) ** (len(levels) - 1 - k)
    return SbcWeights(
        inter_foot=list(w[0:6]),
        amplification=list(w[6:12]),
        limit_penalty=list(w[12:18]),
    )


def run(*, samples=1000):
    model, states = sample_states(samples)
    times, strict = time_methods(model, states)
    agree, inversions, reference_failures = agreement(model, states)
    ticks = times["tick"]
    results = {
        "lp_tick_median_ms": 1e3 * np.median(ticks),
        "lp_tick_p99_ms": 1e3 * np.percentile(ticks, 99),
        # priorities "lexicographic" (LexicographicLP), the same tick else.
        "lexicographic_tick_median_ms": 1e3 * np.median(times["strict_tick"]),
        "lexicographic_tick_p99_ms": 1e3 * np.percentile(times["strict_tick"], 99),
        "lexicographic_over_weighted": np.median(times["strict_tick"])
        / np.median(ticks),
        "lexicographic_lp_solves_median": np.median([s.lp_solves for s in strict]),
        "lexicographic_fallbacks": sum(
            s.success and not s.lexicographic for s in strict
        ),
        "speedup_vs_rebuild": np.median(times["rebuild"]) / np.median(ticks),
        "speedup_vs_lexicographic": np.median(times["lexicographic"])
        / np.median(ticks),
        "speedup_vs_linprog": np.median(times["linprog"]) / np.median(ticks),
        # Over the samples where the lexicographic reference solved.
        "lexicographic_agreement": agree / max(samples - reference_failures, 1),
        "priority_inversions": inversions,
        "lexicographic_reference_failures": reference_failures,
        "lp_samples": samples,
    }
    for ratio in (1e2, 1e3):
        agree, _, failures = agreement(model, states, separated_weights(ratio))
        key = f"lexicographic_agreement_level_ratio_{ratio:.0e}".replace("+0", "")
        results[key] = agree / max(samples - failures, 1)
    print_figures(results)
    return results


def add_arguments(parser):
    """The command-line options."""
    parser.add_argument(
        "--samples", type=int, default=1000, help="sampled operating points"
    )
    return parser


def run_from_args(args):
    return run(samples=args.samples)


def main(argv=None):
    return program_main(__doc__, add_arguments, run_from_args, argv)


if __name__ == "__main__":
    main()
