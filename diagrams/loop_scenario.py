"""The scenario of the linearized loop (exo_drake.frequency.exo_linearization):
the settings a linearization needs, as a loader's overrides, and their
check. The scenario keys live here, in the diagrams layer that defines the
scenario; the linearizer takes the loaded scenario and the built station.
"""

from exo_drake.diagrams.exo_scenario import SensorsConfig
from exo_drake.diagrams.scenario import (
    LoadScenario,
    ScenarioOverrides,
    scenario_texts,
)
from exo_drake.frequency.exo_linearization import resolve_operating_point

__all__ = ["LoadLoopScenario", "linearization_overrides", "require_linearizable"]


def LoadLoopScenario(scenario_file, operating_point="standing", *, data=None):
    """The scenario file (with the `data` overrides, text or a list of
    texts) loaded with linearization_overrides for the operating point (a
    name of OPERATING_POINTS or an OperatingPoint): what ExoLoopLinearizer
    takes."""
    point = resolve_operating_point(operating_point)
    needed = ScenarioOverrides(**linearization_overrides(point))
    return LoadScenario(scenario_file, data=[*scenario_texts(data), needed])


def linearization_overrides(point):
    """The scenario settings a linearization needs (module docstring), as
    nested sections for a scenario loader's overrides (the diagrams layer's
    ScenarioOverrides): the plant's outputs unsampled, no sensor noise, the
    controller on (at the scenario's bandwidth) with no watchdog or
    schedule, no probe, the operator holding `point`."""
    noiseless = dict(noise_std=0.0)
    return dict(
        plant=dict(multibody=dict(use_sampled_output_ports=False)),
        operator=dict(keyframes=list(point.keyframes)),
        sensors={name: noiseless for name in SensorsConfig.channels()},
        controller=dict(
            enabled=True,
            watchdog=dict(enabled=False),
            bandwidth_steps=[],
        ),
        probe=dict(axis=""),
        simulation=dict(duration=float(point.settle_time), meshcat_replay=False),
    )


def require_linearizable(scenario, point):
    """Raises ValueError naming the first setting of `scenario` that is not
    linearization_overrides(point)'s."""
    wanted = linearization_overrides(point)
    for path, value in _leaves(wanted):
        actual = scenario
        for name in path:
            actual = getattr(actual, name)
        if actual != value:
            raise ValueError(
                f"the linearized scenario needs {'.'.join(path)} = {value!r}, got "
                f"{actual!r} (load it with LoadLoopScenario)"
            )


def _leaves(sections, path=()):
    for name, value in sections.items():
        if isinstance(value, dict):
            yield from _leaves(value, (*path, name))
        else:
            yield (*path, name), value
