"""Figures of a comparison: the controllers side by side, per scenario."""

from __future__ import annotations

import numpy as np

from ..figure_labels import metric_label
from ..units import ROTARY
from ._outputs import SHOWN

#: Metrics of the overview maps (controllers against scenarios).
OVERVIEW = ("rms_e", "final_abs_e", "tau_rms_second_difference")

#: What a bar that cannot be drawn shows instead, one meaning each.
MARKS = {
    "failed": "every seed failed (diverged, or could not be built)",
    "never settled": "no seed settled to the tolerance before t_final",
    "0": "the value is exactly 0 (no bar on a log scale)",
}
#: The figure's caption: what each mark means.
CAPTION = "   ".join(f"{mark}: {meaning}" for mark, meaning in MARKS.items())


def bar_marks(rows, metric, controllers) -> list[str | None]:
    """Return, per controller, the mark drawn instead of its bar, or None.

    ``"failed"`` if none of its members succeeded; ``"never settled"`` if
    some succeeded but none has a value (a settling time not reached);
    ``"0"`` if the mean is exactly zero; ``None`` if the bar is drawn.

    Args:
        rows: The scenario's rows of
            :func:`~finite_time_ctrl.comparison._outputs.per_member`.
        metric: The metric column.
        controllers: The controllers, in the order of the bars.
    """
    marks = []
    for name in controllers:
        mine = rows[rows["controller"] == name]
        values = mine.loc[mine["success"], metric].to_numpy(float)
        values = values[np.isfinite(values)]
        if not mine["success"].any():
            marks.append("failed")
        elif values.size == 0:
            marks.append("never settled")
        elif values.mean() == 0.0:
            marks.append("0")
        else:
            marks.append(None)
    return marks


def scenario_figure(scenario, rows, controllers, units=(ROTARY,)):
    """Return the figure of one scenario: a panel per metric of SHOWN.

    Each panel has a bar per controller, the mean over the seeds that
    have a value of the worst joint, with those seeds' min to max as an
    error bar (a log scale where the means span over a decade); a
    controller without a bar gets one of the :data:`MARKS`, explained in
    the caption. Panels are titled by
    :func:`~finite_time_ctrl.figure_labels.metric_label` in the joints'
    ``units``.
    """
    import matplotlib.pyplot as plt
    from matplotlib.ticker import NullFormatter

    x = np.arange(len(controllers))
    fig, axes = plt.subplots(2, 3, figsize=(11.0, 6.0))
    for ax, metric in zip(axes.flat, SHOWN):
        ok_rows = rows[rows["success"]]
        g = ok_rows.groupby("controller", sort=False)[metric]
        mean = g.mean().reindex(controllers).to_numpy(float)
        lo = g.min().reindex(controllers).to_numpy(float)
        hi = g.max().reindex(controllers).to_numpy(float)
        marks = bar_marks(rows, metric, controllers)
        ok = np.array([m is None for m in marks])
        ax.bar(x[ok], mean[ok], color="C0")
        ax.errorbar(
            x[ok],
            mean[ok],
            yerr=[mean[ok] - lo[ok], hi[ok] - mean[ok]],
            fmt="none",
            ecolor="k",
            capsize=3,
        )
        if ok.any() and mean[ok].max() > 10 * mean[ok].min():
            ax.set_yscale("log")
            # Minor labels crowd a log axis: the decades suffice.
            ax.yaxis.set_minor_formatter(NullFormatter())
        for i, mark in enumerate(marks):
            if mark is not None:
                ax.text(
                    i,
                    0.03,
                    mark,
                    ha="center",
                    va="bottom",
                    rotation=90 if len(mark) > 1 else 0,
                    fontsize=7,
                    color="tab:red" if mark == "failed" else "0.3",
                    transform=ax.get_xaxis_transform(),
                )
        # Every controller's slot, bar or mark: autoscaling sees bars only.
        ax.set_xlim(-0.6, len(controllers) - 0.4)
        ax.set_xticks(x, controllers, rotation=45, fontsize=8)
        ax.set_title(metric_label(metric, units), fontsize=9)
    fig.suptitle(
        f"{scenario}: worst joint, mean (bars) and range (whiskers) of "
        "the seeds"
    )
    fig.text(0.5, 0.01, CAPTION, ha="center", va="bottom", fontsize=7)
    # Fixed margins: tight_layout took most of the figures' time.
    fig.subplots_adjust(
        left=0.07, right=0.98, bottom=0.17, top=0.88, hspace=0.6
    )
    return fig


def overview_figure(members, metric, controllers, scenarios, units=(ROTARY,)):
    """Return the map of ``metric``: log10 of the mean, per cell."""
    import matplotlib.pyplot as plt

    means = members.pivot_table(
        index="controller",
        columns="scenario",
        values=metric,
        aggfunc="mean",
    ).reindex(index=controllers, columns=scenarios)
    values = means.to_numpy(float)
    with np.errstate(divide="ignore", invalid="ignore"):
        logs = np.where(values > 0, np.log10(values), np.nan)
    fig, ax = plt.subplots(
        figsize=(1.0 + 0.75 * len(scenarios), 1.2 + 0.4 * len(controllers))
    )
    image = ax.imshow(logs, aspect="auto", cmap="viridis")
    ax.set_xticks(
        range(len(scenarios)),
        scenarios,
        rotation=45,
        ha="right",
        fontsize=8,
    )
    ax.set_yticks(range(len(controllers)), controllers, fontsize=8)
    lo, hi = image.get_clim()
    for i in range(logs.shape[0]):
        for j in range(logs.shape[1]):
            if np.isfinite(values[i, j]):
                # Dark text on the bright (upper) half of viridis.
                bright = logs[i, j] > 0.5 * (lo + hi)
                ax.text(
                    j,
                    i,
                    f"{values[i, j]:.2g}",
                    ha="center",
                    va="center",
                    fontsize=6,
                    color="k" if bright else "w",
                )
    label = metric_label(metric, units)
    fig.colorbar(image, ax=ax, label=f"log10 of {label}")
    ax.set_title(f"{label}, worst joint, mean over seeds", fontsize=9)
    fig.subplots_adjust(left=0.12, right=0.95, bottom=0.3, top=0.9)
    return fig


def draw_figures(members, out, fmt="png", dpi=110.0, units=None) -> None:
    """Draw one figure per scenario and one overview map per metric.

    Per scenario (``<scenario>.<fmt>``): :func:`scenario_figure`.
    Overview (``overview_<metric>.<fmt>``): :func:`overview_figure`, the
    log10 of the mean, controllers against scenarios; failed or unsettled
    members are left out.

    Args:
        members: :func:`~finite_time_ctrl.comparison._outputs.per_member`.
        out: The :class:`~finite_time_ctrl.outputs.OutputDir` to stage in.
        fmt: Figure format.
        dpi: Resolution of PNG figures.
        units: The joints' :func:`~finite_time_ctrl.units.joint_units`;
            rotary joints' if ``None``.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    units = (ROTARY,) if units is None else units
    controllers = list(dict.fromkeys(members["controller"]))
    for scenario, rows in members.groupby("scenario", sort=False):
        fig = scenario_figure(scenario, rows, controllers, units)
        _save(fig, out, scenario, fmt, dpi)
        plt.close(fig)
    scenarios = list(dict.fromkeys(members["scenario"]))
    for metric in OVERVIEW:
        fig = overview_figure(members, metric, controllers, scenarios, units)
        _save(fig, out, f"overview_{metric}", fmt, dpi)
        plt.close(fig)


def _save(fig, out, stem, fmt, dpi):
    out.write(f"{stem}.{fmt}", lambda f: fig.savefig(f, format=fmt, dpi=dpi))
