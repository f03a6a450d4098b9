"""Sphinx configuration: Markdown pages (MyST) and the API from docstrings."""

project = "finite_time_ctrl"
author = "finite_time_ctrl developers"
extensions = [
    "myst_parser",
    "sphinx.ext.autodoc",
    "sphinx.ext.napoleon",
]
autodoc_typehints = "description"
source_suffix = {".md": "markdown"}
root_doc = "index"
exclude_patterns = ["_build"]
napoleon_google_docstring = True
napoleon_numpy_docstring = False
autodoc_member_order = "bysource"
myst_heading_anchors = 3
suppress_warnings = ["myst.xref_missing"]
