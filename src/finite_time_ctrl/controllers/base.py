"""The contract every controller fulfils, and the computed-torque base."""

from __future__ import annotations

import abc
import copy
from typing import Any, ClassVar

import numpy as np

from ..engine import _plan
from ..exceptions import ModelError
from ..robot import Robot
from . import registry


class _FrozenAfterInit(abc.ABCMeta):
    """Make a controller read-only once its ``__init__`` has returned."""

    def __call__(cls, *args, **kwargs):
        obj = super().__call__(*args, **kwargs)
        object.__setattr__(obj, "_frozen", True)
        return obj


class Controller(metaclass=_FrozenAfterInit):
    r"""Model-based joint torque controller on a nominal robot.

    A controller is an immutable description: its gains are fixed at
    construction, and one controller can be shared by the members of a
    batch, pickled to another process and reused across rollouts.
    Implementers follow these rules:

    1. ``__init__`` takes the nominal :class:`~finite_time_ctrl.Robot` first
       and validates every gain there, raising
       :class:`~finite_time_ctrl.exceptions.GainError` that names the gain,
       the valid set and the value received. Once it returns, setting an
       attribute raises ``AttributeError``. The plant a controller drives
       is separate; the two may differ.
    2. :meth:`torques` is the law, written once on batches: it reads the
       states ``q`` (N, nq), ``v`` (N, nv) and the references ``q_d``
       (N, nq), ``v_d``, ``a_d`` (N, nv), float arrays, and returns the
       torques (N, nv) without checking its inputs (it is the loop's hot
       path). :meth:`torque` is the checked N = 1 view of it.
    3. Tracking errors follow Eq. (5): ``e = q - q_d`` (Pinocchio's
       ``difference(q_d, q)`` for joints whose configuration is not a plain
       coordinate), ``de = v - v_d``: :meth:`errors`.
    4. A law with internal state (integral action) creates it per rollout
       in :meth:`init_state` and advances it in :meth:`update_state`; the
       loop carries it and passes it to :meth:`torques`. Neither method
       changes the controller or the state it is given. Stateless laws
       keep the defaults (no state).
    5. :attr:`homogeneity_degree`, :attr:`homogeneity_weights` and
       :attr:`finite_time` declare the theory of the nominal error dynamics
       (model exact, continuous time). ``homogeneity_degree`` is ``None``
       where the dynamics is not homogeneous; the tests check each
       declaration against the closed loop built from :meth:`torque`.
    6. :attr:`gain_names` lists the gains (attributes) ``repr`` shows. A
       law computed from those attributes alone, by broadcasting, lets a
       batch with one controller per member stack their gains into one
       call (:meth:`stack`).
    7. To be offered by ``ftc track --controller NAME``, a class sets
       :attr:`cli_name`, :attr:`default_gains` and :attr:`gain_help`; it
       is registered when it is defined.
    8. A model-based law computes a torque on every joint, so the base
       refuses a robot with joints that have no actuator
       (:attr:`Robot.unactuated`, from a URDF's ``<transmission>``
       elements): the plant would not apply that torque. A law written
       for such a robot sets :attr:`handles_unactuated`.
    """

    #: Homogeneity degree k of the nominal error dynamics, or None.
    homogeneity_degree: float | None = None
    #: Weights (r_position, r_velocity) of that homogeneity, or None.
    homogeneity_weights: tuple[float, float] | None = None
    #: Whether the nominal error dynamics converges in finite time.
    finite_time: bool = False
    #: The gains shown by ``repr`` and stacked by :meth:`stack`.
    gain_names: ClassVar[tuple[str, ...]] = ()
    #: Name in ``ftc track --controller``; None: not offered there.
    cli_name: ClassVar[str | None] = None
    #: Name in tables and file names (the paper's, e.g. ``"CFPD+"``).
    label: ClassVar[str | None] = None
    #: Default gains of ``ftc track`` (acceleration units for laws that
    #: act through M(q)).
    default_gains: ClassVar[dict[str, Any]] = {}
    #: One line of help on those defaults, shown by ``ftc track --help``.
    gain_help: ClassVar[str] = ""
    #: Whether the law is meant for a robot with joints that have no
    #: actuator (rule 8); False: such a robot is refused.
    handles_unactuated: ClassVar[bool] = False

    def __init_subclass__(cls, **kwargs):
        """Register a subclass that declares a ``cli_name``."""
        super().__init_subclass__(**kwargs)
        if "label" not in cls.__dict__:
            cls.label = cls.__name__
        if cls.__dict__.get("cli_name"):
            registry.register(cls)

    def __init__(self, robot: Robot):
        """Keep the nominal robot.

        Args:
            robot: The controller's model of the robot.

        Raises:
            TypeError: If ``robot`` is not a :class:`Robot`.
            ModelError: If it has joints without an actuator and the law
                does not declare :attr:`handles_unactuated` (rule 8).
        """
        if not isinstance(robot, Robot):
            raise TypeError(
                f"controllers are built on a finite_time_ctrl.Robot; got "
                f"{type(robot).__name__} (use finite_time_ctrl.load_robot)"
            )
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
        self.robot = robot

    def __setattr__(self, name, value):
        """Refuse to change a controller after construction."""
        if self.__dict__.get("_frozen", False):
            raise AttributeError(
                f"{type(self).__name__} is immutable: {name} was fixed at "
                f"construction; build a new controller with the gains you "
                f"want"
            )
        super().__setattr__(name, value)

    def __delattr__(self, name):
        """Refuse to delete an attribute of a controller."""
        raise AttributeError(f"{type(self).__name__} is immutable")

    # ------------------------------------------------------------------
    @abc.abstractmethod
    def torques(self, q, v, q_d, v_d, a_d, state=None) -> np.ndarray:
        """Return the joint torques of a batch, shape (N, nv), [N m].

        Args:
            q: Measured configurations, shape (N, nq).
            v: Measured velocities, shape (N, nv) [rad/s or m/s].
            q_d: Desired configurations, shape (N, nq).
            v_d: Desired velocities, shape (N, nv).
            a_d: Desired accelerations, shape (N, nv).
            state: The law's state from :meth:`init_state` (or
                :meth:`update_state`); ignored by stateless laws.
        """

    def init_state(self, n: int):
        """Return the state of ``n`` rollouts at their start (None here).

        Args:
            n: Number of batch members N.
        """
        return None

    def update_state(self, state, dt, q, v, q_d, v_d, a_d):
        """Return the state one control period later (unchanged here).

        Args:
            state: The state at ``t_k``.
            dt: The control period [s].
            q: Configurations at ``t_k``, shape (N, nq).
            v: Velocities at ``t_k``, shape (N, nv).
            q_d: Desired configurations at ``t_k``, shape (N, nq).
            v_d: Desired velocities at ``t_k``, shape (N, nv).
            a_d: Desired accelerations at ``t_k``, shape (N, nv).
        """
        return state

    def torque(self, q, v, q_d, v_d, a_d, state=None) -> np.ndarray:
        """Return the joint torque for one state, shape (nv,), [N m].

        The N = 1 view of :meth:`torques`, with the inputs checked. For
        the built-in laws it is one call of the compiled engine's twin of
        the law (:mod:`finite_time_ctrl.engine`) when the inputs are
        float64 vectors of the robot's sizes.

        Args:
            q: Measured configuration, shape (nq,).
            v: Measured velocity, shape (nv,) [rad/s or m/s].
            q_d: Desired configuration, shape (nq,).
            v_d: Desired velocity, shape (nv,).
            a_d: Desired acceleration, shape (nv,).
            state: The law's state for one rollout; its initial state
                (:meth:`init_state` of 1) if omitted.

        Raises:
            ShapeError: If an input does not have the robot's size.
        """
        r = self.robot
        fast = self.__dict__.get("_engine")
        if fast is None or fast[0] is not r._engine_dynamics:
            fast = self._engine_torque()
        if fast[1] is not None:
            out = np.empty(r.nv)
            # False: an input is not a float64 vector of the robot's size;
            # the checked path below converts it or says what is wrong.
            if fast[1](q, v, q_d, v_d, a_d, state, out):
                return out
        if state is None:
            state = self.init_state(1)
        return self.torques(
            r._q(q)[None],
            r._v(v, "v")[None],
            r._vector(q_d, r.nq, "q_d", "nq")[None],
            r._v(v_d, "v_d")[None],
            r._v(a_d, "a_d")[None],
            state,
        )[0]

    def _engine_torque(self):
        """Build (and keep) the engine's twin of this law for one state."""
        found = _plan.single_state_law(self)
        fast = (None, None) if found is None else found
        if fast[0] is None:
            fast = (self.robot._engine_dynamics, None)
        object.__setattr__(self, "_engine", fast)
        return fast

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
        """Return the default gains of ``ftc track`` for a robot at ``q``.

        Laws that act through M(q) use :attr:`default_gains` as they are;
        a torque-level law scales them (see :class:`CFPDPlus`).
        """
        return dict(cls.default_gains)

    @classmethod
    def stack(cls, controllers):
        """Return one controller computing every member's law at once.

        The controllers are of this class on one robot; their gains are
        stacked along a leading member axis (a scalar gain becomes shape
        (N, 1), a vector (N, nv)), so that :meth:`torques` broadcasts each
        member's gains against its row.

        Returns:
            The stacked controller, or ``None`` if the class declares no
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

    def __repr__(self) -> str:
        """Show the robot and the gains (made once: they cannot change)."""
        text = self.__dict__.get("_repr")
        if text is None:
            text = self._describe()
            if self.__dict__.get("_frozen"):  # not during __init__
                object.__setattr__(self, "_repr", text)
        return text

    def _describe(self) -> str:
        parts = [f"robot={self.robot.name!r}"]
        for key, val in self.gains.items():
            if isinstance(val, np.ndarray):
                val = np.array2string(val, separator=", ")
            parts.append(f"{key}={val}")
        return f"{type(self).__name__}({', '.join(parts)})"


class InverseDynamicsController(Controller):
    r"""A computed-torque law: a commanded acceleration through RNEA.

    .. math:: \tau = M(q)\,u(e, \dot e, \ddot q_d) + C(q, \dot q)\dot q
              + D\dot q + g(q)

    computed as one RNEA call per member, ``rnea(q, v, u) + D v`` (batched
    by ``rneaInParallel``). A subclass overrides one method,
    :meth:`acceleration`, and inherits the errors of Eq. (5) and the
    batched inverse dynamics. With an exact model the closed loop is
    :math:`\ddot e = u - \ddot q_d`, decoupled per joint.
    """

    def torques(self, q, v, q_d, v_d, a_d, state=None) -> np.ndarray:
        """Return ``rnea(q, v, acceleration(e, de, a_d)) + D v``, (N, nv)."""
        e, de = self.errors(q, v, q_d, v_d)
        return self.robot._inverse_dynamics(
            q, v, self.acceleration(e, de, a_d)
        )

    @abc.abstractmethod
    def acceleration(self, e, de, a_d) -> np.ndarray:
        """Return the commanded acceleration u, shape (..., nv) [rad/s^2].

        Args:
            e: Position error of Eq. (5), shape (..., nv).
            de: Velocity error, shape (..., nv).
            a_d: Desired acceleration, shape (..., nv).
        """
