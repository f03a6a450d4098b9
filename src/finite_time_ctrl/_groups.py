"""Batch members that can run together, and the laws they stack.

``simulate_batch`` runs one pipeline per member. Members whose pipelines
share their sensor, estimator and actuator stages and whose laws are of
one class on one robot run as one group: their laws' gains are stacked
into one law (:meth:`~finite_time_ctrl.Controller.stack`), so that a gain
sweep costs one call per step. The others run group by group.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from .pipeline import Pipeline


class Group(NamedTuple):
    """Members that run together: their rows (None: every row) and item."""

    rows: np.ndarray | None
    item: object


def pipeline_groups(pipelines: list) -> list[Group]:
    """Return the groups of a batch's pipelines (one per member).

    Args:
        pipelines: One :class:`~finite_time_ctrl.pipeline.Pipeline` per
            member, length N.
    """
    first = pipelines[0]
    if all(p is first for p in pipelines):
        return [Group(None, first)]
    keyed: dict[tuple, list[int]] = {}
    for i, p in enumerate(pipelines):
        keyed.setdefault(_key(p), []).append(i)
    groups = []
    for rows in keyed.values():
        members = [pipelines[i] for i in rows]
        laws = [p.law for p in members]
        stacked = None
        if not all(law is laws[0] for law in laws):
            stacked = type(laws[0]).stack(laws)
        if stacked is not None or all(p is members[0] for p in members):
            groups.append(
                Group(np.array(rows), _with_law(members[0], stacked))
            )
            continue
        by_object: dict[int, list[int]] = {}
        for i in rows:
            by_object.setdefault(id(pipelines[i].law), []).append(i)
        groups += [
            Group(np.array(r), pipelines[r[0]]) for r in by_object.values()
        ]
    if len(groups) == 1:
        return [Group(None, groups[0].item)]
    return groups


def item_groups(items: list) -> list[Group]:
    """Return members grouped by the identity of their item (None dropped).

    For the plant side's disturbances: one stage per member, or None.
    """
    first = items[0]
    if all(x is first for x in items):
        return [] if first is None else [Group(None, first)]
    by_object: dict[int, list[int]] = {}
    for i, x in enumerate(items):
        if x is not None:
            by_object.setdefault(id(x), []).append(i)
    return [Group(np.array(r), items[r[0]]) for r in by_object.values()]


def _key(pipeline: Pipeline) -> tuple:
    """What members must share to run together (the law's class aside)."""
    law = pipeline.law
    return (
        *(_stage_key(s) for s in (pipeline.sensor, pipeline.estimator)),
        _stage_key(pipeline.actuator),
        _stage_key(pipeline.saturation),
        type(law),
        id(law.robot),
    )


def _stage_key(stage):
    if stage is None:
        return None
    if stage.is_identity:
        return ("identity", type(stage))
    return id(stage)


def _with_law(pipeline: Pipeline, law) -> Pipeline:
    if law is None:
        return pipeline
    return Pipeline(
        law,
        sensor=pipeline.sensor,
        estimator=pipeline.estimator,
        actuator=[
            *([] if pipeline.actuator is None else [pipeline.actuator]),
            *([] if pipeline.saturation is None else [pipeline.saturation]),
        ],
    )
