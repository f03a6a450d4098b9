"""URDF text written by the tests: a 2-link arm with one knob per defect."""

from __future__ import annotations

from pathlib import Path

_INERTIAL = (
    '<inertial><origin xyz="0 0 -0.25"/><mass value="{mass}"/>'
    '<inertia ixx="{ixx}" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.02"/>'
    "</inertial>"
)

_TEMPLATE = """<?xml version="1.0"?>
<robot name="{robot}">
  <link name="base"/>
  <link name="upper">{upper_inertial}</link>
  <link name="fore">{fore_inertial}</link>
  <joint name="shoulder" type="{shoulder_type}">
    <parent link="base"/><child link="upper"/>
    <axis xyz="{shoulder_axis}"/>
    <limit lower="{lower}" upper="{upper}" effort="{effort}" velocity="3"/>
    <dynamics damping="{damping}"/>
  </joint>
  <joint name="elbow" type="{elbow_type}">
    <parent link="{elbow_parent}"/><child link="fore"/>
    <origin xyz="0 0 -0.5"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.5" upper="2.5" effort="{effort}" velocity="3"/>
  </joint>
  {extra}
</robot>
"""

DEFAULTS = dict(
    robot="arm",
    mass="1.0",
    ixx="0.02",
    fore_mass="0.5",
    shoulder_type="revolute",
    elbow_type="revolute",
    shoulder_axis="0 1 0",
    lower="-2.5",
    upper="2.5",
    effort="20",
    damping="0",
    elbow_parent="upper",
    extra="",
    upper_inertial=None,
    fore_inertial=None,
)


def arm_urdf(**changes) -> str:
    """Return the URDF text of the test arm with some fields changed."""
    f = dict(DEFAULTS)
    f.update(changes)
    if f["upper_inertial"] is None:
        f["upper_inertial"] = _INERTIAL.format(mass=f["mass"], ixx=f["ixx"])
    if f["fore_inertial"] is None:
        f["fore_inertial"] = _INERTIAL.format(mass=f["fore_mass"], ixx="0.02")
    return _TEMPLATE.format(**f)


def write(tmp_path: Path, text: str, name="arm.urdf") -> Path:
    """Write URDF text to a file in ``tmp_path``."""
    path = tmp_path / name
    path.write_text(text)
    return path


def chain_urdf(n: int, branch: int | None = None, kind="revolute") -> str:
    """Return the URDF text of an n-link chain (0.1 kg links).

    Args:
        n: Links (and joints).
        branch: If given, the links form chains of this many links, each
            from the base: a tree ``branch`` joints deep.
        kind: The joints' type.
    """
    parts = [
        '<?xml version="1.0"?>',
        '<robot name="chain">',
        '<link name="base"/>',
    ]
    prev = "base"
    for i in range(n):
        if branch is not None and i % branch == 0:
            prev = "base"
        parts.append(
            f'<link name="l{i}"><inertial><origin xyz="0 0 -0.05"/>'
            '<mass value="0.1"/><inertia ixx="1e-4" ixy="0" ixz="0" '
            'iyy="1e-4" iyz="0" izz="1e-4"/></inertial></link>'
        )
        parts.append(
            f'<joint name="j{i}" type="{kind}"><parent link="{prev}"/>'
            f'<child link="l{i}"/><origin xyz="0 0 -0.1"/>'
            '<axis xyz="0 1 0"/>'
            '<limit lower="-1" upper="1" effort="10" velocity="1"/></joint>'
        )
        prev = f"l{i}"
    parts.append("</robot>")
    return "\n".join(parts)
