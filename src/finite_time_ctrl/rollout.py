"""The result of a simulation: time-major samples plus how they were made."""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .rollout_settings import RolloutSettings

#: What to try when the plant diverges.
DIVERGENCE_REMEDY = (
    "reduce dt or raise substeps, lower the gains, or check the model's "
    "inertias"
)

#: Status codes of a :class:`Rollout`, as ``scipy.integrate.solve_ivp``'s:
#: 0 reached ``t_final``, -1 failed (``message`` says how, with a remedy),
#: 1 reached ``t_final`` but lost its reference
#: (:func:`~finite_time_ctrl.tracking.lost_tracking`: the plant ended far
#: from it while staying finite).
STATUS_MESSAGES = {
    0: "the rollout reached t_final",
    -1: "the rollout failed before t_final",
    1: "the rollout reached t_final but lost its reference",
}
#: The status of a rollout that reached ``t_final`` but lost its reference.
LOST = 1

#: The arrays every rollout holds, each with N rows.
ARRAYS = ("t", "q", "v", "tau", "q_d", "v_d", "a_d", "e", "de")


@dataclass(eq=False)
class Rollout:
    """Samples of a closed-loop rollout at the control instants ``t_k``.

    Arrays are time-major; ``N`` is the number of samples, ``t_final / dt +
    1`` for a complete rollout (``t[0] = 0``, ``t[-1] = t_final``).

    Attributes:
        t: Sample times, shape (N,), [s].
        q: Plant configuration, shape (N, nq).
        v: Plant velocity, shape (N, nv).
        tau: Torque the controller computed at ``t[k]`` and held over
            ``[t[k], t[k+1])``, shape (N, nv), [N m]. The last row is the
            controller's output at the final state, not applied.
        q_d: Desired configuration, shape (N, nq).
        v_d: Desired velocity, shape (N, nv).
        a_d: Desired acceleration, shape (N, nv).
        e: Position error of Eq. (5), shape (N, nv).
        de: Velocity error of Eq. (5), shape (N, nv).
        settings: What made the rollout, a
            :class:`~finite_time_ctrl.rollout_settings.RolloutSettings`
            (``dt``, ``t_final``, ``q0``, ``v0``, the plant, the pipeline
            stage by stage, the engine, ...); a dict given here becomes
            one, and it still reads as the dict it was.
        success: Whether the rollout reached ``t_final`` and tracked its
            reference (status 0).
        status: 0 if it reached ``t_final``, -1 if it failed, 1 if it
            reached ``t_final`` but lost its reference (a key of
            :data:`STATUS_MESSAGES`).
        message: What happened: for a failure, its cause (the plant
            diverged, naming the joint; or its mass matrix stopped being
            positive definite), the time, and a remedy; for lost tracking,
            the joint, from when, and a remedy.
        saturated: With ``simulate(..., saturate=True)``, whether the
            controller's torque was clipped to the effort limit, shape
            (N, nv), bool; ``None`` when saturation was off.
    """

    t: np.ndarray
    q: np.ndarray
    v: np.ndarray
    tau: np.ndarray
    q_d: np.ndarray
    v_d: np.ndarray
    a_d: np.ndarray
    e: np.ndarray
    de: np.ndarray
    settings: RolloutSettings = field(default_factory=RolloutSettings)
    success: bool = True
    status: int = 0
    message: str = STATUS_MESSAGES[0]
    saturated: np.ndarray | None = None

    def __post_init__(self):
        """Make the settings a typed record (a mapping is converted)."""
        if not isinstance(self.settings, RolloutSettings):
            self.settings = RolloutSettings.from_dict(self.settings or {})

    @property
    def engine(self) -> str:
        """Which loop ran: ``"cpp"`` (the compiled engine) or ``"numpy"``."""
        return self.settings.engine

    @property
    def dt(self) -> float:
        """The control (sampling) period [s]."""
        return float(self.settings.dt)

    @property
    def controller_name(self) -> str:
        """The controller's class name, e.g. ``"FIDC"``."""
        return self.settings.controller or ""

    def fail(self, message: str) -> None:
        """Mark the rollout failed (status -1) with ``message``."""
        self.success = False
        self.status = -1
        self.message = message

    def lose(self, message: str) -> None:
        """Mark the rollout as having lost its reference (status 1)."""
        self.success = False
        self.status = LOST
        self.message = message

    def __len__(self) -> int:
        """Return the number of samples N."""
        return int(self.t.shape[0])

    def save(self, path) -> Path:
        """Write the rollout to a ``.npz`` file; :meth:`load` reads it back.

        The file is written under a temporary name in the same directory
        and renamed into place
        (:func:`~finite_time_ctrl.outputs.atomic_write`): an interrupted or
        failed save (a full disk) leaves the previous file at ``path``
        intact.

        Args:
            path: Destination; ``.npz`` is appended if missing.

        Returns:
            The path written.

        Raises:
            OSError: If the file cannot be written; ``path`` is untouched.
        """
        from .outputs import atomic_write

        path = Path(path)
        if path.suffix != ".npz":
            path = path.with_name(path.name + ".npz")
        meta = {
            "settings": self.settings.to_dict(),
            "success": self.success,
            "status": self.status,
            "message": self.message,
            "format": 1,
        }
        arrays = {name: getattr(self, name) for name in ARRAYS}
        if self.saturated is not None:
            arrays["saturated"] = self.saturated
        meta_array = np.array(json.dumps(meta))
        return atomic_write(
            path, lambda f: np.savez(f, meta=meta_array, **arrays)
        )

    @classmethod
    def load(cls, path, *, max_bytes: int | None = None) -> Rollout:
        """Read a rollout written by :meth:`save`.

        Nothing is inflated before it is checked: the metadata first, then
        each array's declared shape and dtype (from its ``.npy`` header),
        which must be real numbers, agree with each other and with the
        settings (at most ``t_final / dt + 1`` samples when both are
        given), and fit in ``max_bytes``.

        Args:
            path: A ``.npz`` file.
            max_bytes: Largest total size of the arrays once read [bytes];
                default ``MAX_ROLLOUT_BYTES`` of
                :mod:`finite_time_ctrl._rollout_file` (2 GiB).

        Raises:
            FileNotFoundError: If the file does not exist.
            RolloutFileError: If the file is not a rollout (not a zip,
                truncated, missing arrays or metadata keys, metadata of
                the wrong types or nested too deeply, complex or object
                arrays, shapes the metadata does not explain, above
                ``max_bytes``); the message names the file and what was
                expected.
        """
        from ._rollout_file import MAX_ROLLOUT_BYTES, read_rollout

        if max_bytes is None:
            max_bytes = MAX_ROLLOUT_BYTES
        return cls(**read_rollout(path, ARRAYS, max_bytes))

    # -- notebooks -------------------------------------------------------
    def _repr_html_(self) -> str:
        """Show the rollout in a notebook: what ran, status, figures."""
        from ._rollout_display import rollout_html

        return rollout_html(self)

    def plot(self, kind: str = "errors"):
        """Return a figure of the rollout, one panel per joint.

        Args:
            kind: ``"errors"`` (``|e|`` on a log axis) or ``"torques"``.

        Returns:
            A ``matplotlib.figure.Figure`` (made without pyplot: a
            notebook shows it as the cell's value; ``fig.savefig(path)``
            writes it).

        Raises:
            SettingError: If ``kind`` is unknown.
        """
        from .tracking_figures import tracking_figure

        return tracking_figure(self, kind)

    def to_dataframe(self):
        """Return the samples as a tidy ``pandas.DataFrame``.

        One row per sample and joint: ``t`` [s], ``joint`` (a category in
        the robot's order), ``q``, ``q_d``, ``v``, ``v_d``, ``a_d``,
        ``tau``, ``e``, ``de`` (and ``saturated`` when recorded). Units
        are in ``df.attrs["units"]`` (rad, rad/s, N m; m, m/s, N for a
        prismatic joint). Where nq != nv (continuous joints) ``q`` and
        ``q_d`` are left out and ``df.attrs["note"]`` says why.
        """
        from ._rollout_table import rollout_dataframe

        return rollout_dataframe(self)

    def __repr__(self) -> str:
        """Summarise the rollout."""
        return (
            f"Rollout(controller={self.controller_name!r}, N={len(self)}, "
            f"dt={self.settings.get('dt')}, success={self.success})"
        )
