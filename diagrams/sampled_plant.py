"""The plant with the operator and its sensors sampled, no controller.

The closed loop's controller reads the machine's sensors every control
period, so they are computed every tick. A diagram without a controller
computes none of them: Drake evaluates an output only when something reads
it. MakeSampledPlantDiagram reads them as the controller would, with a
ZeroOrderHold per reading at the control period (C++, no Python of its
own): the baseline of `exo-drake bench`'s closed_loop_over_plant, "the
plant with the operator and sensors alone".
"""

from dataclasses import dataclass

from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import ZeroOrderHold

from exo_drake.diagrams.exo_station import SENSOR_READINGS, MakeExoStation

__all__ = ["SampledPlantDiagram", "MakeSampledPlantDiagram"]


@dataclass
class SampledPlantDiagram:
    """What MakeSampledPlantDiagram built."""

    diagram: object  # the exoskeleton diagram and one hold per reading
    exo: object  # the inner ExoStation
    holds: dict  # reading name -> its ZeroOrderHold

    def create_context(self):
        """The inner ExoStation's initial context (posture, seeded noise),
        zero torque commanded."""
        context = self.diagram.CreateDefaultContext()
        self.exo.set_initial_state(context, self.diagram)
        return context


def MakeSampledPlantDiagram(scenario):
    """The scenario's exoskeleton diagram (its controller must be off) with
    each of SENSOR_READINGS held every controller.period s."""
    if scenario.controller.enabled:
        raise ValueError(
            "MakeSampledPlantDiagram: the scenario must have controller.enabled "
            "false (the controller would read the sensors itself)"
        )
    builder = DiagramBuilder()
    exo = MakeExoStation(scenario)
    builder.AddNamedSystem("exoskeleton", exo.diagram)
    holds = {}
    for name in SENSOR_READINGS:
        port = exo.diagram.GetOutputPort(name)
        hold = builder.AddNamedSystem(
            f"{name}_hold", ZeroOrderHold(scenario.controller.period, port.size())
        )
        builder.Connect(port, hold.get_input_port())
        holds[name] = hold
    diagram = builder.Build()
    diagram.set_name(f"{scenario.name}_sampled")
    return SampledPlantDiagram(diagram, exo, holds)
