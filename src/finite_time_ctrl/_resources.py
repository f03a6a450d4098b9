"""Where the URDFs bundled with finite_time_ctrl live at run time."""

from __future__ import annotations

from pathlib import Path


def bundled_robots_dir() -> Path:
    """Return the directory holding the bundled URDFs.

    A wheel carries the repository's ``robots/`` as
    ``finite_time_ctrl/robots``; an editable install or a source checkout
    finds it at the repository root.
    """
    here = Path(__file__).resolve().parent
    for candidate in (here / "robots", here.parents[1] / "robots"):
        if (candidate / "paper_2dof.urdf").is_file():
            return candidate
    raise FileNotFoundError(
        "the bundled robots/ directory is missing from this installation of "
        f"finite_time_ctrl (looked in {here / 'robots'} and "
        f"{here.parents[1] / 'robots'}); reinstall the package"
    )


def bundled_robots() -> dict[str, Path]:
    """Return the bundled URDFs keyed by name (file stem)."""
    return {p.stem: p for p in sorted(bundled_robots_dir().glob("*.urdf"))}
