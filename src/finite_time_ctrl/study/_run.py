"""``run_study``: chunks to an executor, rows back, parts to disk."""

from __future__ import annotations

import os
from pathlib import Path

from ..exceptions import (
    FiniteTimeCtrlError,
    RobotNotFoundError,
    SettingError,
)
from ..robot_names import find_robot
from ..simulate import usable_cores
from ._chunk import chunks, failed_rows, joint_labels, run_chunk
from ._store import PartStore
from .executors import resolve


def run_study(
    study,
    executor=None,
    *,
    out=None,
    resume: bool = False,
    progress=None,
    chunk_size: int | None = None,
):
    """Run every member of a study; return the tidy table.

    Members are grouped by plant (members with different payloads do not
    share a batch), split into chunks, and each chunk runs as one
    one-thread :func:`~finite_time_ctrl.simulate_batch` on the executor.
    A member that fails is a row with ``success=False``, its status and
    message; the study goes on.

    Args:
        study: The :class:`~finite_time_ctrl.study.Study`.
        executor: ``None`` (local worker processes, one per usable core),
            ``"in-process"``, a ``dask.distributed.Client``, a scheduler
            address, or an executor of
            :mod:`~finite_time_ctrl.study.executors`.
        out: A directory to stream results into: each finished chunk is
            one Parquet part file under ``out/parts``, written atomically.
        resume: With ``out``, skip the members already on disk and run
            the rest; the returned table holds all of them.
        progress: ``None`` shows a tqdm bar on a terminal (stderr) and
            nothing elsewhere; ``False`` never, ``True`` always; a
            callable is called as ``progress(done, total)`` members after
            each chunk.
        chunk_size: Most members per chunk; by default each plant group
            is spread over the executor's workers, at most 256 per chunk.

    Returns:
        A pandas DataFrame, one row per member and joint, in member order:
        ``member``, ``controller``, ``point``, ``seed``, the factors,
        ``joint``, ``success``, ``status`` (0, -1 failed, -2 not run),
        ``message`` and the metrics of :data:`~finite_time_ctrl.study.
        METRICS` (NaN for failed members; a NaN settling time of a
        successful member means it did not settle).

    Raises:
        SettingError: If ``resume`` is given without ``out``, the output
            holds another study's parts, or ``chunk_size`` is invalid.
        RobotNotFoundError: If the robot's name or URDF path does not
            resolve (checked before any worker starts).
        FiniteTimeCtrlError: If not one chunk could run, the error of the
            first (a robot that does not load, e.g. an unknown locked
            joint: a :class:`~finite_time_ctrl.exceptions.ModelError`).
        KeyboardInterrupt: On Ctrl-C, after stopping the workers; the
            parts already written stay on disk.
    """
    import pandas as pd

    if resume and out is None:
        raise SettingError("resume needs out, the directory to resume")
    if chunk_size is not None and (
        isinstance(chunk_size, bool)
        or not isinstance(chunk_size, int)
        or chunk_size < 1
    ):
        raise SettingError(
            f"chunk_size must be an integer >= 1; got {chunk_size!r}"
        )
    _check_robot_exists(study)
    members = study.members().to_dict("records")
    store = None
    done_before = set()
    if out is not None:
        store = PartStore(out, study.fingerprint(), resume=resume)
        done_before = store.done_members() if resume else set()
    todo = [m for m in members if m["member"] not in done_before]
    executor, owned = resolve(executor)
    tables, lost = [], []
    bar = _progress(progress, len(members), len(members) - len(todo))
    try:
        work = chunks(study, todo, chunk_size, executor.workers)
        threads = max(1, usable_cores() // executor.workers)
        results = executor.map_unordered(
            run_chunk, [(study, rows, threads) for rows in work]
        )
        try:
            for i, result in results:
                if isinstance(result, BaseException):
                    lost.append((i, result))
                else:
                    result = pd.DataFrame(result)
                    if store is not None:
                        store.write(result)
                    tables.append(result)
                bar.update(len(work[i]))
        finally:
            results.close()
    finally:
        bar.close()
        if owned:
            executor.close()
    if lost and not tables and not done_before:
        first = lost[0][1]
        if isinstance(first, FiniteTimeCtrlError):
            # Not one chunk ran: a study-level error (a robot that does not
            # load), not a member's.
            raise first
    if lost:
        joints = _joint_labels(study, tables)
        for i, err in lost:
            tables.append(
                pd.DataFrame(
                    failed_rows(
                        study,
                        work[i],
                        joints,
                        f"not run: {type(err).__name__}: {err}; rerun with "
                        "resume=True (--resume) to run it",
                    )
                )
            )
    if store is not None and done_before:
        old = store.read()
        tables.insert(0, old[old["member"].isin(done_before)])
    if not tables:
        return pd.DataFrame()
    table = pd.concat(tables, ignore_index=True)
    return table.sort_values(["member"], kind="stable", ignore_index=True)


def _check_robot_exists(study) -> None:
    """Fail at once on a robot name or URDF path that does not resolve.

    The robot itself is loaded by the workers only: loading it here too
    would delay every worker's start by a load (seconds on a busy
    machine).
    """
    robot = study.robot
    if not isinstance(robot, str):
        return
    path = Path(robot).expanduser()
    if path.suffix.lower() == ".urdf" or os.sep in robot:
        if not path.is_file():
            raise RobotNotFoundError(f"URDF file not found: {path}")
        return
    if not path.is_file():
        find_robot(robot)


def _joint_labels(study, tables) -> list:
    """Return the joint labels of the rows: from a finished chunk if any."""
    for table in tables:
        first = table["member"].iloc[0]
        return table.loc[table["member"] == first, "joint"].tolist()
    from ._build import nominal_robot

    try:
        return joint_labels(nominal_robot(study))
    except FiniteTimeCtrlError:
        return [None]


class _Callback:
    def __init__(self, fn, total, done):
        self.fn, self.total, self.n = fn, total, done

    def update(self, k):
        self.n += k
        self.fn(self.n, self.total)

    def close(self):
        pass


def _progress(progress, total, done):
    """Return a bar-like object with ``update(k)`` and ``close()``."""
    if callable(progress) and not isinstance(progress, bool):
        return _Callback(progress, total, done)
    from ..progress import progress_bar

    return progress_bar(
        total, desc="study", unit="member", show=progress, done=done
    )
