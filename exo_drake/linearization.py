"""Linearizing Drake diagrams into python-control systems."""

import control
import numpy as np
from pydrake.systems.primitives import Linearize

__all__ = ["LinearizePorts"]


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
