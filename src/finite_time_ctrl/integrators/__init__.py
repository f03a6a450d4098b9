"""Fixed-step integrators of the plant, chosen by name or passed in.

Like ``scipy.integrate.solve_ivp``'s ``method``: ``"rk4"`` (the default),
``"midpoint"``, ``"euler"``, or any :class:`Integrator` instance. Each
declares its :attr:`~Integrator.order`, which a test fits.
"""

from __future__ import annotations

from ..exceptions import SettingError
from .base import Integrator
from .euler import SemiImplicitEuler
from .midpoint import Midpoint
from .rk4 import RK4

_BY_NAME = {cls.name: cls for cls in (RK4, Midpoint, SemiImplicitEuler)}


def get(method) -> Integrator:
    """Return the integrator named ``method``, or ``method`` itself.

    Args:
        method: ``"rk4"``, ``"midpoint"``, ``"euler"`` or an
            :class:`Integrator`.

    Raises:
        SettingError: If the name is unknown or the object is not an
            :class:`Integrator`.
    """
    if isinstance(method, Integrator):
        return method
    if isinstance(method, str) and method.lower() in _BY_NAME:
        return _BY_NAME[method.lower()]()
    raise SettingError(
        f"integrator must be one of {', '.join(map(repr, _BY_NAME))} or an "
        f"Integrator instance; got {method!r}"
    )


__all__ = ["Integrator", "Midpoint", "RK4", "SemiImplicitEuler", "get"]
