r"""A fixed-base manipulator: Pinocchio's model and data behind Eq. (1).

.. math:: M(q)\,\ddot q + C(q, \dot q)\,\dot q + D\,\dot q + g(q) = \tau

Pinocchio computes :math:`M` (CRBA), :math:`C` (``computeCoriolisMatrix``),
:math:`g` (``computeGeneralizedGravity``) and, in one O(n) pass,
``rnea(q, v, a) = M a + C v + g``. It applies no joint damping itself: the
URDF's ``<dynamics damping>`` is read into ``model.damping`` and the term
:math:`D \dot q` is added here, in both directions of the dynamics. So is
the URDF's Coulomb ``<dynamics friction>`` (``model.friction``), beyond the
paper's Eq. (1), as the regularised model

.. math:: \tau_{f,i} = F_{c,i} \tanh(\dot q_i / v_s)

with the regularisation velocity :math:`v_s` = :attr:`Robot.coulomb_velocity`
(see ``docs/real_robots.md``). Joint armature (rotor inertia reflected through
the gearbox) lives in ``model.armature``; Pinocchio adds it to the diagonal of
M(q) in CRBA, RNEA and ABA.

The two directions of the dynamics take one state or a batch of N states
(one row each). A batch runs through Pinocchio's ``rneaInParallel`` and
``abaInParallel`` on a ``ModelPool``, with the thread count that
:func:`~finite_time_ctrl.simulate_batch` sets (one by default); one state
through the plain ``rnea`` and ``aba``, which cost less for a single call.
Both give the same numbers, bit for bit, on pin 4.1.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pinocchio as pin

from ._checks import real_array
from ._threads import batch_threads
from .exceptions import ModelError, ShapeError
from .validation import refuse_floating_base

#: Pinocchio's short name of a mimic joint (``JointModel.shortname()``).
MIMIC_JOINT = "JointModelMimic"

#: Default regularisation velocity of the Coulomb friction model [rad/s]:
#: below it friction acts as a viscous term of slope F_c / v_s. Smaller is
#: closer to stick-slip and stiffer: the plant's automatic substeps grow as
#: 1 / v_s (see Robot.damping_rate).
COULOMB_VELOCITY = 1e-2

# The world-frame ABA: the one abaInParallel runs, so that one state and a
# batch give the same bits (pin.aba's default, the local frame, differs
# from it by round-off).
_WORLD = pin.Convention.WORLD


class Robot:
    """A fixed-base robot model with the dynamics terms of Eq. (1).

    A ``Robot`` owns one ``pin.Model`` and one ``pin.Data``; it is not
    thread-safe. Controllers and plants may share one ``Robot``; build a
    second one for the plant to study model mismatch.

    Attributes:
        model: The Pinocchio model.
        data: Pinocchio workspace of ``model``.
        name: A human-readable name.
        urdf_path: The URDF the model came from, or ``None``.
        source: How :func:`~finite_time_ctrl.load_robot` built it, enough
            to build it again (a rollout records it, and ``ftc view``
            reads it): ``{"name", "urdf", "locked_joints", "q_locked",
            "viscous_friction", "armature", "strict"}``, with ``name`` the
            registry name it was loaded by (or None) and ``urdf`` the
            file's absolute path; None for a robot built from a
            ``pin.Model``.
        package_dirs: Directories searched for ``package://`` meshes.
        has_mimic: Whether the model has mimic joints (``aba`` refuses
            them; the forward dynamics then solves CRBA instead).
        is_euclidean: Whether nq == nv (revolute and prismatic joints
            only), so that configurations move by plain addition.
    """

    def __init__(
        self,
        model: pin.Model,
        *,
        name: str | None = None,
        urdf_path: str | Path | None = None,
        package_dirs=(),
        damping=None,
        coulomb_friction=None,
        recipe=None,
        source=None,
        unactuated=(),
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
            coulomb_friction: Coulomb friction per velocity, shape (nv,)
                [N m]; defaults to the URDF's ``<dynamics friction>``
                (``model.friction``).
            recipe: A picklable callable that builds this robot again
                (what :func:`~finite_time_ctrl.load_robot` was called
                with). A robot with mimic joints pickles through it:
                Pinocchio 4.1 serialises such a model into one whose RNEA
                crashes the interpreter.
            source: How :func:`~finite_time_ctrl.load_robot` built it, as
                JSON-ready data (see :attr:`source`); None otherwise.
            unactuated: Names of moving joints without an actuator (a
                URDF's ``<transmission>`` elements leave them out); the
                plants apply no torque to them (:attr:`actuated`).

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
        self.recipe = recipe
        self.source = source
        self.unactuated = tuple(str(n) for n in unactuated)
        self._actuated = _actuated_mask(model, self.unactuated)
        self.has_mimic = any(
            j.shortname() == MIMIC_JOINT for j in model.joints
        )
        self.is_euclidean = model.nq == model.nv
        self._pools: dict[int, pin.ModelPool] = {}
        if damping is None:
            damping = np.array(model.damping, dtype=float)
        self.damping = damping
        if coulomb_friction is None:
            coulomb_friction = np.array(model.friction, dtype=float)
        self.coulomb_friction = coulomb_friction
        self.coulomb_velocity = COULOMB_VELOCITY

    @property
    def damping(self) -> np.ndarray:
        """Viscous damping per velocity, shape (nv,), [N m s/rad]."""
        return self._damping

    @damping.setter
    def damping(self, value):
        damping = self._vector(value, self.nv, "damping").copy()
        damping.flags.writeable = False  # change it by assignment
        self._damping = damping
        self._has_damping = bool(np.any(damping != 0.0))
        self._changed()

    @property
    def coulomb_friction(self) -> np.ndarray:
        r"""Coulomb friction per velocity, shape (nv,), [N m].

        Modelled as :math:`F_c \tanh(\dot q / v_s)` in both directions
        of the dynamics; set it to zeros on a controller's robot to turn
        the compensation off.
        """
        return self._coulomb

    @coulomb_friction.setter
    def coulomb_friction(self, value):
        value = np.asarray(value, dtype=float)
        if value.ndim == 0:
            value = np.full(self.nv, float(value))
        coulomb = self._vector(value, self.nv, "coulomb_friction").copy()
        if not np.all(np.isfinite(coulomb) & (coulomb >= 0)):
            i = int(np.argmax(~(np.isfinite(coulomb) & (coulomb >= 0))))
            raise ModelError(
                f"coulomb_friction must be finite and >= 0 [N m]; got "
                f"coulomb_friction[{i}]={float(coulomb[i])!r}"
            )
        coulomb.flags.writeable = False
        self._coulomb = coulomb
        self._has_coulomb = bool(np.any(coulomb != 0.0))
        self._changed()

    @property
    def coulomb_velocity(self) -> float:
        """Regularisation velocity of the Coulomb model, > 0 [rad/s]."""
        return self._coulomb_velocity

    @coulomb_velocity.setter
    def coulomb_velocity(self, value):
        value = float(value)
        if not (math.isfinite(value) and value > 0):
            raise ModelError(
                f"coulomb_velocity must be a finite number > 0 [rad/s]; "
                f"got coulomb_velocity={value!r}"
            )
        self._coulomb_velocity = value
        self._changed()

    def _changed(self):
        """Note that a dissipation parameter changed (see ``revision``)."""
        self._revision = getattr(self, "_revision", 0) + 1
        self._neutral_rate = None  # dissipation_rate() at neutral

    @property
    def revision(self) -> int:
        """A counter that grows whenever damping or friction is changed.

        What is derived from them elsewhere (the compiled engine's copy of
        the dynamics) is rebuilt when it no longer matches.
        """
        return self._revision

    @property
    def actuated(self) -> np.ndarray:
        """Whether each velocity has an actuator, shape (nv,), bool.

        False on the joints of :attr:`unactuated` (read-only).
        """
        return self._actuated

    @property
    def fully_actuated(self) -> bool:
        """Whether every velocity has an actuator."""
        return not self.unactuated

    @property
    def has_dissipation(self) -> bool:
        """Whether the robot has any viscous damping or Coulomb friction."""
        return self._has_damping or self._has_coulomb

    @property
    def armature(self) -> np.ndarray:
        """Rotor inertia per velocity, shape (nv,), [kg m^2] (read-only).

        Pinocchio's ``model.armature``, set by ``load_robot(armature=)``.
        """
        out = np.array(self.model.armature, dtype=float)
        out.flags.writeable = False
        return out

    def _friction(self, V):
        """Coulomb friction torque at velocities V (N, nv), regularised."""
        return self._coulomb * np.tanh(V / self._coulomb_velocity)

    def __getstate__(self):
        """Pickle without the ModelPools (rebuilt when needed).

        Raises:
            TypeError: If the model has mimic joints and no ``recipe``.
        """
        if self.has_mimic:
            if self.recipe is None:
                raise TypeError(
                    f"cannot pickle {self!r}: it has mimic joints and was "
                    "built from a pin.Model, and Pinocchio's serialisation "
                    "of mimic joints yields a model that crashes; load it "
                    "with finite_time_ctrl.load_robot(urdf_path), which can "
                    "be pickled, or build it in each worker process"
                )
            return {
                "recipe": self.recipe,
                "name": self.name,
                "damping": self.damping,
                "coulomb_friction": self.coulomb_friction,
                "coulomb_velocity": self.coulomb_velocity,
            }
        state = self.__dict__.copy()
        state["_pools"] = {}
        return state

    def __setstate__(self, state):
        """Restore a pickled robot, from its recipe for mimic models."""
        if "model" not in state:
            self.__dict__.update(state["recipe"]().__dict__)
            self.name = state["name"]
            self.damping = state["damping"]
            self.coulomb_friction = state["coulomb_friction"]
            self.coulomb_velocity = state["coulomb_velocity"]
            return
        self.__dict__.update(state)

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
            joint = self.model.joints[i]
            if joint.nv > 0 and joint.shortname() != MIMIC_JOINT:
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
    # Dynamics terms of Eq. (1), one state
    def mass_matrix(self, q) -> np.ndarray:
        """Return the joint-space inertia matrix M(q), shape (nv, nv).

        Pinocchio's Python bindings return fresh arrays, never views of
        ``data``, so no result here needs a copy.

        Args:
            q: Configuration, shape (nq,).
        """
        return pin.crba(self.model, self.data, self._q(q))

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
        """Return C(q, v) v + D v + g(q) + Coulomb friction, (nv,), [N m].

        Args:
            q: Configuration, shape (nq,).
            v: Velocity, shape (nv,).
        """
        v = self._v(v, "v")
        h = pin.nonLinearEffects(self.model, self.data, self._q(q), v)
        h = h + self.damping * v
        if self._has_coulomb:
            h = h + self._friction(v)
        return h

    # ------------------------------------------------------------------
    # The two directions of Eq. (1), one state or a batch
    def inverse_dynamics(self, q, v, a) -> np.ndarray:
        """Return the torque of Eq. (1) for an acceleration [N m].

        One RNEA call per state plus the damping and Coulomb friction
        terms: ``rnea(q, v, a) + D v + F_c tanh(v / v_s)``.

        Args:
            q: Configuration, shape (nq,) or a batch (N, nq).
            v: Velocity, shape (nv,) or (N, nv) [rad/s].
            a: Acceleration, shape (nv,) or (N, nv) [rad/s^2].

        Returns:
            The torque, shape (nv,) or (N, nv).

        Raises:
            ShapeError: If the shapes do not match the robot or each other.
        """
        return self._batch_call(self._inverse_dynamics, q, v, a, "a")

    def forward_dynamics(self, q, v, tau, *, on_singular="raise"):
        """Return the acceleration of Eq. (1) under a torque [rad/s^2].

        ABA where Pinocchio allows it; for models with mimic joints, which
        ``aba`` refuses, a solve of CRBA against ``tau - h``: in closed form
        for nv <= 2, else after a Cholesky test of positive definiteness.

        Args:
            q: Configuration, shape (nq,) or a batch (N, nq).
            v: Velocity, shape (nv,) or (N, nv) [rad/s].
            tau: Joint torque, shape (nv,) or (N, nv) [N m].
            on_singular: Where a mimic model's mass matrix is not positive
                definite: ``"raise"`` a LinAlgError, or ``"nan"``: that
                state's row is NaN (a plant stepping a batch reports the
                member alone).

        Returns:
            The acceleration, shape (nv,) or (N, nv).

        Raises:
            ShapeError: If the shapes do not match the robot or each other.
            numpy.linalg.LinAlgError: If ``on_singular="raise"`` and the
                mass matrix of a mimic model is not positive definite at a
                state.
        """
        out = self._batch_call(self._forward_dynamics, q, v, tau, "tau")
        if on_singular == "nan":
            return out
        if on_singular != "raise":
            raise ValueError(
                f"on_singular must be 'raise' or 'nan'; got {on_singular!r}"
            )
        bad = np.isnan(out).any(axis=-1)
        if np.any(bad):
            raise np.linalg.LinAlgError(
                f"the mass matrix of {self.name!r} is not positive definite "
                f"at the given configuration"
            )
        return out

    def _batch_call(self, f, q, v, x, x_name):
        q = np.asarray(q, dtype=float)
        if (
            q.ndim == 2
            and q.shape[1] == self.nq
            and type(v) is type(x) is np.ndarray
            and v.dtype == x.dtype == np.float64
            and v.shape == x.shape == (q.shape[0], self.nv)
        ):
            return f(q, v, x)  # a batch of the right shapes: the loop's path
        single = q.ndim == 1
        Q = self._rows(q, self.nq, "q", "nq")
        n = Q.shape[0]
        V = self._rows(v, self.nv, "v", "nv", n)
        X = self._rows(x, self.nv, x_name, "nv", n)
        out = f(Q, V, X)
        return out[0] if single else out

    def _inverse_dynamics(self, Q, V, A):
        """``rnea + D v`` (+ friction) on (N, ·) arrays, unchecked."""
        if Q.shape[0] == 1:
            tau = pin.rnea(self.model, self.data, Q[0], V[0], A[0])[None]
        else:
            tau = np.empty(V.shape)
            n_threads, pool = self._pool()
            pin.rneaInParallel(n_threads, pool, Q.T, V.T, A.T, tau.T)
        if self._has_damping:
            tau += self._damping * V
        if self._has_coulomb:
            tau += self._friction(V)
        return tau

    def _forward_dynamics(self, Q, V, TAU):
        """Forward dynamics on (N, ·) float arrays, unchecked; (N, nv).

        A row is NaN where a mimic model's mass matrix is not positive
        definite: the loop reports it for that member alone.
        """
        if self._has_damping:
            TAU = TAU - self._damping * V
        if self._has_coulomb:
            TAU = TAU - self._friction(V)
        model, data = self.model, self.data
        if self.has_mimic:
            crba, nle = pin.crba, pin.nonLinearEffects
            A = np.empty(V.shape)
            for i in range(Q.shape[0]):
                M = crba(model, data, Q[i])
                try:
                    A[i] = _solve_spd(M, TAU[i] - nle(model, data, Q[i], V[i]))
                except np.linalg.LinAlgError:
                    A[i] = np.nan
            return A
        if Q.shape[0] == 1:
            return pin.aba(model, data, Q[0], V[0], TAU[0], _WORLD)[None]
        A = np.empty(V.shape)
        n_threads, pool = self._pool()
        pin.abaInParallel(n_threads, pool, Q.T, V.T, TAU.T, A.T)
        return A

    def _pool(self):
        """Return the thread count and a ModelPool with that many datas."""
        n = batch_threads()
        pool = self._pools.get(n)
        if pool is None:
            pool = self._pools[n] = pin.ModelPool(self.model, n)
        return n, pool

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
        return self._relaxation_rate(self.damping, q)

    def dissipation_rate(self, q=None) -> float:
        r"""Return the fastest relaxation rate of damping and friction [1/s].

        As :meth:`damping_rate` with :math:`D + F_c / v_s`: the Coulomb
        model's slope at rest counts as damping. It bounds the step of an
        explicit integrator (:class:`~finite_time_ctrl.plants.PinocchioPlant`
        picks its substeps from it).

        Args:
            q: Configuration, shape (nq,); neutral if omitted.
        """
        if not self.has_dissipation:
            return 0.0
        if q is None and self._neutral_rate is not None:
            return self._neutral_rate  # kept until damping or friction change
        slope = self.damping + self._coulomb / self._coulomb_velocity
        rate = self._relaxation_rate(slope, q)
        if q is None:
            self._neutral_rate = rate
        return rate

    def _relaxation_rate(self, D, q) -> float:
        M = self.mass_matrix(self.neutral() if q is None else q)
        L = np.linalg.cholesky(M)
        Linv = np.linalg.inv(L)
        # M^-1 D is similar to the symmetric L^-1 D L^-T.
        S = Linv @ (D[:, None] * Linv.T)
        return float(np.linalg.eigvalsh(S)[-1])

    # ------------------------------------------------------------------
    # Configuration space
    def difference(self, q0, q1) -> np.ndarray:
        """Return the tangent vector from ``q0`` to ``q1``.

        Plain subtraction for revolute and prismatic joints, Pinocchio's
        Lie-group ``difference`` otherwise (continuous joints store
        cos/sin, so nq != nv).

        Args:
            q0: Configuration, shape (nq,) or (N, nq).
            q1: Configuration, shape (nq,) or (N, nq).

        Returns:
            Shape (nv,) or (N, nv).
        """
        q0 = np.asarray(q0, dtype=float)
        q1 = np.asarray(q1, dtype=float)
        if self.is_euclidean:
            return q1 - q0
        if q0.ndim == q1.ndim == 1:
            return pin.difference(self.model, self._q(q0), self._q(q1))
        q0, q1 = np.broadcast_arrays(np.atleast_2d(q0), np.atleast_2d(q1))
        return np.array(
            [pin.difference(self.model, a, b) for a, b in zip(q0, q1)]
        ).reshape(q0.shape[0], self.nv)

    def integrate(self, q, dv) -> np.ndarray:
        """Return ``q`` moved along the tangent vector ``dv``.

        Args:
            q: Configuration, shape (nq,) or (N, nq).
            dv: Tangent vector, shape (nv,) or (N, nv).

        Returns:
            Shape (nq,) or (N, nq).
        """
        if self.is_euclidean:
            return q + dv
        q = np.asarray(q, dtype=float)
        dv = np.asarray(dv, dtype=float)
        if q.ndim == dv.ndim == 1:
            return pin.integrate(self.model, q, dv)
        q, dv = np.atleast_2d(q), np.atleast_2d(dv)
        return np.array(
            [pin.integrate(self.model, a, b) for a, b in zip(q, dv)]
        ).reshape(max(q.shape[0], dv.shape[0]), self.nq)

    # ------------------------------------------------------------------
    # Checked inputs
    def configuration_vector(self, q, name: str = "q") -> np.ndarray:
        """Return ``q`` as a float array of shape (nq,), checked.

        Args:
            q: A configuration (any array-like).
            name: Its name, for the message.

        Raises:
            ShapeError: If it does not have shape (nq,).
        """
        return self._vector(q, self.nq, name, "nq")

    def velocity_vector(self, v, name: str = "v") -> np.ndarray:
        """Return a tangent vector as a float array of shape (nv,), checked.

        Args:
            v: A velocity, acceleration or torque (any array-like).
            name: Its name, for the message.

        Raises:
            ShapeError: If it does not have shape (nv,).
        """
        return self._vector(v, self.nv, name, "nv")

    def _q(self, q) -> np.ndarray:
        return self._vector(q, self.nq, "q", "nq")

    def _v(self, v, name) -> np.ndarray:
        return self._vector(v, self.nv, name, "nv")

    @staticmethod
    def _vector(x, n, name, size_name="nv") -> np.ndarray:
        x = real_array(x, name)
        if x.shape != (n,):
            raise ShapeError(
                f"{name} has shape {x.shape} but the robot has "
                f"{size_name}={n}; expected shape ({n},)"
            )
        return x

    @staticmethod
    def _rows(x, n, name, size_name, n_rows=None) -> np.ndarray:
        """Return ``x`` as float rows (N, n): one state or a batch."""
        x = real_array(x, name)
        rows = x[None] if x.ndim == 1 else x
        want = "N" if n_rows is None else str(n_rows)
        if (
            rows.ndim != 2
            or rows.shape[1] != n
            or (n_rows is not None and rows.shape[0] != n_rows)
        ):
            raise ShapeError(
                f"{name} has shape {x.shape} but the robot has "
                f"{size_name}={n}; expected shape ({n},) or ({want}, {n})"
            )
        return rows

    def __repr__(self) -> str:
        """Show the name and sizes."""
        return f"Robot(name={self.name!r}, nq={self.nq}, nv={self.nv})"


def _actuated_mask(model, unactuated) -> np.ndarray:
    """Return (nv,) bool: False on the velocities of the joints named.

    Raises:
        ModelError: If a name is not a joint of the model.
    """
    mask = np.ones(model.nv, dtype=bool)
    for name in unactuated:
        if not model.existJointName(name):
            raise ModelError(
                f"unactuated names {name!r}, which is not a joint of the model"
            )
        joint = model.joints[model.getJointId(name)]
        mask[joint.idx_v : joint.idx_v + joint.nv] = False
    mask.flags.writeable = False
    return mask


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
