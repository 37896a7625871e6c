"""The standard plots of an exoskeleton run: the rows of paper Fig. 8.

Row 1: sagittal backpack forces and torque (hip frame: Fx, Fz, Ty).
Row 2: sagittal joint torques (the joints the machine's standing rule
bends: exo_p5's hip flexion, knee, ankle flexion; both legs).
Row 3: sagittal joint angles (the same joints).
"""


def plot_fig8_rows(log, axes, *, joints, title=None):
    """Draws a SimulationLog on a column of three axes; returns the axes.
    `joints`: the joints of rows 2-3 (Machine.sagittal_joints())."""
    ax_force, ax_torque, ax_angle = axes
    t = log.time
    for name, label in (("backpack_fx", "Fx (N)"), ("backpack_fz", "Fz (N)")):
        ax_force.plot(t, log[name], label=label)
    ax_force.plot(t, log["backpack_ty"], label="Ty (N m)")
    for k, name in enumerate(joints):
        style = "-" if k < len(joints) // 2 else "--"  # left leg, right leg
        if f"tau_{name}" in log.columns:  # a passive joint has no torque log
            ax_torque.plot(t, log[f"tau_{name}"], style, label=name)
        ax_angle.plot(t, log[f"q_{name}"], style, label=name)
    ax_force.set_ylabel("backpack (hip frame)")
    ax_torque.set_ylabel("joint torque (N m)")
    ax_angle.set_ylabel("joint angle (rad)")
    ax_angle.set_xlabel("time (s)")
    for ax in axes:
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=6, ncol=2)
    if title:
        ax_force.set_title(title)
    return axes


def save_fig8_rows(log, path, *, joints, title=None):
    import matplotlib.pyplot as plt

    from exo_drake.analysis._common import save_figure

    fig, axes = plt.subplots(3, 1, figsize=(7, 9), sharex=True)
    plot_fig8_rows(log, axes, joints=joints, title=title)
    fig.tight_layout()
    return save_figure(fig, path.parent, path.name)
