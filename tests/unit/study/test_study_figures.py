"""The figures of a study: titles inside the figure, axes with units."""

from __future__ import annotations

import matplotlib
import numpy as np
import pytest

from finite_time_ctrl.figure_labels import factor_label, metric_label
from finite_time_ctrl.study import Factor, Study
from finite_time_ctrl.study._figures import factor_figure, heat_map
from tests.unit._figure_checks import clipped

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


@pytest.fixture(scope="module")
def study():
    return Study(
        name="panda_fidc_payload_and_a_long_name",
        robot="paper_2dof",
        controllers={"fidc": {"Kp": 50.0, "Kd": 25.0, "a1": 0.5}},
        factors=(
            Factor("gain.a1", values=(0.3, 0.5, 0.7)),
            Factor("gain.Kp", values=(25.0, 50.0, 100.0)),
            Factor("plant.payload_mass", values=(0.0, 2.0)),
            Factor("initial.offset", normal=(0.05, 0.02)),
        ),
        t_final=1.0,
        dt=1e-3,
        seeds=2,
    )


@pytest.fixture(scope="module")
def members(study):
    table = study.members()
    table["success"] = True
    table["rms_e"] = np.random.default_rng(7).uniform(0.01, 0.1, len(table))
    return table


@pytest.mark.parametrize("k", range(4))
def test_a_factor_figure_keeps_its_titles_and_has_units(study, members, k):
    f = study.factors[k]
    fig = factor_figure(members, study, f, "rms_e")
    try:
        ax = fig.axes[0]
        assert ax.get_xlabel() == factor_label(f.name, study.controllers)
        assert ax.get_xlabel().endswith("]")
        assert (
            ax.get_ylabel()
            == metric_label("rms_e")
            == ("RMS position error [rad]")
        )
        assert not clipped(fig)
    finally:
        plt.close(fig)


def test_the_map_keeps_its_titles_and_has_units(study, members):
    fig = heat_map(members, study.factors[:2], "rms_e", study)
    try:
        ax, bar = fig.axes
        assert ax.get_xlabel() == "gain a1 [-]"
        assert ax.get_ylabel() == "gain Kp [1/s²]"
        assert bar.get_ylabel() == "RMS position error [rad]"
        assert not clipped(fig)
        # The map shows the mean over payloads and seeds, cell by cell.
        want = members.groupby(["gain.Kp", "gain.a1"])["rms_e"].mean()
        image = ax.get_images()[0].get_array()
        np.testing.assert_allclose(
            np.asarray(image), want.unstack().to_numpy(), rtol=1e-12
        )
    finally:
        plt.close(fig)
