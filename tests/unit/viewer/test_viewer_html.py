"""export_html: what the self-contained page holds, checked in Python.

The page is decoded the way its script decodes it (base64, gzip, then
length-prefixed msgpack commands) and its content compared with
independent Pinocchio computations. tests/browser/ checks that a browser
plays it.
"""

from __future__ import annotations

import base64
import gzip
import json
import re
import struct
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest
import umsgpack

import finite_time_ctrl as ftc
from finite_time_ctrl import viewer
from finite_time_ctrl.viewer import _scene
from tests.rollouts import zero_rollout
from tests.viewer_testing import panda, swing


def _blobs(page: str) -> list[str]:
    return re.findall(r'inflate\("([A-Za-z0-9+/=]+)"\)', page)


def decode_page(path):
    """Return (info, commands) of a page written by export_html."""
    page = Path(path).read_text(encoding="utf-8")
    info = json.loads(re.search(r"window\.ftcInfo = (\{.*?\});", page)[1])
    client, scene = _blobs(page)
    raw = gzip.decompress(base64.b64decode(scene))
    cmds, off = [], 0
    while off < len(raw):
        (n,) = struct.unpack_from("<I", raw, off)
        cmds.append(umsgpack.unpackb(raw[off + 4 : off + 4 + n]))
        off += 4 + n
    return info, cmds, gzip.decompress(base64.b64decode(client))


def _f32(ext):
    return np.frombuffer(ext.data, dtype=np.float32)


def test_page_needs_no_network(arm, fidc_rollout, tmp_path):
    path = viewer.export_html(arm, fidc_rollout, tmp_path / "p.html")
    page = path.read_text()
    # Nothing is fetched: no external script, style, image or frame.
    assert not re.search(r"<(script|link|img|iframe)[^>]+(src|href)=", page)
    info, cmds, client = decode_page(path)
    # The page carries meshcat's own client, byte for byte.
    import meshcat

    shipped = Path(meshcat.__file__).parent / "viewer/dist/main.min.js"
    assert client == shipped.read_bytes()
    assert cmds[-1]["type"] == "set_animation"


def test_animation_reproduces_the_rollout(arm, fidc_rollout, tmp_path):
    fps = 30.0
    path = viewer.export_html(
        arm, {"FIDC": fidc_rollout}, tmp_path / "p.html", fps=fps
    )
    info, cmds, _ = decode_page(path)
    anim = cmds[-1]["animations"]
    idx = viewer.frame_indices(fidc_rollout.t, fps)
    gm = _scene.visual_model(arm)
    # Every visual object of the robot and of the ghost is animated.
    assert len(anim) == 2 * len(gm.geometryObjects) == info["meshes"]
    by_path = {a["path"]: a["clip"] for a in anim}
    data, gd = arm.model.createData(), gm.createData()
    for g, obj in enumerate(gm.geometryObjects):
        for root, qs in (
            ("robot", fidc_rollout.q),
            ("ghost", fidc_rollout.q_d),
        ):
            clip = by_path[f"/meshcat/FIDC/{root}/visuals/{obj.name}"]
            pos_track, quat_track = clip["tracks"]
            assert pos_track["name"] == ".position"
            times = _f32(pos_track["times"]) / clip["fps"]
            # Animation time is simulation time (speed 1), to float32.
            np.testing.assert_allclose(times, fidc_rollout.t[idx], atol=1e-6)
            pos = _f32(pos_track["values"]).reshape(-1, 3)
            quat = _f32(quat_track["values"]).reshape(-1, 4)
            for k in (0, len(idx) // 2, len(idx) - 1):
                pin.forwardKinematics(arm.model, data, qs[idx[k]])
                pin.updateGeometryPlacements(arm.model, data, gm, gd)
                M = gd.oMg[g]
                # float32 keeps 24 bits: 2e-7 relative on |x| < 3 m.
                np.testing.assert_allclose(pos[k], M.translation, atol=1e-6)
                R = pin.Quaternion(quat[k].astype(float)).normalized()
                np.testing.assert_allclose(R.matrix(), M.rotation, atol=1e-6)


def test_track_bytes_are_float32_and_linear_in_fps(
    arm, fidc_rollout, tmp_path
):
    sizes = {}
    for fps in (30.0, 60.0):
        _, cmds, _ = decode_page(
            viewer.export_html(
                arm, fidc_rollout, tmp_path / f"{fps}.html", fps=fps
            )
        )
        n = 0
        n_frames = len(viewer.frame_indices(fidc_rollout.t, fps))
        for a in cmds[-1]["animations"]:
            for track in a["clip"]["tracks"]:
                n += len(track["times"].data) + len(track["values"].data)
        objects = len(cmds[-1]["animations"])
        # 4 bytes per number: (1 + 3) + (1 + 4) per object and frame.
        assert n == 36 * objects * n_frames
        sizes[fps] = n
    assert sizes[60.0] > 1.9 * sizes[30.0]


def test_paper_arm_page_stays_small(arm, tmp_path):
    from tests.viewer_testing import paper_rollout

    rollout = paper_rollout(arm, "FIDC", 5.0)  # the paper's 5 s
    path = viewer.export_html(arm, rollout, tmp_path / "p.html")
    # meshcat's client alone is 853 kB, 290 kB gzipped and in base64.
    assert path.stat().st_size < 500_000


def test_side_by_side_pages_offset_each_robot(arm, fidc_rollout, tmp_path):
    path = viewer.export_html(
        arm, {"A": fidc_rollout, "B": fidc_rollout}, tmp_path / "p.html"
    )
    info, cmds, _ = decode_page(path)
    assert info["labels"] == ["A", "B"]
    roots = {
        c["path"]: np.array(c["matrix"]).reshape(4, 4).T[:3, 3]
        for c in cmds
        if c["type"] == "set_transform"
        and c["path"] in ("/meshcat/A", "/meshcat/B")
    }
    gap = roots["/meshcat/B"] - roots["/meshcat/A"]
    # Side by side along x (the screen's horizontal: the arm is seen from
    # -y), farther apart than the tip sweeps along x: the two never meet.
    assert abs(gap[1]) < 1e-9 and abs(gap[2]) < 1e-9
    tip_x = _scene.frame_positions(arm, fidc_rollout.q, "tool")[:, 0]
    assert gap[0] > np.ptp(np.append(tip_x, 0.0))


def test_ghost_and_traces_can_be_left_out(arm, fidc_rollout, tmp_path):
    info, cmds, _ = decode_page(
        viewer.export_html(
            arm, fidc_rollout, tmp_path / "p.html", ghost=False, traces=False
        )
    )
    paths = [c.get("path", "") for c in cmds]
    assert not any("/ghost/" in p or "/traces/" in p for p in paths)
    assert info["meshes"] == len(_scene.visual_model(arm).geometryObjects)


def test_traces_follow_the_tip(arm, fidc_rollout, tmp_path):
    _, cmds, _ = decode_page(
        viewer.export_html(arm, fidc_rollout, tmp_path / "p.html")
    )
    lines = {c["path"]: c for c in cmds if "/traces/" in c.get("path", "")}
    actual = lines["/meshcat/FIDC/traces/actual"]["object"]
    pts = _f32(
        actual["geometries"][0]["data"]["attributes"]["position"]["array"]
    ).reshape(-1, 3)
    want = _scene.frame_positions(arm, fidc_rollout.q[[0, -1]], "tool")
    np.testing.assert_allclose(pts[0], want[0], atol=1e-6)
    # The desired path starts at q_d(0), here 2 rad away from q(0).
    desired = lines["/meshcat/FIDC/traces/desired"]["object"]
    d0 = _f32(
        desired["geometries"][0]["data"]["attributes"]["position"]["array"]
    )[:3]
    np.testing.assert_allclose(
        d0,
        _scene.frame_positions(arm, fidc_rollout.q_d[:1], "tool")[0],
        atol=1e-6,
    )


def test_panda_meshes_are_embedded_without_ghost_by_default(tmp_path):
    robot = panda()
    rollout = swing(robot)
    path = viewer.export_html(robot, {"panda": rollout}, tmp_path / "p.html")
    info, cmds, _ = decode_page(path)
    meshes = [
        c
        for c in cmds
        if c["type"] == "set_object"
        and c["object"]["object"].get("type") == "_meshfile_object"
    ]
    gm = _scene.visual_model(robot)
    assert len(meshes) == len(gm.geometryObjects) == 11
    # 10.6 MB of COLLADA: a ghost would embed it twice.
    assert viewer.html.mesh_bytes(robot) > viewer.html.GHOST_MESH_BUDGET
    assert info["ghost"] is False
    size = path.stat().st_size
    # Compressed: the COLLADA text gzips about 2.6-fold (measured 5.4 MB
    # for 10.6 MB of meshes), base64 adds a third back.
    assert size < 0.6 * viewer.html.mesh_bytes(robot)


def test_mismatched_rollout_is_refused(arm, tmp_path):
    bad = zero_rollout(
        3,
        3,
        settings={"dt": 1.0},
    )
    with pytest.raises(
        ftc.ShapeError,
        match=r"q has shape \(3, 3\) but the "
        r"robot 'paper_2dof' has nq=2",
    ):
        viewer.export_html(arm, bad, tmp_path / "p.html")


@pytest.mark.parametrize(
    "kwargs,match",
    [
        ({"fps": 0}, "fps must be a finite number > 0"),
        ({"speed": -1.0}, "speed must be a finite number > 0"),
        ({"ghost": "yes"}, "ghost must be True, False or 'auto'"),
    ],
)
def test_bad_options_are_refused(arm, fidc_rollout, tmp_path, kwargs, match):
    with pytest.raises(ValueError, match=match):
        viewer.export_html(arm, fidc_rollout, tmp_path / "p.html", **kwargs)


def test_paper_pages_one_per_controller_and_all(arm, fidc_rollout, tmp_path):
    rollouts = {"FIDC": fidc_rollout, "CFPD+": fidc_rollout}
    lines = []
    written = viewer.export_paper_html(
        rollouts, tmp_path / "html", robot=arm, echo=lines.append
    )
    assert sorted(p.name for p in written.values()) == [
        "CFPD+.html",
        "FIDC.html",
        "all.html",
    ]
    assert decode_page(written["all"])[0]["labels"] == ["FIDC", "CFPD+"]
    assert all("open it in a browser" in line for line in lines)


def test_script_json_cannot_close_the_script_and_reads_back():
    """Observed: JSON in a <script> escapes <, >, & and U+2028/9."""
    from finite_time_ctrl.viewer.html import script_json

    value = {"x": "</script><!--<script>&amp;\u2028\u2029", "n": [1.5]}
    text = script_json(value)
    for char in "<>&\u2028\u2029":
        assert char not in text
    assert json.loads(text) == value
