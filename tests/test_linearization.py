"""LinearizeDiscretePorts against Drake's Linearize and a closed form."""

import control
import numpy as np
import pytest
from pydrake.systems.framework import DiagramBuilder, LeafSystem
from pydrake.systems.primitives import Linearize

from exo_drake.control.amplification import AmplificationFilter, AmplificationShape
from exo_drake.frequency.linearization import (
    LinearizeByDifferences,
    LinearizeDiscretePorts,
)
from exo_drake.machine.actuator import ActuatorDynamics, ActuatorModel

T = 0.001
SHAPE = AmplificationShape(3.0, 3.6, 0.7)
ETA = ActuatorModel(125.0, 0.7, 0.003)


def test_single_group_matches_drakes_linearize():
    system = AmplificationFilter(
        [SHAPE, None, AmplificationShape(2.0, 8.0, 0.5)], period=T
    )
    context = system.CreateDefaultContext()
    system.GetInputPort("cuff_wrench").FixValue(context, [1.0, -2.0, 0.5])
    context.SetDiscreteState(0, [0.3, -0.1, 0.2, 0.05])
    ours = LinearizeDiscretePorts(system, context, "cuff_wrench", "desired_task_wrench")
    theirs = Linearize(system, context, equilibrium_check_tolerance=1e9)
    for mine, drake in (
        (ours.A, theirs.A()),
        (ours.B, theirs.B()),
        (ours.C, theirs.C()),
        (ours.D, theirs.D()),
    ):
        np.testing.assert_allclose(mine, drake, rtol=1e-12, atol=1e-14)
    assert ours.dt == pytest.approx(T)


def test_two_groups_match_the_series_connection():
    builder = DiagramBuilder()
    amplification = builder.AddSystem(AmplificationFilter([SHAPE], period=T))
    actuator = builder.AddSystem(ActuatorDynamics([ETA], period=T))
    builder.Connect(
        amplification.get_desired_task_wrench_output_port(), actuator.get_input_port()
    )
    builder.ExportInput(amplification.GetInputPort("cuff_wrench"), "cuff_wrench")
    builder.ExportOutput(actuator.get_output_port(), "effort")
    diagram = builder.Build()
    context = diagram.CreateDefaultContext()
    diagram.GetInputPort("cuff_wrench").FixValue(context, [0.0])
    assert context.num_discrete_state_groups() == 2  # Drake's Linearize refuses
    ours = LinearizeDiscretePorts(diagram, context, "cuff_wrench", "effort")
    series = control.series(
        amplification.state_space().to_control(), actuator.state_space().to_control()
    )
    z = np.exp(1j * np.geomspace(0.1, 0.9 * np.pi / T, 50) * T)
    np.testing.assert_allclose(
        np.squeeze(ours(z)), np.squeeze(series(z)), rtol=1e-9, atol=1e-12
    )
    np.testing.assert_allclose(
        np.sort_complex(ours.poles()), np.sort_complex(series.poles()), atol=1e-9
    )


def test_refuses_continuous_state():
    system = AmplificationFilter([SHAPE])
    context = system.CreateDefaultContext()
    system.GetInputPort("cuff_wrench").FixValue(context, [0.0])
    with pytest.raises(ValueError, match="continuous"):
        LinearizeDiscretePorts(system, context, "cuff_wrench", "desired_task_wrench")


class _KinkedLoop(LeafSystem):
    """x+ = 0.5 x + u, y = x (group 0), and a group 1 that records |x| (a
    kink at x = 0, as a controller's logged LP basis changes where its
    optimum does) or, without `kinked`, 0."""

    def __init__(self, kinked):
        super().__init__()
        self._kinked = kinked
        self.DeclareVectorInputPort("u", 1)
        x = self.DeclareDiscreteState(1)
        self.DeclareDiscreteState(1)
        self.DeclarePeriodicDiscreteUpdateEvent(0.001, 0.0, self._Update)
        self.DeclareStateOutputPort("y", x)

    def _Update(self, context, discrete_state):
        x = context.get_discrete_state(0).GetAtIndex(0)
        u = self.get_input_port().Eval(context)[0]
        discrete_state.get_mutable_vector(0).SetAtIndex(0, 0.5 * x + u)
        discrete_state.get_mutable_vector(1).SetAtIndex(0, abs(x) * self._kinked)


class _RunningMaximum(LeafSystem):
    """An observer: m+ = max(m, |x|) (a kink at x = 0), feeding nothing."""

    def __init__(self):
        super().__init__()
        self.DeclareVectorInputPort("x", 1)
        self.DeclareDiscreteState(1)
        self.DeclarePeriodicDiscreteUpdateEvent(0.001, 0.0, self._Update)

    def _Update(self, context, discrete_state):
        m = context.get_discrete_state(0).GetAtIndex(0)
        x = abs(self.get_input_port().Eval(context)[0])
        discrete_state.get_mutable_vector(0).SetAtIndex(0, max(m, x))


def _observed_loop(kinked):
    builder = DiagramBuilder()
    loop = builder.AddNamedSystem("loop", _KinkedLoop(kinked))
    observer = builder.AddNamedSystem("observer", _RunningMaximum())
    builder.Connect(loop.get_output_port(), observer.get_input_port())
    builder.ExportInput(loop.get_input_port(), "u")
    builder.ExportOutput(loop.get_output_port(), "y")
    diagram = builder.Build()
    context = diagram.CreateDefaultContext()
    diagram.get_input_port().FixValue(context, [0.0])
    return LinearizeByDifferences(
        diagram,
        context,
        "u",
        "y",
        exclude=["observer", ("loop", 1)],
        step=1e-4,
        one_sided_tolerance=1e-3,
        min_step=1e-8,
    )


def test_an_excluded_observers_kinks_do_not_shrink_the_step():
    """At x = 0 the observer's running maximum has a kink: a subsystem
    excluded whole is not judged, so the step stays 1e-4 and the column is
    smooth. An excluded group of a kept system is judged: its kink shrinks
    the step to the floor and the column is reported non-smooth. The kept
    model is x+ = 0.5 x + u either way (closed form)."""
    for kinked in (False, True):
        lin = _observed_loop(kinked)
        np.testing.assert_allclose(lin.A, [[0.5]], rtol=0, atol=1e-12)
        np.testing.assert_allclose(lin.B, [[1.0]], rtol=0, atol=1e-12)
        if kinked:
            assert lin.difference_steps[0] < 1e-7
            assert lin.nonsmooth_columns == ["loop/0"]
        else:
            assert lin.difference_steps[0] == 1e-4
            assert lin.nonsmooth_columns == []


class _GuessingSolver(LeafSystem):
    """x = [q, v]; each step solves v+ = a v + b u (+ c q) by accepting its
    guess (the current v) when the residual |guess - (a v + b u + c q)| is
    within `tolerance`, as SAP accepts a warm start; q+ = q + T v+."""

    def __init__(self, a=0.9, b=2.0, c=-0.5, tolerance=1e-3):
        super().__init__()
        self.coefficients, self.tolerance = (a, b, c), tolerance
        self.DeclareVectorInputPort("u", 1)
        state = self.DeclareDiscreteState(2)
        self.DeclarePeriodicDiscreteUpdateEvent(T, 0.0, self._Update)
        self.DeclareStateOutputPort("x", state)

    def _Update(self, context, discrete_state):
        q, v = context.get_discrete_state_vector().CopyToVector()
        u = self.get_input_port(0).Eval(context)[0]
        a, b, c = self.coefficients
        solution = a * v + b * u + c * q
        v_next = v if abs(v - solution) <= self.tolerance else solution
        discrete_state.set_value([q + T * v_next, v_next])


def test_a_step_below_the_solvers_tolerance_grows_until_it_is_resolved():
    """At rest (q = v = u = 0, the guess exact), a 1e-6 difference is
    within the solver's 1e-3: without solver_guess B reads 0; with it the
    step grows until the solver solves, and A, B are the closed form's."""
    from exo_drake.frequency.linearization import SolverGuess

    builder = DiagramBuilder()
    solver = builder.AddNamedSystem("solver", _GuessingSolver())
    builder.ExportInput(solver.get_input_port(0), "u")
    builder.ExportOutput(solver.get_output_port(0), "x")
    system = builder.Build()
    context = system.CreateDefaultContext()
    system.get_input_port(0).FixValue(context, [0.0])
    blind = LinearizeByDifferences(system, context, "u", "x", step=1e-6)
    np.testing.assert_array_equal(blind.B, 0.0)

    def problem(root):  # the solver's input, the rest of its problem's data
        return solver.get_input_port(0).Eval(solver.GetMyContextFromRoot(root))

    guess = SolverGuess("solver", slice(1, 2), problem, 6)
    ours = LinearizeByDifferences(
        system, context, "u", "x", step=1e-6, solver_guess=guess
    )
    a, b, c = solver.coefficients
    np.testing.assert_allclose(ours.A, [[1 + T * c, T * a], [c, a]], rtol=1e-9)
    np.testing.assert_allclose(ours.B, [[T * b], [b]], rtol=1e-9)
    assert ours.unresolved_columns == []
    # The steps grew to the first power of ten the solver resolves.
    assert ours.difference_steps[-1] == pytest.approx(1e-3, rel=1e-9)
    # A solver that resolves nothing within max_growth decades is named.
    stubborn = SolverGuess("solver", slice(1, 2), problem, 1)
    rough = LinearizeByDifferences(
        system, context, "u", "x", step=1e-6, solver_guess=stubborn
    )
    assert "u[0]" in rough.unresolved_columns
