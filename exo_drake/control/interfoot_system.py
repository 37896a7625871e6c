"""InterFootTask: the inter-foot force task as a Drake system (Sec. IV)."""

import enum
import sys

import numpy as np
from pydrake.systems.framework import LeafSystem_, ValueProducer
from pydrake.systems.scalar_conversion import TemplateSystem

from exo_drake.control.interfoot import (
    PROJECTIONS,
    FootPose,
    InterFootConfig,
    dead_zone_widths,
    decomposition,
    weight_distribution,
)
from exo_drake.control.interfoot_kernel import input_fault, task_tick
from exo_drake.machine.exoskeleton import FootSole
from exo_drake.math.spatial_force import values_of
from exo_drake.math.system_tree import python_object_value

__all__ = ["InterFootStatus", "InterFootTask", "InterFootTask_"]


class InterFootStatus(enum.IntEnum):
    """Values of the `status` output."""

    OK = 0
    #: The COP was outside both soles (beyond cop_tolerance); it was moved
    #: to the nearest point of the segment between the sole centres.
    COP_OUTSIDE_SUPPORT = 1
    #: A pose or the COP was not finite; every output is that of the
    #: nominal stance at even weight with both feet loaded and no dead zone
    #: (finite, conservative). Consumers must treat this as a sensor fault.
    NON_FINITE_INPUT = 2
    #: A foot quaternion far from unit norm (outside [0.5, 2], e.g. zero)
    #: or a singular decomposition: the nominal stance, as NON_FINITE_INPUT.
    DEGENERATE_INPUT = 3


#: InterFootStatus of interfoot_kernel.input_fault's codes (0: no fault).
_INPUT_FAULTS = (
    None,
    InterFootStatus.NON_FINITE_INPUT,
    InterFootStatus.DEGENERATE_INPUT,
)


@TemplateSystem.define("InterFootTask_", scope=sys.modules[__name__])
def InterFootTask_(T):
    class Impl(LeafSystem_[T]):
        """The virtual single-foot split and the inter-foot error map.

        .. pydrake_system::

            name: InterFootTask
            input_ports:
            - pose_WF1
            - pose_WF2
            - human_cop_W
            output_ports:
            - foot_force_to_task_map
            - virtual_split_map
            - dead_zone_widths
            - foot_weights
            - loaded_feet
            - status

        Inputs: each foot frame F_i in world as [qw, qx, qy, qz, x, y, z]
        (Drake's floating-base layout; m), and the operator's centre of
        pressure in world (m; z ignored).

        Outputs: `foot_force_to_task_map` is G^-1 (eq. 42), 12 x 12 row-major,
        mapping foot forces (f_1 in F1; f_2 in F2), each [N m x3; N x3], to
        (f_s in frame s; f_d in frame d). `virtual_split_map` is X_bar
        (eq. 24), 12 x 6 row-major: f_s to the split foot forces.
        `dead_zone_widths` are the limit penalty's half widths [N m x3; N x3].
        `foot_weights` is (w1, w2); `loaded_feet` is 1.0 where w_i exceeds
        load_threshold, else 0.0; `status` is an InterFootStatus.

        Args:
            sole: FootSole of both feet.
            config: InterFootConfig (weights and schedules).
            nominal_pose1, nominal_pose2: 7-vectors of the stance used when
                an input is not finite (see InterFootStatus).
            projection: "paper" (eq. 29 as printed) or "q_weighted"; see
                exo_drake.control.interfoot.
        """

        def _construct(
            self,
            sole,
            config=None,
            nominal_pose1=(1, 0, 0, 0, 0, 0.1, 0),
            nominal_pose2=(1, 0, 0, 0, 0, -0.1, 0),
            projection="paper",
            converter=None,
        ):
            LeafSystem_[T].__init__(self, converter)
            self._sole = sole
            self._config = config or InterFootConfig()
            if not isinstance(self._sole, FootSole):
                raise ValueError(f"sole must be a FootSole, got {sole!r}")
            if not isinstance(self._config, InterFootConfig):
                raise ValueError(f"config must be an InterFootConfig, got {config!r}")
            self._nominal = []
            for name, pose in (
                ("nominal_pose1", nominal_pose1),
                ("nominal_pose2", nominal_pose2),
            ):
                pose = np.asarray(pose, float)
                if pose.shape != (7,) or not np.all(np.isfinite(pose)):
                    raise ValueError(
                        f"{name} must be 7 finite numbers [qw qx qy qz x y z]"
                    )
                if abs(np.linalg.norm(pose[:4]) - 1.0) > 1e-6:
                    raise ValueError(f"{name} must have a unit quaternion")
                self._nominal.append(pose)
            if projection not in PROJECTIONS:
                raise ValueError(
                    f"projection must be one of {PROJECTIONS}, got {projection!r}"
                )
            self._projection = projection
            # Constants of the compiled tick (interfoot_kernel.task_tick).
            limits = [self._config.cop_tolerance, self._config.load_threshold]
            self._kernel_constants = (
                self._sole.corners_F(),
                np.array([self._sole.centre_x, self._sole.centre_y, 0.0]),
                self._config.base_cost_inverse(),
                float(self._config.unloaded_floor),
                projection == "paper",
                np.array(limits + list(self._config.dead_zone_max), float),
            )
            self._pose1_port = self.DeclareVectorInputPort("pose_WF1", 7)
            self._pose2_port = self.DeclareVectorInputPort("pose_WF2", 7)
            self._cop_port = self.DeclareVectorInputPort("human_cop_W", 3)
            self._cache = self.DeclareCacheEntry(
                "inter-foot decomposition",
                ValueProducer(allocate=python_object_value, calc=self._CalcTask),
                {self.all_input_ports_ticket()},
            )
            prerequisites = {self._cache.ticket()}
            for name, size, calc in (
                ("foot_force_to_task_map", 144, self._CalcMap),
                ("virtual_split_map", 72, self._CalcSplit),
                ("dead_zone_widths", 6, self._CalcDeadZone),
                ("foot_weights", 2, self._CalcWeights),
                ("loaded_feet", 2, self._CalcLoaded),
                ("status", 1, self._CalcStatus),
            ):
                self.DeclareVectorOutputPort(
                    name, size, calc, prerequisites_of_calc=prerequisites
                )

        def _construct_copy(self, other, converter=None):
            Impl._construct(
                self,
                other._sole,
                other._config,
                other._nominal[0],
                other._nominal[1],
                other._projection,
                converter,
            )

        def _CalcTask(self, context, abstract_value):
            q1 = self._pose1_port.Eval(context)
            q2 = self._pose2_port.Eval(context)
            cop = self._cop_port.Eval(context)
            task = None
            if T is float:
                task, fault = self._float_task(q1, q2, cop)
            else:
                values = values_of(np.concatenate([q1, q2, cop]))
                fault = _INPUT_FAULTS[input_fault(values)]
            if task is None:
                task = self._generic_task(q1, q2, cop, fault)
                if fault is None:
                    w1, w2 = task["weights"]
                    task["widths"] = dead_zone_widths(w1, w2, self._config)
                    shares = values_of(task["weights"])
                    threshold = self._config.load_threshold
                    task["loaded"] = (shares > threshold).astype(float)
            abstract_value.set_value(task)

        def _float_task(self, q1, q2, cop):
            """(the task or None, the input fault or None) in double
            precision: interfoot_kernel.task_tick, the compiled forms of
            weight_distribution, the decomposition and the dead zones, in
            one call; None on a fault (the nominal stance follows)."""
            try:
                code, G_inv, X_bar, weights, status, widths, loaded = task_tick(
                    q1, q2, cop, *self._kernel_constants
                )
            except (np.linalg.LinAlgError, ZeroDivisionError):
                return None, InterFootStatus.DEGENERATE_INPUT
            if code:
                return None, _INPUT_FAULTS[code]
            status = (
                InterFootStatus.COP_OUTSIDE_SUPPORT if status else InterFootStatus.OK
            )
            task = dict(
                G_inv=G_inv,
                X_bar=X_bar,
                weights=weights,
                status=float(status),
                widths=widths,
                loaded=loaded,
            )
            return task, None

        def _generic_task(self, q1, q2, cop, fault):
            """The tick for any scalar type (AutoDiffXd: the linearization),
            and the nominal stance with status `fault` when there is one."""
            status = InterFootStatus.OK
            if fault is not None:
                status = fault
                pose1 = FootPose.from_vector(self._nominal[0])
                pose2 = FootPose.from_vector(self._nominal[1])
                w1 = w2 = 0.5
            else:
                pose1, pose2 = FootPose.from_vector(q1), FootPose.from_vector(q2)
                dist = weight_distribution(
                    cop, pose1, pose2, self._sole, self._config, strict=False
                )
                if not dist.cop_inside:
                    status = InterFootStatus.COP_OUTSIDE_SUPPORT
                w1, w2 = dist.w1, dist.w2
            task = decomposition(pose1, pose2, w1, w2, self._config, self._projection)
            return dict(
                G_inv=task.G_inv,
                X_bar=task.X_bar,
                weights=np.array([w1, w2]),
                status=float(status),
                widths=np.zeros(6),
                loaded=np.ones(2),
            )

        def _task(self, context):
            return self._cache.Eval(context)

        def _CalcMap(self, context, output):
            output.SetFromVector(self._task(context)["G_inv"].reshape(-1))

        def _CalcSplit(self, context, output):
            output.SetFromVector(self._task(context)["X_bar"].reshape(-1))

        def _CalcDeadZone(self, context, output):
            output.SetFromVector(self._task(context)["widths"])

        def _CalcWeights(self, context, output):
            output.SetFromVector(self._task(context)["weights"])

        def _CalcLoaded(self, context, output):
            output.SetFromVector(self._task(context)["loaded"])

        def _CalcStatus(self, context, output):
            output.SetFromVector([self._task(context)["status"]])

    return Impl


InterFootTask = InterFootTask_[None]
