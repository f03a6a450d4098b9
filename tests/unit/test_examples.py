"""Every script in examples/ runs to completion."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

EXAMPLES = sorted(
    (Path(__file__).resolve().parents[2] / "examples").glob("*.py")
)


@pytest.mark.parametrize("script", EXAMPLES, ids=lambda p: p.name)
def test_example_runs(script, tmp_path):
    """Run in a scratch directory: what an example writes stays there."""
    env = dict(os.environ, FTC_HEADLESS="1", MPLBACKEND="Agg")
    done = subprocess.run(
        [sys.executable, str(script)],
        capture_output=True,
        text=True,
        env=env,
        timeout=300,
        check=False,
        cwd=tmp_path,
    )
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip()


def test_examples_are_listed():
    readme = (EXAMPLES[0].parent / "README.md").read_text()
    for script in EXAMPLES:
        assert f"`{script.name}`" in readme
