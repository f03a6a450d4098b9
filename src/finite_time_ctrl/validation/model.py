"""Checks of a Pinocchio model: floating base, bodies and M(q)."""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin

from ..exceptions import ModelError
from ._rules import (
    MASS_MATRIX_REL_TOL,
    N_MASS_MATRIX_SAMPLES,
    inertia_violation,
)
from ._rules import report as _report


def refuse_floating_base(model: pin.Model) -> None:
    """Raise if the model's root joint moves the base freely.

    Raises:
        ModelError: If a joint is a free-flyer, planar or spherical root.
    """
    for i in range(1, model.njoints):
        short = model.joints[i].shortname()
        if short in ("JointModelFreeFlyer", "JointModelPlanar") or (
            short == "JointModelSpherical" and model.parents[i] == 0
        ):
            raise ModelError(
                f"joint {model.names[i]!r} is a {short[10:]} joint: the "
                f"controllers of finite_time_ctrl are for fixed-base "
                f"manipulators. Build the model without a root joint (for a "
                f"URDF, replace the 'floating' or 'planar' joint by a "
                f"'fixed' one), or lock the base with "
                f"pinocchio.buildReducedModel before calling load_robot"
            )


def check_model(
    model: pin.Model, *, strict: bool = True, seed: int = 0, source=None
):
    """Check the bodies of a Pinocchio model and M(q) at sampled points.

    Every body inertia must be physical (:func:`inertia_violation`, mass
    finite and >= 0), every joint with a velocity must move a body with
    mass or inertia, and M(q) must be positive definite (smallest
    eigenvalue above :data:`MASS_MATRIX_REL_TOL` of the largest) at the
    neutral configuration and :data:`N_MASS_MATRIX_SAMPLES` seeded random
    ones inside the position limits.

    Args:
        model: A fixed-base Pinocchio model.
        strict: Raise if True, warn if False.
        seed: Seed of the sampled configurations.
        source: The file the model came from, as the user named it; every
            message starts with it. None for a model built in code.

    Raises:
        ModelError: On the first failed check.
    """
    where_from = "" if source is None else f"{source}: "
    if model.nv == 0:
        raise ModelError(
            f"{where_from}the model has no moving joint (nv=0): there is "
            f"nothing to control"
        )
    for i in range(1, model.njoints):
        inertia = model.inertias[i]
        where = f"{where_from}the body moved by joint {model.names[i]!r}"
        if not math.isfinite(inertia.mass) or inertia.mass < 0:
            _report(
                f"{where} has mass {inertia.mass!r}; must be a finite "
                f"number >= 0",
                strict,
            )
        message = inertia_violation(inertia.inertia)
        if message:
            _report(f"{where}: {message}", strict)
    _check_moving_bodies(model, strict, where_from)
    _check_mass_matrix(model, strict, seed, where_from)


def _check_moving_bodies(model, strict, where_from):
    # A joint whose subtree carries no mass and no inertia adds a zero
    # row and column to M(q).
    carried = np.zeros(model.njoints)
    for i in range(model.njoints - 1, 0, -1):
        inertia = model.inertias[i]
        carried[i] += inertia.mass + float(np.trace(inertia.inertia))
        carried[model.parents[i]] += carried[i]
    for i in range(1, model.njoints):
        if model.joints[i].nv > 0 and carried[i] == 0.0:
            child = next(
                (
                    f.name
                    for f in model.frames
                    if f.parentJoint == i and f.type == pin.FrameType.BODY
                ),
                "?",
            )
            _report(
                f"{where_from}joint {model.names[i]!r} moves no mass and no "
                f"inertia: "
                f"is the <inertial> of link {child!r} missing? Its row of "
                f"M(q) is zero, so M(q) is singular",
                strict,
            )


def _sample_box(model):
    lo = np.array(model.lowerPositionLimit, dtype=float)
    hi = np.array(model.upperPositionLimit, dtype=float)
    bad = ~(np.isfinite(lo) & np.isfinite(hi)) | (lo >= hi)
    lo[bad], hi[bad] = -np.pi, np.pi
    return lo, hi


def _check_mass_matrix(model, strict, seed, where_from):
    if model.nv == 0:
        return
    data = model.createData()
    lo, hi = _sample_box(model)
    rng = np.random.default_rng(seed)
    configs = [pin.neutral(model)]
    for _ in range(N_MASS_MATRIX_SAMPLES):
        # Uniform in the box, then projected on the joints' manifolds
        # (unit cos/sin for continuous joints).
        q = pin.normalize(model, rng.uniform(lo, hi))
        configs.append(q)
    names = _velocity_names(model)
    for q in configs:
        M = pin.crba(model, data, q)
        M = np.triu(M) + np.triu(M, 1).T
        if not np.all(np.isfinite(M)):
            raise ModelError(
                f"{where_from}M(q) is not finite at q={q.tolist()}"
            )
        ev, vec = np.linalg.eigh(M)
        if ev[0] <= MASS_MATRIX_REL_TOL * max(ev[-1], 0.0):
            j = int(np.argmax(np.abs(vec[:, 0])))
            _report(
                f"{where_from}the mass matrix M(q) is not positive definite "
                f"at q={np.round(q, 6).tolist()}: smallest eigenvalue "
                f"{ev[0]:.6g} (largest {ev[-1]:.6g}), mostly along joint "
                f"{names[j]!r}; check the masses and inertias beyond it",
                strict,
            )
            return


def _velocity_names(model) -> list[str]:
    names = [""] * model.nv
    for i in range(1, model.njoints):
        joint = model.joints[i]
        for k in range(joint.nv):
            names[joint.idx_v + k] = model.names[i]
    return names
