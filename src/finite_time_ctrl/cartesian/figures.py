"""Figures of a Cartesian target: the pose error and the path in 3-D."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..tracking_figures import ERROR_FLOOR, new_figure
from . import kinematics as kin
from .errors import frame_errors


def error_figure(errors, *, title: str = ""):
    """Return the position and orientation errors over time, log axes.

    Args:
        errors: :class:`~finite_time_ctrl.cartesian.errors.FrameErrors`.
        title: The figure's title.
    """
    fig = new_figure(figsize=(8, 4))
    top, bottom = fig.subplots(2, 1, sharex=True)
    top.plot(errors.t, np.maximum(errors.position_norm, ERROR_FLOOR), lw=1)
    top.set_ylabel("|p - p_d| [m]", fontsize=8)
    bottom.plot(
        errors.t,
        np.maximum(errors.orientation_norm, ERROR_FLOOR),
        lw=1,
        color="C1",
    )
    bottom.set_ylabel("|log(R_d^T R)| [rad]", fontsize=8)
    bottom.set_xlabel("t [s]")
    for ax in (top, bottom):
        ax.set_yscale("log")
        ax.grid(True, alpha=0.3)
    fig.suptitle(title or "pose error of the frame", fontsize=9)
    fig.tight_layout()
    return fig


def path_figure(rollout, robot, frame: str, path=None, *, title: str = ""):
    """Return the frame's path in 3-D beside its target.

    Args:
        rollout: A rollout of ``robot``.
        robot: The robot.
        frame: The frame's name.
        path: The target :class:`~finite_time_ctrl.cartesian.PosePath`;
            the frame at the reference ``q_d`` if omitted.
        title: The figure's title.
    """
    every = max(1, len(rollout.t) // 2000)
    p, _ = kin.poses(robot, frame, rollout.q[::every])
    if path is None:
        target, _ = kin.poses(robot, frame, rollout.q_d[::every])
    else:
        target = path.sample(rollout.t[::every]).position
    fig = new_figure(figsize=(5.5, 5))
    ax = fig.add_subplot(projection="3d")
    ax.plot(*target.T, color="0.3", lw=2.5, alpha=0.5, label="target")
    ax.plot(*p.T, color="#e8187a", lw=1, label=f"{frame}")
    ax.scatter(*p[0], color="#e8187a", s=12)
    ax.set_xlabel("x [m]", fontsize=8)
    ax.set_ylabel("y [m]", fontsize=8)
    ax.set_zlabel("z [m]", fontsize=8)
    lo, hi = np.vstack([p, target]).min(0), np.vstack([p, target]).max(0)
    half = 0.5 * max(float((hi - lo).max()), 1e-3)
    mid = 0.5 * (lo + hi)
    ax.set_xlim(mid[0] - half, mid[0] + half)
    ax.set_ylim(mid[1] - half, mid[1] + half)
    ax.set_zlim(mid[2] - half, mid[2] + half)
    ax.legend(fontsize=8)
    ax.set_title(title or f"path of {frame}", fontsize=9)
    return fig


def cartesian_figures(
    rollout, robot, frame, out_dir, *, path=None, fmt="png", dpi=100
) -> list[Path]:
    """Write ``cartesian_errors.<fmt>`` and ``cartesian_path.<fmt>``.

    Args:
        rollout: A rollout of ``robot``.
        robot: The robot.
        frame: The frame's name.
        out_dir: Directory written into (made if missing).
        path: The target; the frame at ``q_d`` if omitted.
        fmt: ``"png"``, ``"pdf"`` or ``"svg"``.
        dpi: Resolution of raster formats.

    Returns:
        The two paths written.
    """
    from ..outputs import atomic_write

    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    title = f"{robot.name}: {rollout.controller_name}, frame {frame}"
    figures = {
        "cartesian_errors": error_figure(
            frame_errors(rollout, robot, frame, path), title=title
        ),
        "cartesian_path": path_figure(
            rollout, robot, frame, path, title=title
        ),
    }
    paths = []
    for name, fig in figures.items():
        paths.append(out_dir / f"{name}.{fmt}")
        atomic_write(paths[-1], lambda f: fig.savefig(f, format=fmt, dpi=dpi))
    return paths
