"""The model Pinocchio built carries the inertias the URDF states.

Pinocchio's URDF parser (urdfdom) reads numbers more strictly than Python:
``<mass value=" 1000 "/>`` or ``value="1_000"`` is a number to
``float()`` and to the checks of :mod:`.urdf`, but urdfdom drops the whole
``<inertial>`` it cannot parse, so a 1000 kg link loads as 0 kg.
:func:`check_inertias_match` rebuilds each body's inertia from the XML, as
Pinocchio composes it (links joined by fixed joints are merged into the
body of their moving ancestor), and refuses any difference.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET

import numpy as np
import pinocchio as pin

from ..exceptions import ModelError

#: Relative difference accepted between the URDF's and the model's mass,
#: centre of mass and inertia: both come from the same decimal text, so
#: they differ only by the rounding of a few products and sums (~1e-15);
#: 1e-9 leaves room for long chains of fixed joints.
FIDELITY_REL_TOL = 1e-9


def _vector(el, attr):
    if el is None or el.get(attr) is None:
        return np.zeros(3)
    return np.array([float(x) for x in el.get(attr).split()])


def _link_inertia(inertial: ET.Element) -> pin.Inertia:
    """The link's inertia in the link frame, from Python's parse."""
    origin = inertial.find("origin")
    mass = float(inertial.find("mass").get("value"))
    el = inertial.find("inertia")
    ixx, ixy, ixz, iyy, iyz, izz = (
        float(el.get(k)) for k in ("ixx", "ixy", "ixz", "iyy", "iyz", "izz")
    )
    inertia = np.array([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]])
    R = pin.rpy.rpyToMatrix(*_vector(origin, "rpy"))
    return pin.Inertia(mass, _vector(origin, "xyz"), R @ inertia @ R.T)


def _describe(inertia: pin.Inertia) -> str:
    return (
        f"mass {inertia.mass:.9g}, com "
        f"{np.round(inertia.lever, 9).tolist()}, inertia "
        f"{np.round(inertia.inertia, 9).tolist()}"
    )


def _finite(inertia: pin.Inertia) -> bool:
    return bool(
        np.isfinite(inertia.mass)
        and np.all(np.isfinite(inertia.lever))
        and np.all(np.isfinite(inertia.inertia))
    )


def _differ(a: pin.Inertia, b: pin.Inertia) -> bool:
    if not (_finite(a) and _finite(b)):
        # check_model reports a non-finite body; here only a body that is
        # finite on one side and not on the other differs.
        return _finite(a) != _finite(b)
    scale_m = max(abs(a.mass), abs(b.mass))
    if abs(a.mass - b.mass) > FIDELITY_REL_TOL * scale_m:
        return True
    if scale_m == 0.0:
        return False
    scale_c = max(np.abs(a.lever).max(), np.abs(b.lever).max(), 1e-300)
    if np.abs(a.lever - b.lever).max() > FIDELITY_REL_TOL * scale_c:
        return True
    scale_i = max(np.abs(a.inertia).max(), np.abs(b.inertia).max())
    diff = np.abs(a.inertia - b.inertia).max()
    return diff > FIDELITY_REL_TOL * scale_i


def check_inertias_match(path, root: ET.Element, model: pin.Model) -> None:
    """Refuse a model whose bodies differ from the URDF's ``<inertial>``.

    Args:
        path: The URDF file, for messages.
        root: Its ``<robot>`` element (:func:`.urdf.parse_urdf_xml`).
        model: The model Pinocchio built from it, before any reduction.

    Raises:
        ModelError: If a body's mass, centre of mass or rotational inertia
            differs from what the XML says by more than
            :data:`FIDELITY_REL_TOL` (relative); the message names the
            link(s) and gives both values.
    """
    # Extreme but finite numbers may underflow or overflow on the way; the
    # comparison is what matters, so floating-point flags are not errors.
    with np.errstate(all="ignore"):
        _check(path, root, model)


def _check(path, root, model):
    inertials = {
        link.get("name"): link.find("inertial") for link in root.iter("link")
    }
    expected = [pin.Inertia.Zero() for _ in range(model.njoints)]
    links = [[] for _ in range(model.njoints)]
    for frame in model.frames:
        if frame.type != pin.FrameType.BODY:
            continue
        inertial = inertials.get(frame.name)
        links[frame.parentJoint].append(frame.name)
        if inertial is None:
            continue
        expected[frame.parentJoint] += frame.placement.act(
            _link_inertia(inertial)
        )
    for i in range(1, model.njoints):
        got = model.inertias[i]
        if not _differ(expected[i], got):
            continue
        with_inertial = [n for n in links[i] if inertials.get(n) is not None]
        names = ", ".join(repr(n) for n in with_inertial or links[i])
        raise ModelError(
            f"{path}: link {names} (moved by joint {model.names[i]!r}): the "
            f"URDF says {_describe(expected[i])} but Pinocchio's model has "
            f"{_describe(got)}; Pinocchio drops an <inertial> whose numbers "
            "it cannot parse: write plain decimals, without spaces or "
            'underscores (e.g. value="1000")'
        )
