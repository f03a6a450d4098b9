"""Figures of a comparison: the controllers side by side, per scenario."""

from __future__ import annotations

import numpy as np

from ._outputs import SHOWN

#: Metrics of the overview maps (controllers against scenarios).
OVERVIEW = ("rms_e", "final_abs_e", "tau_rms_second_difference")


def draw_figures(members, out, fmt="png", dpi=110.0) -> None:
    """Draw one figure per scenario and one overview map per metric.

    Per scenario (``<scenario>.<fmt>``): a bar per controller of each
    metric of :data:`SHOWN`, the mean over the seeds of the worst joint,
    with the seeds' min to max as an error bar (a log scale where the
    means span over a decade; "n/a" where a controller failed, did not
    settle or scored exactly 0). Overview
    (``overview_<metric>.<fmt>``): the log10 of that mean, controllers
    against scenarios. Failed or unsettled members are left out.

    Args:
        members: :func:`~finite_time_ctrl.comparison._outputs.per_member`.
        out: The :class:`~finite_time_ctrl.outputs.OutputDir` to stage in.
        fmt: Figure format.
        dpi: Resolution of PNG figures.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.ticker import NullFormatter

    controllers = list(dict.fromkeys(members["controller"]))
    x = np.arange(len(controllers))
    for scenario, rows in members.groupby("scenario", sort=False):
        fig, axes = plt.subplots(2, 3, figsize=(11.0, 5.6))
        for ax, metric in zip(axes.flat, SHOWN):
            g = rows.groupby("controller", sort=False)[metric]
            mean = g.mean().reindex(controllers).to_numpy(float)
            lo = g.min().reindex(controllers).to_numpy(float)
            hi = g.max().reindex(controllers).to_numpy(float)
            ok = np.isfinite(mean) & (mean > 0)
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
            for i in np.flatnonzero(~ok):
                # Failed, not settled, or exactly zero: say so.
                ax.text(
                    i,
                    0.02,
                    "n/a",
                    ha="center",
                    fontsize=7,
                    transform=ax.get_xaxis_transform(),
                )
            ax.set_xticks(x, controllers, rotation=45, fontsize=8)
            ax.set_title(metric, fontsize=9)
        fig.suptitle(
            f"{scenario}: worst joint, mean (bars) and range of seeds"
        )
        # Fixed margins: tight_layout took most of the figures' time.
        fig.subplots_adjust(
            left=0.07, right=0.98, bottom=0.14, top=0.88, hspace=0.55
        )
        _save(fig, out, scenario, fmt, dpi)
        plt.close(fig)
    scenarios = list(dict.fromkeys(members["scenario"]))
    for metric in OVERVIEW:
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
        fig.colorbar(image, ax=ax, label=f"log10 {metric}")
        ax.set_title(f"{metric} (worst joint, mean over seeds)", fontsize=9)
        fig.subplots_adjust(left=0.12, right=0.95, bottom=0.3, top=0.9)
        _save(fig, out, f"overview_{metric}", fmt, dpi)
        plt.close(fig)


def _save(fig, out, stem, fmt, dpi):
    out.write(f"{stem}.{fmt}", lambda f: fig.savefig(f, format=fmt, dpi=dpi))
