"""SharedBodyController: the LP of sbc.lp as a discrete Drake system."""

import enum
import sys

import numpy as np
from pydrake.autodiffutils import ExtractGradient, ExtractValue, InitializeAutoDiff
from pydrake.common.value import AbstractValue
from pydrake.systems.framework import DiscreteStateIndex, LeafSystem_
from pydrake.systems.scalar_conversion import TemplateSystem

from exo_drake.control.sbc.jacobian import (
    active_basis,
    central_difference_jacobian,
    solution_on_basis,
)
from exo_drake.control.sbc.lexicographic import compare_levels, inversion_impossible
from exo_drake.control.sbc.lp import NUM_COLUMNS, SharedBodyLP
from exo_drake.control.sbc.model import ExoControllerModel
from exo_drake.math.spatial_force import values_of
from exo_drake.math.validation import require_in_range

__all__ = ["FALLBACKS", "SbcStatus", "SharedBodyController", "SharedBodyController_"]


class SbcStatus(enum.IntEnum):
    """Which level of the fallback hierarchy produced the command."""

    OPTIMAL = 0  # the LP of eqs. 40-41 solved (lexicographic: every level)
    RELAXED = 1  # infeasible: re-solved without the contact constraints
    HOLD_AND_DECAY = 2  # no solution or non-finite input: the last good
    # command, decaying with time constant decay_time toward the fallback
    # target (FALLBACKS)
    # priorities "lexicographic": a level failed and the weighted LP's
    # optimum (contact limits held) is the command.
    WEIGHTED_FALLBACK = 3
    # fallback "gravity_compensation": the desired task wrench is not finite
    # (the backpack F/T or the amplification filter failed) while every
    # other input is; the LP solved with the amplification target 0.
    GRAVITY_COMPENSATION = 4


#: What the controller falls back to when it cannot use a tick's data.
#: "gravity_compensation": a lost task wrench alone runs the LP with the
#: target 0 (the exoskeleton carries its own weight, VI-D.2); any other
#: hold decays toward the torques that made the backpack force zero at the
#: last good tick (SharedBodyLP.gravity_compensation_torques).
#: "decay_to_zero": every hold decays toward zero torque (the operator
#: takes the exoskeleton's weight over decay_time). analysis/faults.py
#: compares the two; docs/command-line.md gives the figures behind the default.
FALLBACKS = ("gravity_compensation", "decay_to_zero")
#: How a tick solves the LP (SharedBodyController.set_active_set).
ACTIVE_SET_MODES = ("optimal", "held")


# The tick's values as they are computed (held command of the machine's
# n_a actuated joints, predicted forces, task errors, status, priority
# diagnostics, fallback target, the LP's optimal basis or bases; 76 + 2 n_a
# with one basis, 92 on the paper's machine); they are held in six
# discrete-state groups: the command (fed back to the plant), the
# predictions (logged only, so a linearization leaves them out), the
# status, the diagnostics (logged only), the fallback target (read only on
# a hold) and the bases (the warm start of the next tick's LP, which skips
# Clp while the last basis stays optimal; a linearization leaves them out
# too, see basis_state_group).
def _layout(na, bases=1):
    """(the tick's entries, the state groups, the output ports: port, its
    group and its entries within the group) for n_a actuated joints and
    the LP's warm start of `bases` bases (SharedBodyLP.num_bases)."""
    layout = {
        "command": slice(0, na),
        "forces": slice(na, na + 18),
        "errors": slice(na + 18, na + 36),
        "status": slice(na + 36, na + 37),
        "priority_inversions": slice(na + 37, na + 38),
        "lexicographic_fallbacks": slice(na + 38, na + 39),
        "lp_solves": slice(na + 39, na + 40),
        "fallback_target": slice(na + 40, 2 * na + 40),
        "lp_basis": slice(2 * na + 40, 2 * na + 40 + bases * NUM_COLUMNS),
    }
    groups = (
        ("command", layout["command"]),
        ("prediction", slice(na, na + 36)),
        ("status", layout["status"]),
        ("diagnostics", slice(na + 37, na + 40)),
        ("fallback", layout["fallback_target"]),
        ("basis", layout["lp_basis"]),
    )
    outputs = (
        ("actuator_torque_command", "command", slice(0, na)),
        ("predicted_reaction_forces", "prediction", slice(0, 18)),
        ("task_errors", "prediction", slice(18, 36)),
        ("status", "status", slice(0, 1)),
        ("priority_inversions", "diagnostics", slice(0, 1)),
        ("lexicographic_fallbacks", "diagnostics", slice(1, 2)),
        ("lp_solves", "diagnostics", slice(2, 3)),
    )
    return layout, groups, outputs


def _require_fallback(fallback):
    if fallback not in FALLBACKS:
        raise ValueError(f"fallback must be one of {FALLBACKS}, got {fallback!r}")
    return fallback


class _ControllerCore:
    """The double-precision tick, shared by the float and AutoDiff forms."""

    def __init__(self, nq, weights, limits, period, decay_time, plant_config, **kw):
        self.model = ExoControllerModel(plant_config, kw["operator_stiffness"])
        sole = kw["sole"]
        machine = self.model.machine
        self.lp = SharedBodyLP(
            weights,
            limits,
            sole=sole,
            torque_limits=machine.torque_limits(),
            priorities=kw["priorities"],
        )
        self.check_priorities = kw["check_priorities"]
        # The LP's torques are every leg joint's; the command, the actuated.
        self.active = np.array(machine.actuated_indices())
        self.na = len(self.active)
        self.layout, self.groups, self.outputs = _layout(self.na, self.lp.num_bases)
        self.nq = nq
        # The hold fallback shrinks the command every tick (never grows it).
        period = require_in_range("period", period, low=0.0, low_inclusive=False)
        decay_time = require_in_range(
            "decay_time", decay_time, low=0.0, low_inclusive=False
        )
        self.decay = float(np.exp(-period / decay_time))
        # The default of the system's fallback parameter (a Context's own).
        self.fallback = _require_fallback(kw["fallback"])

    def degraded_inputs(self, inputs, fallback):
        """(the tick's inputs, whether the task wrench was replaced): with
        the gravity-compensation fallback a non-finite task wrench alone is
        replaced by zeros (the amplification target 0)."""
        if fallback != "gravity_compensation" or np.isfinite(inputs[1]).all():
            return inputs, False
        others = np.concatenate([inputs[0], *inputs[2:]])
        if not np.isfinite(others).all():
            return inputs, False
        return [inputs[0], np.zeros(6), *inputs[2:]], True

    def _update(self, x, wrench, g_inv, dead_zone, loaded, contacts, operator):
        reaction = self.model.reaction_map(x[: self.nq])
        target = -wrench  # see exo_drake.control.sbc.lp: the force on the exoskeleton
        self.lp.update(
            reaction,
            g_inv.reshape(12, 12),
            target,
            dead_zone,
            loaded,
            contacts=contacts,
            operator_foot_wrenches=operator,
        )
        return reaction, target

    def solve(
        self,
        x,
        wrench,
        g_inv,
        dead_zone,
        loaded,
        operator,
        basis=None,
        fallback=None,
        hold=False,
    ):
        """(status, outputs (36 + n_a) or None, the LP's columns or None,
        this tick's diagnostics [priority inversion 0/1, lexicographic
        fallback 0/1, LPs solved], the fallback target (n_a) or None, the
        LP's optimal basis or None): the LP, then the relaxed LP.
        `operator`: the operator's foot wrenches (12) or None; `basis`: the
        last tick's, the warm start (SharedBodyLP.solve_weighted);
        `fallback` (FALLBACKS; default the core's): which target a hold
        will decay toward; `hold`: the basis's active set held
        (SharedBodyLP.solve_weighted)."""
        fallback = self.fallback if fallback is None else fallback
        solves = 0
        for level, contacts in ((SbcStatus.OPTIMAL, True), (SbcStatus.RELAXED, False)):
            self._update(x, wrench, g_inv, dead_zone, loaded, contacts, operator)
            solution = self.lp.solve(basis, hold=hold)
            solves += solution.lp_solves
            if solution.success:
                # The limits are LP bounds, met to Clp's tolerance on the
                # scaled rows (~1e-4 N m): clipped, so the command never
                # exceeds them.
                tau = self.lp.clipped(solution.tau)
                out = np.concatenate(
                    [tau[self.active], solution.forces, solution.errors]
                )
                inversion = weighted_fallback = 0.0
                if self.lp.priorities == "lexicographic":
                    weighted_fallback = float(not solution.lexicographic)
                    if level == SbcStatus.OPTIMAL and weighted_fallback:
                        level = SbcStatus.WEIGHTED_FALLBACK
                elif self.check_priorities and level == SbcStatus.OPTIMAL:
                    inversion = self._inversion(solution)
                target = np.zeros(self.na)
                if fallback == "gravity_compensation":
                    gravity = self.lp.gravity_compensation_torques(solution)
                    target = gravity[self.active]
                diagnostics = [inversion, weighted_fallback, solves]
                return level, out, solution.columns, diagnostics, target, solution.basis
        return SbcStatus.HOLD_AND_DECAY, None, None, [0.0, 0.0, solves], None, None

    def _inversion(self, solution):
        """1.0 when the weighted optimum gives up a higher priority level for
        a lower one against the lexicographic optimum of the same data (a
        priority-inversion event), else 0.0 (also when the lexicographic
        sequence fails: no event can be shown)."""
        lex = self.lp.lexicographic
        ours = lex.level_costs(solution.columns)
        if inversion_impossible(ours):  # no reference can show one: not solved
            return 0.0
        reference = lex.solve()
        if not reference.success:
            return 0.0
        return float(compare_levels(ours, reference.level_costs)[1])

    def outputs_on_basis(self, theta, basis, loaded, contacts, operator):
        """The 36 + n_a outputs with the LP's basis held fixed (sbc.jacobian)."""
        nx = theta.size - 156
        x, wrench = theta[:nx], theta[nx : nx + 6]
        g_inv, dead_zone = theta[nx + 6 : nx + 150], theta[nx + 150 :]
        self._update(x, wrench, g_inv, dead_zone, loaded, contacts, operator)
        tau, forces, errors = self.lp.outputs(
            solution_on_basis(*self.lp.constraint_rows(), basis)
        )
        return np.concatenate([tau[self.active], forces, errors])


@TemplateSystem.define("SharedBodyController_", scope=sys.modules[__name__])
def SharedBodyController_(T):
    class Impl(LeafSystem_[T]):
        """The Shared-Body Controller (paper Sec. V) at the control rate.

        .. pydrake_system::

            name: SharedBodyController
            input_ports:
            - plant_state
            - desired_task_wrench
            - foot_force_to_task_map
            - dead_zone_widths
            - loaded_feet
            - operator_foot_wrenches (optional)
            output_ports:
            - actuator_torque_command
            - predicted_reaction_forces
            - task_errors
            - status
            - priority_inversions
            - lexicographic_fallbacks
            - lp_solves

        Every `period` s it updates and solves the LP for the measured state
        (q from `plant_state`), the amplification filter's desired task
        wrench (hip frame, [N m x3; N x3]), the InterFootTask's G^-1, dead
        zones and loaded feet. Outputs are held in discrete state (one tick
        of delay): torques of the 8 actuated joints (N m), the predicted
        reaction forces f(tau) on the exoskeleton (backpack, left sole,
        right sole; 18), the task errors e(tau) (18) and an SbcStatus.
        Torques never exceed the limits (they are LP bounds; the fallback
        only shrinks a command).

        `priorities`: "weighted" solves eq. 40's one LP; "lexicographic"
        solves Table V's six levels in strict order (LexicographicLP), with
        the weighted LP as the fallback if a level fails (status
        WEIGHTED_FALLBACK). `check_priorities` (weighted only, a diagnostic
        that costs the lexicographic sequence every tick):
        `priority_inversions` counts the ticks so far whose weighted optimum
        gave up a higher level for a lower one. `lexicographic_fallbacks`
        counts the lexicographic ticks so far that fell back to the weighted
        LP (also on relaxed ticks). `lp_solves` is the number of LPs the
        last tick solved (diagnostics not counted).

        `operator_stiffness` (6, torque first): the operator's |K_h| per
        backpack axis, which a machine of fewer than twelve leg joints needs
        for its statics (exo_drake.control.sbc.model.ReactionMap).

        AutoDiffXd form (for linearization): the tick is solved in double
        and the derivatives are those of the LP's local linear piece (its
        optimal basis held fixed, exo_drake.control.sbc.jacobian); at a non-vertex
        optimum the derivatives of the command are set to zero.
        """

        def _construct(
            self,
            plant,
            *,
            plant_config,
            sole,
            weights=None,
            limits=None,
            period=0.001,
            decay_time=0.2,
            operator_stiffness=None,
            priorities="weighted",
            check_priorities=False,
            fallback="gravity_compensation",
            converter=None,
        ):
            LeafSystem_[T].__init__(self, converter)
            if T is not float and priorities != "weighted":
                raise ValueError(
                    f"priorities {priorities!r} has no local linear model here "
                    "(the AutoDiffXd form holds the weighted LP's basis); "
                    "linearize with controller.priorities: weighted"
                )
            self._args = dict(
                plant_config=plant_config,
                sole=sole,
                weights=weights,
                limits=limits,
                period=period,
                decay_time=decay_time,
                operator_stiffness=operator_stiffness,
                priorities=priorities,
                check_priorities=check_priorities,
                fallback=fallback,
            )
            self._plant = plant
            self._core = _ControllerCore(
                plant.num_positions(),
                weights,
                limits,
                period,
                decay_time,
                plant_config,
                sole=sole,
                operator_stiffness=operator_stiffness,
                priorities=priorities,
                check_priorities=check_priorities,
                fallback=fallback,
            )
            nx = plant.num_multibody_states()
            self._state_port = self.DeclareVectorInputPort("plant_state", nx)
            self._wrench_port = self.DeclareVectorInputPort("desired_task_wrench", 6)
            self._map_port = self.DeclareVectorInputPort("foot_force_to_task_map", 144)
            self._dead_zone_port = self.DeclareVectorInputPort("dead_zone_widths", 6)
            self._loaded_port = self.DeclareVectorInputPort("loaded_feet", 2)
            # Optional: used with limits.count_operator_weight; unconnected = 0.
            self._operator_port = self.DeclareVectorInputPort(
                "operator_foot_wrenches", 12
            )
            # The basis starts unknown (-1: the first tick solves with Clp).
            self._groups = {
                name: int(
                    self.DeclareDiscreteState(
                        np.full(
                            entries.stop - entries.start,
                            -1.0 if name == "basis" else 0.0,
                        )
                    )
                )
                for name, entries in self._core.groups
            }
            # A parameter, so that runs from one Context on can differ in it
            # alone (set_fallback; analysis/faults.py's shared runs).
            self._fallback_index = self.DeclareAbstractParameter(
                AbstractValue.Make(str(self._core.fallback))
            )
            # "optimal" (each tick's optimum) or "held" (the last basis's
            # active set held: set_active_set, for a linearization).
            self._active_set_index = self.DeclareAbstractParameter(
                AbstractValue.Make("optimal")
            )
            self.DeclarePeriodicDiscreteUpdateEvent(period, 0.0, self._Update)
            for name, group, entries in self._core.outputs:
                index = self._groups[group]
                self.DeclareVectorOutputPort(
                    name,
                    entries.stop - entries.start,
                    self._make_output(index, entries),
                    prerequisites_of_calc={
                        self.discrete_state_ticket(DiscreteStateIndex(index))
                    },
                )

        def _construct_copy(self, other, converter=None):
            Impl._construct(self, other._plant, **other._args, converter=converter)

        def _make_output(self, group, entries):
            def calc(context, output):
                output.SetFromVector(context.get_discrete_state(group).value()[entries])

            return calc

        @property
        def command_state_group(self):
            """Index of the discrete-state group of the held command (n_a)."""
            return self._groups["command"]

        @property
        def prediction_state_group(self):
            """Index of the group of the held predicted reaction forces and
            task errors (36; logged only, nothing feeds back from it)."""
            return self._groups["prediction"]

        @property
        def diagnostics_state_group(self):
            """Index of the group of the inversion and fallback counts and
            the LPs solved in the last tick (3; logged only)."""
            return self._groups["diagnostics"]

        @property
        def fallback_state_group(self):
            """Index of the group of the fallback target (n_a): the torques
            a hold decays toward (zero, or the last good tick's gravity
            compensation). It feeds back only on a hold, so a linearization
            about a solved tick leaves it out."""
            return self._groups["fallback"]

        def get_fallback(self, context):
            """The context's fallback (one of FALLBACKS; the constructor's
            `fallback` by default)."""
            return context.get_abstract_parameter(self._fallback_index).get_value()

        def set_fallback(self, context, fallback):
            """Sets the context's fallback (one of FALLBACKS). Before the
            first hold (HOLD_AND_DECAY) and the first GRAVITY_COMPENSATION
            tick (a lost task wrench, which decay_to_zero holds instead),
            the two modes differ only in the held target; so from such a
            context the run goes on as one with that fallback from the
            start, to the bit, when it is "decay_to_zero": such a run holds
            a zero target, and the held target is zeroed here. (To
            "gravity_compensation", the target is held from the next solved
            tick on; a hold before then decays toward zero.)"""
            context.get_mutable_abstract_parameter(self._fallback_index).set_value(
                _require_fallback(fallback)
            )
            if fallback == "decay_to_zero":
                target = context.get_mutable_discrete_state(self._groups["fallback"])
                target.SetZero()

        def get_active_set(self, context):
            """The context's active-set mode: "optimal" (the default) or
            "held"."""
            return context.get_abstract_parameter(self._active_set_index).get_value()

        def set_active_set(self, context, mode):
            """Sets how the context's ticks solve the LP: "optimal" (each
            tick's optimum, warm-started from the last basis) or "held" (the
            last basis's vertex for this tick's data, optimal or not: the
            LP's solution on the piece of its active set, affine in the
            data). A linearization holds it (ExoLoopLinearizer): where the
            settled optimum sits where the active set changes, differences
            that re-solve straddle two pieces, and a growth rate read off
            such a kink is neither piece's (exo_r10 standing with its
            payload: 61 /s, 12 kink columns, against a settled simulation).
            The weighted LP only (priorities: weighted)."""
            if mode not in ACTIVE_SET_MODES:
                raise ValueError(
                    f"active set must be one of {ACTIVE_SET_MODES}, got {mode!r}"
                )
            if mode == "held":
                self._core.lp.require_holdable()
            parameter = context.get_mutable_abstract_parameter(self._active_set_index)
            parameter.set_value(mode)

        @property
        def basis_state_group(self):
            """Index of the group of the LP's last optimal basis (36
            constraint indices, -1 unknown; the lexicographic mode holds one
            more per level): the next tick's warm start. A certified warm
            start returns an exact optimum (SharedBodyLP.solve_weighted);
            Clp's cold optimum is one within Clp's tolerances, which on a
            degenerate or ill-conditioned LP can differ (exo_s8: up to 4.4
            N m where Clp sat 9e-6 outside a column bound), so the command
            can depend on this group. A linearization leaves it out: its
            differences round back to the settled basis (np.rint), so every
            perturbed step is solved on the same basis while it stays
            optimal."""
            return self._groups["basis"]

        def held_values(self, discrete_values):
            """The 40 + 2 n_a + 36 n_b held values of a DiscreteValues (a
            context's, or an update's): command (n_a), predicted forces (18),
            task errors (18), status, inversions, fallbacks, LPs solved, the
            fallback target (n_a), the LP's n_b bases (36 each)."""
            # value(i), set_value(i, ...): half the cost of the vectors'
            # CopyToVector and SetFromVector, once a tick.
            return np.concatenate(
                [discrete_values.value(i) for i in self._groups.values()]
            )

        def set_held_values(self, context, values):
            """Sets a context's held values (in held_values' order)."""
            self._store(context.get_mutable_discrete_state(), np.asarray(values))

        def _held(self, context):
            return self.held_values(context.get_discrete_state())

        def _store(self, discrete_state, values):
            for name, entries in self._core.groups:
                discrete_state.set_value(self._groups[name], values[entries])

        def _inputs(self, context):
            return [
                self._state_port.Eval(context),
                self._wrench_port.Eval(context),
                self._map_port.Eval(context),
                self._dead_zone_port.Eval(context),
                self._loaded_port.Eval(context),
            ]

        def _tick(self, held, inputs, operator, fallback, hold=False):
            """(new state values, status, the LP's columns or None, whether
            the task wrench was replaced by zeros) in double."""
            new, layout = held.copy(), self._core.layout
            status, out, columns = SbcStatus.HOLD_AND_DECAY, None, None
            diagnostics = [0.0, 0.0, 0.0]
            finite, degraded = np.isfinite(np.concatenate(inputs)).all(), False
            if not finite:
                inputs, degraded = self._core.degraded_inputs(inputs, fallback)
                finite = np.isfinite(np.concatenate(inputs)).all()
            held_basis = held[layout["lp_basis"]]
            # Indices held as floats (rounded: a linearization perturbs them).
            basis = np.rint(held_basis).astype(np.int64)
            new_basis = None
            if finite:
                x, wrench, g_inv, dead_zone, loaded = inputs
                try:
                    status, out, columns, diagnostics, target, new_basis = (
                        self._core.solve(
                            x,
                            wrench,
                            g_inv,
                            dead_zone,
                            loaded > 0.5,
                            operator,
                            basis,
                            fallback,
                            hold,
                        )
                    )
                except (np.linalg.LinAlgError, ZeroDivisionError, RuntimeError):
                    # A singular map or a degenerate state (Drake refuses a
                    # zero quaternion): finite but unusable, hold and decay.
                    pass
            command, held_target = layout["command"], layout["fallback_target"]
            if out is None:
                # Toward the target, never past it: each entry stays between
                # the last command and the target, both within the limits.
                target = held[held_target]
                new[command] = target + self._core.decay * (held[command] - target)
            else:
                new[: layout["status"].start] = out
                new[held_target] = target
                if degraded and status != SbcStatus.RELAXED:
                    status = SbcStatus.GRAVITY_COMPENSATION
            new[layout["status"]] = float(status)
            # Counts over the run (inversions, fallbacks), then this tick's LPs.
            counts = layout["priority_inversions"].start
            new[counts : counts + 2] = held[counts : counts + 2] + diagnostics[:2]
            new[layout["lp_solves"]] = diagnostics[2]
            if new_basis is not None:
                new[layout["lp_basis"]] = new_basis
            return new, status, columns, degraded

        def _operator_wrenches(self, context):
            """The operator's foot wrenches for the whole-load contact model,
            or None (count_operator_weight false, unconnected, or not finite)."""
            use = self._core.lp.limits.count_operator_weight
            if not (use and self._operator_port.HasValue(context)):
                return None
            operator = values_of(self._operator_port.Eval(context))
            return operator if np.all(np.isfinite(operator)) else None

        def _Update(self, context, discrete_state):
            held = self._held(context)
            inputs = self._inputs(context)
            operator = self._operator_wrenches(context)
            fallback = self.get_fallback(context)
            hold = self.get_active_set(context) == "held"
            if T is float:
                new, *_ = self._tick(held, inputs, operator, fallback, hold)
                self._store(discrete_state, new)
                return
            new = self._autodiff_tick(held, inputs, operator, fallback, hold)
            self._store(discrete_state, new)

        def _autodiff_tick(self, held, inputs, operator, fallback, hold=False):
            values = [ExtractValue(v).ravel() for v in inputs]
            gradients = [ExtractGradient(v) for v in inputs]
            held_value = ExtractValue(held).ravel()
            held_gradient = ExtractGradient(held)
            width = max([g.shape[1] for g in gradients] + [held_gradient.shape[1]])

            def grad(g, n):
                return g if g.shape[1] == width else np.zeros((n, width))

            new, status, columns, degraded = self._tick(
                held_value, values, operator, fallback, hold
            )
            layout, n = self._core.layout, new.size
            command, held_target = layout["command"], layout["fallback_target"]
            gradient = np.zeros((n, width))
            if degraded:  # the LP solved for a zero task wrench
                values[1], gradients[1] = np.zeros(6), np.zeros((6, width))
            if status == SbcStatus.HOLD_AND_DECAY:
                held_dx = grad(held_gradient, n)
                decay = self._core.decay
                gradient[command] = (
                    decay * held_dx[command] + (1.0 - decay) * held_dx[held_target]
                )
                gradient[held_target] = held_dx[held_target]
            else:
                # (The fallback target's derivatives are left zero: it feeds
                # back only on a hold, see fallback_state_group.)
                theta = np.concatenate(values[:4])
                theta_gradient = np.vstack(
                    [
                        grad(g, v.size)
                        for g, v in zip(gradients[:4], values[:4], strict=True)
                    ]
                )
                jacobian = self._lp_jacobian(
                    theta, values[4] > 0.5, status, columns, operator
                )
                gradient[: self._core.layout["status"].start] = (
                    jacobian @ theta_gradient
                )
            return InitializeAutoDiff(new, gradient).ravel()

        def _lp_jacobian(self, theta, loaded, status, columns, operator, step=1e-6):
            """d outputs / d theta on the basis of the LP's optimal columns."""
            core = self._core
            # Every status but RELAXED solved with the contact rows (a
            # GRAVITY_COMPENSATION tick too).
            contacts = status != SbcStatus.RELAXED
            G, h = core.lp.constraint_rows()
            basis = active_basis(G, h, columns)
            if basis is None:
                return np.zeros((36 + core.na, theta.size))
            nx = theta.size - 156
            _, jacobian = central_difference_jacobian(
                lambda t: core.outputs_on_basis(t, basis, loaded, contacts, operator),
                theta,
                step=step,
                directions=list(range(core.nq)) + list(range(nx, theta.size)),
            )
            return jacobian

        @property
        def lp(self):
            return self._core.lp

        def controller_model_plant(self):
            """The controller's own MultibodyPlant (ExoControllerModel)."""
            return self._core.model.plant

    return Impl


SharedBodyController = SharedBodyController_[None]
