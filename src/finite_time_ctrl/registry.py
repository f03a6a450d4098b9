"""Stages known by name, built in or from other packages (plugins).

Every stage kind has one registry: the laws (``ftc track --controller``,
``ftc compare --controllers``, study specs), the sensors, estimators,
actuators, disturbances and plants. A built-in class joins its kind's
registry when it is defined, by declaring ``cli_name``
(:class:`~finite_time_ctrl.stage.Stage`).

Another package adds its own stages through package entry points, as
pytest's ``pytest11`` plugins do: in its ``pyproject.toml``::

    [project.entry-points."finite_time_ctrl.controllers"]
    mylaw = "my_package.laws:MyLaw"

The groups are named after the kinds (:data:`GROUPS`). The entry point's
name is the name the class is offered under (it must equal the class's
``cli_name`` if it sets one). A kind's plugins are loaded the first time
its registry is read, so a broken plugin of one kind never touches a
command that does not read that kind. One that does not import, is not a
class of its kind, or takes a name already taken is reported as a
:class:`~finite_time_ctrl.exceptions.PluginError` naming the plugin and
its package; the command line prints it as one line and exits 2.
"""

from __future__ import annotations

import difflib
import importlib.metadata
import threading

from .exceptions import PluginError, SettingError

#: Entry-point group of each kind.
GROUPS = {
    "law": "finite_time_ctrl.controllers",
    "sensor": "finite_time_ctrl.sensors",
    "estimator": "finite_time_ctrl.estimators",
    "actuator": "finite_time_ctrl.actuators",
    "disturbance": "finite_time_ctrl.disturbances",
    "plant": "finite_time_ctrl.plants",
}
#: How a kind is named in messages.
_NOUNS = {
    "law": "controller",
    "sensor": "sensor",
    "estimator": "estimator",
    "actuator": "actuator",
    "disturbance": "disturbance",
    "plant": "plant",
}
#: Where a kind's built-in classes are defined (imported before listing).
_BUILT_IN = {
    "law": "finite_time_ctrl.controllers",
    "sensor": "finite_time_ctrl.sensors",
    "estimator": "finite_time_ctrl.estimators",
    "actuator": "finite_time_ctrl.actuators",
    "disturbance": "finite_time_ctrl.disturbances",
    "plant": "finite_time_ctrl.plants",
}


class Registry:
    """The classes of one stage kind, by name.

    Args:
        kind: One of :data:`GROUPS`.
    """

    def __init__(self, kind: str):
        """Start empty; plugins are loaded on first read."""
        self.kind = kind
        self.group = GROUPS[kind]
        self._classes: dict[str, type] = {}
        self._origin: dict[str, str] = {}
        self._errors: list[str] = []
        self._loaded = False
        self._lock = threading.RLock()

    def add(self, name: str, cls: type, origin: str | None = None) -> type:
        """Register ``cls`` under ``name``; return it.

        A class defined again under the same module and name (a module
        imported twice, a test run twice) replaces the earlier one.

        Raises:
            PluginError: If another class has that name; the message names
                both and where they come from.
        """
        where = origin or f"{cls.__module__}.{cls.__qualname__}"
        with self._lock:
            known = self._classes.get(name)
            if known is not None and (
                known.__module__,
                known.__qualname__,
            ) != (cls.__module__, cls.__qualname__):
                raise PluginError(
                    f"{_NOUNS[self.kind]} name {name!r} of {where} is taken "
                    f"by {self._origin[name]}; give one of them another name"
                )
            self._classes[name] = cls
            self._origin[name] = where
        return cls

    def names(self) -> list[str]:
        """Return the registered names, sorted.

        Raises:
            PluginError: If a plugin of this kind failed to load.
        """
        return list(self.classes())

    def classes(self) -> dict[str, type]:
        """Return the registered classes by name, sorted.

        Raises:
            PluginError: If a plugin of this kind failed to load.
        """
        self._load()
        if self._errors:
            raise PluginError("; ".join(self._errors))
        return dict(sorted(self._classes.items()))

    def available(self) -> dict[str, type]:
        """Return the classes that loaded, without raising for the others.

        For help texts, which must be shown even when a plugin is broken
        (see :meth:`problems`).
        """
        self._load()
        return dict(sorted(self._classes.items()))

    def problems(self) -> list[str]:
        """Return one line per plugin of this kind that failed to load."""
        self._load()
        return list(self._errors)

    def get(self, name: str) -> type:
        """Return the class registered as ``name``.

        Raises:
            SettingError: If no class has that name (the message lists the
                known ones and close matches).
            PluginError: If a plugin of this kind failed to load.
        """
        known = self.classes()
        if name in known:
            return known[name]
        close = difflib.get_close_matches(str(name), list(known), n=3)
        hint = f" (did you mean {', '.join(close)}?)" if close else ""
        raise SettingError(
            f"no {_NOUNS[self.kind]} is named {name!r}{hint}; the known ones "
            f"are {', '.join(known)}"
        )

    def _load(self):
        """Import the built-in classes, then the plugins, once."""
        if self._loaded:
            return
        with self._lock:
            if self._loaded:
                return
            self._loaded = True
            importlib.import_module(_BUILT_IN[self.kind])
            for ep in _entry_points(self.group):
                self._load_plugin(ep)

    def _load_plugin(self, ep):
        dist = getattr(ep, "dist", None)
        package = f" of package {dist.name!r}" if dist is not None else ""
        where = f"plugin {ep.name!r} ({ep.value}){package}"
        try:
            cls = ep.load()
        except PluginError as err:
            self._errors.append(f"{where}: {err}")
            return
        except Exception as err:
            self._errors.append(
                f"{where} does not load: {type(err).__name__}: {err}"
            )
            return
        if not _is_kind(cls, self.kind):
            what = _KIND_OF[self.kind]
            self._errors.append(
                f"{where} is not a {_NOUNS[self.kind]} class ({what}); got "
                f"{cls!r}"
            )
            return
        declared = cls.__dict__.get("cli_name")
        if declared is not None and declared != ep.name:
            self._errors.append(
                f"{where}: the class's cli_name is {declared!r}; the entry "
                f"point must have that name"
            )
            return
        try:
            self.add(ep.name, cls, origin=where)
        except PluginError as err:
            self._errors.append(str(err))


def _entry_points(group):
    try:
        return list(importlib.metadata.entry_points(group=group))
    except Exception:  # pragma: no cover - a corrupt distribution's metadata
        return []


#: What a class of each kind is, for messages.
_KIND_OF = {
    "plant": "a class with nq, nv and step(q, v, tau, dt)",
    **{
        kind: f"a finite_time_ctrl stage of kind {kind!r}"
        for kind in ("law", "sensor", "estimator", "actuator", "disturbance")
    },
}


def _is_kind(cls, kind) -> bool:
    """Whether ``cls`` is a class of the kind (stages declare theirs)."""
    if not isinstance(cls, type):
        return False
    if kind == "plant":
        return callable(getattr(cls, "step", None))
    return getattr(cls, "stage_kind", None) == kind


_REGISTRIES = {kind: Registry(kind) for kind in GROUPS}


def of(kind: str) -> Registry:
    """Return the registry of a stage kind (a key of :data:`GROUPS`).

    Raises:
        KeyError: If the kind is unknown.
    """
    return _REGISTRIES[kind]


__all__ = ["GROUPS", "Registry", "of"]
