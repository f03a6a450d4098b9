"""A delay line of d items: what a late sensor and a late actuator share."""

from __future__ import annotations


def delayed(item, state, periods: int):
    """Return the item of ``periods`` instants ago, and the new state.

    The state is the tuple of the last ``periods`` items (empty at the
    start); until it is full the oldest item kept is returned, the first
    one at the first instant: over the first d instants the first item is
    held.

    Args:
        item: This instant's item.
        state: The delay line's state, a tuple of at most ``periods`` items.
        periods: The delay d, an integer >= 1.
    """
    out = state[0] if state else item
    return out, (*state, item)[-periods:]
