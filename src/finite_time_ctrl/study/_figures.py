"""Figures of a study: a metric against each factor, a two-factor map."""

from __future__ import annotations

import numpy as np

from ..figure_labels import factor_label, metric_label

#: The folder of the figures inside a study's output.
FOLDER = "figures"


def draw_figures(members, study, metric, out, fmt="png", dpi=110.0):
    """Draw the figures of a study into ``out``; return their names.

    ``out`` is the open :class:`~finite_time_ctrl.outputs.OutputDir` the
    figures are staged in (as ``figures/<name>.<fmt>``).

    One figure per factor: the members' worst-joint ``metric`` against the
    factor, one line per controller; for a grid factor the line is the
    mean over the seeds (and the other factors) and the band their min to
    max; a drawn factor is a scatter of every member. With two or more
    grid factors, a heat map of the mean over the first two, one panel
    per controller. Failed members are left out (they are counted in
    the summary's ``success_rate``).
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    ok = members[members["success"] & np.isfinite(members[metric])]
    paths = []
    for f in study.factors:
        fig = factor_figure(ok, study, f, metric)
        paths.append(_save(fig, out, f"{metric}_vs_{f.name}", fmt, dpi))
        plt.close(fig)
    grid = [f for f in study.factors if f.is_grid]
    if len(grid) >= 2:
        fig = heat_map(ok, grid[:2], metric, study)
        fx, fy = grid[:2]
        stem = f"{metric}_map_{fx.name}_{fy.name}"
        paths.append(_save(fig, out, stem, fmt, dpi))
        plt.close(fig)
    return paths


def factor_figure(ok, study, f, metric):
    """Return the figure of ``metric`` against the factor ``f``.

    Args:
        ok: The successful members with a value of ``metric``.
        study: The study.
        f: One of its factors.
        metric: The metric column.
    """
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(5.6, 3.8))
    for name, rows in ok.groupby("controller", sort=True):
        if f.is_grid:
            g = rows.groupby(f.name)[metric]
            x = np.array(g.mean().index, dtype=float)
            ax.plot(x, g.mean().to_numpy(), marker="o", label=name)
            ax.fill_between(
                x, g.min().to_numpy(), g.max().to_numpy(), alpha=0.25
            )
        else:
            ax.scatter(rows[f.name], rows[metric], s=10, label=name)
    ax.set_xlabel(factor_label(f.name, study.controllers))
    ax.set_ylabel(metric_label(metric))
    fig.suptitle(study.name, fontsize=10)
    spread = "mean and range of the seeds" if f.is_grid else "every member"
    ax.set_title(f"worst joint: {spread}", fontsize=9)
    if len(ax.get_legend_handles_labels()[0]):
        ax.legend(fontsize=8)
    fig.tight_layout()
    return fig


def heat_map(ok, factors, metric, study):
    """Return the map of the mean ``metric`` over two grid factors.

    One panel per controller; the colour bar carries the metric's unit.
    """
    import matplotlib.pyplot as plt

    fx, fy = factors
    names = list(study.controllers)
    fig, axes = plt.subplots(
        1, len(names), figsize=(4.6 * len(names), 3.8), squeeze=False
    )
    for ax, name in zip(axes[0], names):
        rows = ok[ok["controller"] == name]
        table = rows.pivot_table(
            index=fy.name, columns=fx.name, values=metric, aggfunc="mean"
        ).reindex(index=sorted(fy.values), columns=sorted(fx.values))
        image = ax.imshow(table.to_numpy(), origin="lower", aspect="auto")
        ax.set_xticks(range(table.shape[1]), [f"{v:g}" for v in table.columns])
        ax.set_yticks(range(table.shape[0]), [f"{v:g}" for v in table.index])
        ax.set_xlabel(factor_label(fx.name, study.controllers))
        ax.set_ylabel(factor_label(fy.name, study.controllers))
        ax.set_title(f"{name}: mean over seeds and other factors", fontsize=9)
        fig.colorbar(image, ax=ax, label=metric_label(metric))
    fig.suptitle(f"{study.name}: worst joint", fontsize=10)
    fig.tight_layout()
    return fig


def _save(fig, out, stem, fmt, dpi):
    name = f"{FOLDER}/{stem}.{fmt}"
    out.write(name, lambda f: fig.savefig(f, format=fmt, dpi=dpi))
    return name
