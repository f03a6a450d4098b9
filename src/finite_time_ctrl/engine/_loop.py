"""A rollout on the engine, with the NumPy loop's result.

The engine runs :func:`finite_time_ctrl._loop.run_loop`'s loop in C++,
one chunk of control periods per call (at most
:data:`~finite_time_ctrl._loop.CHUNK`, and :data:`ROBOT_STEPS_PER_CALL`
over the members): Python samples the reference for the chunk, the engine
runs every member through it (in parallel threads without the GIL) and
writes the record. It returns the same
:class:`~finite_time_ctrl._loop.LoopResult`.
"""

from __future__ import annotations

import numpy as np

from .._loop import (
    CHUNK,
    STATE_BOUND,
    LoopResult,
    allocate_record,
    divergence_message,
    record_steps,
)
from . import core
from ._plan import INTEGRATORS, dynamics, engine_law, gains

_NOT_PD = "the plant's mass matrix stopped being positive definite"
#: Robot-steps per call of the engine (about a second of one core on a
#: 7-DOF arm): Python regains control between calls, so Ctrl-C and
#: SIGTERM stop a long batch within about a second.
ROBOT_STEPS_PER_CALL = 100_000


class Plan:
    """A rollout the engine can run: the plant and each member's law."""

    #: The name ``Rollout.engine`` records.
    name = "cpp"

    def __init__(self, plant, controllers):
        """Translate the plant and controllers for the engine."""
        self.plant = plant
        self.method = INTEGRATORS.index(type(plant.integrator))
        self.law_dynamics = dynamics(controllers[0].robot)
        self.plant_dynamics = dynamics(plant.robot)
        by_id = {id(c): c for c in controllers}
        rows = {key: gains(c) for key, c in by_id.items()}  # once per object
        self.laws = np.array(
            [engine_law(c) for c in controllers], dtype=np.int32
        )
        self.gains = np.stack([rows[id(c)] for c in controllers])

    def run(
        self,
        reference,
        q0,
        v0,
        n_steps,
        dt,
        limit,
        names,
        record_every=1,
        n_threads=1,
    ):
        """Run the loop on the engine; return a LoopResult."""
        n, nq = q0.shape
        nv = v0.shape[1]
        steps = record_steps(n_steps, record_every)
        rows = len(steps)
        Q, V, TAU, REF, SAT = allocate_record(
            rows, n, nq, nv, limit is not None, member_major=True
        )
        q = np.array(q0, dtype=float, order="C")
        v = np.array(v0, dtype=float, order="C")
        z = np.zeros((n, nv))
        alive = np.ones(n, dtype=np.uint8)
        n_done = np.full(n, rows, dtype=np.int64)
        last_step = np.full(n, n_steps, dtype=np.int64)
        fail_code = np.zeros(n, dtype=np.int8)
        fail_q = np.zeros((n, nq))
        fail_v = np.zeros((n, nv))
        substeps = self.plant.substeps(dt)
        limit = None if limit is None else np.ascontiguousarray(limit, float)
        run_chunk = core().run_chunk
        chunk = max(16, min(CHUNK, ROBOT_STEPS_PER_CALL // n))
        for k0 in range(0, n_steps + 1, chunk):
            k1 = min(k0 + chunk, n_steps + 1)
            ref_q, ref_v, ref_a = (
                np.ascontiguousarray(r) for r in reference(k0, k1, True)
            )
            run_chunk(
                self.law_dynamics,
                self.plant_dynamics,
                self.laws,
                self.gains,
                q,
                v,
                z,
                ref_q,
                ref_v,
                ref_a,
                k0,
                k1,
                n_steps,
                dt,
                substeps,
                self.method,
                limit,
                STATE_BOUND,
                record_every,
                Q,
                V,
                TAU,
                *REF,
                None if SAT is None else SAT.view(np.uint8),
                alive,
                n_done,
                last_step,
                fail_code,
                fail_q,
                fail_v,
                n_threads,
            )
            if not alive.any():
                break
        failures = {}
        for i in np.flatnonzero(fail_code).tolist():
            k = int(last_step[i])
            if fail_code[i] == 2:
                failures[i] = (
                    f"{_NOT_PD} between t={k * dt:.6g} s and "
                    f"t={(k + 1) * dt:.6g} s"
                )
            else:
                failures[i] = divergence_message(
                    fail_q[i], fail_v[i], (k + 1) * dt, names
                )
        return LoopResult(
            Q, V, TAU, REF, SAT, steps, n_done, last_step, failures
        )
