"""The nominal closed loop built from the library's own controller code.

With the controller's model equal to the plant, ``error_acceleration``
returns :math:`\\ddot e` of the continuous-time closed loop: the plant's
forward dynamics under the controller's torque, minus the reference
acceleration. For FIDC this is Eq. (9); the theory tests check the
controllers' declarations on it.
"""

from __future__ import annotations

import numpy as np

from finite_time_ctrl.trajectories import Trajectory

# A reference state at which the closed loop is evaluated (any will do:
# with an exact model the error dynamics of FIDC and IDC do not depend on
# it, and CFPD+'s does, which the tests must tolerate).
Q_D = np.array([0.4, -0.3])
V_D = np.array([0.2, 0.5])
A_D = np.array([-1.0, 0.7])


def error_acceleration(controller, plant, e, de, q_d=Q_D, v_d=V_D, a_d=A_D):
    """Return e'' at the error state (e, de) in continuous time."""
    q = q_d + e
    v = v_d + de
    tau = controller.torque(q, v, q_d, v_d, a_d)
    return plant.forward_dynamics(q, v, tau) - a_d


class Constant(Trajectory):
    """A set-point: q_d constant, v_d = a_d = 0 (regulation)."""

    def __init__(self, q):
        self.q = np.asarray(q, dtype=float)
        self.nq = self.nv = self.q.size

    def evaluate(self, t):
        n = t.shape[0]
        z = np.zeros((n, self.nv))
        return np.tile(self.q, (n, 1)), z, z.copy()
