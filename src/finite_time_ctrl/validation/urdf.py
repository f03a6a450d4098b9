"""Checks of a URDF's XML, structure, links and joints (before Pinocchio)."""

from __future__ import annotations

import functools
import math
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np

from .._user_files import open_regular
from ..exceptions import ModelError
from ._rules import (
    AXIS_NORM_TOL,
    JOINT_TYPES,
    MAX_DAMPING,
    inertia_violation,
    welded,
)
from ._rules import report as _report

_NUMERIC = {
    "mass": ("value",),
    "inertia": ("ixx", "ixy", "ixz", "iyy", "iyz", "izz"),
    "limit": ("lower", "upper", "effort", "velocity"),
    "dynamics": ("damping", "friction"),
    "mimic": ("multiplier", "offset"),
}


#: Largest URDF file read [bytes]: a URDF with its meshes in other files
#: is at most a few MB; this is far beyond.
MAX_URDF_BYTES = 16 * 2**20
#: Most links a URDF may have: a 16-joint hand on an arm has about 30.
MAX_LINKS = 10_000
#: Deepest tree accepted, in joints from the root link to a link. urdfdom
#: and Pinocchio build the tree recursively, about 2.2 kB of C stack per
#: level: a chain crashed the process (SIGSEGV, no Python error) from
#: about 3750 levels under an 8 MB stack limit and 950 under 2 MB
#: (measured with pin 4.1). 256 levels need about 0.6 MB, a margin of
#: 3.7 below the smallest stack measured; real arms are 6 to 20 deep.
MAX_DEPTH = 256

_REQUIRED = {
    "mass": ("value",),
    "inertia": ("ixx", "ixy", "ixz", "iyy", "iyz", "izz"),
}
_VECTORS = {"origin": ("xyz", "rpy"), "axis": ("xyz",)}


def parse_urdf_xml(path: Path) -> ET.Element:
    """Return the ``<robot>`` element of a URDF, strictly parsed.

    The file must be a regular file of at most :data:`MAX_URDF_BYTES`,
    with at most :data:`MAX_LINKS` links and a tree at most
    :data:`MAX_DEPTH` joints deep: all checked before Pinocchio sees it.

    Args:
        path: The URDF file.

    Raises:
        FileNotFoundError: If there is no such file.
        ModelError: If it is not a regular file or too large, the XML is
            malformed (with line and column), the root is not ``<robot>``,
            a numeric attribute is not a number, or the tree has too many
            links or is too deep.
    """
    try:
        with open_regular(path, "URDF", ModelError, MAX_URDF_BYTES) as f:
            root = ET.parse(f).getroot()
    except ET.ParseError as err:
        line, col = err.position
        reason = str(err).split(":")[0]
        raise ModelError(
            f"{path}: malformed XML at line {line}, column {col}: {reason}"
        ) from None
    if root.tag != "robot":
        raise ModelError(
            f"{path}: the root element must be <robot>; got <{root.tag}>"
        )
    _check_structure(path, root)
    for kind in ("link", "joint"):
        for el in root.iter(kind):
            owner = f"{path}: {kind} {el.get('name')!r}"
            for child in el.iter():
                _check_numbers(owner, child)
    return root


def _check_numbers(owner, el):
    """Check the numeric attributes of one element of a link or joint."""
    for attr in _REQUIRED.get(el.tag, ()):
        if el.get(attr) is None:
            raise ModelError(
                f"{owner}: <{el.tag}> lacks the required attribute {attr!r}"
            )
    for attr in _NUMERIC.get(el.tag, ()):
        text = el.get(attr)
        if text is None:
            continue
        try:
            float(text)
        except ValueError:
            raise ModelError(
                f"{owner}: <{el.tag} {attr}={text!r}> is not a number"
            ) from None
    for attr in _VECTORS.get(el.tag, ()):
        text = el.get(attr)
        if text is None:
            continue
        parts = text.split()
        try:
            values = [float(x) for x in parts]
        except ValueError:
            parts = values = []
        if len(parts) != 3:
            raise ModelError(
                f"{owner}: <{el.tag} {attr}={text!r}> must be three numbers"
            )
        if not all(math.isfinite(x) for x in values):
            # Pinocchio would drop the <inertial> or place the joint at
            # NaN; later checks would then blame a massless link.
            raise ModelError(
                f"{owner}: <{el.tag} {attr}={text!r}> must be three finite "
                f"numbers; got a NaN or infinite value"
            )


def _check_structure(path, root):
    """Names, references and the tree shape required by the URDF format."""
    if not root.get("name"):
        raise ModelError(f"{path}: <robot> has no name attribute")
    links = []
    for el in root.findall("link"):
        if not el.get("name"):
            raise ModelError(f"{path}: a <link> has no name attribute")
        links.append(el.get("name"))
    seen = set()
    for name in links:
        if name in seen:
            raise ModelError(f"{path}: link {name!r} is defined twice")
        seen.add(name)
    parent_of = {}
    joint_names = set()
    for el in root.findall("joint"):
        name = el.get("name")
        if not name:
            raise ModelError(f"{path}: a <joint> has no name attribute")
        if name in joint_names:
            raise ModelError(f"{path}: joint {name!r} is defined twice")
        joint_names.add(name)
        jtype = el.get("type")
        if jtype is None:
            raise ModelError(f"{path}: joint {name!r} has no type attribute")
        ends = {}
        for end in ("parent", "child"):
            tag = el.find(end)
            if tag is None or not tag.get("link"):
                raise ModelError(
                    f"{path}: joint {name!r} has no <{end} link=...> element"
                )
            ends[end] = tag.get("link")
            if ends[end] not in seen:
                fix = ""
                if ends[end] == "world":
                    fix = (
                        ": a file written to be included in a scene (Gazebo, "
                        'ROS) leaves the world to it; add <link name="world"/>'
                        " to the file to fix the base to the world there"
                    )
                raise ModelError(
                    f"{path}: joint {name!r}: its {end} link {ends[end]!r} "
                    f"is not defined in the file{fix}"
                )
        if jtype in ("revolute", "prismatic") and el.find("limit") is None:
            raise ModelError(
                f"{path}: joint {name!r} is {jtype} but has no <limit>; the "
                f"URDF format requires one (effort, velocity, lower, upper)"
            )
        child = ends["child"]
        if child in parent_of:
            raise ModelError(
                f"{path}: link {child!r} is the child of two joints, "
                f"{parent_of[child][0]!r} and {name!r}; a URDF is a tree"
            )
        parent_of[child] = (name, ends["parent"])
    if len(links) > MAX_LINKS:
        raise ModelError(
            f"{path}: the file has {len(links)} links, more than "
            f"{MAX_LINKS}; no manipulator has that many, and parsing it "
            f"would take the time and memory of a much larger model"
        )
    roots = [name for name in links if name not in parent_of]
    if len(roots) != 1:
        what = ", ".join(repr(r) for r in roots) if roots else "none"
        raise ModelError(
            f"{path}: a URDF tree has exactly one root link (a link that is "
            f"no joint's child); found {what}"
            + ("" if roots else ": the joints form a cycle")
        )
    children = {}
    for child, (_, parent) in parent_of.items():
        children.setdefault(parent, []).append(child)
    reached, stack = set(), [(roots[0], 0)]
    while stack:
        link, depth = stack.pop()
        if depth > MAX_DEPTH:
            raise ModelError(
                f"{path}: link {link!r} is {depth} joints from the root "
                f"link {roots[0]!r}, deeper than {MAX_DEPTH}: Pinocchio's "
                f"URDF parser recurses once per level and overflows its "
                f"stack (it crashed the process from about 3750 levels with "
                f"an 8 MB stack, 950 with 2 MB); no manipulator is that "
                f"deep"
            )
        reached.add(link)
        stack.extend((c, depth + 1) for c in children.get(link, ()))
    lost = [name for name in links if name not in reached]
    if lost:
        raise ModelError(
            f"{path}: links {', '.join(repr(n) for n in lost)} are not "
            f"connected to the root link {roots[0]!r}: their joints form a "
            f"cycle"
        )


def check_urdf(path: Path, robot, *, strict: bool = True) -> None:
    """Check the links and joints of a URDF parsed by yourdfpy.

    Rules (see ``docs/robots.md``): joint types are URDF types; link masses
    are finite and >= 0; inertias are finite, positive semi-definite and
    satisfy the triangle inequality (to :data:`INERTIA_REL_TOL`); a link
    with zero mass has zero inertia; joint axes of moving joints are unit
    vectors (to :data:`AXIS_NORM_TOL`); limits are finite where given,
    ``lower <= upper``, effort and velocity >= 0; ``<dynamics>`` damping
    and friction are finite and >= 0; mimic joints name an existing joint.
    A link welded to the world (:func:`welded_links`) whose mass or
    inertia fails a check only warns (``ModelWarning``), even when
    strict: its inertia cannot enter the dynamics.

    Args:
        path: The file, for messages.
        robot: ``yourdfpy.URDF.robot``.
        strict: Raise on a failed check if True, warn if False. Structural
            errors (unknown joint type, dangling link) always raise.

    Raises:
        ModelError: On the first failed check.
    """
    links = {link.name for link in robot.links}
    joints = {joint.name for joint in robot.joints}
    for joint in robot.joints:
        where = f"{path}: joint {joint.name!r}"
        if joint.type not in JOINT_TYPES:
            raise ModelError(
                f"{where} has unknown type {joint.type!r}; URDF joint types "
                f"are {', '.join(JOINT_TYPES)}"
            )
        for end in ("parent", "child"):
            if getattr(joint, end) not in links:
                raise ModelError(
                    f"{where}: its {end} link {getattr(joint, end)!r} is not "
                    f"defined in the file"
                )
        if joint.type in ("revolute", "continuous", "prismatic"):
            _check_axis(where, joint.axis, strict)
        limit = joint.limit
        if limit is not None:
            _check_limit(where, joint.type, limit, strict)
        if joint.dynamics is not None:
            _check_dynamics(where, joint.dynamics, strict)
        if joint.mimic is not None and joint.mimic.joint not in joints:
            raise ModelError(
                f"{where} mimics {joint.mimic.joint!r}, which is not a joint "
                f"of the file"
            )
    fixed = welded_links(robot)
    for link in robot.links:
        if link.inertial is not None:
            _check_inertial(
                f"{path}: link {link.name!r}",
                link.inertial.mass,
                link.inertial.inertia,
                welded
                if link.name in fixed
                else functools.partial(_report, strict=strict),
            )


def welded_links(robot) -> set[str]:
    """Return the links welded to the world: no joint moves them.

    The root link and every link reached from it through ``fixed`` joints
    alone. Pinocchio merges their inertias into the fixed base, which no
    term of Eq. (1) reads.

    Args:
        robot: ``yourdfpy.URDF.robot``.
    """
    links = {link.name for link in robot.links}
    children = {joint.child for joint in robot.joints}
    found = links - children  # the root (the structure check left one)
    fixed = [j for j in robot.joints if j.type == "fixed"]
    grew = True
    while grew:
        grew = False
        for joint in fixed:
            if joint.parent in found and joint.child not in found:
                found.add(joint.child)
                grew = True
    return found


def _check_axis(where, axis, strict):
    axis = np.asarray(axis, dtype=float)
    # math.hypot does not overflow for components near 1e200.
    norm = math.hypot(*axis.tolist()) if np.all(np.isfinite(axis)) else 0
    if norm == 0.0:
        raise ModelError(
            f"{where} has axis {axis.tolist()}: a joint axis must be a unit "
            f"vector, and a zero or non-finite axis moves nothing"
        )
    if abs(norm - 1.0) > AXIS_NORM_TOL:
        _report(
            f"{where} has axis {axis.tolist()} of norm {norm:.6g}; a joint "
            f"axis must be a unit vector (|norm - 1| <= {AXIS_NORM_TOL:g})",
            strict,
        )


def _check_dynamics(where, dynamics, strict):
    for key in ("damping", "friction"):
        val = getattr(dynamics, key, None)
        if val is None:
            continue
        val = float(val)  # yourdfpy keeps the text; the XML check parsed it
        if not math.isfinite(val):
            raise ModelError(
                f"{where} has <dynamics {key}={val!r}>; it must be a finite "
                f"number >= 0"
            )
        if key == "damping" and val > MAX_DAMPING:
            raise ModelError(
                f"{where} has <dynamics damping={val!r}>; it must lie in "
                f"[0, {MAX_DAMPING:g}] N m s/rad (it relaxes a 1 kg m^2 "
                f"link in a nanosecond at the bound)"
            )
        if val < 0:
            _report(
                f"{where} has <dynamics {key}={val!r}>; it must be >= 0 "
                f"(a negative {key} injects energy instead of dissipating "
                f"it)",
                strict,
            )


def _check_limit(where, jtype, limit, strict):
    values = {
        "lower": limit.lower,
        "upper": limit.upper,
        "effort": limit.effort,
        "velocity": limit.velocity,
    }
    for key, val in values.items():
        if val is not None and not math.isfinite(val):
            _report(f"{where} has {key} limit {val!r}; must be finite", strict)
    for key in ("effort", "velocity"):
        val = values[key]
        if val is not None and val < 0:
            _report(f"{where} has {key} limit {val!r}; must be >= 0", strict)
    lo, hi = values["lower"], values["upper"]
    if (
        jtype in ("revolute", "prismatic")
        and lo is not None
        and hi is not None
        and lo > hi
    ):
        _report(
            f"{where} has lower limit {lo!r} > upper limit {hi!r}; limits "
            f"must be ordered, lower <= upper",
            strict,
        )


def _check_inertial(where, mass, inertia, complain):
    """Check one ``<inertial>``; ``complain(message)`` on a soft failure."""
    if mass is None or not math.isfinite(mass):
        raise ModelError(
            f"{where} has mass {mass!r}; a mass must be a finite number >= 0"
        )
    if mass < 0:
        complain(f"{where} has mass {mass!r}; a mass must be >= 0")
    inertia = np.asarray(inertia, dtype=float)
    if not np.all(np.isfinite(inertia)):
        raise ModelError(
            f"{where} has a non-finite inertia {inertia.tolist()}"
        )
    message = inertia_violation(inertia)
    if message:
        complain(f"{where}: {message}")
    if mass == 0 and np.any(inertia != 0):
        complain(
            f"{where} has mass 0 but a non-zero inertia; a body without "
            f"mass has no rotational inertia (is the mass missing?)"
        )
