"""A rollout's scene: the robot, its ghost at q_d, traces and the camera.

Both the live stream and the static HTML page draw the same scene; only the
window the meshcat commands go to differs (a browser socket or a recorder).
Everything here is geometry: which frames to show, where each geometry
object is at each shown frame, where to put the camera.
"""

from __future__ import annotations

import math
import os
import warnings
import weakref
import xml.etree.ElementTree as ET
from dataclasses import dataclass, field

import meshcat
import meshcat.geometry as mg
import numpy as np
import pinocchio as pin
from pinocchio.visualize import MeshcatVisualizer

from ..exceptions import ModelError, SettingError, ShapeError, ViewerWarning
from ..robot import Robot
from ..tip_frame import tip_frame
from ..validation import (
    check_geometry_paths,
    check_mesh_paths,
    parse_urdf_xml,
)

#: RGBA of the translucent ghost drawn at the desired configuration.
GHOST_RGBA = (0.92, 0.92, 0.98, 0.35)
#: RGB of the end-effector traces (desired, actual), as 0xRRGGBB.
DESIRED_TRACE_COLOR = 0xFFFFFF
ACTUAL_TRACE_COLOR = 0xE8187A
#: Most frames an animation shows: every frame holds a pose per visual
#: object (36 bytes each in a page), so duration * fps / speed is bounded.
MAX_FRAMES = 1_000_000
#: The camera's vertical field of view in meshcat's default camera [deg].
_FOV_DEG = 75.0


def frame_indices(t, fps: float, speed: float = 1.0) -> np.ndarray:
    """Return the sample indices to show at ``fps`` frames per second.

    Frame ``k`` is shown at wall time ``k / fps`` and shows the sample
    nearest to simulation time ``t[0] + k * speed / fps``; the last sample
    is always shown, so the final pose is the one left on screen.

    Args:
        t: Sample times, shape (N,), increasing [s].
        fps: Frames per second of the display, > 0.
        speed: Simulation seconds per wall-clock second, > 0.

    Returns:
        Indices into ``t``, shape (F,), non-decreasing.

    Raises:
        SettingError: If ``fps`` or ``speed`` is not a finite positive
            number, or the rollout would take more than
            :data:`MAX_FRAMES` frames.
        ShapeError: If ``t`` is not a non-empty 1-D array.
    """
    t = np.asarray(t, dtype=float)
    for name, value in (("fps", fps), ("speed", speed)):
        if not (
            isinstance(value, (int, float))
            and math.isfinite(value)
            and value > 0
        ):
            raise SettingError(
                f"{name} must be a finite number > 0; got {name}={value!r}"
            )
    if t.ndim != 1 or t.size == 0:
        raise ShapeError(
            f"t must have shape (N,) with N >= 1; got shape {t.shape}"
        )
    duration = float(t[-1] - t[0])
    frames = duration * fps / speed
    if not frames <= MAX_FRAMES:
        raise SettingError(
            f"a {duration:g} s rollout at fps={fps!r} and speed={speed!r} "
            f"takes {frames:.3g} frames, more than MAX_FRAMES={MAX_FRAMES}; "
            "lower fps or raise speed"
        )
    n_frames = int(math.floor(frames + 1e-9)) + 1
    wanted = t[0] + np.arange(n_frames) * (speed / fps)
    idx = np.searchsorted(t, wanted)
    idx = np.clip(idx, 1, t.size - 1) if t.size > 1 else np.zeros_like(idx)
    if t.size > 1:
        # searchsorted gives the right neighbour; step back where the left
        # one is nearer.
        left_nearer = (wanted - t[idx - 1]) <= (t[idx] - wanted)
        idx = np.where(left_nearer, idx - 1, idx)
    if idx[-1] != t.size - 1:
        idx = np.append(idx, t.size - 1)
    return idx


def visual_model(robot: Robot) -> pin.GeometryModel:
    """Build the visual geometry of ``robot`` from its URDF.

    Meshes are resolved by our rules, and read only from inside the trees
    the URDF may use (:func:`~finite_time_ctrl.validation.check_mesh_paths`),
    also for a :class:`Robot` built directly rather than by
    ``load_robot``: Pinocchio is given the URDF with every mesh rewritten
    to the file found, so it reads nothing else. A ``<visual>`` whose mesh
    is not found is left out, and a
    :class:`~finite_time_ctrl.exceptions.ViewerWarning` names them (once
    per robot).

    Raises:
        ModelError: If the robot has no URDF, or a mesh resolves outside
            its package or the URDF's directory.
    """
    if robot.urdf_path is None:
        raise ModelError(
            f"robot {robot.name!r} has no URDF (urdf_path is None), so "
            "there is no geometry to draw; build it with load_robot(path) "
            "or Robot(model, urdf_path=..., package_dirs=...)"
        )
    root = parse_urdf_xml(robot.urdf_path)
    meshes = check_mesh_paths(robot.urdf_path, robot.package_dirs, root)
    missing = {id(m.element): m for m in meshes if m.missing}
    for m in meshes:
        if not m.missing:
            m.element.set("filename", os.path.realpath(m.file))
    left_out = []
    for link in root.iter("link"):
        for visual in link.findall("visual"):
            mesh = visual.find("geometry/mesh")
            if mesh is not None and id(mesh) in missing:
                link.remove(visual)
                left_out.append(missing[id(mesh)])
    if left_out and robot not in _REPORTED:
        _REPORTED.add(robot)
        shown = ", ".join(
            f"link {m.link!r} ({m.filename!r})" for m in left_out[:3]
        )
        more = f" and {len(left_out) - 3} more" if len(left_out) > 3 else ""
        warnings.warn(
            f"{robot.urdf_path}: {len(left_out)} visual mesh(es) not found, "
            f"not drawn: {shown}{more}; the dynamics do not need them. To "
            f"draw them, give the folder holding their packages "
            f"(package_dirs=, ftc: --package-dir)",
            ViewerWarning,
            stacklevel=2,
        )
    try:
        gm = pin.buildGeomFromUrdfString(
            robot.model,
            ET.tostring(root, encoding="unicode"),
            pin.GeometryType.VISUAL,
        )
    except (RuntimeError, ValueError, OSError) as err:
        raise ModelError(
            f"cannot build the visual geometry of {robot.urdf_path}: {err}"
        ) from err
    check_geometry_paths(robot.urdf_path, robot.package_dirs, gm)
    return gm


#: Robots whose meshes not found were reported (once each).
_REPORTED: weakref.WeakSet = weakref.WeakSet()


def check_frame(robot: Robot, frame: str) -> None:
    """Check that ``frame`` names a frame of ``robot``.

    Raises:
        ModelError: If it does not; the message lists the frames.
    """
    if not robot.model.existFrame(frame):
        names = ", ".join(f.name for f in robot.model.frames)
        raise ModelError(
            f"ee_frame must name a frame of {robot.name!r} ({names}); "
            f"got {frame!r}"
        )


def frame_positions(robot: Robot, qs, frame: str) -> np.ndarray:
    """Return the world position of ``frame`` at each row of ``qs``.

    Args:
        robot: The robot.
        qs: Configurations, shape (F, nq).
        frame: A frame name of ``robot.model``.

    Returns:
        Positions, shape (F, 3), [m].

    Raises:
        ModelError: If ``frame`` is not a frame of the model.
    """
    model = robot.model
    check_frame(robot, frame)
    fid = model.getFrameId(frame)
    data = model.createData()
    out = np.empty((len(qs), 3))
    for k, q in enumerate(qs):
        pin.forwardKinematics(model, data, q)
        out[k] = pin.updateFramePlacement(model, data, fid).translation
    return out


#: Most configurations :func:`lowest_point` looks at (evenly spaced).
_FLOOR_SAMPLES = 256


def lowest_point(robot: Robot, qs, gm: pin.GeometryModel | None = None):
    """Return the lowest height any visual geometry reaches over ``qs``.

    Exact for meshes (their vertices), boxes, cylinders, spheres and
    capsules; any other shape counts by its bounding box, which lies at or
    below it. At most :data:`_FLOOR_SAMPLES` configurations, evenly spaced
    with the first and last, are looked at.

    Args:
        robot: The robot.
        qs: Configurations, shape (F, nq).
        gm: Its visual model; :func:`visual_model` if ``None``.

    Returns:
        The lowest world z [m]; 0 if the robot has no visual geometry.
    """
    gm = visual_model(robot) if gm is None else gm
    qs = np.asarray(qs, dtype=float).reshape(-1, robot.nq)
    if len(qs) > _FLOOR_SAMPLES:
        pick = np.linspace(0, len(qs) - 1, _FLOOR_SAMPLES).round()
        qs = qs[pick.astype(int)]
    local = [_lowest_local(obj.geometry) for obj in gm.geometryObjects]
    if not local:
        return 0.0
    gd = pin.GeometryData(gm)
    data = robot.model.createData()
    low = math.inf
    for q in qs:
        pin.forwardKinematics(robot.model, data, q)
        pin.updateGeometryPlacements(robot.model, data, gm, gd)
        for g, lowest in enumerate(local):
            M = gd.oMg[g]
            low = min(low, M.translation[2] + lowest(M.rotation[2]))
    return float(low)


def _lowest_local(geometry):
    """Return the lowest height of ``geometry`` as a function of R[2, :].

    The world height of a local point p is ``t_z + R[2, :] @ p``, so the
    lowest one, given the bottom row ``r`` of the rotation, is the minimum
    of ``r @ p`` over the shape (its support function along -z).
    """
    kind = type(geometry).__name__
    if hasattr(geometry, "vertices"):
        points = np.asarray(geometry.vertices(), dtype=float)
        return lambda r: float((points @ r).min())
    if kind == "Box":
        h = np.abs(np.asarray(geometry.halfSide, dtype=float))
        return lambda r: -float(np.abs(r) @ h)
    if kind == "Sphere":
        return lambda r: -float(geometry.radius)
    if kind in ("Cylinder", "Capsule"):
        radius, half = float(geometry.radius), float(geometry.halfLength)
        cap = kind == "Capsule"

        def lowest(r):
            axial = half * abs(r[2])
            if cap:
                return -(axial + radius)
            return -(axial + radius * math.sqrt(max(0.0, 1.0 - r[2] ** 2)))

        return lowest
    geometry.computeLocalAABB()
    lo = np.asarray(geometry.aabb_local.min_, dtype=float)
    hi = np.asarray(geometry.aabb_local.max_, dtype=float)
    corners = np.array(
        [
            [x, y, z]
            for x in (lo[0], hi[0])
            for y in (lo[1], hi[1])
            for z in (lo[2], hi[2])
        ]
    )
    return lambda r: float((corners @ r).min())


def placements(viz: MeshcatVisualizer, qs) -> tuple[np.ndarray, np.ndarray]:
    """Return each visual object's pose at each configuration.

    Args:
        viz: A visualizer whose ``visual_model`` is drawn.
        qs: Configurations, shape (F, nq).

    Returns:
        ``(positions, quaternions)`` of shapes (G, F, 3) and (G, F, 4),
        quaternions as (x, y, z, w), the order three.js uses.
    """
    gm, gd = viz.visual_model, viz.visual_data
    n_geom = len(gm.geometryObjects)
    pos = np.empty((n_geom, len(qs), 3))
    quat = np.empty((n_geom, len(qs), 4))
    for k, q in enumerate(qs):
        pin.forwardKinematics(viz.model, viz.data, q)
        pin.updateGeometryPlacements(viz.model, viz.data, gm, gd)
        for g in range(n_geom):
            M = gd.oMg[g]
            pos[g, k] = M.translation
            quat[g, k] = pin.Quaternion(M.rotation).coeffs()
    return pos, quat


@dataclass
class Actor:
    """One robot drawn in the scene, with its ghost and traces.

    Attributes:
        label: Its name in the scene tree (a controller name, say).
        robot: The robot.
        viz: Pinocchio's visualizer of the actual motion.
        ghost: The visualizer of the desired motion, or ``None``.
        offset: Where its base is drawn, shape (3,), [m].
        ee_frame: The frame whose path is traced.
    """

    label: str
    robot: Robot
    viz: MeshcatVisualizer
    ghost: MeshcatVisualizer | None
    offset: np.ndarray = field(default_factory=lambda: np.zeros(3))
    ee_frame: str = ""

    def display(self, q, q_d=None) -> None:
        """Show the robot at ``q`` and its ghost at ``q_d``."""
        self.viz.display(q)
        if self.ghost is not None and q_d is not None:
            self.ghost.display(q_d)

    def visualizers(self) -> list[MeshcatVisualizer]:
        """Return the visualizers, the actual robot's first."""
        return [self.viz] + ([self.ghost] if self.ghost else [])


def _visualizer(robot, gm, vis, root, rgba):
    viz = MeshcatVisualizer(robot.model, None, gm, copy_models=False)
    viz.initViewer(viewer=vis)
    if rgba is not None:
        for obj in viz.visual_model.geometryObjects:
            obj.overrideMaterial = True
            # meshcat's client draws COLLADA/OBJ/STL files with their own
            # materials, whatever material comes with them: without the
            # file name Pinocchio sends the triangles it loaded instead,
            # with the translucent material.
            obj.meshPath = ""
    viz.loadViewerModel(rootNodeName=root, visual_color=rgba)
    return viz


def add_actor(
    vis: meshcat.Visualizer,
    robot: Robot,
    label: str,
    *,
    ghost: bool = True,
    offset=(0.0, 0.0, 0.0),
    ee_frame: str | None = None,
) -> Actor:
    """Load ``robot`` (and a ghost) into ``vis`` under ``label``.

    Args:
        vis: The meshcat visualizer (any window).
        robot: The robot to draw.
        label: Scene path of this actor.
        ghost: Also draw a translucent copy for the desired motion.
        offset: Base position in the scene, shape (3,), [m].
        ee_frame: Frame to trace; the arm's tip
            (:func:`~finite_time_ctrl.tip_frame.tip_frame`) if ``None``.

    Raises:
        ModelError: If the robot has no drawable geometry or ``ee_frame``
            is not one of its frames.
    """
    offset = np.asarray(offset, dtype=float).reshape(3)
    viz = _visualizer(robot, visual_model(robot), vis, f"{label}/robot", None)
    ghost_viz = None
    if ghost:
        ghost_viz = _visualizer(
            robot,
            visual_model(robot),
            vis,
            f"{label}/ghost",
            list(GHOST_RGBA),
        )
    T = np.eye(4)
    T[:3, 3] = offset
    vis[label].set_transform(T)
    ee = ee_frame or tip_frame(robot)
    check_frame(robot, ee)
    return Actor(label, robot, viz, ghost_viz, offset, ee)


def add_traces(actor: Actor, q, q_d, linewidth: float = 2.0) -> None:
    """Draw the end-effector paths of ``q`` (actual) and ``q_d`` (desired).

    Args:
        actor: Whose traces.
        q: Actual configurations, shape (F, nq).
        q_d: Desired configurations, shape (F, nq).
        linewidth: Line width [px] (WebGL may draw 1 px regardless).
    """
    vis = actor.viz.viewer
    for name, qs, color in (
        # The desired path last, so it stays visible where both coincide.
        ("actual", q, ACTUAL_TRACE_COLOR),
        ("desired", q_d, DESIRED_TRACE_COLOR),
    ):
        pts = frame_positions(actor.robot, qs, actor.ee_frame)
        vis[f"{actor.label}/traces/{name}"].set_object(
            mg.Line(
                mg.PointsGeometry(pts.T.astype(np.float32)),
                mg.LineBasicMaterial(color=color, linewidth=linewidth),
            )
        )


def set_camera(vis: meshcat.Visualizer, position) -> None:
    """Put meshcat's default camera at ``position``, looking at the origin.

    meshcat 0.3.2 has no ``set_cam_target``/``set_cam_pos`` (Pinocchio's
    ``setCameraTarget`` and ``setCameraPosition`` raise AttributeError on
    it), so this uses the property paths of its browser client: the camera
    object is ``/Cameras/default/rotated/<object>``, in a frame turned by
    +90 deg about x (three.js is y-up), under ``/Cameras/default``. Its
    orbit controls always aim at the world origin, so to look at another
    point move the scene instead (as :func:`..._layout.build` does).

    Args:
        vis: The meshcat visualizer.
        position: Camera position, shape (3,), [m].
    """
    d = np.asarray(position, dtype=float).reshape(3)
    vis["/Cameras/default"].set_transform(np.eye(4))
    # world = Rx(90 deg) @ local, so local = (d_x, d_z, -d_y).
    local = [float(d[0]), float(d[2]), float(-d[1])]
    vis["/Cameras/default/rotated/<object>"].set_property("position", local)


def fit_camera(
    points, aspect: float = 16 / 9
) -> tuple[np.ndarray, np.ndarray]:
    """Choose a camera that frames ``points``.

    A motion that stays in a plane (the paper's arm swings in x-z) is seen
    face on, along the normal of that plane; anything else from a
    three-quarter view. The distance fits the bounding sphere in the
    vertical field of view (and in the horizontal one, for ``aspect``).

    Args:
        points: Points to frame, shape (P, 3), [m].
        aspect: Width over height of the page.

    Returns:
        ``(target, position)``, each shape (3,), [m].
    """
    pts = np.asarray(points, dtype=float).reshape(-1, 3)
    centred = pts - pts.mean(axis=0)
    _, s, vt = np.linalg.svd(centred, full_matrices=False)
    if s.size == 3 and s[2] < 0.05 * s[0]:
        view = vt[2]
        axis = int(np.argmax(np.abs(view)))
        if abs(view[axis]) > math.cos(math.radians(5)):
            # Offsets across the plane (the rotor's 8 cm on the paper's
            # arm) tilt the fitted normal a little: snap it to the axis.
            view = np.eye(3)[axis] * np.sign(view[axis])
        if view[1] > 0 or (abs(view[1]) < 1e-9 and view[0] > 0):
            view = -view  # look from -y (or -x), the usual side view
    else:
        view = np.array([1.0, -1.0, 0.6])
    return fit_camera_along(pts, view, aspect)


def fit_camera_along(
    points, view, aspect: float = 16 / 9
) -> tuple[np.ndarray, np.ndarray]:
    """Frame ``points`` from the direction ``view`` (camera minus target).

    The points' bounding box in the screen's axes fits both fields of view
    with a 10 % margin on each side.

    Args:
        points: Points to frame, shape (P, 3), [m].
        view: Direction from the target to the camera, shape (3,).
        aspect: Width over height of the page.

    Returns:
        ``(target, position)``, each shape (3,), [m].
    """
    pts = np.asarray(points, dtype=float).reshape(-1, 3)
    view = np.asarray(view, dtype=float)
    view = view / np.linalg.norm(view)
    right = image_horizontal(np.zeros(3), view)
    up = np.cross(right, -view)
    axes = np.stack([right, up, view])
    local = pts @ axes.T
    lo, hi = local.min(axis=0), local.max(axis=0)
    center = 0.5 * (lo + hi) @ axes
    half_w, half_h, half_d = np.maximum(0.5 * (hi - lo), 0.1)
    tan_v = math.tan(math.radians(_FOV_DEG) / 2)
    dist = half_d + 1.2 * max(half_h / tan_v, half_w / (tan_v * aspect))
    return center, center + dist * view


def image_horizontal(target, position) -> np.ndarray:
    """Return the world direction that points right on screen, shape (3,)."""
    view = np.asarray(target, float) - np.asarray(position, float)
    right = np.cross(view, [0.0, 0.0, 1.0])
    if np.linalg.norm(right) < 1e-9:
        right = np.array([1.0, 0.0, 0.0])
    return right / np.linalg.norm(right)
