r"""When a rollout that reached ``t_final`` has lost its reference.

A rollout fails (status -1) when its plant diverges: a state beyond
:math:`10^6` or not finite. A plant can also drift far from the reference
and stay finite: an all-point-mass arm loaded with ``--lenient`` ended at
21.8 rad and a hand whose Coulomb friction the law ignores at 50.6 rad,
both reported as success. :func:`lost_tracking` is the rule that tells:

.. math::

    |e_j(t)| > B_j = K \left(|e_j(0)| + R_j\right) + E
    \quad \text{for every } t \in [t_1, t_1 + W]

where :math:`R_j` is the range the reference covers on joint :math:`j`
over the run (:math:`\max - \min` of its displacement from its start),
:math:`K` = :data:`GROWTH` = 10, :math:`E` = :data:`FLOOR` = 1 (rad or
m) and :math:`W` = :data:`WINDOW` = a tenth of the run (at least one
period). An error ten times the start's error plus the reference's own
motion, held over a tenth of the run, is not a transient of any law here
(their overshoot is a fraction of the initial error); the floor of a
radian (57 degrees) keeps a regulation task (no initial error, no motion)
from being "lost" by the steady error a disturbance or a model mismatch
leaves (0.1 rad in the theory tests of a constant disturbance).
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

#: K: how many times the start's error plus the reference's range the
#: error must exceed.
GROWTH = 10.0
#: E: the absolute part of the bound [rad or m].
FLOOR = 1.0
#: W: the fraction of the run the error must stay above the bound.
WINDOW = 0.1


class Lost(NamedTuple):
    """Where a rollout lost its reference.

    Attributes:
        joint: The joint's index (velocity coordinate).
        t_lost: The time from which its error stayed above the bound [s].
        bound: The bound :math:`B_j` [rad or m].
        peak: The largest ``|e_j|`` of the run [rad or m].
        message: What happened, with a remedy.
    """

    joint: int
    t_lost: float
    bound: float
    peak: float
    message: str


def may_be_lost(e) -> bool:
    r"""Whether any joint's error exceeds the bound without the range.

    A cheap test on ``e`` (N, nv) alone: :math:`R_j \ge 0`, so a rollout
    for which it is False has not lost its reference, and the reference's
    displacement need not be computed.
    """
    e = np.abs(np.asarray(e, dtype=float))
    if e.shape[0] == 0:
        return False
    return bool(np.any(e.max(axis=0) > GROWTH * e[0] + FLOOR))


def tracking_bounds(e, reference_offset) -> np.ndarray:
    r"""Return :math:`B_j` per joint, shape (nv,), [rad or m].

    Args:
        e: Position error of Eq. (5), shape (N, nv).
        reference_offset: The reference's displacement from its first
            sample, shape (N, nv) (``q_d - q_d[0]`` on revolute and
            prismatic joints).
    """
    e = np.asarray(e, dtype=float)
    offset = np.asarray(reference_offset, dtype=float)
    span = offset.max(axis=0) - offset.min(axis=0)
    return GROWTH * (np.abs(e[0]) + span) + FLOOR


def lost_tracking(t, e, reference_offset, names) -> Lost | None:
    """Return where the rollout lost its reference, or None if it did not.

    The rule is the module's; the joint reported is the first to stay
    above its bound for the window, at the time it crossed it.

    Args:
        t: Sample times, shape (N,), [s].
        e: Position error of Eq. (5), shape (N, nv).
        reference_offset: The reference's displacement from its first
            sample, shape (N, nv).
        names: A name per velocity coordinate, for the message.
    """
    t = np.asarray(t, dtype=float)
    e = np.abs(np.asarray(e, dtype=float))
    if t.size < 2 or not np.all(np.isfinite(e)):
        return None  # too short to tell, or the divergence check's case
    bounds = tracking_bounds(e, reference_offset)
    window = max(WINDOW * (t[-1] - t[0]), t[1] - t[0])
    best = None
    for j in range(e.shape[1]):
        start = _first_long_stretch(t, e[:, j] > bounds[j], window)
        if start is not None and (best is None or start[1] < best[1]):
            best = (j, start[1], start[0])
    if best is None:
        return None
    j, _, k = best
    peak = float(e[:, j].max())
    message = (
        f"tracking was lost: the error of joint {names[j]!r} stayed above "
        f"{bounds[j]:.3g} (10 times its initial error plus the "
        f"reference's range, plus {FLOOR:g}) from t={t[k]:.6g} s for over "
        f"{window:.3g} s (a tenth of the run), up to {peak:.3g}; the plant "
        f"is not following the reference: check the model the law uses "
        f"(masses, inertias, friction it does not compensate), the gains "
        f"and the torque limits"
    )
    return Lost(j, float(t[k]), float(bounds[j]), peak, message)


def _first_long_stretch(t, above, window):
    """Return ``(k, t_end)`` of the first run of True lasting ``window``.

    ``k`` is the stretch's first sample and ``t_end`` the time at which
    it had lasted ``window``; None if no stretch lasts that long.
    """
    if not above.any():
        return None
    edges = np.diff(np.concatenate(([0], above.astype(np.int8), [0])))
    starts = np.flatnonzero(edges == 1)
    ends = np.flatnonzero(edges == -1) - 1  # last sample of each stretch
    # Sample times are multiples of dt: 1e-9 of slack lets a stretch of
    # exactly one window (0.6 - 0.5 = 0.0999...) count as one.
    window = window * (1.0 - 1e-9)
    for k0, k1 in zip(starts, ends):
        if t[k1] - t[k0] >= window:
            k_end = int(np.searchsorted(t, t[k0] + window))
            return int(k0), float(t[min(k_end, k1)])
    return None
