"""Figures of a tracking rollout: errors and torques per joint.

Figures are made with ``matplotlib.figure.Figure`` directly, never through
pyplot: no backend is chosen for the process (a notebook keeps its
inline one, a server stays headless) and nothing is left open.
"""

from __future__ import annotations

import functools
import io
from pathlib import Path

import numpy as np

from .outputs import atomic_write

#: Smallest |e| drawn on the log axis: errors at rounding level (and exact
#: zeros) sit on this floor instead of vanishing.
ERROR_FLOOR = 1e-16
#: The figures :func:`tracking_figure` draws.
KINDS = ("errors", "torques")


def new_figure(**kwargs):
    """Return a Figure that a notebook shows once, as the cell's value.

    A ``matplotlib.figure.Figure`` made without pyplot, so that pyplot's
    inline backend does not draw it a second time, with a ``_repr_png_``
    so that IPython draws it even before pyplot is imported.

    Args:
        **kwargs: ``Figure``'s (``figsize``, ``dpi``...).
    """
    return _shown_figure_class()(**kwargs)


@functools.cache
def _shown_figure_class():
    from matplotlib.figure import Figure

    class ShownFigure(Figure):
        """A Figure with a PNG for IPython's display."""

        def _repr_png_(self):
            buf = io.BytesIO()
            self.savefig(buf, format="png", bbox_inches="tight")
            return buf.getvalue()

    return ShownFigure


def tracking_figure(rollout, kind: str = "errors", *, units=None, label=None):
    """Return one figure of a rollout, one panel per joint.

    ``errors`` plots |e| of every joint on a log axis, where finite-time
    convergence shows as a plunge and the sampling floor as a plateau;
    each joint has its own panel, so joints with identical curves cannot
    hide one another. ``torques`` plots each joint's torque in its panel.

    Args:
        rollout: The :class:`~finite_time_ctrl.Rollout`.
        kind: ``"errors"`` or ``"torques"``.
        units: Per velocity, its :class:`~finite_time_ctrl.units.JointUnits`
            (:func:`~finite_time_ctrl.units.joint_units` of the robot):
            each panel's axis says rad or m, N m or N. None: "rad or m".
        label: The controller's name in the title; the rollout's
            controller class if None.

    Returns:
        A ``matplotlib.figure.Figure`` (:func:`new_figure`).

    Raises:
        SettingError: If ``kind`` is not one of :data:`KINDS`.
    """
    from .exceptions import SettingError

    if kind not in KINDS:
        raise SettingError(
            f"kind must be one of {', '.join(KINDS)}; got kind={kind!r}"
        )
    nv = rollout.tau.shape[1]
    names = list(rollout.settings.get("joint_names") or [])[:nv]
    names += [f"v{j}" for j in range(len(names), nv)]
    plant = rollout.settings.get("robot") or rollout.settings.get("plant")
    if isinstance(plant, dict):
        plant = plant.get("class", "").rsplit(".", 1)[-1]
    title = (
        f"{plant or ''}: {label or rollout.controller_name}, "
        f"dt={rollout.settings.get('dt')} s"
    )
    if kind == "errors":
        values, quantity = np.maximum(np.abs(rollout.e), ERROR_FLOOR), "|e|"
    else:
        values, quantity = rollout.tau, "τ"
    fig = new_figure(figsize=(8, 1.4 + 1.3 * nv))
    axes = fig.subplots(nv, 1, sharex=True, squeeze=False)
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
    return fig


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
    """Write the errors and torques of a rollout (:func:`tracking_figure`).

    Args:
        rollout: The :class:`~finite_time_ctrl.Rollout`.
        out_dir: Directory to write into (created if missing).
        prefix: Prefix of the file names.
        fmt: ``"png"``, ``"pdf"`` or ``"svg"``.
        dpi: Resolution of raster formats [dots per inch].
        units: Each velocity's units, as for :func:`tracking_figure`.
        label: The controller's name in the titles.

    Returns:
        The paths written: ``errors.<fmt>`` and ``torques.<fmt>``.
    """
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    paths = []
    for kind in KINDS:
        fig = tracking_figure(rollout, kind, units=units, label=label)
        paths.append(out_dir / f"{prefix}{kind}.{fmt}")
        atomic_write(paths[-1], lambda f: fig.savefig(f, format=fmt, dpi=dpi))
    return paths


def _unit(units, j, kind) -> str:
    """The unit of joint ``j``'s panel: its own, or both kinds if unknown."""
    if units is None:
        return "rad or m" if kind == "errors" else "N m or N"
    return units[j].position if kind == "errors" else units[j].effort
