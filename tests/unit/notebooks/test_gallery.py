"""The notebook gallery in examples/ runs on a real kernel (ipykernel).

Each notebook is executed by nbclient, as Jupyter would run it cell by
cell, with ``FTC_QUICK=1`` (short horizons) and ``FTC_HEADLESS=1``; an
error in any cell fails its test. What the cells show is checked where it
is the point of the notebook: the rollout's rich display, figures as
images, the inline replay as a self-contained frame, tables as HTML.
"""

from __future__ import annotations

import html
import re
from pathlib import Path

import pytest

nbformat = pytest.importorskip("nbformat")
nbclient = pytest.importorskip("nbclient")

EXAMPLES = Path(__file__).resolve().parents[3] / "examples"
NOTEBOOKS = sorted(EXAMPLES.glob("*.ipynb"))


def execute(path: Path, tmp_path: Path, monkeypatch):
    """Run a notebook in a fresh kernel; return the executed notebook."""
    monkeypatch.setenv("FTC_QUICK", "1")
    monkeypatch.setenv("FTC_HEADLESS", "1")
    monkeypatch.delenv("MPLBACKEND", raising=False)  # the inline backend
    nb = nbformat.read(path, as_version=4)
    client = nbclient.NotebookClient(
        nb,
        timeout=600,
        kernel_name="python3",
        resources={"metadata": {"path": str(tmp_path)}},
    )
    client.execute()
    return nb


def outputs(cell) -> dict:
    """The mime bundles a cell showed, merged (type -> data)."""
    merged = {}
    for out in cell.get("outputs", []):
        merged.update(out.get("data", {}))
    return merged


def _tour(nb, shown):
    """The paper's tour: a rollout, a figure shown once, a table, the
    inline replay (the whole page inside the cell) and the live page."""
    summary = shown[0]["text/html"]
    assert "ftc-rollout" in summary and "success" in summary
    assert shown[1]["image/png"]
    assert len([c for c in nb.cells if c.cell_type == "code"][1].outputs) == 1
    assert "<table" in shown[2]["text/html"]
    frame = shown[3]["text/html"]
    page = html.unescape(re.search(r'srcdoc="([^"]*)"', frame)[1])
    assert page.startswith("<!DOCTYPE html>") and "FIDC" in page
    live = shown[4]["text/html"]
    assert re.search(r'src="http://127\.0\.0\.1:\d+/static/"', live)


def _cartesian(nb, shown):
    """The circle: the IK's fit, the error and 3-D figures, the replay."""
    assert "IKResult(frame='panda_hand_tcp'" in shown[0]["text/plain"]
    assert shown[1]["image/png"] and shown[2]["image/png"]
    assert "ftc-inline-viewer" in shown[3]["text/html"]
    printed = "".join(o.get("text", "") for o in nb.cells[-1].outputs)
    assert "near a singularity" in printed and "changes the" in printed


CHECKS = {
    "paper_2dof_tour.ipynb": _tour,
    "panda_cartesian_circle.ipynb": _cartesian,
}


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.name)
def test_notebook_runs_on_a_kernel(path, tmp_path, monkeypatch):
    nb = execute(path, tmp_path, monkeypatch)
    code = [c for c in nb.cells if c.cell_type == "code"]
    assert all(c.execution_count for c in code)  # every cell ran
    for c in code:
        assert not [o for o in c.outputs if o.output_type == "error"]
    shown = [outputs(c) for c in code]
    # Every notebook shows a figure or a replay.
    assert any(
        "image/png" in s or "ftc-inline-viewer" in s.get("text/html", "")
        for s in shown
    )
    check = CHECKS.get(path.name)
    if check is not None:
        check(nb, shown)
