"""The controllers known by name: what ``ftc track --controller`` offers.

A controller class joins the registry by declaring ``cli_name``: every
subclass of :class:`~finite_time_ctrl.Controller` that sets it is added
when the class is defined, with its ``default_gains`` and ``gain_help``.
``ftc track``, ``ftc paper`` and the docs read this one table.
"""

from __future__ import annotations

_REGISTRY: dict[str, type] = {}


def register(cls: type) -> type:
    """Add a controller class under its ``cli_name``; return the class.

    A class defined again under the same module and name (a re-imported
    module, a test run twice) replaces the earlier one.

    Raises:
        ValueError: If another controller already has that name.
    """
    name = cls.cli_name
    known = _REGISTRY.get(name)
    if known is not None and (known.__module__, known.__qualname__) != (
        cls.__module__,
        cls.__qualname__,
    ):
        raise ValueError(
            f"controller name {name!r} is taken by "
            f"{known.__module__}.{known.__qualname__}; give "
            f"{cls.__qualname__} another cli_name"
        )
    _REGISTRY[name] = cls
    return cls


def registered() -> dict[str, type]:
    """Return the registered controller classes by CLI name, sorted."""
    return dict(sorted(_REGISTRY.items()))


def controller_class(name: str) -> type:
    """Return the controller class registered as ``name``.

    Raises:
        KeyError: If no controller has that name (the message lists them).
    """
    try:
        return _REGISTRY[name]
    except KeyError:
        raise KeyError(
            f"no controller is named {name!r}; the known ones are "
            f"{', '.join(sorted(_REGISTRY))}"
        ) from None
