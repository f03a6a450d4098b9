"""The contract every control law fulfils, and the computed-torque base."""

from __future__ import annotations

import abc
import copy
import inspect
from typing import Any, ClassVar

import numpy as np

from ..engine import single_state
from ..exceptions import ModelError, SettingError
from ..robot import Robot
from ..stage import Stage


class Controller(Stage):
    r"""A control law: the torque from an estimated state and a reference.

    The law stage of the loop (:mod:`finite_time_ctrl.stage`): built on its
    nominal robot, immutable, shared by the members of a batch, pickled to
    another process and reused across rollouts. Implementers follow these
    rules:

    1. ``__init__`` takes the nominal :class:`~finite_time_ctrl.Robot` first
       and validates every gain there (the gain helpers of
       :mod:`finite_time_ctrl.gains`), raising
       :class:`~finite_time_ctrl.exceptions.GainError` that names the gain,
       the valid set and the value received. Once it returns, setting an
       attribute raises ``AttributeError``. The plant a law drives is
       separate; the two may differ.
    2. :meth:`batch_torques` is the law, written once on batches: it reads
       the estimated states ``q`` (N, nq), ``v`` (N, nv) and the references
       ``q_d`` (N, nq), ``v_d``, ``a_d`` (N, nv), float arrays, and returns
       the torques (N, nv) without checking its inputs (it is the loop's
       hot path). :meth:`torque` is the checked N = 1 view of it.
    3. Tracking errors follow Eq. (5): ``e = q - q_d`` (Pinocchio's
       ``difference(q_d, q)`` for joints whose configuration is not a plain
       coordinate), ``de = v - v_d``: :meth:`errors`.
    4. The loop passes the time ``t`` [s] and the control period ``dt``
       [s] as keywords. A law whose discretization depends on the period
       (sampled-data laws) reads ``dt`` there, never from its constructor,
       and raises :class:`~finite_time_ctrl.exceptions.SettingError` if it
       is None.
    5. An estimator that estimates a lumped acceleration disturbance
       passes it as ``w`` (N, nv) [rad/s^2]: the plant moves as
       :math:`\ddot q = u + w` for the commanded acceleration u. A law that
       can compensate it sets :attr:`compensates_disturbance`; the others
       never receive one.
    6. A law with internal state (integral action, a history) creates it
       per rollout in :meth:`init_state` and advances it in
       :meth:`update_state`; the loop carries it and passes it to
       :meth:`batch_torques`. Neither method changes the law or the state
       it is given. Stateless laws keep the defaults (no state).
    7. :attr:`homogeneity_degree`, :attr:`homogeneity_weights` and
       :attr:`finite_time` declare the theory of the nominal error dynamics
       (model exact, continuous time). ``homogeneity_degree`` is ``None``
       where the dynamics is not homogeneous; the tests check each
       declaration against the closed loop built from :meth:`torque`.
    8. :attr:`gain_names` lists the gains (attributes) ``repr`` shows. A
       law computed from those attributes alone, by broadcasting, lets a
       batch with one law per member stack their gains into one call
       (:meth:`stack`).
    9. To be offered by name (``ftc track --controller NAME``, ``ftc
       compare``, study specs), a class sets :attr:`cli_name`,
       :attr:`default_gains` and :attr:`gain_help` (and, for figures,
       :attr:`gain_units`); it is registered when it is defined. A law
       of another package registers through an entry point of the group
       ``finite_time_ctrl.controllers``
       (:mod:`finite_time_ctrl.registry`).
    10. A law that runs with an estimator of its own (an observer whose
        exponents it is tuned with) returns it from
        :meth:`default_estimator`; the loop runs it when no estimator is
        given (:class:`~finite_time_ctrl.Pipeline`).
    11. :attr:`engine_name` names the law's C++ twin in the compiled engine
        (:mod:`finite_time_ctrl.engine`); the class itself must declare it,
        so a subclass that may change the law runs on NumPy. The engine
        reads the gains by the names its own table lists.
    12. A model-based law computes a torque on every joint, so the base
        refuses a robot with joints that have no actuator
        (:attr:`Robot.unactuated`, from a URDF's ``<transmission>``
        elements): the plant would not apply that torque. A law written
        for such a robot sets :attr:`handles_unactuated`.
    """

    stage_kind = "law"
    #: Homogeneity degree k of the nominal error dynamics, or None.
    homogeneity_degree: float | None = None
    #: Weights (r_position, r_velocity) of that homogeneity, or None.
    homogeneity_weights: tuple[float, float] | None = None
    #: Whether the nominal error dynamics converges in finite time.
    finite_time: bool = False
    #: Whether :meth:`batch_torques` compensates an estimated disturbance.
    compensates_disturbance: ClassVar[bool] = False
    #: The gains shown by ``repr`` and stacked by :meth:`stack`.
    gain_names: ClassVar[tuple[str, ...]] = ()
    #: Name in tables and file names (the paper's, e.g. ``"CFPD+"``).
    label: ClassVar[str | None] = None
    #: Default gains offered by name (acceleration units for laws that act
    #: through M(q)).
    default_gains: ClassVar[dict[str, Any]] = {}
    #: One line of help on those defaults, shown by ``ftc track --help``.
    gain_help: ClassVar[str] = ""
    #: The unit of each gain whose unit does not depend on the robot, for
    #: figures' axes (radians count as dimensionless); a gain left out is
    #: drawn without a unit.
    gain_units: ClassVar[dict[str, str]] = {}
    #: Whether the law is meant for a robot with joints that have no
    #: actuator (rule 12); False: such a robot is refused.
    handles_unactuated: ClassVar[bool] = False
    #: The name of the law's C++ twin in the engine, or None.
    engine_name: ClassVar[str | None] = None
    #: What the law drives to the reference: ``"joints"`` (the joint
    #: reference itself) or ``"frame"`` (a frame's pose along it, a
    #: task-space law); joint-space comparisons take the first kind.
    tracks: ClassVar[str] = "joints"

    def __init_subclass__(cls, **kwargs):
        """Label the class; refuse the signatures of releases before 0.2."""
        _refuse_old_signatures(cls)
        super().__init_subclass__(**kwargs)
        if "label" not in cls.__dict__:
            cls.label = cls.__name__
        if "gain_names" in cls.__dict__ and (
            "parameter_names" not in cls.__dict__
        ):
            cls.parameter_names = cls.gain_names

    def __init__(self, robot: Robot):
        """Keep the nominal robot.

        Args:
            robot: The law's model of the robot.

        Raises:
            TypeError: If ``robot`` is not a :class:`Robot`.
            ModelError: If it has joints without an actuator and the law
                does not declare :attr:`handles_unactuated` (rule 12).
        """
        super().__init__(robot)
        if robot.unactuated and not self.handles_unactuated:
            names = ", ".join(repr(n) for n in robot.unactuated)
            locks = " ".join(f"--lock {n}" for n in robot.unactuated)
            raise ModelError(
                f"{type(self).__name__} computes a torque on every joint, "
                f"but joints {names} of {robot.name!r} have no actuator "
                f"(the URDF's <transmission> elements leave them out), so "
                f"the plant would not apply it: lock them (locked_joints="
                f"{list(robot.unactuated)!r}; ftc: {locks}), or, if the "
                f"file's transmissions are incomplete, load the robot with "
                f"actuation='all' (ftc: --actuation all)"
            )

    def default_estimator(self):
        """Return the estimator the law runs with when none is given.

        None (here): the loop's default, the measurement itself
        (:class:`~finite_time_ctrl.estimators.IdentityEstimator`). A law
        that brings an observer returns it, the same object on every call.
        """
        return None

    # ------------------------------------------------------------------
    @abc.abstractmethod
    def batch_torques(
        self, q, v, q_d, v_d, a_d, state=None, *, t=0.0, dt=None, w=None
    ) -> np.ndarray:
        """Return the joint torques of a batch, shape (N, nv), [N m].

        Args:
            q: Estimated configurations, shape (N, nq).
            v: Estimated velocities, shape (N, nv) [rad/s or m/s].
            q_d: Desired configurations, shape (N, nq).
            v_d: Desired velocities, shape (N, nv).
            a_d: Desired accelerations, shape (N, nv).
            state: The law's state from :meth:`init_state` (or
                :meth:`update_state`); ignored by stateless laws.
            t: The time of the control instant [s].
            dt: The control period [s], or None outside a loop.
            w: The estimated lumped acceleration disturbance (N, nv)
                [rad/s^2], or None (only for a law that sets
                :attr:`compensates_disturbance`).
        """

    def update_state(self, state, q, v, q_d, v_d, a_d, *, t=0.0, dt=None):
        """Return the state one control period later (unchanged here).

        Args:
            state: The state at ``t_k``.
            q: Estimated configurations at ``t_k``, shape (N, nq).
            v: Estimated velocities at ``t_k``, shape (N, nv).
            q_d: Desired configurations at ``t_k``, shape (N, nq).
            v_d: Desired velocities at ``t_k``, shape (N, nv).
            a_d: Desired accelerations at ``t_k``, shape (N, nv).
            t: The time ``t_k`` [s].
            dt: The control period [s].
        """
        return state

    def torque(
        self, q, v, q_d, v_d, a_d, state=None, *, t=0.0, dt=None, w=None
    ) -> np.ndarray:
        """Return the joint torque for one state, shape (nv,), [N m].

        The N = 1 view of :meth:`batch_torques`, with the inputs checked.
        For the built-in laws it is one call of the compiled engine's twin
        of the law (:mod:`finite_time_ctrl.engine`) when the inputs are
        float64 vectors of the robot's sizes.

        Args:
            q: Estimated configuration, shape (nq,).
            v: Estimated velocity, shape (nv,) [rad/s or m/s].
            q_d: Desired configuration, shape (nq,).
            v_d: Desired velocity, shape (nv,).
            a_d: Desired acceleration, shape (nv,).
            state: The law's state for one rollout; its initial state
                (:meth:`init_state` of 1) if omitted.
            t: The time [s].
            dt: The control period [s] (required by sampled-data laws).
            w: Estimated acceleration disturbance, shape (nv,), or None.

        Raises:
            ShapeError: If an input does not have the robot's size.
            SettingError: If ``w`` is given to a law that does not
                compensate a disturbance, or a sampled-data law gets no
                ``dt``.
        """
        r = self.robot
        if w is None:
            fast = self.__dict__.get("_engine")
            if fast is None or fast[0] != r.revision:
                fast = self._keep("_engine", single_state(self))
            if fast[1] is not None:
                out = np.empty(r.nv)
                # False: an input is not a float64 vector of the robot's
                # size; the checked path below converts it or says what is
                # wrong.
                if fast[1](q, v, q_d, v_d, a_d, state, out):
                    return out
        elif not self.compensates_disturbance:
            raise SettingError(
                f"{type(self).__name__} does not compensate an estimated "
                f"disturbance; give w=None"
            )
        else:
            w = r.velocity_vector(w, "w")[None]
        if state is None:
            state = self.init_state(1)
        return self.batch_torques(
            r.configuration_vector(q, "q")[None],
            r.velocity_vector(v, "v")[None],
            r.configuration_vector(q_d, "q_d")[None],
            r.velocity_vector(v_d, "v_d")[None],
            r.velocity_vector(a_d, "a_d")[None],
            state,
            t=t,
            dt=dt,
            w=w,
        )[0]

    def __getstate__(self):
        """Pickle the description, not the engine's handle on it."""
        state = self.__dict__.copy()
        state.pop("_engine", None)
        return state

    def errors(self, q, v, q_d, v_d):
        """Return (e, de) of Eq. (5), each of shape (..., nv).

        ``e = q - q_d`` where nq = nv; Pinocchio's ``difference(q_d, q)``
        on the joints' Lie groups otherwise (continuous joints store
        cos/sin).
        """
        if self.robot.is_euclidean:
            return q - q_d, v - v_d
        return self.robot.difference(q_d, q), v - v_d

    @property
    def gains(self) -> dict[str, Any]:
        """The gains, by name (copies are not made: they are read-only)."""
        return {name: getattr(self, name) for name in self.gain_names}

    @classmethod
    def default_gains_for(cls, robot: Robot, q) -> dict[str, Any]:
        """Return the default gains offered by name for a robot at ``q``.

        Laws that act through M(q) use :attr:`default_gains` as they are;
        a torque-level law scales them (see :class:`CFPDPlus`).
        """
        return dict(cls.default_gains)

    @classmethod
    def stack(cls, controllers):
        """Return one law computing every member's torques at once.

        The laws are of this class on one robot; their gains are stacked
        along a leading member axis (a scalar gain becomes shape (N, 1), a
        vector (N, nv)), so that :meth:`batch_torques` broadcasts each
        member's gains against its row.

        Returns:
            The stacked law, or ``None`` if the class declares no
            :attr:`gain_names` (its law may read other attributes).
        """
        first = controllers[0]
        if not cls.gain_names:
            return None
        stacked = copy.copy(first)
        stacked.__dict__.pop("_engine", None)  # the first member's gains
        stacked.__dict__.pop("_repr", None)
        for name in cls.gain_names:
            values = [np.asarray(getattr(c, name)) for c in controllers]
            if all(np.array_equal(values[0], x) for x in values[1:]):
                continue
            arr = np.stack(values)
            if arr.ndim == 1:
                arr = arr[:, None]
            arr.flags.writeable = False
            object.__setattr__(stacked, name, arr)
        return stacked


def _refuse_old_signatures(cls):
    """Say how to port a law written for the API before 0.2.

    ``torques`` was renamed :meth:`Controller.batch_torques` (with the
    keywords ``t``, ``dt``, ``w``), and ``update_state(state, dt, q, ...)``
    became ``update_state(state, q, ..., *, t, dt)``: a law silently
    called with the old arguments would compute garbage.
    """
    if "torques" in cls.__dict__:
        raise TypeError(
            f"{cls.__qualname__} defines torques(q, v, q_d, v_d, a_d, "
            f"state): since finite_time_ctrl 0.2 the batched law is "
            f"batch_torques(q, v, q_d, v_d, a_d, state=None, *, t=0.0, "
            f"dt=None, w=None); rename it (CHANGELOG)"
        )
    update = cls.__dict__.get("update_state")
    if update is not None:
        params = list(inspect.signature(update).parameters)
        if len(params) > 2 and params[2] == "dt":
            raise TypeError(
                f"{cls.__qualname__}.update_state takes (state, dt, q, ...): "
                f"since finite_time_ctrl 0.2 it is update_state(state, q, v, "
                f"q_d, v_d, a_d, *, t=0.0, dt=None) (CHANGELOG)"
            )


class InverseDynamicsController(Controller):
    r"""A computed-torque law: a commanded acceleration through RNEA.

    .. math:: \tau = M(q)\,u(e, \dot e, \ddot q_d) + C(q, \dot q)\dot q
              + D\dot q + g(q)

    computed as one RNEA call per member, ``rnea(q, v, u) + D v`` (batched
    by ``rneaInParallel``). A subclass overrides one method,
    :meth:`acceleration`, and inherits the errors of Eq. (5) and the
    batched inverse dynamics. With an exact model the closed loop is
    :math:`\ddot e = u - \ddot q_d`, decoupled per joint. An estimated
    lumped disturbance :math:`w` (:math:`\ddot q = u + w` on the plant) is
    cancelled: :math:`u - w` is commanded.
    """

    compensates_disturbance = True

    def batch_torques(
        self, q, v, q_d, v_d, a_d, state=None, *, t=0.0, dt=None, w=None
    ) -> np.ndarray:
        """Return ``rnea(q, v, u - w) + D v``, (N, nv), u the acceleration.

        ``u = acceleration(e, de, a_d)``; an estimated disturbance ``w``
        (if any) is cancelled by the commanded acceleration.
        """
        e, de = self.errors(q, v, q_d, v_d)
        u = self.acceleration(e, de, a_d)
        if w is not None:
            u = u - w
        return self.robot.inverse_dynamics(q, v, u)

    @abc.abstractmethod
    def acceleration(self, e, de, a_d) -> np.ndarray:
        """Return the commanded acceleration u, shape (..., nv) [rad/s^2].

        Args:
            e: Position error of Eq. (5), shape (..., nv).
            de: Velocity error, shape (..., nv).
            a_d: Desired acceleration, shape (..., nv).
        """
