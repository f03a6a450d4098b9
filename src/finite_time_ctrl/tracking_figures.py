"""Figures of a tracking rollout: errors and torques per joint (Agg)."""

from __future__ import annotations

from pathlib import Path


def tracking_figures(rollout, out_dir, *, prefix="") -> list[Path]:
    """Write position-error, velocity-error and torque plots as PNG.

    Args:
        rollout: The :class:`~finite_time_ctrl.Rollout`.
        out_dir: Directory to write into (created if missing).
        prefix: Prefix of the file names.

    Returns:
        The paths written: ``errors.png`` and ``torques.png``.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    names = rollout.settings.get("joint_names") or [
        f"v{j}" for j in range(rollout.tau.shape[1])
    ]
    names = list(names)[: rollout.tau.shape[1]]
    names += [f"v{j}" for j in range(len(names), rollout.tau.shape[1])]
    title = (
        f"{rollout.settings.get('plant', '')}: "
        f"{rollout.controller_name}, dt={rollout.settings.get('dt')} s"
    )
    paths = []
    fig, (ax_e, ax_de) = plt.subplots(2, 1, sharex=True, figsize=(8, 6))
    for j, name in enumerate(names):
        ax_e.plot(rollout.t, rollout.e[:, j], label=name)
        ax_de.plot(rollout.t, rollout.de[:, j], label=name)
    ax_e.set_ylabel("position error e [rad or m]")
    ax_de.set_ylabel("velocity error de [rad/s or m/s]")
    ax_de.set_xlabel("t [s]")
    ax_e.set_title(title)
    ax_e.legend(fontsize="small", ncol=2)
    fig.tight_layout()
    paths.append(out_dir / f"{prefix}errors.png")
    fig.savefig(paths[-1], dpi=100)
    plt.close(fig)
    fig, ax = plt.subplots(figsize=(8, 4))
    for j, name in enumerate(names):
        ax.plot(rollout.t, rollout.tau[:, j], label=name)
    ax.set_xlabel("t [s]")
    ax.set_ylabel("torque tau [N m or N]")
    ax.set_title(title)
    ax.legend(fontsize="small", ncol=2)
    fig.tight_layout()
    paths.append(out_dir / f"{prefix}torques.png")
    fig.savefig(paths[-1], dpi=100)
    plt.close(fig)
    return paths
