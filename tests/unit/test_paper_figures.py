"""Figs 1-10 drawn from the paper's rollouts: legends clear of the curves."""

from __future__ import annotations

import matplotlib
import pytest

from finite_time_ctrl.paper import paper_rollouts
from finite_time_ctrl.paper_figures import PAPER_FIGURES, paper_figure

from ._figure_checks import clipped, points_under, texts_under

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


@pytest.fixture(scope="module")
def rollouts():
    return paper_rollouts()


@pytest.mark.parametrize("number", [f[0] for f in PAPER_FIGURES])
def test_the_legend_covers_no_curve_and_no_text(rollouts, number):
    fig = paper_figure(number, rollouts)
    try:
        fig.canvas.draw()
        renderer = fig.canvas.get_renderer()
        legends = fig.legends + [
            ax.get_legend() for ax in fig.axes if ax.get_legend()
        ]
        assert legends, "every figure names its curves"
        for legend in legends:
            extent = legend.get_window_extent(renderer)
            assert points_under(fig, extent) == 0
            # Nor a title, a label or a tick label.
            assert not texts_under(fig, extent, own=legend.get_texts())
        assert not clipped(fig)
    finally:
        plt.close(fig)


@pytest.mark.parametrize("number", [f[0] for f in PAPER_FIGURES])
def test_axes_carry_units(rollouts, number):
    fig = paper_figure(number, rollouts)
    try:
        for ax in fig.axes:
            assert ax.get_ylabel().endswith("]")
        assert fig.axes[-1].get_xlabel() == "time [s]"
    finally:
        plt.close(fig)
