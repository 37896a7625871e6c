"""The exoskeleton station (diagrams.exo_station): its builders' parts and
the bandwidth as a Context parameter."""

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator

from exo_drake.diagrams.exo_station import MakeExoStation
from exo_drake.diagrams.scenario import LoadScenario

SCENARIO = "vi_d4.yaml"


def _state_after(station, context, duration):
    simulator = Simulator(station.diagram, context)
    simulator.AdvanceTo(duration)
    return station.plant.GetPositionsAndVelocities(
        station.plant.GetMyContextFromRoot(context)
    )


def test_set_bandwidth_runs_the_loop_the_scenario_at_that_bandwidth_runs():
    """SetBandwidth(context, 1.7) on the station of a scenario at its own
    bandwidth, against the station of the scenario loaded at 1.7: the same
    plant state after 0.3 s of the amplified loop, to 1e-9 (the filter's
    states are in the other realization's coordinates, so the arithmetic
    differs by roundoff), and GetBandwidth reads each back."""
    nominal = LoadScenario(SCENARIO)
    station = MakeExoStation(nominal)
    context = station.create_context()
    assert station.GetBandwidth(context) == nominal.controller.bandwidth
    station.SetBandwidth(context, 1.7)
    assert station.GetBandwidth(context) == 1.7
    ours = _state_after(station, context, 0.3)
    loaded = MakeExoStation(
        LoadScenario(SCENARIO, data="{controller: {bandwidth: 1.7}}")
    )
    theirs = _state_after(loaded, loaded.create_context(), 0.3)
    np.testing.assert_allclose(ours, theirs, rtol=0, atol=1e-9)
    # Not a tautology: the nominal bandwidth's loop is elsewhere by then.
    other = _state_after(station, station.create_context(), 0.3)
    assert np.abs(other - theirs).max() > 1e-6


def test_the_stations_parts_are_its_diagrams_systems():
    """Each builder's parts are subsystems of the built diagram, the
    handles analyses use among them, and a station without a controller
    has no bandwidth to set (one line naming the scenario)."""
    station = MakeExoStation(LoadScenario(SCENARIO))
    systems = set(station.diagram.GetSystems())
    parts = [
        station.operator.spring,
        station.operator.schedule,
        station.actuators.dynamics,
        station.sensors.backpack,
        station.sensors.soles,
        station.controller_parts.amplification,
        station.controller_parts.interfoot,
        station.controller_parts.sbc,
        station.contacts.forces,
        station.monitor,
    ]
    assert all(part in systems for part in parts)
    assert station.controller is station.controller_parts.sbc
    assert station.amplification is station.controller_parts.amplification
    assert station.controller_parts.watchdog is None  # vi_d4 has none
    open_loop = MakeExoStation(LoadScenario("vi_d1.yaml"))
    assert open_loop.controller_parts is None and open_loop.controller is None
    with pytest.raises(ValueError, match="vi_d1.*no controller"):
        open_loop.SetBandwidth(open_loop.create_context(), 1.0)


def test_set_faults_and_fallback_through_the_stations_handles():
    """The fault campaign's edits as station methods: SetFaults reaches the
    injectors a scenario's faults put in (a backpack NaN from 0.1 s clears
    to none, so the run is the unfaulted one bit for bit), refuses a signal
    without an injector, and SetFallback sets the controller's."""
    from exo_drake.machine.faults import FaultConfig

    faulted = LoadScenario(SCENARIO, data="{faults: [{signal: backpack, time: 0.1}]}")
    station = MakeExoStation(faulted)
    assert sorted(station.fault_injectors()) == ["backpack"]
    context = station.create_context()
    station.SetFaults(context, {"backpack": None})
    station.SetFallback(context, "decay_to_zero")
    sbc = station.controller
    assert sbc.get_fallback(sbc.GetMyContextFromRoot(context)) == "decay_to_zero"
    cleared = _state_after(station, context, 0.2)
    plain = MakeExoStation(LoadScenario(SCENARIO))
    np.testing.assert_array_equal(
        cleared, _state_after(plain, plain.create_context(), 0.2)
    )
    again = station.create_context()  # the scenario's fault: a NaN reading
    station.SetFaults(again, {"backpack": FaultConfig(signal="backpack", time=0.1)})
    assert np.abs(_state_after(station, again, 0.2) - cleared).max() > 0.0
    with pytest.raises(ValueError, match="no injector on \\['fsr'\\]"):
        station.SetFaults(context, {"fsr": None})
