"""Loading a long chain is bounded (issue 10, item 10).

A 500-link chain took 46 s and 8.1 GB to load and a 2000-link one ended
in a MemoryError traceback: Pinocchio 4.1's ``createData`` allocates about
64 nv^3 bytes for a serial chain, and the robot and its checks each need
one. ``load_robot`` refuses more than ``max_nv`` velocity coordinates
before any Data is created.
"""

from __future__ import annotations

import os
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

import finite_time_ctrl as ftc
from finite_time_ctrl.exceptions import ModelError
from finite_time_ctrl.loading import MAX_NV
from tests.unit._urdf import chain_urdf, write

ROOT = Path(__file__).resolve().parents[2]


@pytest.mark.parametrize("n", [500, 2000])
def test_a_long_chain_is_refused_quickly_in_bounded_memory(tmp_path, n):
    path = write(tmp_path, chain_urdf(n), name=f"chain{n}.urdf")
    code = textwrap.dedent(f"""
        import resource
        resource.setrlimit(resource.RLIMIT_AS, (1536 * 2**20,) * 2)
        import finite_time_ctrl as ftc
        try:
            ftc.load_robot({str(path)!r})
        except ftc.exceptions.ModelError as err:
            print(err)
    """)
    result = subprocess.run(
        [sys.executable, "-c", code],
        capture_output=True,
        text=True,
        timeout=60,  # generous: it takes about 1 s
        env=dict(os.environ, PYTHONPATH=str(ROOT / "src")),
    )
    assert result.returncode == 0, result.stderr[-2000:]
    assert f"nv={n} velocity coordinates, more than max_nv={MAX_NV}" in (
        result.stdout
    )


def test_a_chain_at_the_limit_loads(tmp_path):
    path = write(tmp_path, chain_urdf(40))
    robot = ftc.load_robot(path, max_nv=40)
    assert robot.nv == 40
    with pytest.raises(ModelError, match="max_nv=39"):
        ftc.load_robot(path, max_nv=39)
