"""The README's quickstart runs and prints what it says it prints."""

from __future__ import annotations

import contextlib
import io
import re
from pathlib import Path

README = Path(__file__).resolve().parents[2] / "README.md"


def _quickstart():
    text = README.read_text()
    section = text.split("## Quickstart", 1)[1]
    return re.search(r"```python\n(.*?)```", section, re.S).group(1)


def test_quickstart_runs_and_its_comments_are_true(tmp_path, monkeypatch):
    """Everything runs for real but ``viewer.serve``, which blocks until
    Ctrl-C: it is recorded instead (tests/unit/cli/test_cli_view.py runs
    it in a subprocess and interrupts it)."""
    from finite_time_ctrl import Robot, Rollout, viewer

    served = []
    monkeypatch.setattr(viewer, "serve", lambda *a, **k: served.append(a))
    code = _quickstart()
    monkeypatch.chdir(tmp_path)
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        exec(compile(code, "README quickstart", "exec"), {})
    printed = out.getvalue().splitlines()
    claimed = [
        line.split("#", 1)[1].strip()
        for line in code.splitlines()
        if line.startswith("print(") and "#" in line
    ]
    assert len(printed) == len(claimed) == 2
    # The settling times are claimed to the millisecond (one sample).
    assert printed[0].startswith("[") and claimed[0].startswith(printed[0])
    assert printed[1] == claimed[1] == "True"
    assert (tmp_path / "fidc.npz").is_file()
    assert (tmp_path / "fidc.html").read_text().startswith("<!DOCTYPE html>")
    [(robot, rollout)] = served
    assert isinstance(robot, Robot) and isinstance(rollout, Rollout)


def test_every_python_block_of_the_readme_runs(tmp_path, monkeypatch):
    """The README's other snippets (any robot, batched rollouts) run in
    order after the quickstart, in one namespace, as a reader would."""
    from finite_time_ctrl import Rollout, viewer

    monkeypatch.setattr(viewer, "serve", lambda *a, **k: None)
    monkeypatch.chdir(tmp_path)
    blocks = re.findall(r"```python\n(.*?)```", README.read_text(), re.S)
    assert len(blocks) >= 3
    namespace: dict = {}
    with contextlib.redirect_stdout(io.StringIO()):
        for k, code in enumerate(blocks):
            exec(compile(code, f"README block {k}", "exec"), namespace)
    assert isinstance(namespace["rollout"], Rollout)
    assert len(namespace["rollouts"]) == 64
    assert all(r.success for r in namespace["rollouts"])
    # The sweep: one member per gain, in order, each with its own Kp.
    sweep = namespace["by_gain"]
    assert [
        r.settings["controller_repr"].split("Kp=")[1][:3] for r in sweep
    ] == ["[30", "[50", "[80"]
