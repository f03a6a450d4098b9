"""The Cartesian targets, measured: a TCP on a 10 cm circle.

Usage (from a clone, after ``pip install -e ".[test]"``)::

    python benchmarks/bench_cartesian.py            # 3 s runs, both arms
    python benchmarks/bench_cartesian.py --out benchmarks/results

For the Panda (``panda_hand_tcp``) and the UR5 (``tool0``): the frame on
a circle of 10 cm diameter (and of 10 cm radius) at 0.5 Hz, the
orientation held, in the y-z plane in front of the arm, from a posture
with the elbow bent. The differential IK makes the joint reference (5 ms
knots); the robot starts 0.05 rad off it on every joint, at rest, and is
simulated for 3 s at 1 ms with the exact model (RK4 plant, the same URDF)
under the task-space FIDC and the joint-space FIDC (both Kp = 50,
Kd = 25, a1 = 0.5). Reported per run: the IK's fit and time, the largest
position and orientation errors of the frame against the circle after
settling (t >= 1.5 s), when the frame first stays within 1e-6 m, and
whether the joints stayed inside their position and velocity limits.

Targets: position error <= 1e-6 m and orientation error <= 1e-5 rad after
settling, within the joint limits. Then the singularity report: a UR5
path pushed out to the stretched arm, and the task-space law driven to
it. Timings are reported, not targets. The Markdown goes to stdout (and
``--out DIR/cartesian-<date>.md``).
"""

from __future__ import annotations

import argparse
import datetime as _dt
import os
import sys
import time
from pathlib import Path

import numpy as np

import finite_time_ctrl as ftc
from finite_time_ctrl import cartesian
from finite_time_ctrl.controllers import TaskSpaceFIDC
from finite_time_ctrl.exceptions import IKError, SingularityError
from finite_time_ctrl.trajectories import Quintic

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

ROBOTS = {
    "panda": ("panda_hand_tcp", [0.0, -0.4, 0.0, -2.2, 0.0, 1.8, 0.785, 0.0]),
    "ur5": ("tool0", [0.0, -1.2, 1.5, -1.9, -1.57, 0.0]),
}
TARGET_POSITION = 1e-6  # [m]
TARGET_ORIENTATION = 1e-5  # [rad]
SETTLED_FROM = 1.5  # [s]
T_FINAL = 3.0  # [s]
DT = 1e-3  # [s]
GAINS = {"Kp": 50.0, "Kd": 25.0, "a1": 0.5}


def run_case(name, radius, law_name, t_final=T_FINAL):
    robot = ftc.load_robot(name)
    frame, posture = ROBOTS[name]
    posture = np.array(posture)
    p, R = cartesian.poses(robot, frame, posture[None])
    circle = cartesian.Circle.starting_at(
        p[0], R[0], radius, 0.5, normal=(1, 0, 0)
    )
    t0 = time.perf_counter()
    ik = cartesian.joint_reference(
        robot, frame, circle, posture, t_final=t_final
    )
    t_ik = time.perf_counter() - t0
    if law_name == "task-FIDC":
        law = TaskSpaceFIDC(robot, frame=frame, **GAINS)
    else:
        law = ftc.FIDC(robot, **GAINS)
    start = ik.trajectory(0.0).q
    offset = np.full(robot.nv, 0.05)
    if name == "panda":
        offset[-1] = 0.0  # the finger: at its limit
    q0 = robot.integrate(start, offset)
    t0 = time.perf_counter()
    ro = ftc.simulate(robot, law, ik.trajectory, q0, t_final=t_final, dt=DT)
    t_sim = time.perf_counter() - t0
    err = cartesian.frame_errors(ro, robot, frame, circle)
    late = ro.t >= SETTLED_FROM
    pos, rot = err.position_norm, err.orientation_norm
    outside = np.flatnonzero(pos >= TARGET_POSITION)
    settle = ro.t[outside[-1] + 1] if outside.size < len(pos) else np.nan
    lo, hi = robot.lower_position_limit, robot.upper_position_limit
    in_q = bool(np.all((ro.q >= lo) & (ro.q <= hi)))
    in_v = bool(np.all(np.abs(ro.v) <= robot.velocity_limit))
    ref_in_v = bool(np.all(np.abs(ro.v_d) <= robot.velocity_limit))
    return {
        "robot": name,
        "frame": frame,
        "radius": radius,
        "law": law_name,
        "engine": ro.engine,
        "success": ro.success,
        "ik_knots": ik.times.size,
        "ik_fit": max(ik.position_error.max(), ik.orientation_error.max()),
        "ik_s": t_ik,
        "sim_s": t_sim,
        "pos": pos[late].max(),
        "rot": rot[late].max(),
        "settle": settle,
        "in_limits": in_q and in_v and ref_in_v,
        "min_w": ik.manipulability.min(),
    }


def singular_cases():
    ur5 = ftc.load_robot("ur5")
    frame, posture = ROBOTS["ur5"]
    posture = np.array(posture)
    p, R = cartesian.poses(ur5, frame, posture[None])
    out = p[0] * [1, 1, 0] / np.linalg.norm(p[0, :2])
    path = cartesian.PoseSamples(
        [0, 20], [p[0], p[0] + 0.6 * out], [R[0], R[0]]
    )
    lines = []
    try:
        cartesian.joint_reference(ur5, frame, path, posture, dt=0.05)
    except (IKError, SingularityError) as err:
        lines.append(("IK, path out to the stretched arm", str(err)))
    straight = posture.copy()
    straight[2] = 0.0
    traj = Quintic(ur5, posture, offset=straight - posture, duration=1.0)
    law = TaskSpaceFIDC(ur5, frame=frame, **GAINS)
    try:
        ftc.simulate(ur5, law, traj, posture, t_final=1.0, dt=DT)
    except SingularityError as err:
        lines.append(("task-space law, elbow driven straight", str(err)))
    return lines


def _fmt(x, unit=""):
    return (
        "n/a"
        if x is None or (isinstance(x, float) and np.isnan(x))
        else f"{x:.2g}{unit}"
    )


def markdown(rows, singular, env) -> str:
    out = [
        f"# Cartesian targets, {env['date']}",
        "",
        f"- CPU: {env['cpu']} ({env['cores']} usable cores)",
        f"- versions: {env['versions']}",
        f"- load before/after: {env['load_before']} / {env['load_after']}",
        f"- command: `{env['command']}`",
        "",
        "A circle at 0.5 Hz, orientation held; start 0.05 rad off the IK "
        f"reference on every joint; {T_FINAL:g} s at dt = {DT:g} s, exact "
        f"model. Errors against the circle for t >= {SETTLED_FROM:g} s. "
        f"Targets: position <= {TARGET_POSITION:g} m, orientation <= "
        f"{TARGET_ORIENTATION:g} rad, within the limits.",
        "",
        "| robot | frame | circle | law | engine | IK fit | max position "
        "error [m] | max orientation error [rad] | within 1e-6 m from [s] "
        "| within limits | min manipulability | target | IK [s] | "
        "rollout [s] |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        ok = (
            r["success"]
            and r["pos"] <= TARGET_POSITION
            and r["rot"] <= TARGET_ORIENTATION
            and r["in_limits"]
        )
        circle = (
            f"{2 * r['radius'] * 100:g} cm diameter"
            if r["radius"] < 0.06
            else f"{r['radius'] * 100:g} cm radius"
        )
        out.append(
            f"| {r['robot']} | `{r['frame']}` | {circle} | {r['law']} | "
            f"{r['engine']} | {_fmt(r['ik_fit'])} | {_fmt(r['pos'])} | "
            f"{_fmt(r['rot'])} | {_fmt(r['settle'])} | "
            f"{'yes' if r['in_limits'] else 'no'} | {_fmt(r['min_w'])} | "
            f"{'met' if ok else 'missed'} | {r['ik_s']:.2f} | "
            f"{r['sim_s']:.2f} |"
        )
    out += ["", "## Near a singularity", ""]
    for what, message in singular:
        out += [f"- {what}:", "", f"  > {message}", ""]
    return "\n".join(out) + "\n"


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--out", type=Path, default=None)
    parser.add_argument("--t-final", type=float, default=T_FINAL)
    args = parser.parse_args(argv)
    import run

    load_before = [round(x, 2) for x in os.getloadavg()]
    rows = []
    for name in ROBOTS:
        for radius in (0.05, 0.10):
            for law in ("task-FIDC", "FIDC"):
                rows.append(run_case(name, radius, law, args.t_final))
                print(rows[-1], file=sys.stderr, flush=True)
    singular = singular_cases()
    env = {
        "date": _dt.datetime.now(_dt.timezone.utc).strftime(
            "%Y-%m-%d %H:%M UTC"
        ),
        "cpu": run._cpu(),
        "cores": len(os.sched_getaffinity(0)),
        "versions": run._versions(),
        "load_before": load_before,
        "load_after": [round(x, 2) for x in os.getloadavg()],
        "command": "python benchmarks/bench_cartesian.py",
    }
    text = markdown(rows, singular, env)
    print(text)
    if args.out is not None:
        stamp = _dt.datetime.now(_dt.timezone.utc).strftime("%Y-%m-%dT%H%M")
        path = args.out / f"cartesian-{stamp}.md"
        path.write_text(text)
        print(f"wrote {path}", file=sys.stderr)


if __name__ == "__main__":
    main()
