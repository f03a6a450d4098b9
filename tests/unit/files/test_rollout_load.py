"""Rollout.load checks what a file declares before reading it.

Observed: a 7.8 MB zip inflated to 8 GB; truncated or
non-zip files, a ``.npy`` renamed ``.npz``, metadata with missing keys,
the wrong types or deep nesting, complex arrays: each is one
RolloutFileError naming the file, and exit 2 through ``ftc view``.
"""

from __future__ import annotations

import io
import json
import os
import subprocess
import sys
import textwrap
import zipfile
from pathlib import Path

import numpy as np
import pytest

import finite_time_ctrl as ftc
from finite_time_ctrl.cli import main
from finite_time_ctrl.exceptions import RolloutFileError
from tests.viewer_testing import swing

SRC = Path(__file__).resolve().parents[3] / "src"


@pytest.fixture
def good(paper_arm, tmp_path):
    rollout = swing(paper_arm)
    rollout.settings.update(t_final=1.0, q0=[0.0, 0.0], plant="paper_2dof")
    return rollout.save(tmp_path / "good.npz")


def _members(path):
    with zipfile.ZipFile(path) as z:
        return {i.filename: z.read(i) for i in z.infolist()}


def _npy(array):
    buf = io.BytesIO()
    np.lib.format.write_array(buf, np.asarray(array), allow_pickle=True)
    return buf.getvalue()


def _rewrite(src, dst, compress=zipfile.ZIP_STORED, **replace):
    members = _members(src)
    for name, value in replace.items():
        key = f"{name}.npy"
        if value is None:
            members.pop(key)
        else:
            members[key] = value if isinstance(value, bytes) else _npy(value)
    with zipfile.ZipFile(dst, "w", compression=compress) as z:
        for name, data in members.items():
            z.writestr(name, data)
    return dst


def _meta(good, **changes):
    meta = json.loads(str(np.load(good)["meta"]))
    for key, value in changes.items():
        if value is KeyError:
            meta.pop(key)
        else:
            meta[key] = value
    return np.array(json.dumps(meta))


def test_a_saved_rollout_loads_back(good, paper_arm):
    rollout = ftc.Rollout.load(good)
    ref = swing(paper_arm)
    np.testing.assert_array_equal(rollout.q, ref.q)
    assert rollout.success is True and rollout.settings["t_final"] == 1.0


def test_a_zip_bomb_is_refused_from_its_headers(good, tmp_path):
    # 10^8 samples (0.8 GB per array, 8 GB in all) of zeros deflate to a
    # few MB; the settings (dt = 1/30 s, t_final = 1 s) explain 31.
    n = 100_000_000
    header = io.BytesIO()
    np.lib.format.write_array_header_1_0(
        header, {"descr": "<f8", "fortran_order": False, "shape": (n,)}
    )
    bomb = tmp_path / "bomb.npz"
    members = _members(good)
    with zipfile.ZipFile(bomb, "w", zipfile.ZIP_DEFLATED) as z:
        for name, data in members.items():
            if name == "t.npy":
                with z.open(name, "w", force_zip64=True) as out:
                    out.write(header.getvalue())
                    chunk = bytes(2**24)
                    for _ in range(n * 8 // len(chunk)):
                        out.write(chunk)
            else:
                z.writestr(name, data)
    assert bomb.stat().st_size < 20_000_000
    code = textwrap.dedent(f"""
        import resource
        resource.setrlimit(resource.RLIMIT_AS, (1536 * 2**20,) * 2)
        from finite_time_ctrl import Rollout
        from finite_time_ctrl.exceptions import RolloutFileError
        try:
            Rollout.load({str(bomb)!r})
        except RolloutFileError as err:
            print("refused:", err)
    """)
    result = subprocess.run(
        [sys.executable, "-c", code],
        capture_output=True,
        text=True,
        timeout=120,
        env=dict(os.environ, PYTHONPATH=str(SRC)),
    )
    assert result.returncode == 0, result.stderr[-2000:]
    assert result.stdout.startswith("refused:")
    assert "t has 100000000 samples" in result.stdout
    assert "explain at most 32" in result.stdout


def test_sizes_the_settings_explain_are_bounded_by_max_bytes(good, tmp_path):
    path = _rewrite(good, tmp_path / "r.npz")
    with pytest.raises(RolloutFileError, match=r"more than the limit of 99"):
        ftc.Rollout.load(path, max_bytes=99)


def _bad_files(good, tmp_path):
    t = np.load(good)["t"]
    n = len(t)
    data = good.read_bytes()
    deep = "[" * 100_000 + "]" * 100_000
    return {
        "truncated": data[: len(data) // 2],
        "truncated-head": data[:20],
        "empty": b"",
        "not-a-zip": b"PK\x03\x04 this is not a zip at all",
        "npy-renamed": _npy(np.zeros(3)),
        "meta-missing-key": _rewrite(
            good, tmp_path / "a.npz", meta=_meta(good, status=KeyError)
        ),
        "meta-wrong-type": _rewrite(
            good, tmp_path / "b.npz", meta=_meta(good, settings=[1, 2])
        ),
        "meta-deep": _rewrite(
            good, tmp_path / "c.npz", meta=np.array(f'{{"settings": {deep}}}')
        ),
        "settings-wrong-type": _rewrite(
            good,
            tmp_path / "o.npz",
            meta=_meta(good, settings={"dt": 0.1, "plant_package_dirs": 3}),
        ),
        "meta-not-json": _rewrite(
            good, tmp_path / "d.npz", meta=np.array("{")
        ),
        "meta-bytes": _rewrite(good, tmp_path / "e.npz", meta=np.zeros(2)),
        "complex": _rewrite(
            good, tmp_path / "f.npz", q=np.zeros((n, 2), complex)
        ),
        "object": _rewrite(
            good, tmp_path / "g.npz", tau=np.array([[None] * 2] * n)
        ),
        "missing-array": _rewrite(good, tmp_path / "h.npz", de=None),
        "short-column": _rewrite(good, tmp_path / "i.npz", v=np.zeros((n, 1))),
        "other-length": _rewrite(good, tmp_path / "j.npz", e=np.zeros((3, 2))),
        "q0-mismatch": _rewrite(good, tmp_path / "k.npz", q=np.zeros((n, 3))),
        "nan-in-success": _rewrite(
            good, tmp_path / "l.npz", q=np.full((n, 2), np.nan)
        ),
        "t-decreasing": _rewrite(good, tmp_path / "m.npz", t=t[::-1]),
        "bad-header": _rewrite(
            good,
            tmp_path / "n.npz",
            t=b"\x93NUMPY\x01\x00\x10\x00{'descr': 1}",
        ),
    }


BAD = [
    "truncated",
    "truncated-head",
    "empty",
    "not-a-zip",
    "npy-renamed",
    "meta-missing-key",
    "meta-wrong-type",
    "meta-deep",
    "meta-not-json",
    "settings-wrong-type",
    "meta-bytes",
    "complex",
    "object",
    "missing-array",
    "short-column",
    "other-length",
    "q0-mismatch",
    "nan-in-success",
    "t-decreasing",
    "bad-header",
]
EXPECTED = {
    "meta-missing-key": "lacks the key 'status'",
    "meta-wrong-type": r"meta\['settings'\] must be a dict",
    "meta-deep": "nested too deeply",
    "settings-wrong-type": r"settings\['plant_package_dirs'\] must be a list",
    "complex": "'q' has dtype '<c16'",
    "object": "'tau' has dtype '|O'",
    "missing-array": "lacks de",
    "short-column": r"v has shape \(31, 1\); expected \(31, 2\)",
    "other-length": r"e has shape \(3, 2\); expected \(31, nv\)",
    "q0-mismatch": r"len\(settings\['q0'\]\)",
    "nan-in-success": "success=True but q holds non-finite",
    "t-decreasing": "strictly increasing",
}


@pytest.mark.parametrize("case", BAD)
def test_a_malformed_rollout_is_one_rollout_file_error(good, tmp_path, case):
    made = _bad_files(good, tmp_path)[case]
    path = tmp_path / f"{case}.npz"
    if isinstance(made, bytes):
        path.write_bytes(made)
    else:
        os.replace(made, path)
    with pytest.raises(RolloutFileError) as info:
        ftc.Rollout.load(path)
    message = str(info.value)
    assert "\n" not in message
    assert str(path) in message
    if case in EXPECTED:
        assert info.match(EXPECTED[case])


@pytest.mark.parametrize("case", ["truncated", "npy-renamed", "meta-deep"])
def test_ftc_view_reports_a_malformed_rollout_in_one_line(
    good, tmp_path, capsys, case
):
    made = _bad_files(good, tmp_path)[case]
    path = tmp_path / f"{case}.npz"
    if isinstance(made, bytes):
        path.write_bytes(made)
    else:
        os.replace(made, path)
    status = main(["view", str(path), "--html", str(tmp_path / "x.html")])
    err = capsys.readouterr().err
    assert status == 2
    assert err.count("\n") == 1 and str(path) in err
