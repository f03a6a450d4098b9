"""Sampled trajectories: O(K) spline, bounded and checked files.

Observed: a 20 000-row CSV took 67 s and 6.5 GB (the C2
spline built a dense K x K system); a 50 MB CSV tried to allocate 16 TiB;
binary or Latin-1 CSVs, a ``.npy`` renamed ``.npz``, truncated or
complex-valued archives raised builtin exceptions or lost data.
"""

from __future__ import annotations

import io
import os
import subprocess
import sys
import textwrap
import zipfile
from pathlib import Path

import numpy as np
import pytest

from finite_time_ctrl.exceptions import TrajectoryError
from finite_time_ctrl.trajectories import SampledTrajectory
from finite_time_ctrl.trajectories._cubic import (
    cubic_moments,
    solve_tridiagonal,
)

SRC = Path(__file__).resolve().parents[3] / "src"
EPS = np.finfo(float).eps


def _dense(t, y, v0, v1):
    """The spline's system written out densely (the former solver)."""
    K = len(t)
    h = np.diff(t)
    s = np.diff(y, axis=0) / h[:, None]
    A, b = np.zeros((K, K)), np.zeros_like(y)
    for k in range(1, K - 1):
        A[k, k - 1 : k + 2] = h[k - 1], 2 * (h[k - 1] + h[k]), h[k]
        b[k] = 6 * (s[k] - s[k - 1])
    if v0 is None:
        A[0, 0] = 1
    else:
        A[0, :2] = 2 * h[0], h[0]
        b[0] = 6 * (s[0] - v0)
    if v1 is None:
        A[-1, -1] = 1
    else:
        A[-1, -2:] = h[-1], 2 * h[-1]
        b[-1] = 6 * (v1 - s[-1])
    return A, b


@pytest.mark.parametrize("K", [2, 3, 4, 17, 60])
@pytest.mark.parametrize("clamped", [False, True])
def test_thomas_solves_the_spline_system(rng, K, clamped):
    t = np.cumsum(rng.uniform(1e-3, 1.0, K))
    y = rng.normal(size=(K, 3))
    v = rng.normal(size=3) if clamped else None
    A, b = _dense(t, y, v, v)
    m = cubic_moments(t, y, v, v)
    # Thomas without pivoting is backward stable on a diagonally dominant
    # matrix: the residual is a small multiple of eps (|A| |m| + |b|);
    # 8 K covers the K-step recurrences' rounding.
    scale = np.abs(A) @ np.abs(m) + np.abs(b)
    assert np.all(np.abs(A @ m - b) <= 8 * K * EPS * scale + 1e-300)


def test_solve_tridiagonal_matches_a_dense_solve(rng):
    K = 40
    sub, sup = rng.uniform(-1, 1, K), rng.uniform(-1, 1, K)
    diag = 2.5 + rng.uniform(0, 1, K)  # strictly dominant: |sub|+|sup| < 2
    rhs = rng.normal(size=(K, 2))
    A = np.diag(diag) + np.diag(sub[1:], -1) + np.diag(sup[:-1], 1)
    x = solve_tridiagonal(sub, diag, sup, rhs)
    # cond(A) <= (2.5 + 2) / (2.5 - 2) = 9 by dominance.
    ref = np.linalg.solve(A, rhs)
    np.testing.assert_allclose(x, ref, rtol=0, atol=9 * 8 * K * EPS * 10)


def _limited(code, mem_bytes, timeout=120):
    """Run ``code`` in a Python child with RLIMIT_AS = ``mem_bytes``."""
    prelude = textwrap.dedent(f"""
        import resource
        resource.setrlimit(resource.RLIMIT_AS, ({mem_bytes}, {mem_bytes}))
    """)
    env = dict(os.environ, PYTHONPATH=str(SRC))
    return subprocess.run(
        [sys.executable, "-c", prelude + textwrap.dedent(code)],
        capture_output=True,
        text=True,
        timeout=timeout,
        env=env,
    )


def test_a_20000_row_csv_loads_in_bounded_memory(tmp_path):
    # The dense solver needed 2 x 3.2 GB for 20 000 rows; the O(K) one
    # needs a few MB on top of the ~0.5 GB address space of the imports.
    path = tmp_path / "long.csv"
    t = np.arange(20_000) * 1e-3
    np.savetxt(path, np.c_[t, np.sin(t), np.cos(t)], delimiter=",")
    result = _limited(
        f"""
        import numpy as np
        import finite_time_ctrl as ftc
        from finite_time_ctrl.trajectories import SampledTrajectory
        robot = ftc.load_robot("paper_2dof")
        traj = SampledTrajectory.from_file(robot, {str(path)!r})
        q, _, _ = traj.sample(np.array([0.5, 10.0]))
        assert np.allclose(q[:, 0], np.sin([0.5, 10.0]), atol=1e-9)
        print("ok", len(traj.times))
        """,
        mem_bytes=1536 * 2**20,
    )
    assert result.returncode == 0, result.stderr[-2000:]
    assert result.stdout.split() == ["ok", "20000"]


def test_a_csv_over_the_size_limit_is_refused(paper_arm, tmp_path):
    path = tmp_path / "big.csv"
    path.write_text("0,0,0\n1,0,0\n" + "# padding\n" * 200)
    size = path.stat().st_size
    with pytest.raises(TrajectoryError) as info:
        SampledTrajectory.from_file(paper_arm, path, max_bytes=size - 1)
    message = str(info.value)
    assert f"at most {size - 1} bytes; got {size}" in message
    assert "max_bytes=" in message
    traj = SampledTrajectory.from_file(paper_arm, path, max_bytes=size)
    assert traj.t_end == 1.0


def test_an_npz_whose_arrays_exceed_the_limit_is_refused_before_reading(
    paper_arm, tmp_path
):
    # A zip of zeros declaring 80 MB of samples: refused from its header.
    path = tmp_path / "bomb.npz"
    n = 5_000_000
    np.savez_compressed(path, t=np.zeros(n), q=np.zeros((n, 1)))
    assert path.stat().st_size < 1_000_000
    with pytest.raises(TrajectoryError, match=r"80000000 bytes.*limit"):
        SampledTrajectory.from_file(paper_arm, path)


def _npy_bytes(array):
    buf = io.BytesIO()
    np.save(buf, array)
    return buf.getvalue()


BAD_FILES = {
    "latin1.csv": ("t,q1,q2\n0,1,2\n1,2,3\n# caf\xe9\n".encode("latin-1")),
    "binary.csv": bytes(range(256)) * 4,
    "nul.csv": b"0,1,2\n1,\x00,2\n",
    "renamed.npz": _npy_bytes(np.zeros((3, 3))),
    "empty.npz": b"",
    "text.npz": b"t,q\n0,1\n",
}


@pytest.mark.parametrize("name", sorted(BAD_FILES))
def test_a_malformed_file_is_one_trajectory_error(paper_arm, tmp_path, name):
    path = tmp_path / name
    path.write_bytes(BAD_FILES[name])
    with pytest.raises(TrajectoryError) as info:
        SampledTrajectory.from_file(paper_arm, path)
    assert str(path) in str(info.value)
    assert "\n" not in str(info.value)


def test_a_truncated_npz_is_one_trajectory_error(paper_arm, tmp_path):
    good = tmp_path / "good.npz"
    t = np.linspace(0, 1, 50)
    np.savez(good, t=t, q=np.c_[t, t])
    data = good.read_bytes()
    for cut in (10, len(data) // 2, len(data) - 30):
        path = tmp_path / f"cut{cut}.npz"
        path.write_bytes(data[:cut])
        with pytest.raises(TrajectoryError, match=str(path)):
            SampledTrajectory.from_file(paper_arm, path)


@pytest.mark.parametrize(
    "q", [np.zeros((3, 2), complex), np.array([[None] * 2] * 3)]
)
def test_complex_or_object_samples_are_refused(paper_arm, tmp_path, q):
    path = tmp_path / "odd.npz"
    with zipfile.ZipFile(path, "w") as z:
        z.writestr("t.npy", _npy_bytes(np.arange(3.0)))
        buf = io.BytesIO()
        np.lib.format.write_array(buf, q, allow_pickle=True)
        z.writestr("q.npy", buf.getvalue())
    with pytest.raises(TrajectoryError, match=r"'q' has dtype .*real"):
        SampledTrajectory.from_file(paper_arm, path)
