"""What ``ftc compare`` writes: the table (CSV, Parquet), summary, figures."""

from __future__ import annotations

import numpy as np

from .._version import __version__
from ..outputs import OutputDir
from ..study import METRICS
from ._run import KEYS

#: The columns that name one member: a rollout of a scenario.
MEMBER = list(KEYS[:3])

#: The documented columns of the table, in order (``saturation_fraction``
#: with ``saturate``; the scenarios' factor columns follow).
COLUMNS = (*KEYS, "success", "status", "message", *METRICS)
#: The metrics the summary and the figures show.
SHOWN = (
    "rms_e",
    "final_abs_e",
    "settling_time_1e-3",
    "rms_tau",
    "tau_rms_second_difference",
    "peak_abs_tau",
)


def per_member(table):
    """Return one row per scenario, controller and seed: worst joints.

    Each metric is its largest value over the joints; a NaN on any joint
    (failed, or not settled) makes it NaN.
    """
    keys = MEMBER
    metrics = [m for m in (*METRICS, "saturation_fraction") if m in table]
    grouped = table.groupby(keys, sort=False)
    worst = grouped[metrics].max()
    worst[grouped[metrics].apply(lambda x: x.isna().any())] = np.nan
    worst["success"] = grouped["success"].all()
    return worst.reset_index()


def summary(table):
    """Return per scenario and controller the mean over seeds.

    Columns: ``scenario``, ``controller``, ``seeds``, ``success_rate``
    and, per metric, the mean over the seeds of the worst joint (NaN if a
    seed failed or did not settle).
    """
    members = per_member(table)
    keys = ["scenario", "controller"]
    grouped = members.groupby(keys, sort=False)
    metrics = [m for m in (*METRICS, "saturation_fraction") if m in members]
    out = grouped[metrics].agg(lambda x: x.mean(skipna=False))
    out.insert(0, "success_rate", grouped["success"].mean())
    out.insert(0, "seeds", grouped["seed"].count())
    return out.reset_index()


def write_outputs(
    table,
    out,
    *,
    settings: dict,
    figures: bool = True,
    fmt: str = "png",
    dpi: float = 110.0,
    units=None,
) -> list:
    """Write ``table.csv``, ``table.parquet``, ``summary.csv`` and figures.

    Written as one unit through :class:`~finite_time_ctrl.outputs.OutputDir`
    (``manifest.json`` last, with the settings and versions).

    Args:
        table: The table of :func:`~finite_time_ctrl.comparison.compare`.
        out: The output directory.
        settings: JSON-ready settings of the run, for the manifest.
        figures: Whether to draw the figures (matplotlib).
        fmt: Figure format, ``png``, ``pdf`` or ``svg``.
        dpi: Resolution of PNG figures.
        units: The robot's :func:`~finite_time_ctrl.units.joint_units`,
            for the figures' axes; rotary joints' units if ``None``.

    Returns:
        The names of the files written.

    Raises:
        OutputError: If another run holds the directory's lock.
    """
    with OutputDir(out, "ftc compare", settings) as d:
        stage_outputs(table, d, figures=figures, fmt=fmt, dpi=dpi, units=units)
        return d.names


def stage_outputs(
    table, d, *, figures=True, fmt="png", dpi=110.0, units=None
) -> None:
    """Stage the outputs in an open OutputDir ``d`` and commit it."""
    import pandas as pd
    import pinocchio as pin

    summ = summary(table)
    d.write("table.csv", lambda f: table.to_csv(f, index=False))
    d.write("table.parquet", lambda f: table.to_parquet(f, index=False))
    d.write("summary.csv", lambda f: summ.to_csv(f, index=False))
    if figures:
        from ._figures import draw_figures

        draw_figures(per_member(table), d, fmt, dpi, units=units)
    versions = {
        "finite_time_ctrl": __version__,
        "pinocchio": pin.__version__,
        "numpy": np.__version__,
        "pandas": pd.__version__,
    }
    # Members that could not run (status -2) leave the comparison partial.
    not_run = int(table.drop_duplicates(MEMBER)["status"].eq(-2).sum())
    d.commit(
        complete=not_run == 0,
        rows=int(len(table)),
        not_run=not_run,
        versions=versions,
    )
