"""The figures of ``ftc compare``: labelled panels, one meaning per mark."""

from __future__ import annotations

import matplotlib
import numpy as np
import pandas as pd
import pytest

from finite_time_ctrl.comparison._figures import (
    MARKS,
    bar_marks,
    overview_figure,
    scenario_figure,
)
from finite_time_ctrl.comparison._outputs import SHOWN
from finite_time_ctrl.figure_labels import metric_label

from ._figure_checks import clipped, texts

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

CONTROLLERS = ["good", "diverged", "slow", "still"]


def _members():
    """Two seeds per controller: one of each way a bar can be missing."""
    rows = []
    for name in CONTROLLERS:
        for seed in (0, 1):
            row = {
                "scenario": "nominal",
                "controller": name,
                "seed": seed,
                "success": name != "diverged",
            }
            for m in SHOWN:
                row[m] = 0.1 * (seed + 1)
            if name == "diverged":
                row.update(dict.fromkeys(SHOWN, np.nan))
            if name == "slow":  # ran to t_final, never within 1e-3
                row["settling_time_1e-3"] = np.nan
            if name == "still":  # never moved: no roughness at all
                row["tau_rms_second_difference"] = 0.0
            rows.append(row)
    return pd.DataFrame(rows)


@pytest.fixture
def figure():
    fig = scenario_figure("nominal", _members(), CONTROLLERS)
    yield fig
    plt.close(fig)


def test_marks_say_why_a_bar_is_missing():
    members = _members()
    assert bar_marks(members, "settling_time_1e-3", CONTROLLERS) == [
        None,
        "failed",
        "never settled",
        None,
    ]
    assert bar_marks(members, "tau_rms_second_difference", CONTROLLERS) == [
        None,
        "failed",
        None,
        "0",
    ]


def test_each_mark_is_drawn_at_its_controller(figure):
    figure.canvas.draw()
    for ax, metric in zip(figure.axes, SHOWN):
        marks = bar_marks(_members(), metric, CONTROLLERS)
        drawn = {round(t.get_position()[0]): t.get_text() for t in ax.texts}
        assert drawn == {i: m for i, m in enumerate(marks) if m}
        # ... inside its panel, not on or past an edge.
        renderer = figure.canvas.get_renderer()
        for t in ax.texts:
            e = t.get_window_extent(renderer)
            assert ax.bbox.x0 < e.x0 and e.x1 < ax.bbox.x1, t.get_text()


def test_the_caption_explains_every_mark(figure):
    caption = " ".join(t.get_text() for t in figure.texts)
    for mark, meaning in MARKS.items():
        assert f"{mark}: {meaning}" in caption


def test_panels_are_titled_in_words_with_units(figure):
    for ax, metric in zip(figure.axes, SHOWN):
        assert ax.get_title() == metric_label(metric)
        assert ax.get_title().endswith("]") and metric not in ax.get_title()
    assert not clipped(figure)


def test_the_overview_names_its_metric_with_a_unit():
    members = _members()
    fig = overview_figure(members, "rms_e", CONTROLLERS, ["nominal"])
    try:
        words = [t.get_text() for t in texts(fig)]
        assert "log10 of RMS position error [rad]" in words
        assert not any(w == "rms_e" or w.startswith("rms_e ") for w in words)
    finally:
        plt.close(fig)


def test_a_prismatic_joint_puts_its_units_on_the_panels():
    from finite_time_ctrl.units import LINEAR, ROTARY

    fig = scenario_figure(
        "nominal", _members(), CONTROLLERS, units=(ROTARY, LINEAR)
    )
    try:
        titles = [ax.get_title() for ax in fig.axes]
        assert "RMS position error [rad or m]" in titles
        assert "peak |torque| [N m or N]" in titles
    finally:
        plt.close(fig)
