"""Figures of a tracking rollout: errors and torques per joint (Agg)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from .outputs import atomic_write

#: Smallest |e| drawn on the log axis: errors at rounding level (and exact
#: zeros) sit on this floor instead of vanishing.
ERROR_FLOOR = 1e-16


def tracking_figures(
    rollout, out_dir, *, prefix="", fmt="png", dpi=100
) -> list[Path]:
    """Write the errors and torques of a rollout, one panel per joint.

    ``errors`` plots |e| of every joint on a log axis, where finite-time
    convergence shows as a plunge and the sampling floor as a plateau;
    each joint has its own panel, so joints with identical curves cannot
    hide one another. ``torques`` plots each joint's torque in its panel.

    Args:
        rollout: The :class:`~finite_time_ctrl.Rollout`.
        out_dir: Directory to write into (created if missing).
        prefix: Prefix of the file names.
        fmt: ``"png"``, ``"pdf"`` or ``"svg"``.
        dpi: Resolution of raster formats [dots per inch].

    Returns:
        The paths written: ``errors.<fmt>`` and ``torques.<fmt>``.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    nv = rollout.tau.shape[1]
    names = list(rollout.settings.get("joint_names") or [])[:nv]
    names += [f"v{j}" for j in range(len(names), nv)]
    title = (
        f"{rollout.settings.get('plant', '')}: "
        f"{rollout.controller_name}, dt={rollout.settings.get('dt')} s"
    )
    paths = []
    for kind, values, label in (
        ("errors", np.maximum(np.abs(rollout.e), ERROR_FLOOR), "|e|"),
        ("torques", rollout.tau, "tau"),
    ):
        fig, axes = plt.subplots(
            nv, 1, sharex=True, figsize=(8, 1.2 + 1.1 * nv), squeeze=False
        )
        for j, ax in enumerate(axes[:, 0]):
            ax.plot(rollout.t, values[:, j], color=f"C{j % 10}", lw=1.0)
            if kind == "errors":
                ax.set_yscale("log")
            ax.set_ylabel(f"{label} {names[j]}", fontsize=7)
            ax.grid(True, alpha=0.3)
        axes[-1, 0].set_xlabel("t [s]")
        unit = "[rad or m]" if kind == "errors" else "[N m or N]"
        fig.suptitle(f"{title}; {label} per joint {unit}", fontsize=9)
        fig.tight_layout()
        paths.append(out_dir / f"{prefix}{kind}.{fmt}")
        atomic_write(paths[-1], lambda f: fig.savefig(f, format=fmt, dpi=dpi))
        plt.close(fig)
    return paths
