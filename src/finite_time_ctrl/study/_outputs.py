"""What ``ftc study`` writes: the table, a summary, figures, a manifest."""

from __future__ import annotations

import json
import os
from pathlib import Path

import numpy as np

from .._version import __version__
from ..exceptions import SettingError
from ._chunk import METRICS


def member_table(table, metric: str):
    """Return one row per member: its worst joint's ``metric``.

    The worst joint is the largest value; a NaN (failed, or not settled)
    on any joint makes the member's value NaN.

    Raises:
        SettingError: If ``metric`` is not a column of the table.
    """
    if metric not in table.columns or metric in ("member", "joint"):
        raise SettingError(
            f"metric must be one of {list(METRICS)}; got {metric!r}"
        )
    keys = [c for c in table.columns if c not in (*METRICS, "joint")]
    keys = [c for c in keys if c != "saturation_fraction"]
    grouped = table.groupby("member", sort=True)
    worst = grouped[metric].apply(
        lambda x: np.nan if x.isna().any() else float(x.max())
    )
    out = grouped[keys].first().drop(columns="member", errors="ignore")
    out[metric] = worst
    return out.reset_index()


def summary(table, study, metric: str):
    """Return the summary: per controller and grid point, over the seeds.

    Columns: ``controller``, the grid factors, ``members``,
    ``success_rate`` and the mean, std, min and max of the members'
    worst-joint ``metric`` (successful members only).
    """
    per_member = member_table(table, metric)
    grid = [f.name for f in study.factors if f.is_grid]
    keys = ["controller", *grid]
    ok = per_member[per_member["success"]]
    stats = ok.groupby(keys, sort=True)[metric].agg(
        ["mean", "std", "min", "max"]
    )
    stats.columns = [f"{metric}_{c}" for c in stats.columns]
    counts = per_member.groupby(keys, sort=True).agg(
        members=("member", "count"), success_rate=("success", "mean")
    )
    return counts.join(stats).reset_index()


def write_outputs(
    table,
    study,
    out,
    *,
    metric: str = "rms_e",
    figures: bool = True,
    fmt: str = "png",
    dpi: float = 110.0,
    run: dict | None = None,
) -> dict:
    """Write ``table.parquet``, ``summary.csv``, figures and ``manifest.json``.

    Args:
        table: The table of :func:`~finite_time_ctrl.study.run_study`.
        study: The study that made it.
        out: The output directory.
        metric: The metric of the summary and the figures.
        figures: Whether to draw the figures (matplotlib).
        fmt: Figure format, ``png``, ``pdf`` or ``svg``.
        dpi: Resolution of PNG figures.
        run: What ran it (executor, workers, seconds), for the manifest.

    Returns:
        The manifest.
    """
    import pandas as pd

    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    _replace(out / "table.parquet", lambda p: table.to_parquet(p, index=False))
    summ = summary(table, study, metric)
    _replace(out / "summary.csv", lambda p: summ.to_csv(p, index=False))
    drawn = []
    if figures:
        from ._figures import draw_figures

        drawn = draw_figures(
            member_table(table, metric), study, metric, out, fmt, dpi
        )
    per_member = table.groupby("member")["status"].first()
    import pinocchio as pin
    import pyarrow

    manifest = {
        "format": 1,
        "study": study.describe(),
        "fingerprint": study.fingerprint(),
        "members": int(per_member.size),
        "succeeded": int((per_member == 0).sum()),
        "failed": int((per_member == -1).sum()),
        "not_run": int((per_member == -2).sum()),
        "rows": int(len(table)),
        "metric": metric,
        "run": run or {},
        "files": {
            "table": "table.parquet",
            "summary": "summary.csv",
            "parts": "parts/",
            "figures": [str(p.relative_to(out)) for p in drawn],
        },
        "versions": {
            "finite_time_ctrl": __version__,
            "pinocchio": pin.__version__,
            "numpy": np.__version__,
            "pandas": pd.__version__,
            "pyarrow": pyarrow.__version__,
        },
    }
    text = json.dumps(manifest, indent=2, allow_nan=False)
    _replace(out / "manifest.json", lambda p: Path(p).write_text(text))
    return manifest


def _replace(path: Path, write) -> None:
    """Write through a temporary file, then move it into place."""
    tmp = path.with_name(f".tmp-{path.name}-{os.getpid()}")
    write(tmp)
    os.replace(tmp, path)
