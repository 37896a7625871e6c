"""exo-drake check-model DESCRIPTION: what to run first on your own machine.

Reads an exoskeleton description (models/*.yaml; see README "Your own
exoskeleton") and its model file, and reports: the joints found and the
role of each, the actuators and their effort limits (from the model or the
description), each joint's damping, the total and per-body mass, the frame
links (massless bodies welded to a body with mass: a ROS export's sole or
camera links), where the hip frame (the sensor weld's child: the frame of
the backpack wrench and the amplification task) sits from the hip joints
standing, each foot's sole (frame, rectangle and where it came from,
contact points, insole sensors); then a
short zero-torque settle standing with the operator's springs (the
backpack load, and whether the machine falls over), the controller
Jacobian's condition number at standing and whether the Shared-Body
Controller's LP is feasible there (gravity compensation, even weight).

Every missing or inconsistent item is one `error:` line naming it; the
exit status is then 1 (and the settle and the LP are skipped while the
description has static errors). A `warning:` line (the exit status stays)
names each joint without damping. --json writes the report.
"""

from dataclasses import asdict, dataclass, field

import numpy as np

from exo_drake.analysis._common import (
    add_scenario_text_argument,
    program_main,
    write_json,
)
from exo_drake.analysis.paper.reproduce_results import FALL_DROP_M, FALL_TILT_DEG
from exo_drake.control.monitor import tilt_deg
from exo_drake.machine.description import LoadExoskeletonDescription
from exo_drake.machine.machine import machine_problems

# Falling over at zero torque within the settle is reproduce's fall: the
# hip drops FALL_DROP_M (m) or tilts FALL_TILT_DEG from level. (exo_p5
# pitches ~11 deg on the operator's spring as it settles: not a fall.)


@dataclass
class ModelCheck:
    description: str
    errors: list = field(default_factory=list)
    joints: list = field(default_factory=list)  # [name, role, limit N m]
    masses: dict = field(default_factory=dict)  # body -> kg
    total_mass: float = 0.0
    frames: dict = field(default_factory=dict)  # massless body -> welded to
    joint_damping: dict = field(default_factory=dict)  # joint -> N m s/rad
    # The hip frame's origin from the hip flexion joints' midpoint, in the
    # hip frame standing, m, and those joints.
    hip_frame: str = ""
    hip_frame_from_hip_joints_m: list = field(default_factory=list)
    hip_joints: list = field(default_factory=list)
    warnings: list = field(default_factory=list)
    feet: list = field(default_factory=list)  # dicts
    zero_torque: dict = field(default_factory=dict)  # backpack load, fall
    jacobian_condition: float = float("nan")
    lp_feasible: bool = False


def check_model(description_path, *, settle=1.0, scenario_text=None):
    """A ModelCheck of the description at `description_path`."""
    try:
        description = LoadExoskeletonDescription(description_path)
    except ValueError as e:
        return ModelCheck(str(description_path), errors=[str(e)])
    machine, problems = machine_problems(description)
    report = ModelCheck(description.path, errors=list(problems))
    if machine is None:
        return report
    report.joints = _joint_roles(machine)
    report.masses, report.total_mass = dict(machine.masses), machine.total_mass()
    report.frames = dict(machine.frames)
    report.joint_damping = dict(machine.joint_damping)
    report.warnings = _damping_warnings(machine)
    report.hip_frame, report.hip_joints = machine.hip_frame, list(machine.hip_joints)
    report.hip_frame_from_hip_joints_m = machine.hip_frame_from_hip_joints.tolist()
    report.feet = [_foot(foot) for foot in machine.feet]
    scenario = _scenario(description.path, settle, scenario_text)
    report.errors += _friction_errors(machine, scenario)
    if report.errors:  # fix what is wrong before anything is simulated
        return report
    report.zero_torque = _zero_torque(scenario)
    if report.zero_torque["falls"]:
        report.errors.append(
            "standing: the machine falls over at zero torque with the "
            f"operator's springs (hip drop {report.zero_torque['hip_drop_m']:.3f} "
            f"m, tilt {report.zero_torque['tilt_deg']:.1f} deg in {settle} s)"
        )
    report.jacobian_condition, report.lp_feasible = _controller_at_standing(scenario)
    if not report.lp_feasible:
        report.errors.append(
            "controller: the Shared-Body Controller's LP is infeasible standing "
            "(gravity compensation, even weight): check effort limits and soles"
        )
    return report


def _damping_warnings(machine):
    """One line per moving joint (the floating base's aside) without damping:
    its loop may ring on at the operating point a linearization settles to."""
    return [
        f"joint {name!r} has no damping (0 N m s/rad in the model): a loop "
        "without joint damping may not settle before a linearization"
        for name, damping in machine.joint_damping.items()
        if not damping > 0
    ]


def _joint_roles(machine):
    effort = dict(zip(machine.actuated, machine.effort_limits, strict=True))
    overridden = machine.description.effort_limits
    rows = [
        [machine.interface_body, "floating base (the operator's backpack)", None],
        [
            machine.sensor_joint,
            f"weld: the F/T sensor, child {machine.hip_frame} (the hip centre)",
            None,
        ],
    ]
    for name in machine.joints:
        if name in effort:
            source = "description" if name in overridden else "model"
            rows.append([name, f"actuated ({source})", float(effort[name])])
        else:
            rows.append([name, "passive (operator's share)", machine.passive[name]])
    return rows


def _foot(foot):
    r = foot.contact_points_F - foot.sole_position
    return dict(
        side=foot.side,
        body=foot.body,
        sole_position_m=foot.sole_position.tolist(),
        sole_size_m=[2 * foot.sole.half_length, 2 * foot.sole.half_width],
        sole_source=foot.sole_source,
        contact_points_in_sole_frame_m=np.round(r, 4).tolist(),
        fsr_sensors=len(foot.fsr_points_F),
        friction=foot.friction,
    )


def _friction_errors(machine, scenario):
    """The controller's friction pyramid must fit the contact's coefficient
    (Drake's combination of the sole's and the ground's, 2 a b / (a + b))."""
    ground, pyramid = (
        scenario.plant.ground_friction,
        scenario.controller.limits.friction,
    )
    errors = []
    for i, foot in enumerate(machine.feet):
        mu = foot.friction
        if not np.isfinite(mu):
            errors.append(f"legs[{i}].foot.body: {foot.body!r} states no friction")
            continue
        contact = 2 * mu * ground / (mu + ground)
        if pyramid > contact:
            errors.append(
                f"legs[{i}].foot: controller.limits.friction {pyramid} exceeds the "
                f"contact's friction coefficient {contact:.3g} (sole {mu:g}, ground "
                f"{ground:g}): the controller would count on grip the feet lack"
            )
    return errors


def _scenario(path, settle, scenario_text):
    from exo_drake.diagrams.scenario import LoadScenario, ScenarioOverrides

    overrides = ScenarioOverrides(
        plant=dict(exoskeleton=str(path)),
        simulation=dict(duration=float(settle), meshcat_replay=False),
    )
    # The user's text first: it may change the operator or the contact
    # model, not the machine, the zero torque or the settle.
    zero_torque = ScenarioOverrides(controller=dict(enabled=False))
    return LoadScenario(data=[scenario_text, overrides, zero_torque])


def _zero_torque(scenario):
    """The backpack load over the settle's last 20 % and the fall verdict."""
    from exo_drake.diagrams.simulate_exo import SimulateScenario

    log, _ = SimulateScenario(scenario)
    late = log.time >= 0.8 * log.time[-1]
    drop = float(log["hip_z"][0] - log["hip_z"].min())
    tilt = float(np.max(tilt_deg(log["hip_qx"], log["hip_qy"])))
    return dict(
        backpack_fz_n=float(np.mean(log["backpack_true_fz"][late])),
        backpack_ty_nm=float(np.mean(log["backpack_true_ty"][late])),
        hip_drop_m=drop,
        tilt_deg=tilt,
        falls=bool(drop > FALL_DROP_M or tilt > FALL_TILT_DEG),
    )


def _controller_at_standing(scenario):
    """(cond(J), LP feasible) at the standing posture, even weight."""
    from pydrake.systems.framework import DiagramBuilder

    from exo_drake.control.interfoot import (
        MakeInterFootDecomposition,
        dead_zone_widths,
    )
    from exo_drake.control.sbc.lp import SharedBodyLP
    from exo_drake.control.sbc.model import ExoControllerModel
    from exo_drake.machine.exoskeleton import AddExoskeleton

    exo = AddExoskeleton(DiagramBuilder(), scenario.plant)
    q = exo.standing_positions(scenario.knee_bend())
    model = ExoControllerModel(scenario.plant, scenario.human.stiffness)
    machine, config = model.machine, scenario.controller.interfoot
    reaction = model.reaction_map(q)
    decomposition = MakeInterFootDecomposition(*model.sole_poses(q), 0.5, 0.5, config)
    lp = SharedBodyLP(
        scenario.controller.weights,
        scenario.controller.limits,
        sole=machine.sole,
        torque_limits=machine.torque_limits(),
    )
    lp.update(
        reaction,
        decomposition.G_inv,
        np.zeros(6),
        dead_zone_widths(0.5, 0.5, config),
        [True, True],
    )
    return float(np.linalg.cond(reaction.J)), bool(lp.solve().success)


def format_report(report):
    """The report as text lines."""
    lines = [f"exoskeleton description: {report.description}"]
    if report.joints:
        lines.append("joints, torso down, left leg then right (|tau| limit):")
        lines += [_joint_line(report, *row) for row in report.joints]
        lines.append(f"mass: {report.total_mass:.2f} kg in total")
        lines += [f"  {body:<28} {kg:8.3f} kg" for body, kg in report.masses.items()]
        lines.append(
            f"frames (massless, welded to a body with mass): {len(report.frames)}"
        )
        lines += [f"  {frame:<28} on {body}" for frame, body in report.frames.items()]
        lines.append(
            f"hip frame {report.hip_frame}: "
            f"{np.round(report.hip_frame_from_hip_joints_m, 4).tolist()} m from the "
            f"midpoint of {' and '.join(report.hip_joints)} (hip frame, standing)"
        )
    for foot in report.feet:
        length, width = foot["sole_size_m"]
        lines.append(
            f"foot {foot['side']}: body {foot['body']}, sole centre "
            f"{np.round(foot['sole_position_m'], 4).tolist()} m, sole {length:.3f} x "
            f"{width:.3f} m (from the {foot['sole_source']}), "
            f"{len(foot['contact_points_in_sole_frame_m'])} contact points, "
            f"friction {foot['friction']:g}, {foot['fsr_sensors']} insole sensors"
        )
        lines += [f"    contact {p}" for p in foot["contact_points_in_sole_frame_m"]]
    if report.zero_torque:
        z = report.zero_torque
        lines.append(
            f"zero torque, standing: backpack Fz {z['backpack_fz_n']:.1f} N, Ty "
            f"{z['backpack_ty_nm']:.2f} N m; hip drop {z['hip_drop_m']:.4f} m, "
            f"tilt {z['tilt_deg']:.2f} deg ({'falls' if z['falls'] else 'stands'})"
        )
        lines.append(
            f"controller at standing: cond(J) {report.jacobian_condition:.3g}, LP "
            f"{'feasible' if report.lp_feasible else 'INFEASIBLE'}"
        )
    lines += [f"warning: {w}" for w in report.warnings]
    lines += [f"error: {e}" for e in report.errors]
    lines.append(f"{len(report.errors)} error(s), {len(report.warnings)} warning(s)")
    return lines


def _joint_line(report, name, role, limit):
    """A joint's report line: role, |tau| limit and damping."""
    line = f"  {name:<22} {role:<40} " + ("" if limit is None else f"{limit:7.1f} N m")
    damping = report.joint_damping.get(name)
    if damping is not None:
        line += f"  damping {damping:g} N m s/rad"
    return line


def run(*, description, settle=1.0, json_out=None, scenario_text=None):
    """Prints the report; returns it (a ModelCheck)."""
    report = check_model(description, settle=settle, scenario_text=scenario_text)
    print("\n".join(format_report(report)))
    write_json(asdict(report), json_out)
    return report


def add_arguments(parser):
    parser.add_argument("description", help="exoskeleton description YAML")
    parser.add_argument(
        "--settle", type=float, default=1.0, help="zero-torque settle, s"
    )
    parser.add_argument("--json", dest="json_out", help="write the report here")
    add_scenario_text_argument(parser)
    return parser


def run_from_args(args):
    """Runs; the exit status: 1 with errors, else 0."""
    report = run(
        description=args.description,
        settle=args.settle,
        json_out=args.json_out,
        scenario_text=args.scenario_text,
    )
    return 1 if report.errors else 0


def main(argv=None):
    return program_main(__doc__, add_arguments, run_from_args, argv)


if __name__ == "__main__":
    raise SystemExit(main())
