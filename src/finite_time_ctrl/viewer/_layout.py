"""Lay one or several rollouts out in a meshcat scene.

Shared by the live stream and the HTML export: the actors (robot, ghost,
traces) side by side along the screen's horizontal, and a camera that
frames them all.
"""

from __future__ import annotations

import dataclasses
import warnings
from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from ..exceptions import SettingError, ShapeError, ViewerWarning
from ..robot import Robot
from ..rollout import ARRAYS, Rollout
from ..tip_frame import tip_frame
from . import _captions, _scene

#: Pixel aspect ratio the camera is fitted for (a typical browser window).
ASPECT = 16 / 9
#: Gap between side-by-side robots, as a fraction of one robot's width.
_GAP = 0.25
#: Most points drawn per end-effector trace.
_TRACE_POINTS = 2000
#: meshcat's floor grid: 40 squares a side, of 0.5 m at scale 1.
_MESHCAT_CELLS = 40
_MESHCAT_CELL = 0.5


def as_rollout_dict(rollouts) -> dict[str, Rollout]:
    """Return ``rollouts`` as an ordered ``{label: Rollout}``.

    Args:
        rollouts: A :class:`Rollout`, a mapping of labels to rollouts, or a
            sequence of rollouts (labelled by controller name).

    Raises:
        TypeError: If an item is not a :class:`Rollout`.
        SettingError: If there is no rollout, or two share a label.
    """
    if isinstance(rollouts, Rollout):
        items = [(rollouts.controller_name or "rollout", rollouts)]
    elif isinstance(rollouts, Mapping):
        items = [(str(k), v) for k, v in rollouts.items()]
    else:
        items = []
        for r in rollouts:
            items.append((getattr(r, "controller_name", "") or "rollout", r))
    for label, r in items:
        if not isinstance(r, Rollout):
            raise TypeError(
                f"rollouts must be Rollout objects; {label!r} is a "
                f"{type(r).__name__}"
            )
    if not items:
        raise SettingError("rollouts must hold at least one Rollout; got none")
    labels = [label for label, _ in items]
    dup = sorted({x for x in labels if labels.count(x) > 1})
    if dup:
        raise SettingError(
            f"rollout labels must be unique; {', '.join(dup)} repeat: pass "
            "a dict {label: rollout}"
        )
    return dict(items)


def check_rollout(robot: Robot, label: str, rollout: Rollout) -> None:
    """Check that ``rollout`` was made on a robot with ``robot``'s sizes.

    Raises:
        ShapeError: If the configuration arrays do not have nq columns.
    """
    for name in ("q", "q_d"):
        arr = np.asarray(getattr(rollout, name))
        if arr.ndim != 2 or arr.shape[1] != robot.nq or len(arr) == 0:
            raise ShapeError(
                f"rollout {label!r}: {name} has shape {arr.shape} but the "
                f"robot {robot.name!r} has nq={robot.nq}; expected "
                f"(N, {robot.nq}) with N >= 1. Is this rollout of another "
                "robot? Pass the robot it was simulated on."
            )
    if len(rollout.t) != len(rollout.q):
        raise ShapeError(
            f"rollout {label!r}: t has {len(rollout.t)} samples but q has "
            f"{len(rollout.q)}"
        )


def finite_part(label: str, rollout: Rollout) -> Rollout:
    """Return the samples of ``rollout`` that can be drawn.

    A failed rollout may end in non-finite positions (the plant
    diverged); they are cut off with a
    :class:`~finite_time_ctrl.exceptions.ViewerWarning` that says from
    when, and the samples before are drawn.

    Raises:
        ShapeError: If not even the first sample is finite.
    """
    finite = np.isfinite(rollout.q).all(axis=1) & np.isfinite(rollout.q_d).all(
        axis=1
    )
    if finite.all():
        return rollout
    k = int(np.argmin(finite))
    if k == 0:
        raise ShapeError(
            f"rollout {label!r}: its first sample holds non-finite "
            f"positions; there is nothing to draw"
        )
    warnings.warn(
        f"rollout {label!r}: the positions are not finite from "
        f"t={rollout.t[k]:.6g} s on ({rollout.message}); drawing the "
        f"{k} samples before",
        ViewerWarning,
        stacklevel=3,
    )
    cut = {name: getattr(rollout, name)[:k] for name in ARRAYS}
    if rollout.saturated is not None:
        cut["saturated"] = rollout.saturated[:k]
    return dataclasses.replace(rollout, **cut)


def traced_frame(robot: Robot, rollouts) -> str:
    """Return the frame whose path the viewer traces by default.

    The frame of a Cartesian target: the one the first rollout's
    task-space law tracks (its ``frame`` parameter), or the one ``ftc
    track --frame`` recorded (``settings["cartesian"]["frame"]``); else
    the arm's tip (:func:`~finite_time_ctrl.tip_frame.tip_frame`).
    """
    for r in rollouts:
        s = r.settings
        law = (s.get("pipeline") or {}).get("law") or {}
        frame = (law.get("parameters") or {}).get("frame")
        cartesian = s.get("cartesian")
        if frame is None and isinstance(cartesian, dict):
            frame = cartesian.get("frame")
        if isinstance(frame, str) and robot.model.existFrame(frame):
            return frame
    return tip_frame(robot)


@dataclass
class Layout:
    """Actors in a scene, the frames each one shows, and the camera.

    Attributes:
        actors: One per rollout, in order.
        rollouts: The rollouts, in the same order.
        frames: Per actor, the sample indices shown (see
            :func:`~finite_time_ctrl.viewer.frame_indices`).
        target: Camera target in world coordinates, shape (3,), [m]; the
            scene is drawn shifted by ``-target``.
        position: Camera position in world coordinates, shape (3,), [m].
        floor: Height of the floor grid in world coordinates: the
            robot's lowest point over the frames shown [m].
        grid_cell: Side of the grid's squares [m], or ``None`` if the
            grid is hidden (a side view).
    """

    actors: list
    rollouts: list
    frames: list
    target: np.ndarray
    position: np.ndarray
    floor: float = 0.0
    grid_cell: float | None = None

    @property
    def n_frames(self) -> int:
        """Frames of the longest rollout."""
        return max(len(f) for f in self.frames)

    def show_frame(self, k: int) -> None:
        """Display frame ``k`` of every actor (the last one if past it)."""
        for actor, r, idx in zip(self.actors, self.rollouts, self.frames):
            i = idx[min(k, len(idx) - 1)]
            actor.display(r.q[i], r.q_d[i])


def build(
    vis,
    robot: Robot,
    rollouts,
    *,
    fps: float,
    speed: float = 1.0,
    ghost: bool = True,
    traces: bool = True,
    ee_frame: str | None = None,
) -> Layout:
    """Load every rollout's actor into ``vis`` and aim the camera.

    Args:
        vis: A ``meshcat.Visualizer`` on any window.
        robot: The robot all rollouts were simulated on.
        rollouts: See :func:`as_rollout_dict`.
        fps: Frames per second shown, > 0.
        speed: Simulation seconds per wall-clock second, > 0.
        ghost: Draw a translucent robot at ``q_d``.
        traces: Draw the end-effector paths, desired and actual.
        ee_frame: Frame traced; if ``None``, :func:`traced_frame`.

    Raises:
        ShapeError: If a rollout does not match the robot.
        ModelError: If the robot cannot be drawn or ``ee_frame`` is
            unknown.
        SettingError: If ``fps`` or ``speed`` is invalid.
    """
    named = as_rollout_dict(rollouts)
    for label, r in named.items():
        check_rollout(robot, label, r)
    named = {label: finite_part(label, r) for label, r in named.items()}
    frames = [_scene.frame_indices(r.t, fps, speed) for r in named.values()]
    ee = ee_frame or traced_frame(robot, named.values())
    # Frame one robot first: every point its geometry and tip reach.
    clouds = []
    for r, idx in zip(named.values(), frames):
        clouds.append(_scene.frame_positions(robot, r.q[idx], ee))
        clouds.append(_scene.frame_positions(robot, r.q_d[idx], ee))
    clouds.append(_joint_origins(robot, named.values()))
    cloud = np.vstack(clouds)
    target, position = _scene.fit_camera(cloud, ASPECT)
    right = _scene.image_horizontal(target, position)
    view = (position - target) / np.linalg.norm(position - target)
    up = np.cross(view, right)
    width = float(np.ptp(cloud @ right)) + 0.3
    step = width * (1 + _GAP)
    n = len(named)
    offsets = [(i - (n - 1) / 2) * step * right for i in range(n)]
    # Side by side, each robot gets its own name tag above it.
    captions = (
        [_captions.place(label, cloud, right, up, width) for label in named]
        if n > 1
        else []
    )
    if n > 1:
        everything = np.vstack(
            [cloud + off for off in offsets]
            + [c.corners() + off for c, off in zip(captions, offsets)]
        )
        target, position = _scene.fit_camera_along(
            everything, position - target, ASPECT
        )
    # meshcat's camera aims at the world origin: move the scene so that
    # the target is there.
    offsets = [off - target for off in offsets]
    view = position - target
    actors = []
    for (label, r), idx, off in zip(named.items(), frames, offsets):
        actor = _scene.add_actor(
            vis, robot, label, ghost=ghost, offset=off, ee_frame=ee
        )
        actor.display(r.q[idx[0]], r.q_d[idx[0]])
        if captions:
            _captions.add(vis, f"{label}/caption", captions[len(actors)])
        if traces:
            # Denser than the frames (the transient is fast), at most
            # _TRACE_POINTS points: 12 bytes each in the page.
            every = max(1, len(r.q) // _TRACE_POINTS)
            _scene.add_traces(actor, r.q[::every], r.q_d[::every])
        actors.append(actor)
    # The floor at the robot's lowest point over the motion (its base, if
    # nothing reaches below it), so the grid never cuts through the arm,
    # and only somewhat wider than the robots: meshcat's 20 m grid shows
    # a 1 m arm nothing but its far edge, a line across the robot.
    shown = [
        qs[idx]
        for r, idx in zip(named.values(), frames)
        for qs in (r.q, r.q_d)
    ]
    gm = actors[0].viz.visual_model  # loaded once, for the actors
    floor = _scene.lowest_point(robot, np.vstack(shown), gm)
    spread = np.vstack([cloud + off for off in offsets])
    cell = grid_cell(float(np.ptp(spread[:, :2], axis=0).max()))
    # A position, not a transform: that would drop the grid's own turn
    # into the x-y plane.
    grid = -target + [0.0, 0.0, floor]
    vis["/Grid"].set_property("position", [float(x) for x in grid])
    vis["/Grid"].set_property("scale", [cell / _MESHCAT_CELL] * 3)
    vis["/Axes"].set_property("visible", False)
    if abs(view[2]) < 0.3 * np.linalg.norm(view):
        # Seen from the side, the floor grid is only a line across.
        vis["/Grid"].set_property("visible", False)
        cell = None
    _scene.set_camera(vis, view)
    return Layout(
        actors,
        list(named.values()),
        frames,
        target,
        position,
        floor=floor,
        grid_cell=cell,
    )


def grid_cell(span: float) -> float:
    """Return the side of the floor grid's squares for robots ``span`` wide.

    The grid (:data:`_MESHCAT_CELLS` squares a side) covers at least
    twice the span, with squares of 1, 2 or 5 times a power of ten [m].

    Args:
        span: Widest horizontal extent of everything drawn [m].
    """
    need = 2.0 * max(span, 0.1) / _MESHCAT_CELLS
    decade = 10.0 ** np.floor(np.log10(need))
    for k in (1.0, 2.0, 5.0, 10.0):
        if k * decade >= need * (1 - 1e-9):
            return float(k * decade)
    return float(10.0 * decade)  # pragma: no cover - k = 10 always fits


def _joint_origins(robot: Robot, rollouts) -> np.ndarray:
    """World positions of every joint over a few samples of each rollout."""
    data = robot.model.createData()
    pts = [np.zeros((1, 3))]
    for r in rollouts:
        for i in np.linspace(0, len(r.q) - 1, 25).astype(int):
            pin.forwardKinematics(robot.model, data, r.q[i])
            pts.append(np.array([M.translation for M in data.oMi]))
    return np.vstack(pts)
