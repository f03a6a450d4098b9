"""``load_robot``: a checked :class:`~finite_time_ctrl.Robot` from anywhere.

A name (bundled, or a fixed-base arm of example-robot-data, see
:mod:`~finite_time_ctrl.robot_names`), a URDF path, a ``pin.Model`` or a
``pin.RobotWrapper``. URDFs go through a strict XML parse, yourdfpy, the
physics checks of :mod:`~finite_time_ctrl.validation`, then Pinocchio
(``mimic=True``); the model is checked again (bodies, M(q)) and optionally
reduced by locking joints.
"""

from __future__ import annotations

import contextlib
import difflib
import functools
import os
import tempfile
import warnings
from pathlib import Path

import numpy as np
import pinocchio as pin

from ._actuation import unactuated_joints
from ._checks import integer_at_least_one, real_array, shown
from ._packages import search_dirs
from .exceptions import (
    ModelError,
    RobotNotFoundError,
    SettingError,
    ShapeError,
    UnreadPhysicsWarning,
)
from .robot import MIMIC_JOINT, Robot
from .robot_names import find_robot
from .validation import (
    MAX_ARMATURE,
    MAX_DAMPING,
    check_inertias_match,
    check_mesh_paths,
    check_model,
    check_urdf,
    parse_urdf_xml,
    refuse_floating_base,
    unread_physics,
)

#: Most velocity coordinates ``load_robot`` accepts (raise it with
#: ``max_nv=``). Pinocchio 4.1's ``Model.createData()`` allocates about
#: 64 nv^3 bytes for a serial chain: 0.5 GB and 0.25 s at nv = 200, 8 GB
#: and over 20 s at nv = 500, and the robot and its checks each need one.
MAX_NV = 200


def load_robot(
    name_or_path,
    *,
    package_dirs=(),
    locked_joints=(),
    q_locked=None,
    viscous_friction=None,
    armature=None,
    strict: bool = True,
    max_nv: int = MAX_NV,
    actuation: str | None = None,
) -> Robot:
    """Load and check a fixed-base robot.

    Args:
        name_or_path: A name listed by ``ftc robots`` (``"paper_2dof"``,
            ``"panda"``, ``"ur5"``...), the path of a URDF file, a
            ``pin.Model`` or a ``pin.RobotWrapper``.
        package_dirs: Where ``package://`` URIs (meshes) are found, after
            the directories of a named robot: folders that each hold a
            folder per package, a mapping ``{package_name: folder}`` for a
            package installed under another name (CLI: ``--package-dir
            NAME=FOLDER``), or a sequence mixing both.
        locked_joints: Names of joints fixed at their value in
            ``q_locked``; the robot is Pinocchio's reduced model without
            them (e.g. a Panda with its fingers fixed). Locking the joint a
            mimic joint follows locks the mimic joint too.
        q_locked: Configuration of the full model at which joints are
            locked, shape (nq,) of the full model; neutral if omitted.
        viscous_friction: Viscous friction per velocity of the (reduced)
            robot, shape (nv,) or a scalar [N m s/rad], added to the URDF's
            ``<dynamics damping>`` in D of Eq. (1). The URDF's Coulomb
            ``<dynamics friction>`` is modelled too
            (:attr:`~finite_time_ctrl.Robot.coulomb_friction`).
        armature: Rotor inertia reflected through the gearbox, per
            velocity of the (reduced) robot, shape (nv,) or a scalar
            [kg m^2]: written to Pinocchio's ``model.armature``, which
            adds it to the diagonal of M(q) in every dynamics call.
        strict: If True a failed physics check raises; if False it warns
            (:class:`~finite_time_ctrl.exceptions.ModelWarning`) and the
            model is used anyway. Malformed files always raise. Links
            welded to the world (no joint moves them) only warn, even if
            strict: their inertia never enters the dynamics.
        max_nv: Most velocity coordinates accepted, after locking joints;
            default :data:`MAX_NV`.
        actuation: ``"urdf"``: a URDF with ``<transmission>`` elements
            actuates the joints they name and no other (the plant applies
            no torque to the others, the model-based laws refuse the
            robot until they are locked; a ModelWarning names them);
            ``"all"``: every joint is actuated. None: ``"urdf"``, or the
            registry's choice for a robot known by name whose file's
            transmissions are incomplete
            (:data:`~finite_time_ctrl.robot_names.ACTUATED_ANYWAY`).

    Returns:
        The robot, with mimic joints resolved (``mimic=True``).

    Raises:
        RobotNotFoundError: If the name is unknown (the message lists the
            close matches) or the file is missing.
        ModelError: If the model has more than ``max_nv`` velocity
            coordinates, the file is malformed, fails a physics check, has a
            floating base, names a mesh outside its package or its own
            directory (:func:`~finite_time_ctrl.validation.check_mesh_paths`),
            or a locked joint is unknown, or the URDF has no ``<inertial>``
            at all (a kinematics-only file: the message says where
            inertial parameters come from).
        SettingError: If a ``package_dirs`` mapping names an invalid
            package or a folder that does not exist, or ``actuation`` is
            not ``"urdf"``, ``"all"`` or None.
        ShapeError: If ``q_locked``, ``viscous_friction`` or ``armature``
            has the wrong shape.
    """
    _check_arguments(name_or_path, max_nv)
    entry = root = None
    if isinstance(name_or_path, pin.RobotWrapper):
        model, name, urdf, dirs = name_or_path.model, None, None, ()
    elif isinstance(name_or_path, pin.Model):
        model, name, urdf, dirs = name_or_path, None, None, ()
    else:
        urdf, name, dirs, entry = resolve_robot(name_or_path)
        model = None
    if actuation is None:
        actuation = "urdf" if entry is None else entry.actuation
    dirs = tuple(str(d) for d in (*dirs, *search_dirs(package_dirs)))
    if model is None:
        model, root = _parse_urdf(urdf, dirs, strict)
    else:
        model = pin.Model(model)
    refuse_floating_base(model)
    if locked_joints:
        model = _lock(model, locked_joints, q_locked)
    elif q_locked is not None:
        raise ModelError("q_locked was given but locked_joints is empty")
    _check_size(model, max_nv)
    unactuated = ()
    if root is not None:
        unactuated = unactuated_joints(urdf, root, model, actuation)
    if armature is not None:
        model.armature = np.array(model.armature, dtype=float) + (
            _per_velocity(
                armature, model.nv, "armature", "kg m^2", MAX_ARMATURE
            )
        )
    check_model(model, strict=strict, source=urdf)
    damping = np.array(model.damping, dtype=float)
    if viscous_friction is not None:
        damping = damping + _per_velocity(
            viscous_friction,
            model.nv,
            "viscous_friction",
            "N m s/rad",
            MAX_DAMPING,
        )
    # How to build this robot again: a Robot with mimic joints pickles
    # through it (Pinocchio cannot, see Robot.__getstate__).
    recipe = source = None
    if urdf is not None:
        source = {
            "name": None if entry is None else name,
            "urdf": str(Path(urdf).resolve()),
            "locked_joints": [str(j) for j in _names(locked_joints)],
            "q_locked": None if q_locked is None else _json(q_locked),
            "viscous_friction": _json(viscous_friction),
            "armature": _json(armature),
            "strict": bool(strict),
            "actuation": actuation,
        }
        recipe = functools.partial(
            load_robot,
            str(Path(urdf).resolve()),
            package_dirs=dirs,
            locked_joints=tuple(locked_joints),
            q_locked=None if q_locked is None else np.array(q_locked),
            viscous_friction=viscous_friction,
            armature=armature,
            strict=strict,
            max_nv=max_nv,
            actuation=actuation,
        )
    return Robot(
        model,
        name=name,
        urdf_path=urdf,
        package_dirs=dirs,
        damping=damping,
        recipe=recipe,
        source=source,
        unactuated=unactuated,
    )


def _json(value):
    """Return a number or array option as JSON-ready data (None stays)."""
    if value is None:
        return None
    array = np.asarray(value, dtype=float)
    return array.tolist()


def _names(joints) -> list:
    """Return ``locked_joints`` as a list (one name may be given bare)."""
    return [joints] if isinstance(joints, str) else list(joints)


def _per_velocity(
    value, nv: int, name: str, unit: str, most: float
) -> np.ndarray:
    """Return a scalar or (nv,) option as (nv,), in [0, ``most``]."""
    f = real_array(value, name, ModelError)
    if f.ndim == 0:
        f = np.full(nv, float(f))
    if f.shape != (nv,):
        raise ShapeError(
            f"{name} has shape {f.shape} but the robot has nv={nv}; "
            f"expected a scalar or shape ({nv},)"
        )
    good = np.isfinite(f) & (f >= 0) & (f <= most)
    if not np.all(good):
        i = int(np.argmax(~good))
        raise ModelError(
            f"{name} must lie in [0, {most:g}] [{unit}]; got "
            f"{name}[{i}]={float(f[i])!r}"
        )
    return f


def _check_arguments(name_or_path, max_nv) -> None:
    """Refuse a robot argument or ``max_nv`` of the wrong kind.

    Raises:
        SettingError: Naming the argument, what it takes and what it got.
    """
    if not isinstance(
        name_or_path, (str, os.PathLike, pin.Model, pin.RobotWrapper)
    ):
        raise SettingError(
            f"load_robot takes a robot name, the path of a URDF file, a "
            f"pin.Model or a pin.RobotWrapper; got "
            f"{type(name_or_path).__name__} {shown(name_or_path)}"
        )
    integer_at_least_one(max_nv, "max_nv", "load_robot")


def _check_size(model: pin.Model, max_nv: int) -> None:
    """Refuse a model whose Pinocchio ``Data`` would not fit in memory."""
    if model.nv > max_nv:
        estimate = 64 * model.nv**3 / 1e9
        raise ModelError(
            f"the model has nv={model.nv} velocity coordinates, more than "
            f"max_nv={max_nv}: Pinocchio's Data for it takes about 64 nv^3 "
            f"bytes ({estimate:.3g} GB); lock joints (locked_joints=) or "
            f"pass a larger max_nv="
        )


def resolve_robot(name_or_path):
    """Return ``(urdf, name, package_dirs, entry)`` of a name or a path.

    ``entry`` is the :class:`~finite_time_ctrl.robot_names.
    RobotEntry` if it named a robot of the registry (whose package
    directories come with it), None for a file.
    """
    key = os.fspath(name_or_path)
    path = Path(key).expanduser()
    is_pathlike = (
        not isinstance(name_or_path, str)
        or path.suffix.lower() == ".urdf"
        or os.sep in key
    )
    if is_pathlike or path.is_file():
        if not path.exists():
            raise RobotNotFoundError(f"URDF file not found: {path}")
        # Anything else that exists (a directory, a device, a FIFO) is
        # refused by name when it is opened (parse_urdf_xml).
        return path, path.stem, (), None
    entry = find_robot(key)
    return entry.urdf, entry.name, entry.package_dirs, entry


def _parse_urdf(path: Path, package_dirs, strict) -> pin.Model:
    yourdfpy = _import_yourdfpy()

    root = parse_urdf_xml(path)
    _refuse_kinematics_only(path, root)
    unread = unread_physics(root)
    if unread:
        more = f" and {len(unread) - 4} more" if len(unread) > 4 else ""
        warnings.warn(
            f"{path}: no parser reads these, so the dynamics leave them "
            f"out: {'; '.join(unread[:4])}{more}",
            UnreadPhysicsWarning,
            stacklevel=3,
        )
    check_mesh_paths(path, package_dirs, root)
    try:
        with _captured_stderr():
            urdf = yourdfpy.URDF.load(
                str(path),
                build_scene_graph=False,
                build_collision_scene_graph=False,
                load_meshes=False,
                load_collision_meshes=False,
            )
    except Exception as err:  # yourdfpy raises many builtin types
        raise ModelError(
            f"{path}: not a valid URDF ({type(err).__name__}: {err})"
        ) from err
    check_urdf(path, urdf.robot, strict=strict)
    failure = None
    with _captured_stderr() as log:
        try:
            model = pin.buildModelFromUrdf(str(path), mimic=True)
        except (RuntimeError, ValueError) as err:
            failure = err
    if failure is not None:
        # The log is complete only once stderr is restored.
        detail = _first_error(log) or str(failure)
        raise ModelError(f"{path}: Pinocchio cannot parse it: {detail}")
    check_inertias_match(path, root, model)
    return model, root


def _refuse_kinematics_only(path: Path, root) -> None:
    """Refuse a URDF without a single ``<inertial>``: no dynamics at all."""
    if any(link.find("inertial") is not None for link in root.iter("link")):
        return
    raise ModelError(
        f"{path}: no link has an <inertial> element: the file describes "
        "the kinematics only, and model-based control needs each moving "
        "link's mass, centre of mass and inertia. Get them from the "
        "vendor's description package (ROS '<robot>_description', which "
        "often ships a separate URDF or xacro with inertials), from the "
        "manufacturer's data sheet, from CAD mass properties (with the "
        "real materials), or by identification on the robot (excitation "
        "trajectories and least squares on the regressor, e.g. "
        "pinocchio.computeJointTorqueRegressor)"
    )


def _import_yourdfpy():
    """Import yourdfpy as a critical step (``ftc`` holds signals meanwhile).

    yourdfpy imports trimesh, whose optional imports catch
    ``BaseException``: a Ctrl-C landing during that import is swallowed
    and leaves trimesh half-built, so the run fails later with an unrelated
    TypeError (or, for SIGTERM, the run goes on as if none came). Under
    ``ftc`` the signal is delivered once the import is complete, as the
    interrupt it is.
    """
    from ._critical import critical

    with critical():
        import yourdfpy
    return yourdfpy


@contextlib.contextmanager
def _captured_stderr():
    """Collect what C++ code writes on file descriptor 2.

    urdfdom prints its diagnostics there; they are turned into the message
    of the ModelError instead of cluttering the terminal.
    """
    log = {"text": ""}
    try:
        fd = os.dup(2)
    except OSError:
        yield log
        return
    with tempfile.TemporaryFile(mode="w+b") as tmp:
        os.dup2(tmp.fileno(), 2)
        try:
            yield log
        finally:
            os.dup2(fd, 2)
            os.close(fd)
            tmp.seek(0)
            log["text"] = tmp.read().decode(errors="replace")


def _first_error(log) -> str:
    for line in log["text"].splitlines():
        line = line.strip()
        if line.startswith("Error:"):
            return line[len("Error:") :].strip()
    return ""


def _lock(model: pin.Model, names, q_locked) -> pin.Model:
    if isinstance(names, str):
        names = [names]
    ids = []
    for name in names:
        if not model.existJointName(name):
            movable = [model.names[i] for i in range(1, model.njoints)]
            close = difflib.get_close_matches(name, movable, n=3)
            hint = f"; did you mean {', '.join(close)}?" if close else ""
            raise ModelError(
                f"locked_joints: the model has no joint {name!r}{hint} "
                f"Joints: {', '.join(movable)}"
            )
        ids.append(model.getJointId(name))
    # A mimic joint follows the joint sharing its idx_q; lock followers
    # with their primary, and refuse a follower on its own.
    for i in range(1, model.njoints):
        joint = model.joints[i]
        if joint.shortname() != MIMIC_JOINT:
            continue
        primary = next(
            k
            for k in range(1, model.njoints)
            if model.joints[k].nq > 0 and model.joints[k].idx_q == joint.idx_q
        )
        if primary in ids and i not in ids:
            ids.append(i)
        elif i in ids and primary not in ids:
            raise ModelError(
                f"locked_joints: {model.names[i]!r} is a mimic joint of "
                f"{model.names[primary]!r}; lock {model.names[primary]!r} "
                f"instead (its mimic joints are locked with it)"
            )
    if q_locked is None:
        q_locked = pin.neutral(model)
    q_locked = real_array(q_locked, "q_locked", ShapeError)
    if q_locked.shape != (model.nq,):
        raise ShapeError(
            f"q_locked has shape {q_locked.shape} but the full model has "
            f"nq={model.nq}; expected shape ({model.nq},)"
        )
    return pin.buildReducedModel(model, sorted(set(ids)), q_locked)
