"""Figures of a tracking rollout: errors and torques per joint (Agg)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from .outputs import atomic_write

#: Smallest |e| drawn on the log axis: errors at rounding level (and exact
#: zeros) sit on this floor instead of vanishing.
ERROR_FLOOR = 1e-16


def tracking_figures(
    rollout,
    out_dir,
    *,
    prefix="",
    fmt="png",
    dpi=100,
    units=None,
    label=None,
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
        units: Per velocity, its :class:`~finite_time_ctrl.units.JointUnits`
            (:func:`~finite_time_ctrl.units.joint_units` of the robot):
            each panel's axis says rad or m, N m or N. None: "rad or m".
        label: The controller's name in the titles; the rollout's
            controller class if None.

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
        f"{label or rollout.controller_name}, "
        f"dt={rollout.settings.get('dt')} s"
    )
    paths = []
    for kind, values, quantity in (
        ("errors", np.maximum(np.abs(rollout.e), ERROR_FLOOR), "|e|"),
        ("torques", rollout.tau, "τ"),
    ):
        fig, axes = plt.subplots(
            nv, 1, sharex=True, figsize=(8, 1.4 + 1.3 * nv), squeeze=False
        )
        for j, ax in enumerate(axes[:, 0]):
            ax.plot(rollout.t, values[:, j], color=f"C{j % 10}", lw=1.0)
            if kind == "errors":
                ax.set_yscale("log")
            unit = _unit(units, j, kind)
            ax.set_ylabel(f"{names[j]}\n{quantity} [{unit}]", fontsize=9)
            ax.tick_params(labelsize=8)
            ax.grid(True, alpha=0.3)
        axes[-1, 0].set_xlabel("time [s]", fontsize=9)
        what = "tracking error" if kind == "errors" else "joint torque"
        fig.suptitle(f"{title}: {what} per joint", fontsize=10)
        fig.tight_layout()
        paths.append(out_dir / f"{prefix}{kind}.{fmt}")
        atomic_write(paths[-1], lambda f: fig.savefig(f, format=fmt, dpi=dpi))
        plt.close(fig)
    return paths


def _unit(units, j, kind) -> str:
    """The unit of joint ``j``'s panel: its own, or both kinds if unknown."""
    if units is None:
        return "rad or m" if kind == "errors" else "N m or N"
    return units[j].position if kind == "errors" else units[j].effort
