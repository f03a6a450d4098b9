"""How much memory a rollout's record takes, checked before allocating.

``simulate`` preallocates its record: a horizon of 10^6 s at 1 ms asked
for hundreds of GB and was killed by the kernel. The estimate is exact up
to temporaries; above ``max_memory`` the call is refused with the
estimate and what to change.
"""

from __future__ import annotations

import math
import numbers

from .exceptions import SettingError

#: Default of ``max_memory`` [bytes]: the record of a rollout or batch.
MAX_MEMORY = 2 * 1024**3


def record_bytes(n_steps, record_every, n, nq, nv, saturate) -> int:
    """Estimate the memory of a rollout's or batch's record [bytes].

    The loop's record (q, v, tau, q_d, v_d, a_d per row and member, and
    the saturation flags), the Rollouts' copies of a batch's member
    columns and their ``t``, ``e``, ``de``: what is alive at once when the
    Rollouts are built. The reference is sampled in chunks of
    ``finite_time_ctrl._loop.CHUNK`` periods and is not counted.
    """
    rows = len(range(0, n_steps + 1, record_every)) + bool(
        n_steps % record_every
    )
    record = 8 * (2 * nq + 4 * nv) + (nv if saturate else 0)
    copies = record if n > 1 else 0  # a batch's columns are strided
    return rows * (n * (record + copies + 8 * 2 * nv) + 8)


def check_memory(n_steps, every, n, nq, nv, saturate, limit, single):
    """Refuse a record above ``limit`` bytes (None: ``MAX_MEMORY``).

    Raises:
        SettingError: If ``limit`` is not a number > 0, or the estimate of
            :func:`record_bytes` exceeds it; the message gives the estimate
            and the options, with the smallest ``record_every`` that fits.
    """
    if limit is None:
        limit = MAX_MEMORY
    if (
        isinstance(limit, bool)
        or not isinstance(limit, numbers.Real)
        or not limit > 0
    ):
        raise SettingError(
            f"max_memory must be a number of bytes > 0; got "
            f"max_memory={limit!r}"
        )
    need = record_bytes(n_steps, every, n, nq, nv, saturate)
    if need <= limit:
        return
    # The smallest decimation that fits, if one does.
    fits = next(
        (
            k
            for k in _doubling(every)
            if record_bytes(n_steps, k, n, nq, nv, saturate) <= limit
        ),
        None,
    )
    members = "" if single else f" x {n} members"
    decimate = (
        f"keep every K-th sample with record_every=K (K={fits} fits; "
        f"ftc track: --record-every), "
        if fits is not None
        else ""
    )
    raise SettingError(
        f"the record of {n_steps + 1} samples{members} would take about "
        f"{_size(need)}, above max_memory={_size(limit)}; shorten t_final, "
        f"{decimate}or raise max_memory"
    )


def _doubling(start):
    k = start
    while k < 2**62:
        k *= 2
        yield k


def _size(n_bytes) -> str:
    if not math.isfinite(n_bytes):
        return str(n_bytes)
    for unit in ("B", "KiB", "MiB", "GiB", "TiB", "PiB"):
        if n_bytes < 1024 or unit == "PiB":
            return f"{n_bytes:.3g} {unit}"
        n_bytes /= 1024
