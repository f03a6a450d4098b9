r"""A fixed-base manipulator: Pinocchio's model and data behind Eq. (1).

.. math:: M(q)\,\ddot q + C(q, \dot q)\,\dot q + D\,\dot q + g(q) = \tau

Pinocchio computes :math:`M` (CRBA), :math:`C` (``computeCoriolisMatrix``),
:math:`g` (``computeGeneralizedGravity``) and, in one O(n) pass,
``rnea(q, v, a) = M a + C v + g``. It applies no joint damping itself: the
URDF's ``<dynamics damping>`` is read into ``model.damping`` and the term
:math:`D \dot q` is added here, in both directions of the dynamics.
"""

from __future__ import annotations

import functools
from pathlib import Path

import numpy as np
import pinocchio as pin

from . import _fast
from .exceptions import ShapeError
from .validation import refuse_floating_base

_MIMIC = "JointModelMimic"


class Robot:
    """A fixed-base robot model with the dynamics terms of Eq. (1).

    A ``Robot`` owns one ``pin.Model`` and one ``pin.Data``; it is not
    thread-safe. Build one per controller and one for the plant when the two
    must differ (model mismatch).

    Attributes:
        model: The Pinocchio model.
        data: Pinocchio workspace of ``model``.
        name: A human-readable name.
        urdf_path: The URDF the model came from, or ``None``.
        package_dirs: Directories searched for ``package://`` meshes.
    """

    def __init__(
        self,
        model: pin.Model,
        *,
        name: str | None = None,
        urdf_path: str | Path | None = None,
        package_dirs=(),
        damping=None,
    ):
        """Wrap ``model``.

        Args:
            model: A fixed-base Pinocchio model.
            name: Name shown in reprs and reports; defaults to
                ``model.name``.
            urdf_path: Source URDF, kept for the viewer.
            package_dirs: Directories for ``package://`` URIs.
            damping: Viscous damping per velocity, shape (nv,)
                [N m s/rad]; defaults to the URDF's ``<dynamics damping>``
                as parsed by Pinocchio into ``model.damping``.

        Raises:
            ShapeError: If ``damping`` does not have shape (nv,).
            ModelError: If the model has a floating (free-flyer or planar)
                base: the controllers here are for fixed-base manipulators.
        """
        refuse_floating_base(model)
        self.model = model
        self.data = model.createData()
        self.name = name or model.name or "robot"
        self.urdf_path = None if urdf_path is None else Path(urdf_path)
        self.package_dirs = tuple(str(p) for p in package_dirs)
        if damping is None:
            damping = np.array(model.damping, dtype=float)
        self.has_mimic = any(j.shortname() == _MIMIC for j in model.joints)
        # Revolute and prismatic joints only: q lives in R^nq and the Lie
        # group operations reduce to + and -, which are much cheaper.
        self.is_euclidean = model.nq == model.nv
        self._crba_upper_only = self._detect_upper_only_crba()
        self.damping = damping

    @property
    def damping(self) -> np.ndarray:
        """Viscous damping per velocity, shape (nv,), [N m s/rad]."""
        return self._damping

    @damping.setter
    def damping(self, value):
        # Assigning re-selects the forward-dynamics kernel (with or without
        # the D v term); change it by assignment, not in place.
        self._damping = self._vector(value, self.nv, "damping")
        self._has_damping = bool(np.any(self._damping != 0.0))
        self._fd = self._forward_function()

    def __getstate__(self):
        """Pickle without the bound forward-dynamics kernel (a closure).

        Pinocchio 4.1 serialises a model with mimic joints into one whose
        RNEA crashes the interpreter (pickle, ``saveToString`` and
        ``saveToXML`` alike). Such a robot is pickled as the recipe
        :func:`~finite_time_ctrl.load_robot` kept (the URDF and the load
        options) and rebuilt from it.

        Raises:
            TypeError: If the model has mimic joints and was not loaded
                from a URDF by ``load_robot``.
        """
        if self.has_mimic:
            recipe = getattr(self, "_recipe", None)
            if recipe is None:
                raise TypeError(
                    f"cannot pickle {self!r}: it has mimic joints and was "
                    "built from a pin.Model, and Pinocchio's serialisation "
                    "of mimic joints yields a model that crashes; load it "
                    "with finite_time_ctrl.load_robot(urdf_path), which can "
                    "be pickled, or build it in each worker process"
                )
            return {
                "_recipe": recipe,
                "name": self.name,
                "damping": self.damping,
            }
        state = self.__dict__.copy()
        state.pop("_fd", None)
        return state

    def __setstate__(self, state):
        """Restore a pickled robot and rebind its kernel."""
        if "_recipe" in state and "model" not in state:
            from .loading import load_robot

            self.__dict__.update(load_robot(**state["_recipe"]).__dict__)
            self.name = state["name"]
            self.damping = state["damping"]
            return
        self.__dict__.update(state)
        self._fd = self._forward_function()

    # ------------------------------------------------------------------
    # Sizes and limits
    @property
    def nq(self) -> int:
        """Size of the configuration vector."""
        return self.model.nq

    @property
    def nv(self) -> int:
        """Size of the velocity vector (number of degrees of freedom)."""
        return self.model.nv

    @property
    def joint_names(self) -> list[str]:
        """Names of the joints that carry a velocity, in model order."""
        names = []
        for i in range(1, self.model.njoints):
            if self.model.joints[i].nv > 0 and (
                self.model.joints[i].shortname() != _MIMIC
            ):
                names.append(self.model.names[i])
        return names

    @property
    def velocity_names(self) -> list[str]:
        """Name of the joint of each velocity entry, length nv."""
        names = [""] * self.nv
        for i in range(1, self.model.njoints):
            joint = self.model.joints[i]
            for k in range(joint.nv):
                names[joint.idx_v + k] = self.model.names[i]
        return names

    @property
    def effort_limit(self) -> np.ndarray:
        """Torque limit per velocity from the URDF, shape (nv,), [N m]."""
        return np.array(self.model.effortLimit, dtype=float)

    @property
    def velocity_limit(self) -> np.ndarray:
        """Velocity limit per velocity from the URDF, shape (nv,)."""
        return np.array(self.model.velocityLimit, dtype=float)

    @property
    def lower_position_limit(self) -> np.ndarray:
        """Lower configuration limit, shape (nq,)."""
        return np.array(self.model.lowerPositionLimit, dtype=float)

    @property
    def upper_position_limit(self) -> np.ndarray:
        """Upper configuration limit, shape (nq,)."""
        return np.array(self.model.upperPositionLimit, dtype=float)

    def neutral(self) -> np.ndarray:
        """Return the neutral configuration, shape (nq,)."""
        return pin.neutral(self.model)

    # ------------------------------------------------------------------
    # Dynamics terms of Eq. (1)
    def mass_matrix(self, q) -> np.ndarray:
        """Return the joint-space inertia matrix M(q), shape (nv, nv).

        CRBA of Pinocchio < 3 filled only the upper triangle (pinocchio
        issues #1298, #2027); when the robot is built, one CRBA call tells
        whether this Pinocchio does, and only then is the lower triangle
        completed. Pinocchio's Python bindings return fresh arrays, never
        views of ``data``, so no result here needs a copy.

        Args:
            q: Configuration, shape (nq,).
        """
        return self._crba(self._q(q))

    def _crba(self, q):
        M = pin.crba(self.model, self.data, q)
        if self._crba_upper_only:
            M = np.triu(M) + np.triu(M, 1).T
        return M

    def _detect_upper_only_crba(self) -> bool:
        """Whether CRBA leaves the strict lower triangle empty."""
        if self.nv < 2:
            return False
        q = pin.neutral(self.model)
        M = pin.crba(self.model, self.data, q)
        lower = M[np.tril_indices(self.nv, -1)]
        upper = M[np.triu_indices(self.nv, 1)]
        return not lower.any() and bool(upper.any())

    def coriolis_matrix(self, q, v) -> np.ndarray:
        r"""Return C(q, v) with :math:`\dot M = C + C^T`, shape (nv, nv).

        Args:
            q: Configuration, shape (nq,).
            v: Velocity, shape (nv,).
        """
        return pin.computeCoriolisMatrix(
            self.model, self.data, self._q(q), self._v(v, "v")
        )

    def gravity(self, q) -> np.ndarray:
        """Return the generalized gravity g(q), shape (nv,), [N m].

        Args:
            q: Configuration, shape (nq,).
        """
        return pin.computeGeneralizedGravity(self.model, self.data, self._q(q))

    def nonlinear_effects(self, q, v) -> np.ndarray:
        """Return C(q, v) v + D v + g(q), shape (nv,), [N m].

        Args:
            q: Configuration, shape (nq,).
            v: Velocity, shape (nv,).
        """
        v = self._v(v, "v")
        h = pin.nonLinearEffects(self.model, self.data, self._q(q), v)
        return h + self.damping * v

    def inverse_dynamics(self, q, v, a) -> np.ndarray:
        """Return the torque of Eq. (1) for an acceleration, shape (nv,).

        One RNEA call plus the damping term: ``rnea(q, v, a) + D v``.

        Args:
            q: Configuration, shape (nq,).
            v: Velocity, shape (nv,) [rad/s].
            a: Acceleration, shape (nv,) [rad/s^2].
        """
        v = self._v(v, "v")
        tau = pin.rnea(self.model, self.data, self._q(q), v, self._v(a, "a"))
        if self._has_damping:
            tau = tau + self.damping * v
        return tau

    def forward_dynamics(self, q, v, tau) -> np.ndarray:
        """Return the acceleration of Eq. (1) under a torque, shape (nv,).

        ABA where Pinocchio allows it; for models with mimic joints, which
        ``aba`` refuses, a solve of CRBA against ``tau - h``: in closed form
        for nv <= 2, else after a Cholesky test of positive definiteness.

        Args:
            q: Configuration, shape (nq,).
            v: Velocity, shape (nv,) [rad/s].
            tau: Joint torque, shape (nv,) [N m].
        """
        return self._forward(self._q(q), self._v(v, "v"), self._v(tau, "tau"))

    def _forward(self, q, v, tau):
        """Forward dynamics without input checks (the integrator's path)."""
        return self._fd(q, v, tau)

    def _forward_function(self):
        """Return the cheapest unchecked ``fd(q, v, tau) -> a`` for the model.

        A bare ``pin.aba`` (world convention) bound to the model and data
        when there is no damping and no mimic joint, so that the integrator
        pays for the Pinocchio call and nothing else; ``tau - D v`` first
        with damping; for mimic models (``aba`` refuses them), CRBA and the
        nonlinear effects followed by :func:`_solve_spd`. Assigning
        ``damping`` rebuilds it.
        """
        model, data = self.model, self.data
        aba, nle = pin.aba, pin.nonLinearEffects
        # CRBA completed to a full matrix where this Pinocchio fills only
        # the upper triangle (the Cholesky factorisation reads the lower).
        if self._crba_upper_only:
            crba = lambda model, data, q: self._crba(q)  # noqa: E731
        else:
            crba = pin.crba
        D = self._damping
        # The world-frame ABA: the one pin.abaInParallel runs, so that a
        # batched rollout repeats a single one bit for bit. (pin.aba's
        # default, the local frame, differs from it by round-off.)
        world = pin.Convention.WORLD
        if not self.has_mimic:
            if not self._has_damping:
                return functools.partial(aba, model, data, convention=world)

            def fd_damped(q, v, tau):
                return aba(model, data, q, v, tau - D * v, world)

            return fd_damped
        kernels = _fast.kernels
        if kernels is not None and self.nv == 2:
            return _mimic_2dof_compiled(kernels, model, data, crba, D)
        if self._has_damping:

            def fd_mimic_damped(q, v, tau):
                M = crba(model, data, q)
                h = nle(model, data, q, v)
                return _solve_spd(M, tau - D * v - h)

            return fd_mimic_damped

        def fd_mimic(q, v, tau):
            M = crba(model, data, q)
            return _solve_spd(M, tau - nle(model, data, q, v))

        return fd_mimic

    def damping_rate(self, q=None) -> float:
        r"""Return the fastest relaxation rate of the damping [1/s].

        The largest eigenvalue of :math:`M(q)^{-1} D`: under a held
        torque the joint velocities relax at this rate. A sampled-data loop
        whose period ``dt`` is not well below :math:`1/\lambda` cannot
        compensate the damping it sees only at the samples (URDFs written
        for Gazebo often give damping far above their link inertias).

        Args:
            q: Configuration, shape (nq,); neutral if omitted.
        """
        if not self._has_damping:
            return 0.0
        M = self.mass_matrix(self.neutral() if q is None else q)
        L = np.linalg.cholesky(M)
        Linv = np.linalg.inv(L)
        # M^-1 D is similar to the symmetric L^-1 D L^-T.
        S = Linv @ (self.damping[:, None] * Linv.T)
        return float(np.linalg.eigvalsh(S)[-1])

    # ------------------------------------------------------------------
    # Configuration space
    def difference(self, q0, q1) -> np.ndarray:
        """Return the tangent vector from ``q0`` to ``q1``, shape (nv,).

        Plain subtraction for revolute and prismatic joints, Pinocchio's
        Lie-group ``difference`` otherwise (continuous joints store
        cos/sin, so nq != nv).
        """
        if self.is_euclidean:
            return np.asarray(q1, dtype=float) - q0
        return pin.difference(self.model, self._q(q0), self._q(q1))

    def integrate(self, q, dv) -> np.ndarray:
        """Return ``q`` moved along the tangent vector ``dv``, shape (nq,)."""
        if self.is_euclidean:
            return q + dv
        return pin.integrate(
            self.model, np.asarray(q, dtype=float), np.asarray(dv, dtype=float)
        )

    # ------------------------------------------------------------------
    def _q(self, q) -> np.ndarray:
        return self._vector(q, self.nq, "q", "nq")

    def _v(self, v, name) -> np.ndarray:
        return self._vector(v, self.nv, name, "nv")

    @staticmethod
    def _vector(x, n, name, size_name="nv") -> np.ndarray:
        x = np.asarray(x, dtype=float)
        if x.shape != (n,):
            raise ShapeError(
                f"{name} has shape {x.shape} but the robot has "
                f"{size_name}={n}; expected shape ({n},)"
            )
        return x

    def __repr__(self) -> str:
        """Show the name and sizes."""
        return f"Robot(name={self.name!r}, nq={self.nq}, nv={self.nv})"


def _mimic_2dof_compiled(kernels, model, data, crba, D):
    """Return the forward dynamics of a 2-DOF mimic model, solved in C.

    ``_kernels.solve_spd2`` forms ``tau - D v - h`` (or ``tau - h``) and
    solves with the closed form of :func:`_solve_spd`, the same operations
    in the same order: the same bits, in one call instead of five.
    """
    nle, solve, empty = pin.nonLinearEffects, kernels.solve_spd2, np.empty
    damping = D if bool(np.any(D != 0.0)) else None

    def fd_mimic_2dof(q, v, tau):
        M = crba(model, data, q)
        h = nle(model, data, q, v)
        a = empty(2)
        try:
            ok = solve(M, tau, h, damping, v, a)
        except _fast.KERNEL_INPUT_ERRORS:  # e.g. a strided view of tau
            b = tau - h if damping is None else tau - damping * v - h
            return _solve_spd(M, b)
        if ok:
            return a
        raise np.linalg.LinAlgError("Matrix is not positive definite")

    # What simulate's compiled RK4 step (_kernels.rk4_step_mimic2) needs to
    # do these operations itself, without a Python call per stage.
    fd_mimic_2dof.mimic2_parts = (crba, nle, model, data, damping)
    return fd_mimic_2dof


def _solve_spd(M, b):
    """Solve ``M x = b`` for a symmetric positive definite ``M``.

    Closed form for ``nv <= 2`` (NumPy's LAPACK calls cost 5 µs each on a
    2x2 matrix, ten times the CRBA that built it); a Cholesky factorisation
    (which tests positive definiteness) and an LU solve otherwise.

    Args:
        M: Symmetric matrix, shape (n, n).
        b: Right-hand side, shape (n,).

    Raises:
        numpy.linalg.LinAlgError: If ``M`` is not positive definite.
    """
    n = b.shape[0]
    if n == 2:
        (m00, m01), (m10, m11) = M.tolist()
        det = m00 * m11 - m01 * m10
        if not (m00 > 0.0 and det > 0.0):
            raise np.linalg.LinAlgError("Matrix is not positive definite")
        b0, b1 = b.tolist()
        return np.array(
            ((m11 * b0 - m01 * b1) / det, (m00 * b1 - m10 * b0) / det)
        )
    if n == 1:
        if not M[0, 0] > 0.0:
            raise np.linalg.LinAlgError("Matrix is not positive definite")
        return b / M[0, 0]
    np.linalg.cholesky(M)
    return np.linalg.solve(M, b)
