"""Fixtures of the viewer unit tests (short paper rollouts, so fast)."""

from __future__ import annotations

import pytest

import finite_time_ctrl as ftc
from tests.viewer_testing import paper_rollout


@pytest.fixture(scope="module")
def arm():
    return ftc.load_robot("paper_2dof")


@pytest.fixture(scope="module")
def fidc_rollout(arm):
    return paper_rollout(arm, "FIDC", 1.0)
