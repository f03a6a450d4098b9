r"""What every stage of the loop shares: a robot, parameters, explicit state.

The loop a robot runs is a pipeline of stages on one clock (see
``docs/simulation.md``)::

    reference -> sensor -> estimator -> law -> actuator -> plant
                                                  disturbance ^

Each stage kind is a public abstract class in its own package
(:mod:`~finite_time_ctrl.sensors`, :mod:`~finite_time_ctrl.estimators`,
:mod:`~finite_time_ctrl.controllers` for the laws,
:mod:`~finite_time_ctrl.actuators`, :mod:`~finite_time_ctrl.disturbances`);
:class:`Stage` is what they share. The idea is Drake's systems framework
(``systems/framework/leaf_system.h``): a system declares its ports and
keeps its state in a context the simulator carries, and time reaches it
from the simulator. Here, without the diagram machinery:

1. A stage is an immutable description built on a
   :class:`~finite_time_ctrl.Robot` (whose joints it reads: sizes, names,
   the configuration manifold), validated in ``__init__``. Once built its
   attributes cannot change; one stage can be shared by the members of a
   batch, pickled to another process and reused.
2. Its state is explicit and batched: :meth:`init_state` returns the state
   of ``n`` rollouts at their start, and the kind's step method takes the
   state and returns the new one beside its output; it never changes the
   stage or the state it is given. Random generators live in that state,
   so a seeded rollout is reproducible.
3. The loop passes the time :math:`t_k = kT` and the period :math:`T`
   (keywords ``t`` and ``dt``) to every step. No stage takes the period in
   its constructor; one whose constants depend on :math:`T` derives them
   from the ``dt`` it is run at.
4. :attr:`parameter_names` lists the parameters (attributes) that ``repr``
   and :meth:`describe` show. :attr:`engine_name` names the stage's C++
   twin in the compiled engine (:mod:`finite_time_ctrl.engine`), whose
   table lists the attributes it reads, by name; the class itself must
   declare it, so a subclass that may change the stage runs on NumPy.
5. A class that sets :attr:`cli_name` is registered under its kind
   (:mod:`~finite_time_ctrl.registry`) when it is defined, and offered by
   name by the command line, study specs and ``ftc compare`` scenarios.
"""

from __future__ import annotations

import abc
import numbers
from typing import Any, ClassVar

import numpy as np

from .robot import Robot


class Frozen(abc.ABCMeta):
    """Make an object read-only once its ``__init__`` has returned."""

    def __call__(cls, *args, **kwargs):
        """Build the object, then freeze it."""
        obj = super().__call__(*args, **kwargs)
        object.__setattr__(obj, "_frozen", True)
        return obj


class Immutable(metaclass=Frozen):
    """Attributes are set in ``__init__`` and never changed afterwards."""

    def __setattr__(self, name, value):
        """Refuse to change the object after construction."""
        if self.__dict__.get("_frozen", False):
            raise AttributeError(
                f"{type(self).__name__} is immutable: {name} was fixed at "
                f"construction; build a new {type(self).__name__} instead"
            )
        super().__setattr__(name, value)

    def __delattr__(self, name):
        """Refuse to delete an attribute."""
        raise AttributeError(f"{type(self).__name__} is immutable")

    def _keep(self, name, value):
        """Cache a value derived from the fixed attributes (a repr, a table).

        The object stays what it was; only work is saved.
        """
        object.__setattr__(self, name, value)
        return value


class Stage(Immutable):
    """A stage of the loop (see the module docstring for the contract).

    A sensor, an estimator, a law, an actuator or a disturbance.

    Args:
        robot: The robot whose joints the stage acts on.

    Raises:
        TypeError: If ``robot`` is not a :class:`~finite_time_ctrl.Robot`.
    """

    #: The stage kind: "sensor", "estimator", "law", "actuator" or
    #: "disturbance" (also the name of its registry).
    stage_kind: ClassVar[str] = ""
    #: Name under which the command line and specs offer the class.
    cli_name: ClassVar[str | None] = None
    #: The parameters ``repr`` and :meth:`describe` show, by attribute.
    parameter_names: ClassVar[tuple[str, ...]] = ()
    #: True for a stage that passes its input through unchanged (the
    #: default sensor and estimator): the loop then skips it.
    is_identity: ClassVar[bool] = False
    #: The name of the stage's C++ twin in the engine, or None.
    engine_name: ClassVar[str | None] = None

    def __init_subclass__(cls, **kwargs):
        """Register a class that declares a ``cli_name`` under its kind."""
        super().__init_subclass__(**kwargs)
        if cls.__dict__.get("cli_name"):
            from . import registry

            registry.of(cls.stage_kind).add(cls.cli_name, cls)

    def __init__(self, robot: Robot):
        """Keep the robot (see the class docstring)."""
        if not isinstance(robot, Robot):
            raise TypeError(
                f"{type(self).__name__} is built on a finite_time_ctrl.Robot; "
                f"got {type(robot).__name__} (use finite_time_ctrl.load_robot)"
            )
        self.robot = robot

    def check_period(self, dt: float) -> None:
        """Refuse a control period the stage cannot run at (none here).

        The loop calls it once, before the first instant.

        Args:
            dt: The control period [s].

        Raises:
            SettingError: If the stage cannot run at ``dt``.
        """

    def init_state(self, n: int):
        """Return the state of ``n`` rollouts at their start (None here).

        Args:
            n: Number of batch members N.
        """
        return None

    @property
    def parameters(self) -> dict[str, Any]:
        """The parameters, by name (read-only arrays are not copied)."""
        return {name: getattr(self, name) for name in self.parameter_names}

    def describe(self) -> dict:
        """Return what the stage is, as JSON-ready data.

        ``{"kind": ..., "class": ..., "parameters": {...}}``; the
        provenance of a Rollout and of ``metrics.json``.
        """
        return {
            "kind": self.stage_kind,
            "class": _qualified(type(self)),
            "parameters": {k: plain(v) for k, v in self.parameters.items()},
        }

    def __repr__(self) -> str:
        """Show the robot and the parameters (made once: they are fixed)."""
        text = self.__dict__.get("_repr")
        if text is None:
            parts = [f"robot={self.robot.name!r}"]
            for key, val in self.parameters.items():
                if isinstance(val, np.ndarray):
                    val = np.array2string(val, separator=", ")
                else:
                    val = repr(val)
                parts.append(f"{key}={val}")
            text = f"{type(self).__name__}({', '.join(parts)})"
            if self.__dict__.get("_frozen"):
                self._keep("_repr", text)
        return text


def plain(value):
    """Return a parameter as JSON-ready data (lists, floats, dicts)."""
    if isinstance(value, Stage):
        return value.describe()
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, (tuple, list)):
        return [plain(v) for v in value]
    if isinstance(value, dict):
        return {str(k): plain(v) for k, v in value.items()}
    if value is None or isinstance(value, (str, bool, numbers.Number)):
        return value
    return repr(value)


def _qualified(cls) -> str:
    module = cls.__module__
    public = module.split(".")
    # finite_time_ctrl.sensors.noise.Noise is known as ...sensors.Noise.
    if public[0] == "finite_time_ctrl" and len(public) > 2:
        module = ".".join(public[:2])
    return f"{module}.{cls.__qualname__}"


__all__ = ["Frozen", "Immutable", "Stage", "plain"]
