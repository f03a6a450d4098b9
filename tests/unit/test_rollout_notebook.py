"""A Rollout in a notebook: rich display, figures, a tidy table, a replay."""

from __future__ import annotations

import html
import re

import numpy as np
import pytest

import finite_time_ctrl as ftc
from finite_time_ctrl import viewer
from finite_time_ctrl.exceptions import SettingError
from finite_time_ctrl.paper import Q0, paper_controllers
from finite_time_ctrl.trajectories import PaperTrajectory
from tests.rollouts import zero_rollout


@pytest.fixture(scope="module")
def arm():
    return ftc.load_robot("paper_2dof")


@pytest.fixture(scope="module")
def rollout(arm):
    ctrl = paper_controllers(arm)["FIDC"]
    return ftc.simulate(arm, ctrl, PaperTrajectory(), Q0, t_final=0.3, dt=1e-3)


def test_rich_display_says_what_ran_and_how_it_ended(rollout):
    text = rollout._repr_html_()
    assert "FIDC" in text and "paper_2dof" in text and "success" in text
    assert "dt = 0.001 s, 301 samples" in text
    assert html.escape(rollout.settings.controller_repr) in text
    rows = re.findall(r"<tr><td[^>]*>(joint\d)</td>", text)
    assert rows == rollout.settings.joint_names
    # The small error plot is an embedded PNG: no file, no script.
    assert "src='data:image/png;base64,iVBOR" in text
    assert "<script" not in text


def test_rich_display_escapes_what_the_rollout_holds(rollout):
    other = ftc.Rollout(
        **{
            k: getattr(rollout, k)
            for k in ("t", "q", "v", "tau", "q_d", "v_d", "a_d", "e", "de")
        },
        settings=rollout.settings.copy(),
    )
    other.settings.controller = "<script>alert(1)</script>"
    other.fail("diverged <b>here</b>")
    text = other._repr_html_()
    assert "<script>" not in text and "&lt;script&gt;" in text
    assert "failed (status -1)" in text and "&lt;b&gt;here" in text


def test_plot_returns_one_panel_per_joint(rollout):
    fig = rollout.plot()
    assert len(fig.axes) == 2 and fig.axes[0].get_yscale() == "log"
    assert fig._repr_png_()[:8] == b"\x89PNG\r\n\x1a\n"
    np.testing.assert_allclose(
        fig.axes[1].lines[0].get_ydata(),
        np.maximum(np.abs(rollout.e[:, 1]), 1e-16),
    )
    assert rollout.plot("torques").axes[0].get_yscale() == "linear"
    with pytest.raises(SettingError, match="kind must be one of"):
        rollout.plot("phase")


def test_to_dataframe_is_tidy_with_units(rollout):
    df = rollout.to_dataframe()
    n, nv = rollout.tau.shape
    assert len(df) == n * nv
    assert list(df.columns) == [
        "t",
        "joint",
        "q",
        "q_d",
        "v",
        "v_d",
        "a_d",
        "tau",
        "e",
        "de",
    ]
    for j, name in enumerate(rollout.settings.joint_names):
        one = df[df.joint == name]
        np.testing.assert_array_equal(one.e.to_numpy(), rollout.e[:, j])
        np.testing.assert_array_equal(one.t.to_numpy(), rollout.t)
    assert df.attrs["units"]["tau"] == "N m" and df.attrs["units"]["t"] == "s"
    assert df.attrs["success"] is True


def test_to_dataframe_leaves_out_q_when_nq_differs_from_nv():
    ro = zero_rollout(
        4,
        2,
        nq=3,
        settings={"joint_names": ["a", "b"]},
    )
    df = ro.to_dataframe()
    assert "q" not in df.columns and "nq=3" in df.attrs["note"]


def test_inline_viewer_is_a_sandboxed_self_contained_frame(arm, rollout):
    view = viewer.inline(arm, rollout, height=300)
    out = view._repr_html_()
    assert out.startswith(
        "<iframe class='ftc-inline-viewer' sandbox='allow-scripts'"
    )
    assert "height:300px" in out
    page = html.unescape(re.search(r'srcdoc="([^"]*)"', out)[1])
    assert page == view.page and page.startswith("<!DOCTYPE html>")
    # No address to fetch from: the client and the scene are inside.
    assert "src=" not in page.split("<script>")[0] and "http" not in out
    with pytest.raises(SettingError, match="height must be an integer"):
        viewer.inline(arm, rollout, height=5)


def test_live_frame_points_at_the_server():
    with viewer.MeshcatServer(0) as server:
        frame = viewer.live_frame(server, height=200)
        assert frame.url == server.url
        assert f'src="{server.url}"' in frame._repr_html_()
