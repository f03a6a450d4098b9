"""A rollout of zeros for tests of what reads rollouts, not of the loop.

Tests of files, settings, tables and the viewer need a Rollout of given
shapes and settings; its numbers are beside the point. Import as
``tests.rollouts``.
"""

from __future__ import annotations

import numpy as np

import finite_time_ctrl as ftc


def zero_rollout(n, nv, *, nq=None, dt=1.0, settings=None):
    """Return a Rollout of ``n`` samples, every array zero.

    Args:
        n: Samples.
        nv: Velocity size (``tau``, ``v``, ``e``...).
        nq: Configuration size (``q``, ``q_d``); ``nv`` if None.
        dt: Time between samples [s] (``t = k dt``).
        settings: The rollout's settings.
    """
    zq = np.zeros((n, nv if nq is None else nq))
    zv = np.zeros((n, nv))
    return ftc.Rollout(
        t=np.arange(n) * dt,
        q=zq,
        v=zv,
        tau=zv,
        q_d=zq,
        v_d=zv,
        a_d=zv,
        e=zv,
        de=zv,
        settings=settings or {},
    )


def replay_rollout(t, q, nv):
    """Return a Rollout that moves through positions ``q`` at times ``t``.

    The reference is the motion itself (``q_d = q``); velocities, torques
    and errors are zero: what the viewer draws, nothing more.
    """
    t = np.asarray(t, float)
    z = np.zeros((t.size, nv))
    return ftc.Rollout(
        t=t,
        q=q,
        v=z,
        tau=z,
        q_d=q,
        v_d=z,
        a_d=z,
        e=z,
        de=z,
        settings={"dt": float(t[1] - t[0])},
    )
