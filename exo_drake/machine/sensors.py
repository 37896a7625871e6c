"""Sensors with bias, noise and saturation; the backpack F/T sensor and the
FSR insoles with the operator's centre-of-pressure estimate."""

from dataclasses import dataclass

import numpy as np
from pydrake.common import RandomDistribution
from pydrake.systems.framework import LeafSystem
from pydrake.systems.primitives import (
    Adder,
    ConstantVectorSource,
    Gain,
    MatrixGain,
    RandomSource,
    Saturation,
)

__all__ = [
    "SensorChannelConfig",
    "AddSensorChannel",
    "BackpackForceSensor",
    "FsrInsoles",
    "CopEstimator",
    "AddOperatorFootWrenches",
    "operator_foot_wrench_map",
]


@dataclass
class SensorChannelConfig:
    # Constant bias added to every entry (units of the signal).
    bias: float = 0.0
    # Standard deviation of white Gaussian noise, sampled every `period`.
    noise_std: float = 0.0
    # Symmetric saturation |reading| <= saturation (inf: none).
    saturation: float = float("inf")
    # Sample period of the noise, s.
    period: float = 0.001

    def validate(self, name):
        for field_name in ("bias", "noise_std", "saturation", "period"):
            value = getattr(self, field_name)
            if not isinstance(value, int | float) or np.isnan(value):
                raise ValueError(f"{name}.{field_name} must be a number, got {value!r}")
        if self.noise_std < 0:
            raise ValueError(f"{name}.noise_std must be >= 0, got {self.noise_std}")
        if self.saturation <= 0:
            raise ValueError(f"{name}.saturation must be > 0, got {self.saturation}")
        if self.period <= 0:
            raise ValueError(f"{name}.period must be > 0, got {self.period}")
        return self


def AddSensorChannel(builder, name, signal, config):
    """signal + bias + noise, saturated. Returns the reading's output port.

    The noise is a Drake RandomSource: seed it through the root context
    (Diagram.SetRandomContext with a seeded RandomGenerator), and the same
    seed gives the same readings.
    """
    config.validate(name)
    n = signal.size()
    terms = [signal]
    if config.bias:
        terms.append(
            builder.AddNamedSystem(
                f"{name}_bias", ConstantVectorSource(np.full(n, config.bias))
            ).get_output_port()
        )
    if config.noise_std > 0:
        source = builder.AddNamedSystem(
            f"{name}_noise_source",
            RandomSource(RandomDistribution.kGaussian, n, config.period),
        )
        gain = builder.AddNamedSystem(f"{name}_noise_gain", Gain(config.noise_std, n))
        builder.Connect(source.get_output_port(), gain.get_input_port())
        terms.append(gain.get_output_port())
    if len(terms) > 1:
        adder = builder.AddNamedSystem(f"{name}_sum", Adder(len(terms), n))
        for i, term in enumerate(terms):
            builder.Connect(term, adder.get_input_port(i))
        signal = adder.get_output_port()
    if np.isfinite(config.saturation):
        limit = np.full(n, config.saturation)
        saturation = builder.AddNamedSystem(
            f"{name}_saturation", Saturation(-limit, limit)
        )
        builder.Connect(signal, saturation.get_input_port())
        signal = saturation.get_output_port()
    return signal


class BackpackForceSensor(LeafSystem):
    """The backpack 6-axis force/torque sensor, read in the hip frame.

    .. pydrake_system::

        name: BackpackForceSensor
        input_ports:
        - reaction_forces
        output_ports:
        - backpack_wrench_H
        - backpack_wrench_true_H

    The true wrench is the machine's sensor weld's reaction on the hip
    ([N m x3; N x3] about the hip origin, in the hip frame): the load the
    operator carries. The reading lets `force_leak` of it (per axis,
    fractions in [0, 1]; the paper's Sec. VI-E finding) bypass the sensor.
    """

    def __init__(self, plant, machine, force_leak=(0.0,) * 6):
        super().__init__()
        leak = np.asarray(force_leak, float)
        if (
            leak.shape != (6,)
            or np.any(~np.isfinite(leak))
            or np.any((leak < 0) | (leak > 1))
        ):
            raise ValueError("force_leak must be 6 fractions in [0, 1]")
        self._leak = leak
        self._joint = plant.GetJointByName(machine.sensor_joint).index()
        self._reactions = self.DeclareAbstractInputPort(
            "reaction_forces", plant.get_reaction_forces_output_port().Allocate()
        )
        # Functions of the reaction forces alone (not of time): a log's read
        # after a step stays valid for the next step's update.
        inputs = {self.all_input_ports_ticket()}
        self.DeclareVectorOutputPort(
            "backpack_wrench_H", 6, self._CalcReading, prerequisites_of_calc=inputs
        )
        self.DeclareVectorOutputPort(
            "backpack_wrench_true_H", 6, self._CalcTrue, prerequisites_of_calc=inputs
        )

    def _true(self, context):
        return self._reactions.Eval(context)[int(self._joint)].get_coeffs()

    def _CalcTrue(self, context, output):
        output.SetFromVector(self._true(context))

    def _CalcReading(self, context, output):
        output.SetFromVector((1.0 - self._leak) * self._true(context))


class FsrInsoles(LeafSystem):
    """The insole pressure sensors (the machine's n per foot), N.

    .. pydrake_system::

        name: FsrInsoles
        input_ports:
        - foot_weight_shares
        - foot_cop_offsets
        - swing_heights
        output_ports:
        - fsr_forces

    The operator's load on a stance foot is spread over the sensors by a
    Gaussian pressure kernel (width `spread`, m) centred on their centre of
    pressure: what each sensor reads sums to the load, but its centroid is
    only an estimate of the true COP (the kernel is sampled at n points).
    fsr_forces: the left foot's n, then the right's.
    """

    def __init__(self, operator_weight, machine, spread=0.04):
        super().__init__()
        self._weight = float(operator_weight)
        self._spread = spread
        # Per foot: the sole centre's and the sensors' (n, 2) x, y, contiguous.
        self._sole_xy = [foot.sole_position[:2].copy() for foot in machine.feet]
        self._fsr_xy = [foot.fsr_points_F[:, :2].copy() for foot in machine.feet]
        self._shares = self.DeclareVectorInputPort("foot_weight_shares", 2)
        self._cop = self.DeclareVectorInputPort("foot_cop_offsets", 2)
        self._swing = self.DeclareVectorInputPort("swing_heights", 2)
        self.DeclareVectorOutputPort("fsr_forces", 2 * machine.num_fsr, self._Calc)

    def _Calc(self, context, output):
        shares = self._shares.Eval(context)
        cops = self._cop.Eval(context)
        swings = self._swing.Eval(context)
        readings = []
        for i, (sole, sensors) in enumerate(
            zip(self._sole_xy, self._fsr_xy, strict=True)
        ):
            dx, dy = (sensors - [sole[0] + cops[i], sole[1]]).T
            kernel = np.exp(-0.5 * (dx * dx + dy * dy) / self._spread**2)
            load = 0.0 if swings[i] > 0 else shares[i] * self._weight
            readings.append(load * kernel / kernel.sum())
        output.SetFromVector(np.concatenate(readings))


class CopEstimator(LeafSystem):
    """The operator's centre of pressure in world from the FSR forces.

    .. pydrake_system::

        name: CopEstimator
        input_ports:
        - fsr_forces
        - body_poses
        output_ports:
        - human_cop_W

    The force-weighted mean of the sensor locations in world (m). With less
    than `min_load` N on the insoles it holds the midpoint of the soles.
    """

    def __init__(self, plant, machine, min_load=20.0):
        super().__init__()
        self._feet = [plant.GetBodyByName(foot.body).index() for foot in machine.feet]
        self._points_F = [foot.fsr_points_F for foot in machine.feet]
        self._min_load = min_load
        self._fsr = self.DeclareVectorInputPort("fsr_forces", 2 * machine.num_fsr)
        self._poses = self.DeclareAbstractInputPort(
            "body_poses", plant.get_body_poses_output_port().Allocate()
        )
        self.DeclareVectorOutputPort("human_cop_W", 3, self._Calc)

    def _Calc(self, context, output):
        forces = np.clip(self._fsr.Eval(context), 0.0, None)
        poses = self._poses.Eval(context)
        points = np.vstack(
            [
                poses[foot].multiply(points.T).T
                for foot, points in zip(self._feet, self._points_F, strict=True)
            ]
        )
        total = forces.sum()
        if total < self._min_load:
            output.SetFromVector(points.mean(axis=0))
        else:
            output.SetFromVector(forces @ points / total)


def operator_foot_wrench_map(machine):
    """(12, 2 n): the insole forces (the left foot's n, then the right's) ->
    per foot, in its sole frame (at the sole centre), [N m x3; N x3], the
    ground's upward reaction sum_j F_j e_z at the FSR points (the operator
    pushes the plate down with the same)."""
    n = machine.num_fsr
    wrench_map = np.zeros((12, 2 * n))
    for i, foot in enumerate(machine.feet):
        r = foot.fsr_points_F - foot.sole_position
        # [r x (0, 0, F); (0, 0, F)] = F [r_y, -r_x, 0, 0, 0, 1] per sensor.
        zeros = np.zeros(n)
        wrench_map[6 * i : 6 * i + 6, n * i : n * i + n] = np.column_stack(
            [r[:, 1], -r[:, 0], zeros, zeros, zeros, np.ones(n)]
        ).T
    return wrench_map


def AddOperatorFootWrenches(builder, machine, fsr_forces):
    """The ground's extra reaction for the operator's weight on each plate,
    from the insole readings `fsr_forces` (an output port, 2 n, N):
    negative readings clipped to zero, then operator_foot_wrench_map (12:
    per foot [N m x3; N x3] in its sole frame). Drake's Saturation and
    MatrixGain (no Python per tick). For the Shared-Body Controller's
    whole-load contact model (SbcLimits.count_operator_weight). Returns the
    wrenches' output port."""
    n = 2 * machine.num_fsr
    clip = builder.AddNamedSystem(
        "operator_fsr_nonnegative", Saturation(np.zeros(n), np.full(n, np.inf))
    )
    builder.Connect(fsr_forces, clip.get_input_port())
    wrenches = builder.AddNamedSystem(
        "operator_foot_wrenches", MatrixGain(operator_foot_wrench_map(machine))
    )
    builder.Connect(clip.get_output_port(), wrenches.get_input_port())
    return wrenches.get_output_port()
