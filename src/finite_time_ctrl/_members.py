"""One batch law from one controller per member.

``simulate_batch`` takes one controller for every member or one per
member. Members sharing a controller object are computed together; those
whose controllers are of one class on one robot have their gains stacked
into one controller (:meth:`~finite_time_ctrl.Controller.stack`), so that a
gain sweep costs one call per step; the rest run group by group.
"""

from __future__ import annotations

import numpy as np


def batch_law(controllers):
    """Return an object with the loop's controller methods for the batch.

    Args:
        controllers: One controller per member, length N.

    Returns:
        The shared controller itself, a stacked controller, or a
        :class:`_Groups` running each group on its rows.
    """
    first = controllers[0]
    if all(c is first for c in controllers):
        return first
    groups: dict[tuple, list[int]] = {}
    for i, c in enumerate(controllers):
        groups.setdefault((type(c), id(c.robot)), []).append(i)
    laws = []
    for rows in groups.values():
        members = [controllers[i] for i in rows]
        stacked = type(members[0]).stack(members)
        if stacked is not None:
            laws.append((np.array(rows), stacked))
            continue
        by_object: dict[int, list[int]] = {}
        for i in rows:
            by_object.setdefault(id(controllers[i]), []).append(i)
        laws += [(np.array(r), controllers[r[0]]) for r in by_object.values()]
    if len(laws) == 1:
        return laws[0][1]
    return _Groups(laws)


class _Groups:
    """Several laws, each on its own rows of the batch."""

    def __init__(self, laws):
        self.laws = laws

    def init_state(self, n):
        return [law.init_state(len(rows)) for rows, law in self.laws]

    def update_state(self, state, dt, q, v, q_d, v_d, a_d):
        return [
            law.update_state(s, dt, q[r], v[r], q_d[r], v_d[r], a_d[r])
            for (r, law), s in zip(self.laws, state)
        ]

    def torques(self, q, v, q_d, v_d, a_d, state):
        tau = np.empty(v.shape)
        for (r, law), s in zip(self.laws, state):
            tau[r] = law.torques(q[r], v[r], q_d[r], v_d[r], a_d[r], s)
        return tau
