"""Pickling a Robot with mimic joints must not hand back a crashing model.

Observed with pin 4.1.0: pickling, ``saveToString`` or ``saveToXML`` of a
model with mimic joints gives a model whose RNEA segfaults. Robot pickles
such models as the recipe load_robot kept. The round trip runs in a
subprocess so that a regression crashes that process, not the test run.
"""

from __future__ import annotations

import pickle
import subprocess
import sys

import pinocchio as pin
import pytest

import finite_time_ctrl as ftc

ROUND_TRIP = """
import pickle, numpy as np, finite_time_ctrl as ftc
arm = ftc.load_robot("paper_2dof", viscous_friction=[0.1, 0.2])
arm.name = "renamed"
back = pickle.loads(pickle.dumps(arm))
q, v, a = np.array([0.3, -1.1]), np.array([0.4, 0.2]), np.array([1.0, -2.0])
assert back.name == "renamed" and back.has_mimic
np.testing.assert_array_equal(back.damping, [0.1, 0.2])
np.testing.assert_array_equal(
    back.inverse_dynamics(q, v, a), arm.inverse_dynamics(q, v, a)
)
tau = arm.inverse_dynamics(q, v, a)
np.testing.assert_array_equal(
    back.forward_dynamics(q, v, tau), arm.forward_dynamics(q, v, tau)
)
print("ok")
"""


def test_mimic_robot_round_trips_through_pickle():
    done = subprocess.run(
        [sys.executable, "-c", ROUND_TRIP],
        capture_output=True,
        text=True,
        timeout=120,
        check=False,
    )
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip() == "ok"


def test_mimic_robot_from_a_bare_model_refuses_to_pickle(paper_arm):
    bare = ftc.Robot(pin.Model(paper_arm.model))
    with pytest.raises(TypeError, match="mimic joints.*load_robot"):
        pickle.dumps(bare)
