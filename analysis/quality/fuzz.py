"""Fuzz the per-tick systems: seeded random, degenerate and non-finite
inputs into the InterFootTask and the SharedBodyController.

Prints `name: value` lines: per system the inputs tried, exceptions raised,
non-finite outputs, commands above the torque limits (the controller's)
and the time taken. Targets: 0 exceptions, 0 non-finite outputs, 0
commands above the limits (issue 15, item 7).
"""

import time

import numpy as np

from exo_drake.analysis._common import print_figures, program_main

#: Non-finite and huge values the inputs are drawn from, beside normal ones.
SPECIAL = (np.nan, np.inf, -np.inf, 1e12, -1e12, 0.0)


def _sprinkle(rng, x, rate):
    """x with a share `rate` of its entries replaced by SPECIAL values."""
    x = np.array(x, float)
    hit = rng.random(x.shape) < rate
    x[hit] = rng.choice(SPECIAL, size=int(hit.sum()))
    return x


def _quaternion(rng):
    kind = rng.integers(4)
    if kind == 0:
        return np.zeros(4)  # degenerate
    q = rng.normal(size=4)
    return q / np.linalg.norm(q) if kind < 3 else q * rng.uniform(0, 10)


def fuzz_interfoot(n, rng):
    from exo_drake.control.interfoot_system import InterFootTask
    from exo_drake.machine.description import DEFAULT_EXOSKELETON
    from exo_drake.machine.machine import LoadMachine

    task = InterFootTask(LoadMachine(DEFAULT_EXOSKELETON).sole)
    context = task.CreateDefaultContext()
    ports = [task.GetOutputPort(task.get_output_port(i).get_name()) for i in range(6)]
    counts = dict(inputs=0, exceptions=0, non_finite=0)
    for _ in range(n):
        rate = rng.choice([0.0, 0.05, 0.3])
        poses = [
            _sprinkle(rng, [*_quaternion(rng), *rng.normal(0, 0.3, 3)], rate)
            for _ in range(2)
        ]
        cop = _sprinkle(rng, rng.normal(0, 0.5, 3), rate)
        for name, value in zip(("pose_WF1", "pose_WF2"), poses, strict=True):
            task.GetInputPort(name).FixValue(context, value)
        task.GetInputPort("human_cop_W").FixValue(context, cop)
        counts["inputs"] += 1
        try:
            outputs = [p.Eval(context) for p in ports]
        except Exception:  # noqa: BLE001 (counted: the target is none)
            counts["exceptions"] += 1
            continue
        counts["non_finite"] += not all(np.all(np.isfinite(o)) for o in outputs)
    return counts


def fuzz_controller(n, rng):
    from pydrake.systems.framework import DiagramBuilder

    from exo_drake.control.interfoot import InterFootConfig, MakeInterFootDecomposition
    from exo_drake.control.sbc.model import ExoControllerModel
    from exo_drake.control.sbc.system import SharedBodyController
    from exo_drake.machine.exoskeleton import AddExoskeleton, ExoPlantConfig

    exo = AddExoskeleton(DiagramBuilder())
    plant, machine = exo.plant, exo.machine
    model = ExoControllerModel(ExoPlantConfig())
    controller = SharedBodyController(
        plant, plant_config=ExoPlantConfig(), sole=machine.sole
    )
    context = controller.CreateDefaultContext()
    limits = np.asarray(machine.torque_limits())[np.array(machine.actuated_indices())]
    joints = exo.joint_position_indices()
    na, nv = len(machine.actuated), plant.num_velocities()
    counts = dict(inputs=0, exceptions=0, non_finite=0, above_limits=0)
    counts["max_excess_Nm"] = -np.inf
    for _ in range(n):
        rate = rng.choice([0.0, 0.02, 0.2])
        q = exo.standing_positions(rng.uniform(0.0, 1.0))
        q[joints] += rng.normal(0, 0.3, len(joints))
        w1 = float(rng.choice([0.0, 1.0, rng.uniform()]))
        try:
            G_inv = MakeInterFootDecomposition(
                *model.sole_poses(q), w1, 1 - w1, InterFootConfig()
            ).G_inv
        except np.linalg.LinAlgError:
            G_inv = np.zeros((12, 12))
        if rng.random() < 0.1:
            G_inv = rng.choice([np.zeros((12, 12)), rng.normal(size=(12, 12))])
        inputs = dict(
            plant_state=_sprinkle(rng, [*q, *rng.normal(0, 1, nv)], rate),
            desired_task_wrench=_sprinkle(rng, rng.normal(0, 50, 6), rate),
            foot_force_to_task_map=_sprinkle(rng, G_inv.ravel(), rate),
            dead_zone_widths=_sprinkle(rng, rng.uniform(0, 40, 6), rate),
            loaded_feet=rng.integers(0, 2, 2).astype(float),
        )
        held = controller.held_values(context.get_discrete_state())
        held[:na] = rng.uniform(-1, 1, na) * limits
        held[-na:] = rng.uniform(-1, 1, na) * limits  # a fallback target
        controller.set_held_values(context, held)
        for name, value in inputs.items():
            controller.GetInputPort(name).FixValue(context, value)
        counts["inputs"] += 1
        try:
            new = controller.held_values(
                controller.EvalUniquePeriodicDiscreteUpdate(context)
            )
        except Exception:  # noqa: BLE001 (counted: the target is none)
            counts["exceptions"] += 1
            continue
        command = new[:na]
        counts["non_finite"] += not np.all(np.isfinite(new))
        excess = float(np.max(np.abs(command) - limits))
        counts["above_limits"] += excess > 1e-6
        counts["max_excess_Nm"] = max(counts.get("max_excess_Nm", 0.0), excess)
    return counts


def run(*, samples=10000, seed=0):
    rng = np.random.default_rng(seed)
    results = {}
    for name, fuzz in (("interfoot", fuzz_interfoot), ("controller", fuzz_controller)):
        start = time.perf_counter()
        counts = fuzz(samples, rng)
        results |= {f"{name}_{k}": float(v) for k, v in counts.items()}
        results[f"{name}_seconds"] = time.perf_counter() - start
    print_figures(results)
    return results


def add_arguments(parser):
    parser.add_argument("--samples", type=int, default=10000, help="inputs per system")
    parser.add_argument("--seed", type=int, default=0, help="random seed (>= 0)")
    return parser


def run_from_args(args):
    if args.samples < 1:
        raise ValueError(f"--samples must be >= 1, got {args.samples}")
    if args.seed < 0:
        raise ValueError(f"--seed must be >= 0, got {args.seed}")
    results = run(samples=args.samples, seed=args.seed)
    bad = sum(v for k, v in results.items() if not k.endswith(("_inputs", "_seconds")))
    return 1 if bad else 0


def main(argv=None):
    return program_main(__doc__, add_arguments, run_from_args, argv)


if __name__ == "__main__":
    main()
