"""Split members into chunks, and run one chunk as one batch (in a worker).

A chunk holds members of one plant key (:meth:`Study.plant_key`), so that
it runs as one :func:`~finite_time_ctrl.simulate_batch` call on one
thread. Its result is the chunk's rows of the study's table.
"""

from __future__ import annotations

import math
import re
import warnings

import numpy as np

from ..exceptions import FiniteTimeCtrlError
from ..metrics import SETTLING_TOLERANCES, joint_metrics, tolerance_key
from ..simulate import simulate_batch
from ._build import nominal_robot, pipeline_for, plant_for, reference_for
from ._sizing import batch_size, default_chunk_size

_BATCH_MEMBER = re.compile(r"^member \d+: ")

#: Status of a member: 0 reached t_final, -1 failed (diverged or could not
#: be built), -2 not run (its chunk was lost with a worker).
STATUS = {0: "reached t_final", -1: "failed", -2: "not run"}

#: The metric columns, per member and joint.
METRICS = (
    *(f"settling_time_{tolerance_key(t)}" for t in SETTLING_TOLERANCES),
    "final_abs_e",
    "final_abs_de",
    "rms_e",
    "rms_tau",
    "peak_abs_tau",
    "t_peak_abs_tau",
    "tau0",
    "tau_rms_second_difference",
)


def chunks(
    study, members, chunk_size: int | None, workers: int, elastic=False
):
    """Return the chunks: lists of member rows, one plant key each.

    Args:
        study: The study.
        members: Member rows (dicts), in member order.
        chunk_size: Most members per chunk; ``None``:
            :func:`~._sizing.default_chunk_size` of each plant group.
        workers: Parallel slots of the executor now.
        elastic: Whether workers may join later (a Dask cluster).
    """
    groups: dict[tuple, list[dict]] = {}
    for m in members:
        groups.setdefault(study.plant_key(m), []).append(m)
    out = []
    for rows in groups.values():
        size = chunk_size or default_chunk_size(len(rows), workers, elastic)
        out += [rows[i : i + size] for i in range(0, len(rows), size)]
    return out


def run_chunk(
    study,
    members: list[dict],
    n_threads: int = 1,
    *,
    source=None,
    where=None,
    budget=None,
):
    """Run one chunk; return its rows (as columns) and its batch size.

    Args:
        study: The study.
        members: The chunk's member rows.
        n_threads: The engine's threads for the chunk's batches.
        source: The client's :class:`~._identity.RobotSource` (made here
            if ``None``).
        where: What this process is, for messages (a worker).
        budget: Memory the batches may take [bytes]; the chunk runs as
            batches of :func:`~._sizing.batch_size` members. ``None``: one
            batch (within ``simulate_batch``'s own limit).

    A member that cannot be built (an invalid gain drawn by a factor) or
    whose rollout fails is a row with ``success=False``, status -1, its
    message and NaN metrics; the others run on, its batch-mates too (a
    batch that raises is run again member by member).
    """
    robot = nominal_robot(study, source, where)
    joints = joint_labels(robot)
    built, failed = [], {}
    try:
        plant = plant_for(study, study.plant_key(members[0]), source, where)
    except FiniteTimeCtrlError as err:
        plant = None
        failed = {
            m["member"]: _why("building the plant", err) for m in members
        }
    notes = {}
    if plant is not None:
        # Members sharing their reference parameters share one trajectory
        # object, which the batch then samples once.
        references = {}
        for m in members:
            try:
                # A gain the theory does not cover (FIDC's a2 off 2a1/(1+a1))
                # warns: the warning goes in the member's message, not on
                # every worker's stderr.
                with warnings.catch_warnings(record=True) as caught:
                    warnings.simplefilter("always")
                    pipeline, disturbance = pipeline_for(study, m, robot)
                if caught:
                    notes[m["member"]] = "; ".join(
                        f"warning: {w.message}" for w in caught
                    )
                key = _reference_key(study, m)
                if key not in references:
                    references[key] = reference_for(study, m, robot)
                trajectory, q0 = references[key]
            except (
                FiniteTimeCtrlError,
                ValueError,
                TypeError,
                ArithmeticError,  # 1e308 s: the quintic overflows
            ) as err:
                failed[m["member"]] = _why("building the member", err)
                continue
            built.append((m, pipeline, trajectory, q0, disturbance))
    size = batch_size(
        study.n_steps, robot.nq, robot.nv, study.saturate, budget
    )
    results = {}
    for i in range(0, len(built), size):
        results.update(
            _simulated(study, plant, built[i : i + size], n_threads)
        )
    for member, outcome in list(results.items()):
        if isinstance(outcome, Exception):
            failed[member] = _why("simulating", outcome)
            del results[member]
    rows = _rows(study, members, joints, results, failed, notes=notes)
    return rows, size


def _simulated(study, plant, built, n_threads) -> dict:
    """Return member -> Rollout (or the exception of a member alone).

    A batch that raises (rather than reporting a failed member) is run
    again member by member, so that one bad member fails alone.
    """
    try:
        rollouts = simulate_batch(
            plant,
            [b[1] for b in built],
            [b[2] for b in built],
            np.stack([b[3] for b in built]),
            disturbance=[b[4] for b in built],
            t_final=study.n_steps * study.dt,
            dt=study.dt,
            throw=False,
            saturate=study.saturate,
            n_threads=n_threads,
            dynamics=_dynamics(study, len(built)),
        )
    except MemoryError:
        raise  # the chunk's, not a member's: the chunk is not run
    except Exception as err:
        if len(built) == 1:
            return {built[0][0]["member"]: err}
        out = {}
        for one in built:
            out.update(_simulated(study, plant, [one], n_threads))
        return out
    return {b[0]["member"]: ro for b, ro in zip(built, rollouts)}


def _dynamics(study, n_members: int) -> str:
    """Return the chunk's dynamics: the study's, by CODEGEN_MIN_STEPS."""
    from .study import CODEGEN_MIN_STEPS

    steps = n_members * study.n_steps
    if study.dynamics == "codegen" and steps >= CODEGEN_MIN_STEPS:
        return "codegen"
    return "generic"


def joint_labels(robot) -> list[str]:
    """Return one label per velocity: the joint names where they match."""
    names = robot.joint_names
    return names if len(names) == robot.nv else robot.velocity_names


def failed_rows(study, members, joints, message: str, status: int = -2):
    """Return, as columns, the rows of members that did not run."""
    return _rows(
        study,
        members,
        joints,
        {},
        {m["member"]: message for m in members},
        status=status,
    )


def _rows(study, members, joints, results, failed, status=-1, notes=None):
    """Return the rows as columns (name -> list).

    Not a DataFrame: the workers then never import pandas, which would
    slow every worker's start.
    """
    nan = math.nan
    rows = []
    for m in members:
        ro = results.get(m["member"])
        figures = None
        if ro is not None and ro.success:
            figures = [f.to_dict() for f in joint_metrics(ro)]
            ok, code, msg = True, 0, ro.message
        elif ro is not None:
            # The batch numbers its members from 0; the table has its own.
            ok, code, msg = False, -1, _BATCH_MEMBER.sub("", ro.message)
        else:
            ok, code, msg = False, status, failed[m["member"]]
        if notes and m["member"] in notes:
            msg = f"{msg}; {notes[m['member']]}"
        names = joints or [None]
        for j, joint in enumerate(names):
            row = {**m, "joint": joint, "success": ok, "status": code}
            row["message"] = msg
            if figures is None:
                row.update(dict.fromkeys(METRICS, nan))
                if study.saturate:
                    row["saturation_fraction"] = nan
            else:
                fig = figures[j]
                for tol, t in fig.pop("settling_time").items():
                    row[f"settling_time_{tol}"] = nan if t is None else t
                row.update(fig)
            rows.append(row)
    return {key: [row[key] for row in rows] for key in rows[0]}


def _reference_key(study, member) -> tuple:
    return tuple(
        member[f.name]
        for f in study.factors
        if f.target in ("trajectory", "initial")
    )


def _why(stage: str, err: Exception) -> str:
    return f"{stage}: {type(err).__name__}: {err}"
