"""Linearizing Drake diagrams into python-control systems."""

from collections.abc import Callable
from dataclasses import dataclass

import control
import numpy as np
from pydrake.multibody.tree import JointIndex
from pydrake.systems.primitives import Linearize

from exo_drake.math.system_tree import leaf_systems

__all__ = [
    "LinearizePorts",
    "LinearizeDiscretePorts",
    "LinearizeByDifferences",
    "SolverGuess",
]


def LinearizePorts(system, context, input_name, output_name, *, fix_inputs=True):
    """The first-order Taylor model of `system` from one named input port to
    one named output port, as a python-control StateSpace.

    Inputs other than `input_name` keep their values in `context`; with
    `fix_inputs`, any that has no value is fixed to zero first. The operating
    point must be an equilibrium (Drake checks, to 1e-6) for a continuous
    system; a discrete system gives a discrete ss with its period.
    """
    for i in range(system.num_input_ports()):
        port = system.get_input_port(i)
        if fix_inputs and not port.HasValue(context):
            port.FixValue(context, np.zeros(port.size()))
    linear = Linearize(
        system,
        context,
        input_port_index=system.GetInputPort(input_name).get_index(),
        output_port_index=system.GetOutputPort(output_name).get_index(),
        equilibrium_check_tolerance=1e-6,
    )
    return control.ss(
        linear.A(), linear.B(), linear.C(), linear.D(), linear.time_period()
    )


def LinearizeDiscretePorts(system, context, input_name, output_name):
    """Like LinearizePorts for a discrete-time system with any number of
    discrete-state groups (Drake's Linearize accepts only one).

    All groups must share one periodic update (the exoskeleton loop: plant,
    filters, actuators, human spring and controller at the control period)
    and there must be no continuous state. The system is converted to
    AutoDiffXd, every discrete state and the chosen input are seeded, and
    one periodic update and the output give [A B] and [C D]. Inputs other
    than `input_name` keep their values in `context`. Returns a discrete
    python-control StateSpace whose states are the groups' concatenation.
    """
    from pydrake.autodiffutils import ExtractGradient, InitializeAutoDiff

    if context.num_continuous_states():
        raise ValueError("system has continuous state: use LinearizePorts")
    period = system.GetUniquePeriodicDiscreteUpdateAttribute()
    if period is None:
        raise ValueError("system has no unique periodic discrete update")
    ad = system.ToAutoDiffXd()
    ad_context = ad.CreateDefaultContext()
    ad_context.SetTimeStateAndParametersFrom(context)
    groups = [
        context.get_discrete_state(i).CopyToVector()
        for i in range(context.num_discrete_state_groups())
    ]
    sizes = [g.size for g in groups]
    chosen = system.GetInputPort(input_name)
    u0 = chosen.Eval(context)
    nx, nu = sum(sizes), u0.size
    seeds = np.eye(nx + nu)
    start = 0
    for i, group in enumerate(groups):
        rows = seeds[start : start + group.size]
        ad_context.SetDiscreteState(i, InitializeAutoDiff(group, rows).ravel())
        start += group.size
    for i in range(system.num_input_ports()):
        port = system.get_input_port(i)
        if port.get_index() == chosen.get_index():
            value = InitializeAutoDiff(u0, seeds[nx:]).ravel()
        elif port.HasValue(context):
            value = port.Eval(context)
        else:
            continue
        ad.get_input_port(i).FixValue(ad_context, value)
    update = ad.EvalUniquePeriodicDiscreteUpdate(ad_context)
    AB = np.vstack(
        [
            ExtractGradient(update.get_vector(i).CopyToVector())
            for i in range(len(groups))
        ]
    )
    CD = ExtractGradient(ad.GetOutputPort(output_name).Eval(ad_context))
    return control.ss(
        AB[:, :nx], AB[:, nx:], CD[:, :nx], CD[:, nx:], period.period_sec()
    )


@dataclass(frozen=True)
class SolverGuess:
    """A solver inside the step that starts from a guess held in the state
    and stops as soon as the guess meets its tolerance (SAP and its lagged
    and similar approximations start a discrete MultibodyPlant's step from
    its current velocities). A perturbation below that tolerance leaves the
    guess accepted: the step does not move, and a difference quotient reads
    zero. LinearizeByDifferences detects it and grows the step.

    subsystem: the name of the leaf system whose discrete state holds the
    solver's problem (the plant); guess: the entries of that state that are
    the solver's guess (the plant's velocities, after its positions);
    problem: root context -> the rest of its problem data as a vector (the
    plant's inputs); max_growth: decades a step may grow to be resolved."""

    subsystem: str
    guess: slice
    problem: Callable
    max_growth: int = 3

    def rows(self, owners):
        """(state rows, guess rows) in a state vector whose entries belong
        to `owners` (subsystem names, entry by entry)."""
        state = np.flatnonzero(np.asarray(owners) == self.subsystem)
        if not state.size:
            raise ValueError(f"solver_guess: no subsystem state {self.subsystem!r}")
        return state, state[self.guess]


def LinearizeByDifferences(
    system,
    context,
    input_name,
    output_name,
    *,
    exclude=(),
    step=1e-6,
    one_sided_tolerance=None,
    min_step=1e-8,
    solver_guess=None,
):
    """The first-order model of `system` (a Diagram) from one named input
    port to one named output port by central differences of the whole
    diagram's step: its time derivatives (continuous state only) or its
    unique periodic discrete update (discrete state only, any number of
    groups). For diagrams that cannot be converted to AutoDiffXd; a solver
    inside (an LP, a contact solver) must be piecewise smooth and resolve
    the steps taken (`solver_guess`).

    `exclude`: state left out, as a subsystem's name (all of its state: a
    monitor that only observes) or a (name, group) pair for one of its
    discrete-state groups (outputs held only for logging); checked:
    ValueError if they feed the kept states or the output. The unit
    quaternions of MultibodyPlant floating bodies are perturbed on their
    tangent space, so A has 3 rotation states per body
    (body-frame rotation vector, rad) and no redundant norm direction.
    Steps start at `step` x max(1, |value|).

    `one_sided_tolerance`: for a piecewise-smooth step (an LP's optimum is
    piecewise linear), each column's forward and backward quotients are
    compared on every row but those of a subsystem excluded whole (an
    observer's own kinks, a running maximum's, do not count; an excluded
    group of a kept system, a controller's LP basis, does); while they
    differ by more than this fraction of the column there (the step
    straddles a kink), the step shrinks tenfold, down to
    `min_step`.

    `solver_guess` (SolverGuess): a perturbation that changes the solver's
    problem but returns its guess to the bit was not resolved (below its
    tolerance); the step then grows tenfold, up to max_growth decades, and
    never shrinks below the smallest resolved step for a kink.

    The result's `difference_steps` holds each column's step (states, then
    inputs), `nonsmooth_columns` the labels of those whose quotients never
    agreed (a kink at the operating point itself) and `unresolved_columns`
    those the solver never resolved.

    Returns a python-control StateSpace (discrete with the update's period,
    or continuous) whose `state_labels` name each state
    `system_name/index`.
    """
    map_ = _StepMap(system, context, exclude)
    port = system.GetInputPort(input_name)
    out_port = system.GetOutputPort(output_name)
    u0 = np.array(port.Eval(context), float)
    x0 = map_.x0
    work = context.Clone()
    problem0 = None if solver_guess is None else solver_guess.problem(context)
    if solver_guess is not None:
        state_rows, guess_rows = solver_guess.rows(map_.owners)

    def evaluate(dx, du):
        map_.set(work, x0 + dx)
        port.FixValue(work, u0 + du)
        after = map_.step(work)
        value = np.concatenate([after, np.array(out_port.Eval(work), float)])
        if solver_guess is None:
            return value, False
        changed = np.any(dx[state_rows] != 0.0) or not np.array_equal(
            solver_guess.problem(work), problem0
        )
        kept = np.array_equal(after[guess_rows], (x0 + dx)[guess_rows])
        return value, bool(changed and kept)

    tangent, cotangent = map_.tangent()
    n_red, nu, nx = tangent.shape[1], u0.size, x0.size
    directions = [(tangent[:, k], np.zeros(nu)) for k in range(n_red)]
    directions += [(np.zeros(nx), e) for e in np.eye(nu)]
    if map_.excluded:  # all at once: a state that feeds nothing changes nothing
        directions.append((sum(map_.unit(i) for i in map_.excluded), np.zeros(nu)))
    checks = None
    if one_sided_tolerance:
        # Every row but an excluded subsystem's judges a step: an observer's
        # own kinks (a monitor's running maximum) must not shrink it, while
        # an excluded group of a kept system (a controller's LP basis) still
        # shows where that system's active set changes.
        base = evaluate(np.zeros(nx), np.zeros(nu))[0]
        judged = np.setdiff1d(np.arange(base.size), map_.observers)
        # A base step that returned the solver's guess is off by up to its
        # tolerance: the check then compares the slopes beyond +-h instead.
        stalled = solver_guess is not None and np.array_equal(
            base[guess_rows], x0[guess_rows]
        )
        checks = _Checks(
            None if stalled else base, judged, one_sided_tolerance, min_step
        )
    growth = 0 if solver_guess is None else solver_guess.max_growth
    columns, steps, verdicts = [], [], []
    for k, (dx, du) in enumerate(directions):
        weights = np.abs(np.concatenate([dx, du]))
        magnitude = np.abs(np.concatenate([x0, u0])) @ weights / weights.sum()
        h = step * max(1.0, float(magnitude))
        checked = checks if k < n_red + nu else None
        central, h, verdict = _difference_column(evaluate, dx, du, h, checked, growth)
        columns.append(central)
        steps.append(h)
        verdicts.append(verdict)
    map_.set(work, x0)
    J = np.array(columns).T
    F_kept, Y = cotangent @ J[:nx], J[nx:]
    # A state that feeds nothing leaves every kept value bitwise unchanged.
    leak = np.abs(np.vstack([F_kept, Y])[:, n_red + nu :])
    if leak.size and leak.max() > 0.0:
        raise ValueError(f"excluded systems {list(exclude)} feed the kept states")
    A, B = F_kept[:, :n_red], F_kept[:, n_red : n_red + nu]
    C, D = Y[:, :n_red], Y[:, n_red : n_red + nu]
    labels = map_.labels(n_red)
    linear = control.ss(A, B, C, D, map_.period, states=labels, name=system.get_name())
    linear.difference_steps = np.array(steps[: n_red + nu])
    names = labels + [f"{input_name}[{i}]" for i in range(nu)]
    named = list(zip(names, verdicts[: len(names)], strict=True))
    linear.nonsmooth_columns = [n for n, v in named if v == "kink"]
    linear.unresolved_columns = [n for n, v in named if v == "unresolved"]
    return linear


@dataclass(frozen=True)
class _Checks:
    """The one-sided check of LinearizeByDifferences: the unperturbed step
    (None where the solver returned its guess there), the rows that judge,
    the tolerance and the smallest step."""

    base: np.ndarray | None
    judged: np.ndarray
    tolerance: float
    min_step: float


def _difference_column(evaluate, dx, du, h, checks, max_growth):
    """(central quotient, its step, verdict) of one direction: "smooth",
    "kink" (the one-sided quotients never agreed) or "unresolved" (the
    solver returned its guess even max_growth decades up)."""
    resolved, grown = None, 0
    while True:
        (plus, stalled_plus), (minus, stalled_minus) = (
            evaluate(h * dx, h * du),
            evaluate(-h * dx, -h * du),
        )
        if stalled_plus or stalled_minus:
            if resolved is not None:  # shrunk for a kink down to the resolution
                return resolved[1], resolved[0], "kink"
            if grown >= max_growth:
                return (plus - minus) / (2 * h), h, "unresolved"
            h, grown = h * 10.0, grown + 1
            continue
        central = (plus - minus) / (2 * h)
        resolved = (h, central)
        if checks is None:
            return central, h, "smooth"
        if checks.base is not None:
            curvature = (plus - checks.base) - (checks.base - minus)
        else:  # the slopes on (h, 2h) and (-2h, -h): the same piece's
            far_plus, far_minus = (evaluate(f * h * dx, f * h * du)[0] for f in (2, -2))
            curvature = (far_plus - plus) - (minus - far_minus)
        gap = np.abs(curvature[checks.judged]).max() / h
        scale = max(np.abs(central[checks.judged]).max(), 1e-300)
        if gap <= checks.tolerance * scale:
            return central, h, "smooth"
        if h / 10 < checks.min_step:
            return central, h, "kink"
        h /= 10


class _StepMap:
    """The whole state of a diagram's context as one vector, where each
    leaf's entries sit in it, and one step (derivatives or the update)."""

    def __init__(self, system, context, exclude):
        self.system = system
        discrete = context.num_discrete_state_groups() > 0
        if discrete and context.num_continuous_states():
            raise ValueError("system mixes continuous and discrete state")
        if context.num_abstract_states():
            raise ValueError(
                "system has abstract state (a MultibodyPlant needs "
                "use_sampled_output_ports=False)"
            )
        self.discrete = discrete
        self.period = 0.0
        if discrete:
            attribute = system.GetUniquePeriodicDiscreteUpdateAttribute()
            if attribute is None:
                raise ValueError("system has no unique periodic discrete update")
            self.period = attribute.period_sec()
            self.sizes = [
                context.get_discrete_state(i).size()
                for i in range(context.num_discrete_state_groups())
            ]
        self.x0 = self.get(context)
        self.quaternions = []
        # "name" drops a subsystem's whole state, (name, group) one group.
        wanted = {
            (item, None) if isinstance(item, str) else tuple(item) for item in exclude
        }
        unknown = set(wanted)
        self.groups = []  # (subsystem name, its group index or None) per entry
        for leaf in leaf_systems(system):
            sub = leaf.GetMyContextFromRoot(context)
            start = len(self.groups)
            if discrete:
                for group in range(sub.num_discrete_state_groups()):
                    n = sub.get_discrete_state(group).size()
                    self.groups += [(leaf.get_name(), group)] * n
                    unknown.discard((leaf.get_name(), group))
            else:
                self.groups += [(leaf.get_name(), None)] * sub.num_continuous_states()
            unknown.discard((leaf.get_name(), None))
            if hasattr(leaf, "num_multibody_states"):  # a MultibodyPlant
                for index in range(leaf.num_joints()):
                    joint = leaf.get_joint(JointIndex(index))
                    if joint.type_name() == "quaternion_floating":
                        self.quaternions.append(start + joint.position_start())
        self.owners = [name for name, _ in self.groups]
        if unknown:
            names = sorted(n if g is None else f"{n} group {g}" for n, g in unknown)
            raise ValueError(f"exclude: no subsystem state {names}")
        self.quaternion_entries = {q + k for q in self.quaternions for k in range(4)}
        dropped = {
            i
            for i, (name, group) in enumerate(self.groups)
            if (name, None) in wanted or (name, group) in wanted
        }
        self.excluded = sorted(dropped)
        # The entries of the subsystems excluded whole (observers).
        self.observers = [i for i in dropped if (self.groups[i][0], None) in wanted]
        self.kept = [i for i in range(len(self.owners)) if i not in dropped]

    def get(self, context):
        if self.discrete:
            return np.concatenate(
                [
                    context.get_discrete_state(i).CopyToVector()
                    for i in range(len(self.sizes))
                ]
            )
        return context.get_continuous_state_vector().CopyToVector()

    def set(self, context, x):
        if not self.discrete:
            context.SetContinuousState(x)
            return
        start = 0
        for i, n in enumerate(self.sizes):
            context.SetDiscreteState(i, x[start : start + n])
            start += n

    def step(self, context):
        if not self.discrete:
            return self.system.EvalTimeDerivatives(context).CopyToVector()
        update = self.system.EvalUniquePeriodicDiscreteUpdate(context)
        return np.concatenate(
            [update.get_vector(i).CopyToVector() for i in range(len(self.sizes))]
        )

    def unit(self, i):
        e = np.zeros(self.x0.size)
        e[i] = 1.0
        return e

    def tangent(self):
        """(T, T+): kept-state perturbations from reduced coordinates and
        back; a unit quaternion q's block is 0.5 L(q)[:, 1:] (dq = q (x)
        [0, dtheta] / 2) and its inverse 2 L(q)^T[1:, :]."""
        columns, rows = [], []
        for i in self.kept:
            if i in self.quaternion_entries:
                if i in self.quaternions:
                    block = 0.5 * _left_product(self.x0[i : i + 4])[:, 1:]
                    for k in range(3):
                        col = np.zeros(self.x0.size)
                        col[i : i + 4] = block[:, k]
                        columns.append(col)
                        rows.append(4.0 * col)  # (2 L^T)[1:] = 4 (0.5 L[:, 1:])^T
                continue
            columns.append(self.unit(i))
            rows.append(self.unit(i))
        return np.array(columns).T, np.array(rows)

    def labels(self, n_reduced):
        names = []
        for i in self.kept:
            if i in self.quaternions:
                names += [f"{self.owners[i]}/rotation_{a}" for a in "xyz"]
            elif i not in self.quaternion_entries:
                names.append(
                    f"{self.owners[i]}/{i - self.owners.index(self.owners[i])}"
                )
        assert len(names) == n_reduced
        return names


def _left_product(q):
    """L(q) with q (x) p = L(q) p, quaternions [w, x, y, z]."""
    w, x, y, z = q
    return np.array(
        [[w, -x, -y, -z], [x, w, -z, y], [y, z, w, -x], [z, -y, x, w]], float
    )
