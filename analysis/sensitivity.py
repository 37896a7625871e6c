"""exo-drake sensitivity: what limits the amplification bandwidth.

From the linearized closed loop (exo_drake.frequency.exo_linearization) at
VI-D.4's operating point (standing, the scenario's payload), with the
scenario's amplified axes: the maximum stable bandwidth lambda_max and each
sagittal axis's human phase margin at the bandwidth VI-D.4 ran at
(diagrams/vi_d4.yaml's, 3.63 rad/s), as each
model parameter of PARAMETERS moves to the low and the high end of its
plausible range while the others keep their defaults, and the elasticity
d ln(lambda_max) / d ln(p) at the default (central differences at p (1 +-
ELASTICITY_STEP), numeric parameters only). The ranges and their sources
are the parameter table of docs/model.md.

Jobs (one linearizer each) run on a local process pool or a Dask cluster
(--scheduler), as `exo-drake tune`. Writes DIR/sensitivity.json and
DIR/tornado.png (low and high lambda_max per parameter about the default).
--reduced: the low and high ends only (no elasticities), for reproduce.
"""

import json
import math
from dataclasses import asdict, dataclass

import numpy as np

from exo_drake.analysis._common import (
    VI_D4_VARIANT,
    add_exo_scenario_argument,
    check_output_folder,
    finite_json,
    output_folder,
    parallel_executor,
    program_main,
    run_options,
    save_figure,
)
from exo_drake.diagrams.scenario import LoadScenario, ScenarioOverrides

ELASTICITY_STEP = 0.1
#: The scenario of VI-D.4 as the paper ran it: its bandwidth is where the
#: margins are taken.
PAPER_SCENARIO = "vi_d4.yaml"
#: The lowest bandwidth searched, rad/s: a loop unstable there is reported
#: with lambda_max = LOWEST (its growth is not the amplification's).
LOWEST = 0.1
SAGITTAL = ("ty", "fx", "fz")


@dataclass(frozen=True)
class Parameter:
    """A model parameter, where a scenario sets it, and its plausible range
    (the parameter table of docs/model.md gives the sources)."""

    name: str
    unit: str
    # The scenario section it lives in, as ScenarioOverrides' nesting: a
    # path of keys; an int step indexes a list (the stiffness per axis).
    path: tuple
    low: object
    high: object
    numeric: bool = True
    # The factors of the default the elasticity is taken between (a delay
    # must stay a whole number of plant steps: one step either side).
    elasticity_factors: tuple = (1.0 - ELASTICITY_STEP, 1.0 + ELASTICITY_STEP)


PARAMETERS = (
    Parameter("operator stiffness ty", "N m/rad", ("human", "stiffness", 1), 0.5, 2.0),
    Parameter("operator stiffness fx", "N/m", ("human", "stiffness", 3), 0.5, 2.0),
    Parameter("operator stiffness fz", "N/m", ("human", "stiffness", 5), 0.5, 2.0),
    Parameter("operator phase lag", "deg", ("human", "phase_lag_deg"), -35.0, -10.0),
    Parameter(
        "actuator torque bandwidth",
        "rad/s",
        ("actuators", "torque_bandwidth"),
        2 * math.pi * 10,
        2 * math.pi * 40,
    ),
    Parameter("actuator damping ratio", "-", ("actuators", "damping_ratio"), 0.5, 1.0),
    Parameter(
        "actuator delay",
        "s",
        ("actuators", "delay"),
        0.001,
        0.005,
        elasticity_factors=(2.0 / 3.0, 4.0 / 3.0),  # 2 and 4 ms about 3 ms
    ),
    Parameter("payload mass", "kg", ("plant", "payload_mass"), 0.0, 22.0),
    Parameter(
        "contact model (operator's weight counted)",
        "-",
        ("controller", "limits", "count_operator_weight"),
        False,
        True,
        numeric=False,
    ),
    Parameter(
        "LP friction coefficient", "-", ("controller", "limits", "friction"), 0.3, 0.8
    ),
    Parameter("knee bend", "rad", ("simulation", "knee_bend"), 0.1, 0.5),
)


def default_value(scenario, parameter):
    value = scenario
    for key in parameter.path:
        value = value[key] if isinstance(key, int) else getattr(value, key)
    if parameter.path[-1] == "knee_bend" and value is None:
        value = scenario.knee_bend()
    if parameter.path[-1] == "payload_mass" and value is None:
        value = scenario.plant.payload()[0]
    return value


def _value(scenario, parameter, end):
    """The parameter's value at `end` ("low", "high") or a factor of its
    default (a float)."""
    default = default_value(scenario, parameter)
    if isinstance(end, float):
        return default * end
    bound = getattr(parameter, end)
    if parameter.path[:2] == ("human", "stiffness"):
        return default * bound  # a factor of the default stiffness
    return bound


def override(scenario, parameter, value):
    """YAML text setting one parameter (ScenarioOverrides' form)."""
    *sections, last = parameter.path
    if isinstance(last, int):  # an entry of a list: the whole list, changed
        values = list(default_value(scenario, _parent(parameter)))
        values[last] = float(value)
        *sections, last = sections
        value = values
    nested = value if not isinstance(value, np.generic) else value.item()
    for key in reversed([*sections[1:], last]):
        nested = {key: nested}
    return ScenarioOverrides(**{sections[0]: nested})


def _parent(parameter):
    return Parameter(parameter.name, parameter.unit, parameter.path[:-1], None, None)


def job(args):
    """(label, lambda_max rad/s, {axis: margin deg at the scenario's
    bandwidth}) of one parameter value; (label, NaN, -inf margins) where the
    loop does not settle at the linearizer's settle bandwidth."""
    from exo_drake.diagrams.exo_station import MakeExoLoopLinearizer
    from exo_drake.frequency.exo_linearization import (
        DEFAULT_BANDWIDTH_CEILING,
        LoopNotSettledError,
    )

    scenario_file, text, label, value_text, bandwidth = args
    # Differenced at the bandwidth the margins are taken at.
    try:
        linearizer = MakeExoLoopLinearizer(
            scenario_file,
            data=[text, value_text],
            differenced_bandwidth=min(bandwidth, DEFAULT_BANDWIDTH_CEILING),
        )
    except LoopNotSettledError:
        # The loop does not come to rest at the settle bandwidth with this
        # value: no limit to linearize (NaN) and unstable there (-inf).
        return label, math.nan, {axis: -math.inf for axis in SAGITTAL}
    lambda_max, _ = linearizer.max_stable_bandwidth(LOWEST, rel_tol=0.02)
    lin = linearizer.linearize(linearizer.differenced_bandwidth)
    margins = {axis: lin.margin(axis).margin_deg for axis in SAGITTAL}
    return label, float(lambda_max), margins


def selected(names=None):
    """The PARAMETERS named (all for None); an unknown name is refused."""
    if not names:
        return PARAMETERS
    known = {p.name: p for p in PARAMETERS}
    unknown = [n for n in names if n not in known]
    if unknown:
        raise ValueError(f"--parameters: unknown {unknown}; known: {sorted(known)}")
    return tuple(known[n] for n in names)


def jobs(scenario_file, text, reduced, parameters=PARAMETERS):
    scenario = LoadScenario(scenario_file, data=text)
    bandwidth = LoadScenario(PAPER_SCENARIO).controller.bandwidth
    out = [(scenario_file, text, ("default", None), "", bandwidth)]
    for p in parameters:
        ends = ["low", "high"]
        if p.numeric and not reduced:
            ends += list(p.elasticity_factors)
        for end in ends:
            value = _value(scenario, p, end)
            if value == default_value(scenario, p):
                continue  # the default's own loop: tabulate takes its result
            label = (p.name, end if isinstance(end, str) else f"x{end:g}")
            change = override(scenario, p, value)
            LoadScenario(scenario_file, data=[text, change])  # refused here, not late
            out.append((scenario_file, text, label, change, bandwidth))
    return scenario, out


def tabulate(scenario, results, parameters=PARAMETERS):
    """{parameter: row} with the default, the low/high values, lambda_max
    and margins there, and the elasticity."""
    by_label = {label: (lam, margins) for label, lam, margins in results}
    base, base_margins = by_label[("default", None)]
    rows = {}
    for p in parameters:
        row = dict(asdict(p), default=default_value(scenario, p))
        for end in ("low", "high"):
            lam, margins = by_label.get((p.name, end), (base, base_margins))
            row[end] = _value(scenario, p, end)
            row[f"lambda_max_{end}"] = lam
            row[f"margins_{end}"] = margins
        f_down, f_up = p.elasticity_factors
        down = by_label.get((p.name, f"x{f_down:g}"))
        up = by_label.get((p.name, f"x{f_up:g}"))
        row["elasticity"] = (
            math.log(up[0] / down[0]) / math.log(f_up / f_down)
            if up and down
            else math.nan
        )
        rows[p.name] = row
    return {"lambda_max": base, "margins": base_margins, "parameters": rows}


def plot_tornado(table, *, ax):
    """Low/high lambda_max per parameter about the default (a tornado)."""
    rows = sorted(
        table["parameters"].values(),
        key=lambda r: abs(r["lambda_max_high"] - r["lambda_max_low"]),
    )
    base = table["lambda_max"]
    for i, r in enumerate(rows):
        for end, colour in (("low", "tab:blue"), ("high", "tab:orange")):
            value = r[f"lambda_max_{end}"]
            ax.barh(i, value - base, left=base, color=colour, alpha=0.8)
    ax.axvline(base, color="k", lw=1)
    ax.set_yticks(range(len(rows)), [r["name"] for r in rows])
    ax.set_xlabel("linearized lambda_max, rad/s (blue: low end, orange: high end)")
    return ax


def write_outputs(table, out_dir):
    """DIR/sensitivity.json and DIR/tornado.png, complete or absent."""
    import matplotlib.pyplot as plt

    with output_folder(out_dir) as out:
        text, _ = finite_json(table)
        (out / "sensitivity.json").write_text(json.dumps(text, indent=2, default=str))
        fig, ax = plt.subplots(figsize=(8, 5))
        plot_tornado(table, ax=ax)
        fig.tight_layout()
        save_figure(fig, out, "tornado.png")


def run(
    *,
    scenario_file=VI_D4_VARIANT,
    scenario_text=None,
    out_dir="out/sensitivity",
    scheduler=None,
    reduced=False,
    parameters=None,
):
    check_output_folder(out_dir)
    chosen = selected(parameters)
    scenario, todo = jobs(scenario_file, scenario_text, reduced, chosen)
    with parallel_executor(scheduler) as executor:
        results = list(executor.map(job, todo))
    table = tabulate(scenario, results, chosen)
    write_outputs(table, out_dir)
    print(f"lambda_max at the defaults: {table['lambda_max']:.3f} rad/s")
    for name, r in table["parameters"].items():
        print(
            f"{name}: {r['low']} -> {r['lambda_max_low']:.3f}, "
            f"{r['high']} -> {r['lambda_max_high']:.3f} rad/s, "
            f"elasticity {r['elasticity']:.3f}"
        )
    return table


def add_arguments(parser):
    add_exo_scenario_argument(
        parser,
        help="exo scenario (its loop; the margins are taken at vi_d4.yaml's bandwidth)",
    )
    parser.add_argument("--out", dest="out_dir", default="out/sensitivity")
    parser.add_argument("--scheduler", help="Dask scheduler address (else local)")
    parser.add_argument(
        "--reduced", action="store_true", help="range ends only, no elasticities"
    )
    parser.add_argument(
        "--parameters", nargs="+", help="the PARAMETERS varied, by name (all)"
    )
    return parser


def run_from_args(args):
    run(**run_options(args))


def main(argv=None):
    return program_main(__doc__, add_arguments, run_from_args, argv)


if __name__ == "__main__":
    main()
