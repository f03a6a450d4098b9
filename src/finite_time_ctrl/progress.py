"""Progress bars of long jobs: studies, ``ftc paper``, ``ftc design``.

A tqdm bar on stderr (done, rate, ETA) when stderr is a terminal, or when
asked; silent otherwise, and with ``--quiet`` on the CLI. tqdm rather than
our own: it handles terminal widths, rates, ETAs and non-terminals well.
"""

from __future__ import annotations

import sys


def progress_bar(total: int, *, desc: str, unit: str, show=None, done=0):
    """Return a bar with ``update(k)`` and ``close()``.

    Args:
        total: How many units the job has.
        desc: What the bar counts for, e.g. ``"ftc paper"``.
        unit: One unit's name, e.g. ``"controller"``.
        show: ``None``: on a terminal only; True or False: always or never.
        done: Units already done (a resumed job).
    """
    from tqdm import tqdm

    visible = sys.stderr.isatty() if show is None else bool(show)
    return tqdm(
        total=total,
        initial=done,
        unit=unit,
        desc=desc,
        disable=not visible,
        file=sys.stderr,
        smoothing=0.1,
        mininterval=0.5,
    )
