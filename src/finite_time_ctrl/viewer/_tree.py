"""The state of a meshcat scene as the packed commands that rebuild it.

meshcat's browser client is driven by msgpack-encoded commands
(``set_object``, ``set_transform``, ``set_property``, ``delete``,
``set_animation``). A page that connects late, and a static HTML file, both
need the *current* scene, not the history: :class:`SceneState` keeps, per
path, the last object, the last transform and the last value of each
property, and replays them parents first, with the animation last so that
its targets exist when the browser binds it.
"""

from __future__ import annotations

import umsgpack

from ..exceptions import SettingError

_COMMANDS = (
    "set_object",
    "set_transform",
    "set_property",
    "delete",
    "set_animation",
)


def _split(path: str) -> tuple[str, ...]:
    return tuple(p for p in path.split("/") if p)


class _Node:
    __slots__ = ("object", "transform", "properties")

    def __init__(self):
        self.object = None
        self.transform = None
        self.properties = {}


class SceneState:
    """The latest meshcat scene, as the commands that rebuild it."""

    def __init__(self):
        """Start from the empty scene."""
        self._nodes: dict[tuple[str, ...], _Node] = {}
        self._animation: bytes | None = None

    def record(self, command) -> bytes:
        """Record one meshcat command; return its msgpack bytes.

        Args:
            command: Anything with meshcat's ``lower()`` protocol (the
                command classes of ``meshcat.commands`` and Pinocchio's
                ``DaeMeshGeometry``).

        Raises:
            SettingError: If the command is not one of meshcat's five scene
                commands.
        """
        lowered = command.lower()
        kind = lowered.get("type")
        if kind not in _COMMANDS:
            raise SettingError(
                f"command type must be one of {', '.join(_COMMANDS)}; "
                f"got {kind!r}"
            )
        data = umsgpack.packb(lowered)
        self._apply(kind, lowered.get("path", ""), data, lowered)
        return data

    def _apply(self, kind, path, data, lowered) -> None:
        key = _split(path)
        if kind == "set_animation":
            self._animation = data
            return
        if kind == "delete":
            n = len(key)
            for other in [k for k in self._nodes if k[:n] == key]:
                del self._nodes[other]
            if not key:
                self._animation = None
            return
        node = self._nodes.setdefault(key, _Node())
        if kind == "set_object":
            node.object = data
            node.properties = {}
        elif kind == "set_transform":
            node.transform = data
        else:
            node.properties[lowered["property"]] = data

    def commands(self) -> list[bytes]:
        """Return the packed commands that rebuild the scene, in order."""
        out = []
        for key in sorted(self._nodes, key=len):
            node = self._nodes[key]
            if node.object is not None:
                out.append(node.object)
            out.extend(node.properties.values())
            if node.transform is not None:
                out.append(node.transform)
        if self._animation is not None:
            out.append(self._animation)
        return out

    def __len__(self) -> int:
        """Return the number of commands :meth:`commands` returns."""
        return len(self.commands())
