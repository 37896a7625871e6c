"""Injected faults in a sensing or actuation path (a scenario's `faults`).

A FaultInjector passes its input through until the fault time, then
changes the chosen entries: NaN ("nan"), 0 ("zero", a dropout), the last
value before the fault ("stuck"), value x the reading for one step
("spike"), clipped to +-value ("saturate"), or + value ("offset").
"""

from dataclasses import dataclass, field

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.systems.framework import BasicVector, LeafSystem

from exo_drake.math.validation import require_in_range

__all__ = ["FAULT_KINDS", "FAULT_SIGNALS", "FaultConfig", "FaultInjector"]

FAULT_KINDS = ("nan", "zero", "stuck", "spike", "saturate", "offset")
#: Where a fault can be injected: the backpack F/T reading, the insoles'
#: readings, the operator's COP estimate, the state the controller reads
#: (its encoders) and the torques the actuators apply.
FAULT_SIGNALS = ("backpack", "fsr", "cop", "state", "actuator")


@dataclass
class FaultConfig:
    signal: str = "backpack"  # one of FAULT_SIGNALS
    kind: str = "nan"  # one of FAULT_KINDS
    time: float = 1.0  # s, when it starts (it lasts to the end; a spike one step)
    # The entries of the signal it hits (empty: all of them).
    entries: list[int] = field(default_factory=list)
    value: float = 0.0  # spike factor, saturation level, offset (the signal's units)

    def validate(self, prefix="faults"):
        if self.signal not in FAULT_SIGNALS:
            raise ValueError(
                f"{prefix}.signal must be one of {FAULT_SIGNALS}, got {self.signal!r}"
            )
        if self.kind not in FAULT_KINDS:
            raise ValueError(
                f"{prefix}.kind must be one of {FAULT_KINDS}, got {self.kind!r}"
            )
        require_in_range(f"{prefix}.time", self.time, low=0.0)
        require_in_range(f"{prefix}.value", self.value)
        if self.kind == "saturate":
            require_in_range(f"{prefix}.value", self.value, low=0.0)
        return self


class FaultInjector(LeafSystem):
    """u -> y, the input until `fault.time`, then the fault on its entries.

    .. pydrake_system::

        name: FaultInjector
        input_ports:
        - u
        output_ports:
        - y

    `size`: the signal's length; `step`: the simulation step, s (a spike
    lasts one, and the stuck value is latched at each). The fault is a
    parameter of the Context (set_fault; None: no fault, the input passes),
    so one simulated context can be cloned and go on with another fault
    (analysis.faults' campaign branches so at the fault time).
    """

    def __init__(self, size, fault, step):
        super().__init__()
        self._size = int(size)
        self._signal = fault.signal  # where the diagram put it
        self._step = require_in_range("step", step, low=0.0, low_inclusive=False)
        self._fault = self.DeclareAbstractParameter(
            AbstractValue.Make(self._active(fault))
        )
        self._u = self.DeclareVectorInputPort("u", size)
        self._latched = self.DeclareDiscreteState(size)  # the last good input
        self.DeclarePeriodicDiscreteUpdateEvent(step, 0.0, self._Latch)
        self.DeclareVectorOutputPort(
            "y", BasicVector(size), self._CalcOutput, {self.all_sources_ticket()}
        )

    def _active(self, fault):
        """(fault, mask of the entries it hits), or () for no fault (the
        parameter's value: nanobind's Value[object] refuses None)."""
        if fault is None:
            return ()
        fault.validate()
        entries = np.asarray(fault.entries, int)
        if entries.size and (entries.min() < 0 or entries.max() >= self._size):
            raise ValueError(
                f"faults.entries must be in [0, {self._size}), got {entries}"
            )
        mask = np.zeros(self._size, bool)
        mask[entries if entries.size else slice(None)] = True
        return fault, mask

    def _active_in(self, context):
        """The context's (fault, mask), or None (see _active)."""
        return context.get_abstract_parameter(self._fault).get_value() or None

    def fault(self, context):
        """The context's FaultConfig, or None."""
        active = self._active_in(context)
        return None if active is None else active[0]

    @property
    def signal(self):
        """The signal (of FAULT_SIGNALS) this injector sits on."""
        return self._signal

    def set_fault(self, context, fault):
        """Sets the context's fault (a FaultConfig on this injector's signal,
        checked; None: none)."""
        if fault is not None and fault.signal != self._signal:
            raise ValueError(
                f"fault.signal must be {self._signal!r} (this injector's), "
                f"got {fault.signal!r}"
            )
        value = self._active(fault)
        context.get_mutable_abstract_parameter(self._fault).set_value(value)

    def _Latch(self, context, discrete_state):
        active = self._active_in(context)
        if active is None or context.get_time() < active[0].time:
            discrete_state.set_value(self._u.Eval(context))

    def _CalcOutput(self, context, output):
        u = np.array(self._u.Eval(context), float)
        active = self._active_in(context)
        t = context.get_time()
        if active is not None and t >= active[0].time:
            fault, hit = active
            kind = fault.kind
            if kind == "nan":
                u[hit] = np.nan
            elif kind == "zero":
                u[hit] = 0.0
            elif kind == "stuck":
                u[hit] = context.get_discrete_state(self._latched).value()[hit]
            elif kind == "spike" and t < fault.time + self._step:
                u[hit] *= fault.value
            elif kind == "saturate":
                u[hit] = np.clip(u[hit], -fault.value, fault.value)
            elif kind == "offset":
                u[hit] += fault.value
        output.SetFromVector(u)
