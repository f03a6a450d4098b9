"""What made a rollout, as a typed record: :class:`RolloutSettings`.

``Rollout.settings`` was a plain dict; it is now a dataclass whose
attributes have types and documentation, and which still reads (and
writes) as the mapping it was: ``settings["dt"]``, ``settings.get(...)``
and ``dict(settings)`` give the JSON of ``rollout.npz`` and
``metrics.json`` exactly as before, so every saved rollout loads, and
code written against the dict keeps working. Keys the record does not
know (a newer file's, a command's own such as ``ftc compare``'s
``gains``) are kept in :attr:`RolloutSettings.extra`.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping, MutableMapping
from dataclasses import dataclass, field
from typing import Any


@dataclass(frozen=True)
class BatchInfo:
    """Where a rollout sat in a ``simulate_batch`` call.

    Attributes:
        member: Its index in the batch.
        size: The batch's number of members N.
        n_threads: Threads the batch ran on.
    """

    member: int
    size: int
    n_threads: int

    def to_dict(self) -> dict:
        """Return the JSON of the record: ``{"member", "size", ...}``."""
        return dataclasses.asdict(self)


@dataclass(eq=False)
class RolloutSettings(MutableMapping):
    """The provenance of a :class:`~finite_time_ctrl.Rollout`.

    Every attribute is also a key of the mapping view (``settings[key]``,
    the JSON of the files); a field that a file written by an older
    release lacks reads as absent there and as its default here.

    Attributes:
        dt: The control period [s].
        t_final: The duration [s].
        saturate: Whether ``saturate=True`` clipped torques.
        record_every: The record's decimation (every k-th period).
        engine: ``"cpp"`` (the compiled engine) or ``"numpy"``.
        engine_reason: Why NumPy ran, or None.
        dynamics: The engine's dynamics, ``"generic"`` (Pinocchio's) or
            ``"codegen"`` (compiled for the robot).
        robot: The plant's robot name.
        plant: The plant's description (``class``, ``integrator``,
            ``substeps``, ...), a dict; a name in files before 0.2.
        plant_urdf: The plant's URDF path, or None.
        plant_package_dirs: Directories of its ``package://`` meshes.
        plant_load: How the plant's robot was loaded, to rebuild it
            (``name`` or ``urdf``, ``locked_joints``, ``q_locked``,
            friction, armature, ``actuation``), a dict; None in files
            written before it was recorded.
        joint_names: Names of the joints that carry a velocity.
        q0: Initial configuration, length nq.
        v0: Initial velocity, length nv.
        controller: The law's class name, e.g. ``"FIDC"``.
        controller_repr: The law's repr (its gains).
        pipeline: The loop stage by stage (``sensor``, ``estimator``,
            ``law``, ``actuator``, ...), each a stage description.
        disturbance: The disturbance's description, or None.
        trajectory: The reference's repr.
        batch: Where the rollout sat in a batch, or None.
        extra: Keys beyond these, by name (kept as read).
    """

    dt: float | None = None
    t_final: float | None = None
    saturate: bool = False
    record_every: int = 1
    engine: str = "numpy"
    engine_reason: str | None = None
    dynamics: str = "generic"
    robot: str | None = None
    plant: Any = None
    plant_urdf: str | None = None
    plant_package_dirs: list = field(default_factory=list)
    plant_load: dict | None = None
    joint_names: list = field(default_factory=list)
    q0: list | None = None
    v0: list | None = None
    controller: str | None = None
    controller_repr: str | None = None
    pipeline: dict | None = None
    disturbance: dict | None = None
    trajectory: str | None = None
    batch: BatchInfo | None = None
    extra: dict = field(default_factory=dict)
    #: Fields a file did not have (absent from the mapping view).
    _absent: set = field(default_factory=set, repr=False)

    @classmethod
    def from_dict(cls, data: Mapping) -> RolloutSettings:
        """Return the record of a settings mapping (a file's JSON).

        Known keys fill the fields, the others :attr:`extra`; a field
        without a key keeps its default and stays absent from the mapping
        view, so that :meth:`to_dict` gives the mapping back.
        """
        if isinstance(data, RolloutSettings):
            return data.copy()
        data = dict(data)
        known = {}
        for name in _FIELDS:
            if name in data:
                known[name] = data.pop(name)
        batch = known.get("batch")
        if isinstance(batch, Mapping) and set(batch) == _BATCH_KEYS:
            known["batch"] = BatchInfo(**batch)
        absent = {n for n in _FIELDS if n not in known and n != "batch"}
        return cls(**known, extra=data, _absent=absent)

    def to_dict(self) -> dict:
        """Return the settings as JSON-ready data, the files' layout."""
        out = {}
        for name in _FIELDS:
            if name in self._absent:
                continue
            value = getattr(self, name)
            if name == "batch":
                if value is None:
                    continue
                value = (
                    value.to_dict() if isinstance(value, BatchInfo) else value
                )
            out[name] = value
        out.update(self.extra)
        return out

    def copy(self) -> RolloutSettings:
        """Return a copy whose containers are not shared."""
        return RolloutSettings.from_dict(_deep(self.to_dict()))

    # The mapping view ------------------------------------------------
    def __getitem__(self, key):
        """Return the JSON value of ``key`` (a field or an extra)."""
        if key in _FIELD_SET and key not in self._absent:
            value = getattr(self, key)
            if key == "batch":
                if value is None:
                    raise KeyError(key)
                return (
                    value.to_dict() if isinstance(value, BatchInfo) else value
                )
            return value
        return self.extra[key]

    def __setitem__(self, key, value) -> None:
        """Set a field (by its key) or an extra."""
        if key in _FIELD_SET:
            if key == "batch" and isinstance(value, Mapping):
                if set(value) == _BATCH_KEYS:
                    value = BatchInfo(**value)
            setattr(self, key, value)
            self._absent.discard(key)
        else:
            self.extra[key] = value

    def __delitem__(self, key) -> None:
        """Remove an extra, or make a field absent."""
        if key in _FIELD_SET:
            if key in self._absent:
                raise KeyError(key)
            default = _DEFAULTS[key]
            setattr(self, key, default() if callable(default) else default)
            self._absent.add(key)
        else:
            del self.extra[key]

    def __iter__(self):
        """Iterate over the keys of :meth:`to_dict`."""
        return iter(self.to_dict())

    def __len__(self) -> int:
        """Return the number of keys."""
        return len(self.to_dict())

    def __contains__(self, key) -> bool:
        """Whether ``key`` is a present field or an extra."""
        return key in self.to_dict()

    def __eq__(self, other) -> bool:
        """Equal to any mapping with the same JSON."""
        if not isinstance(other, Mapping):
            return NotImplemented
        return self.to_dict() == dict(other)

    __hash__ = None  # mutable


_FIELDS = tuple(
    f.name
    for f in dataclasses.fields(RolloutSettings)
    if f.name not in ("extra", "_absent")
)
_FIELD_SET = frozenset(_FIELDS)
_DEFAULTS = {
    f.name: (
        f.default_factory
        if f.default_factory is not dataclasses.MISSING
        else f.default
    )
    for f in dataclasses.fields(RolloutSettings)
}
_BATCH_KEYS = {"member", "size", "n_threads"}


def _deep(value):
    if isinstance(value, dict):
        return {k: _deep(v) for k, v in value.items()}
    if isinstance(value, list):
        return [_deep(v) for v in value]
    return value


__all__ = ["BatchInfo", "RolloutSettings"]
