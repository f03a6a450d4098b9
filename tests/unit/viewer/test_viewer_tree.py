"""SceneState: the latest scene as the commands that rebuild it."""

from __future__ import annotations

import numpy as np
import pytest
import umsgpack
from meshcat.commands import Delete, SetObject, SetProperty, SetTransform
from meshcat.geometry import Box
from meshcat.path import Path

from finite_time_ctrl.viewer._tree import SceneState


def _path(s):
    return Path(tuple(p for p in s.split("/") if p))


def _decoded(state):
    return [umsgpack.unpackb(c) for c in state.commands()]


def test_last_transform_and_property_win():
    s = SceneState()
    for x in (1.0, 2.0, 3.0):
        T = np.eye(4)
        T[0, 3] = x
        s.record(SetTransform(T, _path("/meshcat/a")))
        s.record(SetProperty("visible", x > 2, _path("/meshcat/a")))
    cmds = _decoded(s)
    # One transform and one property remain, with the last values.
    assert [c["type"] for c in cmds] == ["set_property", "set_transform"]
    assert cmds[0]["value"] is True
    assert cmds[1]["matrix"][12] == 3.0  # column-major: x translation


def test_parents_before_children_and_animation_last():
    s = SceneState()
    anim = type(
        "A",
        (),
        {
            "lower": lambda self: {
                "type": "set_animation",
                "path": "",
                "animations": [],
                "options": {},
            }
        },
    )()
    s.record(anim)
    s.record(SetObject(Box([1, 1, 1]), path=_path("/meshcat/a/b/c")))
    s.record(SetTransform(np.eye(4), _path("/meshcat/a")))
    types = [(c["type"], c.get("path", "")) for c in _decoded(s)]
    assert types == [
        ("set_transform", "/meshcat/a"),
        ("set_object", "/meshcat/a/b/c"),
        ("set_animation", ""),
    ]


def test_delete_removes_the_subtree_only():
    s = SceneState()
    s.record(SetObject(Box([1, 1, 1]), path=_path("/meshcat/a/x")))
    s.record(SetObject(Box([1, 1, 1]), path=_path("/meshcat/ab")))
    s.record(Delete(_path("/meshcat/a")))
    paths = [c["path"] for c in _decoded(s)]
    # "/meshcat/ab" shares a prefix string with "/meshcat/a" but is not
    # under it.
    assert paths == ["/meshcat/ab"]


def test_set_object_clears_the_node_properties():
    s = SceneState()
    s.record(SetProperty("visible", False, _path("/meshcat/a")))
    s.record(SetObject(Box([1, 1, 1]), path=_path("/meshcat/a")))
    assert [c["type"] for c in _decoded(s)] == ["set_object"]


def test_unknown_command_is_refused():
    bad = type("B", (), {"lower": lambda self: {"type": "capture_image"}})()
    with pytest.raises(ValueError, match="must be one of set_object"):
        SceneState().record(bad)
