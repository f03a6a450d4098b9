"""What a URDF says about its physics that the parsers do not read.

Pinocchio's parser (urdfdom) and yourdfpy read the URDF specification's
elements and attributes and drop the rest without a word. Some of what
they drop would change the dynamics: an ``<origin quat="...">`` (an
extension some exporters write instead of ``rpy``; honouring it changed
g(q) by 3 % and M(q) by 1 % on a file that uses it), an attribute or
element of a joint or an ``<inertial>`` outside the specification
(``<dynamics spring_stiffness=...>``). :func:`unread_physics` lists them,
so that the loader can name them.

A URDF's ``<transmission>`` elements say which joints have an actuator.
:func:`transmission_joints` reads them: a file that has some and leaves
a moving joint out actuates that joint not at all.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET

#: The attributes of each element of a joint, as the URDF specification
#: has them; an element name absent here is not in the specification.
_JOINT_SPEC = {
    "joint": {"name", "type"},
    "origin": {"xyz", "rpy"},
    "parent": {"link"},
    "child": {"link"},
    "axis": {"xyz"},
    "calibration": {"rising", "falling", "reference_position"},
    "dynamics": {"damping", "friction"},
    "limit": {"lower", "upper", "effort", "velocity"},
    "mimic": {"joint", "multiplier", "offset"},
    "safety_controller": {
        "soft_lower_limit",
        "soft_upper_limit",
        "k_position",
        "k_velocity",
    },
}
#: The same for an ``<inertial>`` and its elements.
_INERTIAL_SPEC = {
    "inertial": set(),
    "origin": {"xyz", "rpy"},
    "mass": {"value"},
    "inertia": {"ixx", "ixy", "ixz", "iyy", "iyz", "izz"},
}


def unread_physics(root: ET.Element) -> list[str]:
    """Return what the joints and inertials say that no parser reads.

    Args:
        root: A URDF's ``<robot>`` element.

    Returns:
        One phrase per element, naming the joint or link, the element and
        its unread attributes, e.g. ``"joint 'elbow': <origin quat='0 0 0
        1'> (URDF orientations are rpy)"``, or an element outside the
        specification.
    """
    found = []
    for joint in root.findall("joint"):
        where = f"joint {joint.get('name')!r}"
        found.extend(_outside(joint, _JOINT_SPEC, where))
    for link in root.findall("link"):
        for inertial in link.findall("inertial"):
            where = f"link {link.get('name')!r}"
            found.extend(_outside(inertial, _INERTIAL_SPEC, where))
    return found


def _outside(el: ET.Element, spec: dict, where: str) -> list:
    out = []
    known = spec.get(el.tag)
    if known is None:
        out.append(f"{where}: <{el.tag}> (not a URDF element there)")
        return out
    unread = [(a, v) for a, v in el.attrib.items() if a not in known]
    if unread:
        shown = " ".join(f"{a}={v!r}" for a, v in unread)
        hint = (
            " (URDF orientations are rpy)"
            if any(a == "quat" for a, _ in unread)
            else ""
        )
        out.append(f"{where}: <{el.tag} {shown}>{hint}")
    for child in el:
        if isinstance(child.tag, str):  # not a comment
            out.extend(_outside(child, spec, where))
    return out


def transmission_joints(root: ET.Element) -> set[str] | None:
    """Return the joints the ``<transmission>`` elements actuate.

    Both forms are read: ROS's (``<transmission><joint name="..."/>``)
    and the older ``<transmission type="..."><joint name="..."/>``.

    Args:
        root: A URDF's ``<robot>`` element.

    Returns:
        Their names, or None if the file has no ``<transmission>`` (it
        then says nothing about actuation: every joint is actuated).
    """
    transmissions = root.findall("transmission")
    if not transmissions:
        return None
    return {
        joint.get("name")
        for t in transmissions
        for joint in t.findall("joint")
        if joint.get("name")
    }
