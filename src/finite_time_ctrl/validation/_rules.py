"""Shared rules and tolerances of the physics checks."""

from __future__ import annotations

import warnings

import numpy as np

from ..exceptions import ModelError, ModelWarning

#: URDF joint types (the URDF specification).
JOINT_TYPES = (
    "revolute",
    "continuous",
    "prismatic",
    "fixed",
    "floating",
    "planar",
)
#: Allowed deviation of a joint axis norm from 1: a file that rounds a
#: unit axis to 4 digits, e.g. (0, 0.7071, 0.7071), is off by 1e-5.
AXIS_NORM_TOL = 1e-3
#: Allowed violation of the triangle inequality or of positive
#: semi-definiteness, relative to the inertia's trace: a file rounding its
#: inertias to 5 significant digits is off by up to 5e-5 of the trace.
INERTIA_REL_TOL = 1e-4
#: Largest viscous damping accepted, from a URDF's ``<dynamics damping>``
#: or ``load_robot(viscous_friction=)`` (``ftc track --friction``)
#: [N m s/rad]: it relaxes a 1 kg m^2 link in a nanosecond, beyond any
#: joint; far above it the relaxation rate M(q)^-1 D and the torques D q'
#: overflow double precision (1e308 made the rate NaN).
MAX_DAMPING = 1e9
#: Largest armature accepted (``load_robot(armature=)``, ``ftc track
#: --armature``) [kg m^2]: a 1000-tonne flywheel of 1 m radius.
MAX_ARMATURE = 1e9
#: Smallest eigenvalue of M(q) accepted, relative to its largest.
MASS_MATRIX_REL_TOL = 1e-12
#: Configurations at which M(q) is checked (plus the neutral one).
N_MASS_MATRIX_SAMPLES = 8


#: What a strict refusal adds: how to override it, and what that risks.
OVERRIDE_ADVICE = (
    "to load it anyway, pass strict=False to load_robot (ftc: --lenient), "
    "at the risk of simulating unphysical dynamics (an indefinite or "
    "singular M(q), energy created from nothing) and of tracking results "
    "that no real robot would reproduce"
)


def report(message: str, strict: bool) -> None:
    """Raise ``message`` if ``strict``, else warn with a ModelWarning.

    A refusal ends with :data:`OVERRIDE_ADVICE`.
    """
    if strict:
        raise ModelError(f"{message}; {OVERRIDE_ADVICE}")
    warnings.warn(
        f"{message} (accepted because strict=False)",
        ModelWarning,
        stacklevel=4,
    )


def welded(message: str) -> None:
    """Warn that a check failed on a link no joint moves.

    Such a link is welded to the world through fixed joints: Pinocchio
    merges its inertia into the fixed base (``model.inertias[0]``), which
    no term of Eq. (1) reads, so the failure cannot change the dynamics.
    """
    warnings.warn(
        f"{message}; accepted because the link is welded to the world "
        "(only fixed joints lead to it from the root), so its inertia "
        "never enters the dynamics",
        ModelWarning,
        stacklevel=4,
    )


def inertia_violation(inertia) -> str:
    r"""Return why a 3x3 rotational inertia is not physical, or ``""``.

    Physical means symmetric positive semi-definite with principal moments
    satisfying the triangle inequality :math:`I_1 + I_2 \\ge I_3`, each to
    :data:`INERTIA_REL_TOL` of the trace.

    Args:
        inertia: Rotational inertia about the centre of mass, (3, 3)
            [kg m^2].
    """
    inertia = np.asarray(inertia, dtype=float)
    if not np.all(np.isfinite(inertia)):
        return f"inertia {inertia.tolist()} is not finite"
    peak = float(np.abs(inertia).max())
    if peak == 0.0:
        return ""
    # Work on inertia / peak (entries in [-1, 1]) so that neither the
    # eigenvalues nor the sums below overflow for entries near 1e308.
    with np.errstate(under="ignore", over="ignore"):
        unit = inertia / peak
        ev = np.linalg.eigvalsh(0.5 * (unit + unit.T))
        scale = max(float(np.trace(unit)), 0.0)
        tol = INERTIA_REL_TOL * scale
        moments = (ev * peak).tolist()
        pair, third = float((ev[0] + ev[1]) * peak), float(ev[2] * peak)
    if ev[0] < -tol or (scale == 0.0 and ev[0] < 0):
        return (
            f"inertia has principal moments {moments}; it must be "
            f"positive semi-definite (every moment >= 0)"
        )
    if ev[0] + ev[1] < ev[2] - tol:
        return (
            f"inertia has principal moments {moments}, which break the "
            f"triangle inequality I1 + I2 >= I3 "
            f"({pair:.6g} < {third:.6g})"
        )
    return ""
