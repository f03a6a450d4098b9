"""docs/figures cannot go stale: each PNG is what the library plots today.

docs/make_figures.py makes every figure of docs/figures with the library's
own commands and records in docs/figures/manifest.json a fingerprint of
the numbers each one plots. These tests hold the files to the manifest
and the manifest to today's numbers: the paper's four rollouts are rerun
in full, the study's first members are rerun, and each is compared with
the recorded fingerprint. A change of the library's numbers without
``python docs/make_figures.py`` fails here.
"""

from __future__ import annotations

import dataclasses
import importlib.util
import json
import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
DOCS = ROOT / "docs"
FIGURES = DOCS / "figures"


def _load_script():
    spec = importlib.util.spec_from_file_location(
        "make_figures", DOCS / "make_figures.py"
    )
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


make_figures = _load_script()


@pytest.fixture(scope="module")
def manifest():
    return json.loads((FIGURES / "manifest.json").read_text())


def test_every_png_is_in_the_manifest_and_every_entry_is_a_png(manifest):
    pngs = {p.name for p in FIGURES.glob("*.png")}
    assert pngs == set(manifest["figures"])
    # ... and the script knows how to make each of them.
    made = {f for _, files in make_figures.GROUPS.values() for f in files}
    assert made == pngs


def test_every_png_is_the_file_the_script_wrote(manifest):
    for name, entry in manifest["figures"].items():
        assert make_figures.sha256(FIGURES / name) == entry["sha256"], (
            f"docs/figures/{name} was changed by hand: regenerate it with "
            "python docs/make_figures.py"
        )


def test_the_manifest_says_what_made_each_figure(manifest):
    for name, entry in manifest["figures"].items():
        assert entry["command"].startswith("ftc "), name
        assert entry["versions"]["finite_time_ctrl"], name
        assert entry["fingerprint"], name


def test_every_figure_the_docs_show_comes_from_the_script(manifest):
    shown = set()
    for page in DOCS.glob("*.md"):
        shown |= set(re.findall(r"\(figures/([^)]+\.png)\)", page.read_text()))
    assert shown and shown <= set(manifest["figures"])


def test_a_changed_number_is_caught_and_round_off_is_not():
    recorded = {"curves": {"c": {"min": -2.0, "max": 1.0, "at": [0.5, 0]}}}
    moved = json.loads(json.dumps(recorded))
    moved["curves"]["c"]["at"][1] = 1e-4  # a tenth of a pixel of a panel
    assert make_figures.differences(recorded, moved)
    jitter = json.loads(json.dumps(recorded))
    jitter["curves"]["c"]["at"][1] = 1e-12  # round-off at the zero error
    assert not make_figures.differences(recorded, jitter)
    assert make_figures.differences({"a": 1.0}, {"b": 1.0})


def test_the_paper_figures_plot_todays_rollouts(manifest):
    from finite_time_ctrl.paper import paper_rollouts

    fresh = make_figures.paper_fingerprints(paper_rollouts())
    assert set(fresh) == {f"fig{n:02d}.png" for n in range(1, 11)}
    for name, fingerprint in fresh.items():
        recorded = manifest["figures"][name]["fingerprint"]
        diff = make_figures.differences(recorded, fingerprint)
        assert not diff, (
            f"{name} is stale ({diff[:3]}): python docs/make_figures.py "
            "--only paper"
        )


def test_the_study_map_plots_todays_first_members(manifest):
    """The first grid point of the map's two factors, every payload and
    seed: the study's first members, with the same draws (a point's draws
    depend on its index, the same in the full grid)."""
    from finite_time_ctrl.study import Factor, load_study, run_study

    study = load_study(make_figures.STUDY_SPEC)
    recorded = manifest["figures"]["study_panda_fidc_map.png"]["fingerprint"]
    assert recorded["study"] == make_figures.study_describe_digest(study), (
        "examples/panda_fidc_study.toml changed: python "
        "docs/make_figures.py --only study"
    )
    grid = [f for f in study.factors if f.is_grid]
    first = {f.name: Factor(f.name, values=f.values[:1]) for f in grid[:2]}
    sub = dataclasses.replace(
        study, factors=tuple(first.get(f.name, f) for f in study.factors)
    )
    table = run_study(sub, "in-process", progress=False)
    fresh = make_figures.study_fingerprint(table, sub)["members"]
    assert len(fresh) == 4  # 2 payloads x 2 seeds
    for member, value in fresh.items():
        diff = make_figures.differences(
            {member: recorded["members"][member]}, {member: value}
        )
        assert not diff, (
            f"study_panda_fidc_map.png is stale ({diff}): python "
            "docs/make_figures.py --only study"
        )
