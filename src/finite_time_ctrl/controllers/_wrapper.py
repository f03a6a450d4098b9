"""The base of controller wrappers: a Controller around another one."""

from __future__ import annotations

import numbers

from ..exceptions import SettingError
from .base import Controller


class ControllerWrapper(Controller):
    """A controller that changes what another one sees or commands.

    Real conditions (sensing, delay, actuator limits) wrap any controller
    and compose with each other, without a change to the loop: the wrapper
    is a :class:`Controller` whose state is the pair ``(inner state, own
    state)``, carried by the loop through :meth:`init_state` and
    :meth:`update_state` like any law's (random generators included, so a
    seeded rollout is reproducible). ``torques`` never changes the state:
    what it needs of step k (a noise sample, a past torque) was put there
    at step k - 1.

    Args:
        inner: The wrapped controller.
    """

    def __init__(self, inner: Controller):
        """Keep the wrapped controller and its robot."""
        if not isinstance(inner, Controller):
            raise TypeError(
                f"a wrapper wraps a finite_time_ctrl Controller; got "
                f"{type(inner).__name__}"
            )
        super().__init__(inner.robot)
        self.inner = inner

    def __init_subclass__(cls, **kwargs):
        """Keep the wrapped controller's label for every wrapper class."""
        super().__init_subclass__(**kwargs)
        cls.label = ControllerWrapper.__dict__["label"]

    @property
    def label(self) -> str:
        """The wrapped controller's label (names tables and files)."""
        return self.inner.label

    def __repr__(self) -> str:
        """Show the wrapper's settings and the wrapped controller."""
        parts = [f"{k}={v!r}" for k, v in self._settings().items()]
        return f"{type(self).__name__}({self.inner!r}, {', '.join(parts)})"

    def _settings(self) -> dict:
        return {}


def period(dt, where: str) -> float:
    """Return a control period [s], finite and > 0.

    Raises:
        SettingError: Naming ``where`` otherwise.
    """
    if isinstance(dt, bool) or not isinstance(dt, numbers.Real):
        raise SettingError(f"{where}: dt must be a number > 0; got {dt!r}")
    dt = float(dt)
    if not (0.0 < dt < float("inf")):
        raise SettingError(f"{where}: dt must be finite and > 0; got {dt!r}")
    return dt


def check_period(dt, expected: float, where: str) -> None:
    """Refuse a loop period other than the one the wrapper was built for."""
    if abs(dt - expected) > 1e-12 * expected:
        raise SettingError(
            f"{where} was built for dt={expected:g} s but the loop runs at "
            f"dt={dt:g} s; build it with dt={dt:g}"
        )
