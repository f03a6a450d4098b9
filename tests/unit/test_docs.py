"""The documentation's links resolve and every public name is documented."""

from __future__ import annotations

import inspect
import re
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


@pytest.mark.parametrize("name", ftc.__all__)
def test_public_names_have_docstrings(name):
    obj = getattr(ftc, name)
    assert inspect.getdoc(obj), name
