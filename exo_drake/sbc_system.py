"""SharedBodyController: the LP of exo_drake.sbc as a discrete Drake system."""

import enum

import numpy as np
from pydrake.systems.framework import BasicVector, LeafSystem

from exo_drake.exoskeleton import PASSIVE_LEG_JOINTS, joint_names
from exo_drake.sbc import SharedBodyLP
from exo_drake.sbc_model import ExoControllerModel

__all__ = ["SbcStatus", "SharedBodyController"]


class SbcStatus(enum.IntEnum):
    """Which level of the fallback hierarchy produced the command."""

    OPTIMAL = 0  # the LP of eqs. 40-41 solved
    RELAXED = 1  # infeasible: re-solved without the contact constraints
    HOLD_AND_DECAY = 2  # no solution or non-finite input: the last good
    # command, decaying toward zero with time constant decay_time


class SharedBodyController(LeafSystem):
    """The Shared-Body Controller (paper Sec. V) at the control rate.

    .. pydrake_system::

        name: SharedBodyController
        input_ports:
        - plant_state
        - desired_task_wrench
        - foot_force_to_task_map
        - dead_zone_widths
        - loaded_feet
        output_ports:
        - actuator_torque_command
        - predicted_reaction_forces
        - task_errors
        - status

    Every `period` s it updates and solves the LP for the measured state
    (q from `plant_state`), the amplification filter's desired task wrench
    (hip frame, [N m x3; N x3]), the InterFootTask's G^-1, dead zones and
    loaded feet. Outputs are held in discrete state (one tick of delay):
    torques of the 8 actuated joints (N m), the predicted reaction forces
    f(tau) on the exoskeleton (backpack, left sole, right sole; 18), the
    task errors e(tau) (18) and an SbcStatus. Torques never exceed the
    limits (they are LP bounds; the fallback only shrinks a command).
    """

    def __init__(
        self,
        plant,
        *,
        weights=None,
        limits=None,
        period=0.001,
        decay_time=0.2,
        model_url="package://exo_drake_models/exo_p5.sdf",
    ):
        super().__init__()
        self._model = ExoControllerModel(model_url)
        self._lp = SharedBodyLP(weights, limits)
        names = joint_names()
        self._active = np.array(
            [i for i, n in enumerate(names) if not n.endswith(PASSIVE_LEG_JOINTS)]
        )
        self._nq = plant.num_positions()
        self._decay = float(np.exp(-period / decay_time))
        self._state_port = self.DeclareVectorInputPort(
            "plant_state", plant.num_multibody_states()
        )
        self._wrench_port = self.DeclareVectorInputPort("desired_task_wrench", 6)
        self._map_port = self.DeclareVectorInputPort("foot_force_to_task_map", 144)
        self._dead_zone_port = self.DeclareVectorInputPort("dead_zone_widths", 6)
        self._loaded_port = self.DeclareVectorInputPort("loaded_feet", 2)
        # Held: command (8), forces (18), errors (18), status (1).
        self._layout = {
            "command": slice(0, 8),
            "forces": slice(8, 26),
            "errors": slice(26, 44),
            "status": slice(44, 45),
        }
        self.DeclareDiscreteState(BasicVector(np.zeros(45)))
        self.DeclarePeriodicDiscreteUpdateEvent(period, 0.0, self._Update)
        for name, key in (
            ("actuator_torque_command", "command"),
            ("predicted_reaction_forces", "forces"),
            ("task_errors", "errors"),
            ("status", "status"),
        ):
            size = self._layout[key].stop - self._layout[key].start
            self.DeclareVectorOutputPort(
                name,
                size,
                self._make_output(key),
                prerequisites_of_calc={self.xd_ticket()},
            )

    def _make_output(self, key):
        def calc(context, output):
            output.SetFromVector(
                context.get_discrete_state_vector().value()[self._layout[key]]
            )

        return calc

    def _Update(self, context, discrete_state):
        held = context.get_discrete_state_vector().value()
        x = self._state_port.Eval(context)
        inputs = [
            self._wrench_port.Eval(context),
            self._map_port.Eval(context),
            self._dead_zone_port.Eval(context),
            self._loaded_port.Eval(context),
        ]
        new = held.copy()
        finite = np.all(np.isfinite(x)) and all(np.all(np.isfinite(v)) for v in inputs)
        status = SbcStatus.HOLD_AND_DECAY
        if finite:
            wrench, g_inv, dead_zone, loaded = inputs
            reaction = self._model.reaction_map(x[: self._nq])
            for level, contacts in (
                (SbcStatus.OPTIMAL, True),
                (SbcStatus.RELAXED, False),
            ):
                self._lp.update(
                    reaction,
                    g_inv.reshape(12, 12),
                    -wrench,
                    dead_zone,
                    loaded > 0.5,
                    contacts=contacts,
                )
                solution = self._lp.solve()
                if solution.success:
                    status = level
                    new[self._layout["command"]] = solution.tau[self._active]
                    new[self._layout["forces"]] = solution.forces
                    new[self._layout["errors"]] = solution.errors
                    break
        if status == SbcStatus.HOLD_AND_DECAY:
            new[self._layout["command"]] = self._decay * held[self._layout["command"]]
        new[self._layout["status"]] = float(status)
        discrete_state.get_mutable_vector().SetFromVector(new)

    @property
    def lp(self):
        return self._lp
