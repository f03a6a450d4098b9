"""The documentation's links resolve and every public name is documented."""

from __future__ import annotations

import inspect
import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

import finite_time_ctrl as ftc

ROOT = Path(__file__).resolve().parents[2]
PAGES = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]
LINK = re.compile(r"\]\(([^)#]+)(?:#[^)]*)?\)")


@pytest.mark.parametrize("page", PAGES, ids=lambda p: p.name)
def test_relative_links_resolve(page):
    for target in LINK.findall(page.read_text()):
        if "://" in target:
            continue
        assert (page.parent / target).exists(), f"{page.name}: {target}"


def test_every_docs_page_is_in_the_index():
    index = (ROOT / "docs" / "index.md").read_text()
    for page in PAGES[1:]:
        if page.name != "index.md":
            assert f"({page.name})" in index, page.name
            assert f"\n{page.stem}\n" in index, f"{page.name}: not in toctree"


@pytest.mark.parametrize("name", ftc.__all__)
def test_public_names_have_docstrings(name):
    obj = getattr(ftc, name)
    assert inspect.getdoc(obj), name


def test_sphinx_builds_the_docs_without_a_warning(tmp_path):
    """Every page and every docstring of the API reference renders: -W
    turns Sphinx's warnings (a broken cross-reference, a malformed
    docstring, a duplicate object) into errors."""
    env = dict(os.environ, PYTHONWARNINGS="ignore::DeprecationWarning")
    done = subprocess.run(
        [
            sys.executable,
            "-m",
            "sphinx",
            "-W",
            "--keep-going",
            "-q",
            "-b",
            "html",
            str(ROOT / "docs"),
            str(tmp_path / "html"),
        ],
        capture_output=True,
        text=True,
        env=env,
        timeout=300,
        check=False,
    )
    assert done.returncode == 0, done.stderr
    api = (tmp_path / "html" / "api.html").read_text()
    for name in ("FIDC", "simulate_batch", "load_robot", "export_html"):
        assert name in api, name
