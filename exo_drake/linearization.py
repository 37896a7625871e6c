"""Linearizing Drake diagrams into python-control systems."""

import control
import numpy as np
from pydrake.systems.primitives import Linearize

__all__ = ["LinearizePorts", "LinearizeDiscretePorts"]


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
