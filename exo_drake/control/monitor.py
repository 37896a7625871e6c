"""SafetyMonitor: worst cases over every control tick of a run.

A log sampled at 10 ms cannot show that a limit held at every 1 ms tick;
this system checks at every tick and keeps running maxima in its state, so
the last logged sample is the run's worst case.
"""

import numpy as np
from pydrake.systems.framework import LeafSystem

from exo_drake.control.monitor_kernel import update_figures
from exo_drake.control.sbc.lp import contact_rows, scale_rows
from exo_drake.control.sbc.system import SbcStatus
from exo_drake.machine.exoskeleton import SIDES

__all__ = [
    "SafetyMonitor",
    "MONITOR_FIGURES",
    "STANCE_FORCE",
    "TOUCHDOWN_S",
    "monitor_value",
    "tilt_deg",
]

#: The monitor's output, in order.
MONITOR_FIGURES = (
    "torque_limit_ratio",  # max_j |tau_j| / limit_j over applied torques
    "contact_violation_N",  # worst predicted friction/COP/unilateral excess
    "slip_left_m",  # sole centre travel during one stance, horizontal
    "slip_right_m",
    "tilt_deg",  # largest stance-sole tilt from level, after touchdown
    "relaxed_ticks",  # LP ticks solved without contact rows
    "hold_ticks",  # ticks held by the fallback (no LP solution)
)

#: A foot whose ground normal force exceeds this is in stance, N (about 5 %
#: of the exoskeleton's and the operator's weight; below it a foot is
#: touching down or rolling off, which is neither slip nor tipping).
STANCE_FORCE = 50.0

#: Tipping is a loaded foot rotating: the first TOUCHDOWN_S of a stance (a
#: landing swing foot, at its swing orientation, impacting) is not counted
#: in the tilt; it is in the slip.
TOUCHDOWN_S = 0.01

# State layout: figures, then per foot [time in stance, anchor x, y], then
# the loaded flags and operator wrenches of the previous tick (the SBC's
# outputs are one tick old: they answer the previous tick's inputs).
_N = len(MONITOR_FIGURES)
_ANCHOR = slice(_N, _N + 6)
_LOADED = slice(_N + 6, _N + 8)
_OPERATOR = slice(_N + 8, _N + 20)
#: The SbcStatus values whose ticks are held to the contact rows; any other
#: status of the controller's is a hold (counted in hold_ticks), but RELAXED.
_CONTACT_CHECKED = (
    SbcStatus.OPTIMAL,
    SbcStatus.WEIGHTED_FALLBACK,
    SbcStatus.GRAVITY_COMPENSATION,
)
_NO_PREDICTION = np.zeros(18)  # (not read when the contact is not checked)


def tilt_deg(qx, qy):
    """Angle (deg) between a frame's z axis and the world's, from its unit
    quaternion's x and y parts: R_zz = 1 - 2 (qx^2 + qy^2)."""
    cos_tilt = np.clip(1.0 - 2.0 * (np.square(qx) + np.square(qy)), -1.0, 1.0)
    return _tilt_deg_of_cos(cos_tilt)


def _tilt_deg_of_cos(cos_tilt):
    """The tilt (deg) of a clipped R_zz (monitor_kernel gives the tick's;
    numpy's arccos, which the kernel's libm one differs from in the last
    bit)."""
    return np.degrees(np.arccos(cos_tilt))


class SafetyMonitor(LeafSystem):
    """Running worst cases, updated every `period` s.

    .. pydrake_system::

        name: SafetyMonitor
        input_ports:
        - actuator_torques
        - foot_contact_forces_W
        - sole_pose_left_W
        - sole_pose_right_W
        - sbc_predicted_reaction_forces (optional)
        - sbc_status (optional)
        - loaded_feet (optional)
        - operator_foot_wrenches (optional)
        output_ports:
        - worst_case

    Torques in N m against `torque_limits` (N m, one per actuated joint);
    ground forces in N (world); sole poses as [qw qx qy qz x y z] (m). The
    optional controller inputs are the SharedBodyController's outputs and
    the InterFootTask's loaded feet: at OPTIMAL ticks every loaded foot's
    predicted reaction (sole frame) is checked against `limits` (an
    SbcLimits, on the FootSole `sole`; with count_operator_weight the
    operator's wrench is added,
    as the LP does). The violation is in N: each contact row divided by its
    largest coefficient, so it reads as force (or force-equivalent) excess.
    """

    def __init__(self, torque_limits, limits, period, *, sole):
        super().__init__()
        self._limit = np.asarray(torque_limits, float)
        if np.any(self._limit <= 0.0):
            raise ValueError("torque_limits must be > 0 (N m) for every joint")
        C, self._c = scale_rows(*contact_rows(limits, sole))
        self._C = np.ascontiguousarray(C, float)
        self._shared = limits.count_operator_weight
        # monitor_kernel.update_figures's constants (see its docstring).
        self._constants = np.array(
            [period, STANCE_FORCE, TOUCHDOWN_S]
            + [_ANCHOR.start, _LOADED.start, _OPERATOR.start],
            float,
        )
        self._tau = self.DeclareVectorInputPort("actuator_torques", self._limit.size)
        self._grf = self.DeclareVectorInputPort("foot_contact_forces_W", 6)
        self._soles = [
            self.DeclareVectorInputPort(f"sole_pose_{side}_W", 7) for side in SIDES
        ]
        self._predicted = self.DeclareVectorInputPort(
            "sbc_predicted_reaction_forces", 18
        )
        self._status = self.DeclareVectorInputPort("sbc_status", 1)
        self._loaded = self.DeclareVectorInputPort("loaded_feet", 2)
        self._operator = self.DeclareVectorInputPort("operator_foot_wrenches", 12)
        state = self.DeclareDiscreteState(_N + 20)
        self.DeclarePeriodicDiscreteUpdateEvent(period, 0.0, self._Update)
        self.DeclareVectorOutputPort(
            "worst_case",
            _N,
            lambda context, out: out.SetFromVector(
                context.get_discrete_state(state).value()[:_N]
            ),
            {self.discrete_state_ticket(state)},
        )

    def _Update(self, context, discrete_state):
        x = context.get_discrete_state_vector().CopyToVector()
        status = None
        if self._status.HasValue(context):
            status = int(round(self._status.Eval(context)[0]))
        check = status in _CONTACT_CHECKED
        tilt_cos = update_figures(
            x,
            self._tau.Eval(context),
            self._limit,
            self._grf.Eval(context),
            (self._soles[0].Eval(context), self._soles[1].Eval(context)),
            self._constants,
            check,
            self._predicted.Eval(context) if check else _NO_PREDICTION,
            self._C,
            self._c,
        )
        for c in tilt_cos:  # each foot's, in stance past touchdown
            if c <= 1.0:
                x[4] = max(x[4], _tilt_deg_of_cos(c))
        if status is not None:
            if status == SbcStatus.RELAXED:
                x[5] += 1
            elif not check:
                x[6] += 1
            x[_LOADED] = self._loaded.Eval(context)
            if self._shared and self._operator.HasValue(context):
                # As the SBC: a non-finite reading counts as no operator
                # load (the LP's rows then had none; and a NaN here would
                # vanish from the max in the contact violation).
                operator = self._operator.Eval(context)
                x[_OPERATOR] = operator if np.isfinite(operator).all() else 0.0
        discrete_state.set_value(x)


def monitor_value(vector):
    """The worst_case output as a dict of MONITOR_FIGURES."""
    values = np.asarray(vector, float)[:_N]
    return dict(zip(MONITOR_FIGURES, values.tolist(), strict=True))
