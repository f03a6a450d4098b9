"""Loading a long chain is bounded.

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
from finite_time_ctrl.validation.urdf import MAX_DEPTH, MAX_LINKS
from tests.unit._urdf import chain_urdf, write

ROOT = Path(__file__).resolve().parents[2]


@pytest.mark.parametrize("n", [500, 2000])
def test_a_long_chain_is_refused_quickly_in_bounded_memory(tmp_path, n):
    # Branches of 250 links: within MAX_DEPTH, so that nv is what refuses.
    path = write(tmp_path, chain_urdf(n, branch=250), name=f"chain{n}.urdf")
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


def _load_in_a_child(path):
    """Load ``path`` in a child process: before the bound, it crashed."""
    code = textwrap.dedent(f"""
        import finite_time_ctrl as ftc
        try:
            ftc.load_robot({str(path)!r})
        except ftc.exceptions.ModelError as err:
            print(err)
    """)
    return subprocess.run(
        [sys.executable, "-c", code],
        capture_output=True,
        text=True,
        timeout=120,
        env=dict(os.environ, PYTHONPATH=str(ROOT / "src")),
    )


@pytest.mark.parametrize("kind", ["revolute", "fixed"])
def test_a_deep_tree_is_refused_before_pinocchio_crashes_on_it(tmp_path, kind):
    """Observed: 5000 links in a chain was SIGSEGV in buildModelFromUrdf.

    Fixed joints recurse in the parser as moving ones do.
    """
    path = write(tmp_path, chain_urdf(5000, kind=kind), name="deep.urdf")
    result = _load_in_a_child(path)
    assert result.returncode == 0, (result.returncode, result.stderr[-2000:])
    assert (
        f"link 'l{MAX_DEPTH}' is {MAX_DEPTH + 1} joints from the root link "
        f"'base', deeper than {MAX_DEPTH}" in result.stdout
    )


def test_a_tree_as_deep_as_the_bound_loads(tmp_path):
    # MAX_DEPTH fixed joints, then one that moves the last link.
    text = chain_urdf(MAX_DEPTH, kind="fixed")
    text = text.replace(
        f'<joint name="j{MAX_DEPTH - 1}" type="fixed"',
        f'<joint name="j{MAX_DEPTH - 1}" type="revolute"',
    )
    robot = ftc.load_robot(write(tmp_path, text))
    assert robot.nv == 1


def test_too_many_links_are_refused_before_pinocchio(tmp_path):
    path = write(
        tmp_path, chain_urdf(MAX_LINKS, branch=100, kind="fixed"), "wide.urdf"
    )
    with pytest.raises(ModelError, match=f"more than {MAX_LINKS}"):
        ftc.load_robot(path)
