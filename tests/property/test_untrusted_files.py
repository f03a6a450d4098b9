"""Property: an untrusted file gives a valid result or one library error.

Tested: rollout files (random bytes, random zips of
random arrays, random metadata), trajectory files (random CSV and npz
content) and URDFs (the bundled paper_2dof.urdf with one attribute
replaced by a random string, number or NaN). The outcome is either a
valid result, with finite numbers, or a FiniteTimeCtrlError; never
another exception. Profiles (fixed seed, bounded examples) are registered
in tests/conftest.py.
"""

from __future__ import annotations

import io
import json
import tempfile
import xml.etree.ElementTree as ET
import zipfile
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

import finite_time_ctrl as ftc
from finite_time_ctrl.exceptions import FiniteTimeCtrlError
from finite_time_ctrl.trajectories import SampledTrajectory

ROOT = Path(__file__).resolve().parents[2]
PAPER_URDF = ROOT / "robots" / "paper_2dof.urdf"
NAMES = ("t", "q", "v", "tau", "q_d", "v_d", "a_d", "e", "de")

text = st.text(st.characters(exclude_categories=("Cs",)), max_size=40)
floats = st.floats(allow_nan=True, allow_infinity=True)
json_values = st.recursive(
    st.none() | st.booleans() | st.integers() | floats | text,
    lambda inner: (
        st.lists(inner, max_size=4) | st.dictionaries(text, inner, max_size=4)
    ),
    max_leaves=20,
)


@pytest.fixture(scope="module")
def arm():
    return ftc.load_robot("paper_2dof")


def _tmp(name: str, data: bytes) -> tuple[tempfile.TemporaryDirectory, Path]:
    tmp = tempfile.TemporaryDirectory()
    path = Path(tmp.name) / name
    path.write_bytes(data)
    return tmp, path


# Rollout files ----------------------------------------------------------

DTYPES = st.sampled_from(
    ["<f8", "<f4", "<i8", "|b1", "<c16", "<U3", "|O", "|V4", ">f8"]
)


@st.composite
def arrays(draw):
    n = draw(st.integers(0, 6))
    shape = draw(st.sampled_from([(n,), (n, 2), (n, 1), (), (n, 2, 2)]))
    dtype = np.dtype(draw(DTYPES))
    size = int(np.prod(shape))
    if dtype.kind == "O":
        data = np.array([None] * size, dtype=object).reshape(shape)
    elif dtype.kind in "fc":
        values = draw(st.lists(floats, min_size=size, max_size=size))
        with np.errstate(all="ignore"):  # float32 of 1e300 is inf
            data = np.array(values, float).reshape(shape).astype(dtype)
    else:
        data = np.zeros(shape, dtype)
    buf = io.BytesIO()
    np.lib.format.write_array(buf, data, allow_pickle=True)
    raw = buf.getvalue()
    if draw(st.booleans()):  # sometimes truncate or corrupt it
        cut = draw(st.integers(0, len(raw)))
        raw = raw[:cut]
    return raw


def _good_meta():
    return {
        "settings": {"dt": 0.1, "t_final": 0.5, "q0": [0.0, 0.0]},
        "success": True,
        "status": 0,
        "message": "ok",
        "format": 1,
    }


@st.composite
def metas(draw):
    meta = _good_meta()
    choice = draw(st.integers(0, 3))
    if choice == 0:
        return json.dumps(draw(json_values))
    if choice == 1:
        key = draw(st.sampled_from(sorted(meta)))
        meta[key] = draw(json_values)
    elif choice == 2:
        key = draw(st.sampled_from(["dt", "t_final", "q0", "plant"]))
        meta["settings"][key] = draw(json_values)
    return json.dumps(meta)


def _meta_npy(text_value: str) -> bytes:
    buf = io.BytesIO()
    np.lib.format.write_array(buf, np.array(text_value))
    return buf.getvalue()


def _check_rollout(path):
    try:
        rollout = ftc.Rollout.load(path)
    except FiniteTimeCtrlError:
        return
    assert len(rollout) >= 1
    if rollout.success:
        for name in NAMES:
            assert np.all(np.isfinite(getattr(rollout, name)))


@given(st.binary(max_size=600))
def test_random_bytes_are_not_a_rollout(data):
    tmp, path = _tmp("r.npz", data)
    with tmp:
        with pytest.raises(FiniteTimeCtrlError):
            ftc.Rollout.load(path)


@given(
    members=st.dictionaries(
        st.sampled_from(NAMES + ("saturated", "extra")), arrays(), max_size=11
    ),
    meta=metas(),
    compress=st.booleans(),
)
def test_random_zips_load_or_raise_a_library_error(members, meta, compress):
    buf = io.BytesIO()
    mode = zipfile.ZIP_DEFLATED if compress else zipfile.ZIP_STORED
    with zipfile.ZipFile(buf, "w", mode) as z:
        z.writestr("meta.npy", _meta_npy(meta))
        for name, raw in members.items():
            z.writestr(f"{name}.npy", raw)
    tmp, path = _tmp("r.npz", buf.getvalue())
    with tmp:
        _check_rollout(path)


@given(
    n=st.integers(1, 6),
    meta=metas(),
    values=st.lists(floats, min_size=1, max_size=4),
)
def test_valid_arrays_with_random_metadata(n, meta, values):
    # Arrays of the right shapes; only the metadata (and values) vary.
    fill = np.resize(np.array(values), (n, 2))
    arrays = {name: fill for name in NAMES}
    arrays["t"] = np.arange(n) * 0.1
    buf = io.BytesIO()
    np.savez(buf, meta=np.array(meta), **arrays)
    tmp, path = _tmp("r.npz", buf.getvalue())
    with tmp:
        _check_rollout(path)


# Trajectory files --------------------------------------------------------

cells = st.one_of(
    floats.map(repr),
    st.integers(-10, 10).map(str),
    text,
    st.sampled_from(["nan", "inf", "-inf", "1e400", " 1 ", "1_0", ""]),
)
rows = st.lists(st.lists(cells, min_size=1, max_size=4), max_size=8)


def _check_trajectory(arm, path):
    try:
        traj = SampledTrajectory.from_file(arm, path)
    except FiniteTimeCtrlError:
        return
    ts = np.linspace(traj.t_start, traj.t_end, 7)
    with np.errstate(all="ignore"):
        q, v, a = traj.sample(ts)
    # A trajectory the library accepted evaluates to finite numbers.
    assert np.all(np.isfinite(q)) and np.all(np.isfinite(v))
    assert np.all(np.isfinite(a))


@given(rows=rows, encoding=st.sampled_from(["utf-8", "latin-1", "utf-16"]))
def test_random_csv_gives_a_trajectory_or_a_library_error(arm, rows, encoding):
    body = "\n".join(",".join(r) for r in rows)
    data = body.encode(encoding, errors="replace")
    tmp, path = _tmp("traj.csv", data)
    with tmp:
        _check_trajectory(arm, path)


@given(st.binary(max_size=300))
def test_random_bytes_as_csv(arm, data):
    tmp, path = _tmp("traj.csv", data)
    with tmp:
        _check_trajectory(arm, path)


@given(t=arrays(), q=arrays(), keep=st.sampled_from(["tq", "t", "q", ""]))
def test_random_npz_gives_a_trajectory_or_a_library_error(arm, t, q, keep):
    buf = io.BytesIO()
    with zipfile.ZipFile(buf, "w") as z:
        if "t" in keep:
            z.writestr("t.npy", t)
        if "q" in keep:
            z.writestr("q.npy", q)
    tmp, path = _tmp("traj.npz", buf.getvalue())
    with tmp:
        _check_trajectory(arm, path)


# URDF mutations ------------------------------------------------------------

_TREE = ET.parse(PAPER_URDF)
SLOTS = [
    (i, attr)
    for i, el in enumerate(_TREE.getroot().iter())
    for attr in sorted(el.attrib)
]
replacement = st.one_of(
    text,
    floats.map(repr),
    st.sampled_from(["nan", "NaN", "inf", "-1", "0", "1e308", " 1 "]),
    st.tuples(floats, floats, floats).map(lambda v: " ".join(map(repr, v))),
)


@given(slot=st.sampled_from(SLOTS), value=replacement)
def test_a_mutated_urdf_loads_or_raises_a_library_error(slot, value):
    index, attr = slot
    root = ET.parse(PAPER_URDF).getroot()
    list(root.iter())[index].set(attr, value)
    tmp, path = _tmp("arm.urdf", ET.tostring(root, encoding="utf-8"))
    with tmp:
        try:
            robot = ftc.load_robot(path)
        except FiniteTimeCtrlError:
            return
    q = robot.neutral()
    M = robot.mass_matrix(q)
    assert np.all(np.isfinite(M))
    assert np.all(np.isfinite(robot.gravity(q)))
