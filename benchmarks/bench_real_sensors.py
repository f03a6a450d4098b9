"""Output-feedback FIDC on the sensors robots have, and its targets.

Run ``python benchmarks/bench_real_sensors.py`` (``--quick``: one seed,
the paper's arm only; ``--only paper|arms|observers``). It writes
``benchmarks/results/real_sensors-<date>T<time>.md``: the tables quoted
in docs/real_sensors.md and docs/compare.md, each target met or missed.

Every rollout is ``ftc compare``'s: a 0.3 rad quintic on every joint from
mid-range over the first second of 2 s, starting 0.05 rad off it, 1 ms,
torques clipped to the URDF's effort limits. Metrics, worst joint, mean
over the seeds: rest = RMS |e| over 1.5-2 s [rad]; move = max |e| over
0.5-1 s [rad]; rough = RMS of tau_{k+1} - 2 tau_k + tau_{k-1} [N m]. The
noise of seed k is ``Noise(seed=k)``, the same for every controller
(common random numbers); scenarios without noise are deterministic, so
their seeds repeat one rollout and one is run.
"""

from __future__ import annotations

import argparse
import datetime
import os
import platform
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

import finite_time_ctrl as ftc
from finite_time_ctrl.design import output_feedback_gains_for
from finite_time_ctrl.disturbances import TorqueDisturbance
from finite_time_ctrl.estimators import HomogeneousObserver
from finite_time_ctrl.mismatch import perturbed
from finite_time_ctrl.sensors import (
    Noise,
    PositionsOnly,
    Quantization,
    VelocityFromPositions,
)
from finite_time_ctrl.tip_frame import tip_frame
from finite_time_ctrl.trajectories import Quintic

RESULTS = Path(__file__).parent / "results"
CUTOFFS = (3.0, 10.0, 30.0)  # [Hz] of the finite-difference baselines
DT = 1e-3  # [s]
ROBOTS = {
    "paper_2dof": {},
    "panda": {"locked_joints": ["panda_finger_joint1"]},
    "ur5": {},
}


class Arm:
    """A robot, the compare reference and its plants."""

    def __init__(self, name):
        self.name = name
        self.robot = ftc.load_robot(name, **ROBOTS[name])
        r = self.robot
        mid = 0.5 * (r.lower_position_limit + r.upper_position_limit)
        self.traj = Quintic(r, mid, offset=np.full(r.nv, 0.3), duration=1.0)
        self.q0 = r.integrate(self.traj(0.0).q, np.full(r.nv, 0.05))
        tip = tip_frame(r)
        self.plants = {
            "nominal": r,
            "mass": perturbed(r, mass_scale=1.2),
            "payload": perturbed(r, payload=(1.0, tip)),
            "mass+payload": perturbed(r, mass_scale=1.2, payload=(1.0, tip)),
        }


class Scenario:
    """Plant, sensors and disturbance of one row."""

    def __init__(
        self, name, plant="nominal", counts=None, noise=0.0, torque=0.0
    ):
        self.name, self.plant = name, plant
        self.counts, self.noise, self.torque = counts, noise, torque

    def sensors(self, robot, seed, cutoff):
        out = []
        if self.counts:
            out.append(Quantization(robot, self.counts))
        if self.noise:
            out.append(Noise(robot, q_noise=self.noise, seed=seed))
        if cutoff is not None:
            out += [PositionsOnly(robot), VelocityFromPositions(robot, cutoff)]
        return out or None

    def seeds(self, seeds):
        return seeds if self.noise else seeds[:1]


def metrics(ro):
    t = ro.t
    rest = np.sqrt(np.mean(ro.e[t >= 1.5] ** 2, axis=0)).max()
    move = np.abs(ro.e[(t >= 0.5) & (t <= 1.0)]).max()
    rough = np.sqrt(np.mean(np.diff(ro.tau, 2, axis=0) ** 2, axis=0)).max()
    return np.array([rest, move, rough])


def run(arm, law, scen, seeds, cutoff=None, t_final=2.0, full=False):
    """Mean metrics over the seeds (and the rollouts if ``full``)."""
    out, rollouts = [], []
    for k in scen.seeds(seeds):
        dist = None
        if scen.torque:
            dist = TorqueDisturbance(arm.robot, "constant", scen.torque)
        sensor = scen.sensors(arm.robot, k, cutoff)
        if isinstance(law, ftc.Pipeline):
            law = ftc.Pipeline(law.law, sensor=sensor, estimator=law.estimator)
            sensor = None
        ro = ftc.simulate(
            arm.plants[scen.plant],
            law,
            arm.traj,
            arm.q0,
            t_final=t_final,
            dt=DT,
            sensor=sensor,
            disturbance=dist,
            saturate=True,
            throw=False,
        )
        out.append(metrics(ro) if ro.success else np.full(3, np.nan))
        rollouts.append(ro)
    m = np.mean(out, axis=0)
    return (m, rollouts) if full else m


def best_of_cutoffs(arm, law, scen, seeds):
    """Each metric's best over the filters, and which filter gave it."""
    rows = {fc: run(arm, law, scen, seeds, fc) for fc in CUTOFFS}
    table = np.array([rows[fc] for fc in CUTOFFS])
    i = np.nanargmin(table, axis=0)
    return table[i, range(3)], [CUTOFFS[j] for j in i], rows


def fmt(x, digits=2):
    return "n/a" if not np.isfinite(x) else f"{x:.{digits}g}"


def cell(m):
    return f"{fmt(m[0])} / {fmt(m[1])} / {fmt(m[2], 3)}"


# ----------------------------------------------------------------------
PAPER_SCENARIOS = [
    Scenario("exact"),
    Scenario("position noise 1e-4 rad", noise=1e-4),
    Scenario("12-bit encoders", counts=4096),
    Scenario("mass +20 %", plant="mass"),
    Scenario("constant 2 N m", torque=2.0),
    Scenario(
        "12-bit + mass +20 % + 2 N m", plant="mass", counts=4096, torque=2.0
    ),
]
#: (scenario, rest bound [rad], roughness bound as a multiple of IDC's).
PAPER_TARGETS = {
    "position noise 1e-4 rad": (2e-5, 0.55),
    "12-bit encoders": (2e-4, 1.0 / 3.0),
    "12-bit + mass +20 % + 2 N m": (1e-3, 0.3),
}


def settled_by(ro, tol):
    big = np.flatnonzero(~(np.abs(ro.e).max(axis=1) < tol))
    if big.size == 0:
        return 0.0
    return np.inf if big[-1] == ro.t.size - 1 else float(ro.t[big[-1] + 1])


def paper_part(seeds, lines):
    arm = Arm("paper_2dof")
    r = arm.robot
    idc = ftc.IDC(r, **ftc.IDC.default_gains)
    fidc = ftc.FIDC(r, **ftc.FIDC.default_gains)
    law = ftc.OutputFeedbackFIDC(r, **ftc.OutputFeedbackFIDC.default_gains)
    lines += [
        "## The paper's arm",
        "",
        f"`ofidc` at its defaults ({law!r}); IDC (Kp = 50, Kd = 25) and "
        f"FIDC (Kp = 50, Kd = 25, a1 = 0.5) with a tachometer (exact "
        f"velocity) and without one (velocity from a filtered finite "
        f"difference of the measured positions; each metric the best of "
        f"{', '.join(f'{c:g}' for c in CUTOFFS)} Hz, the filter in "
        f"brackets). rest / move / rough:",
        "",
        "| scenario | IDC, tachometer | FIDC, tachometer | IDC, finite "
        "difference | FIDC, finite difference | ofidc, positions only |",
        "|---|---|---|---|---|---|",
    ]
    results = {}
    for scen in PAPER_SCENARIOS:
        m_idc = run(arm, idc, scen, seeds)
        m_fidc = run(arm, fidc, scen, seeds)
        fd_idc, c_idc, _ = best_of_cutoffs(arm, idc, scen, seeds)
        fd_fidc, c_fidc, _ = best_of_cutoffs(arm, fidc, scen, seeds)
        m_of = run(arm, law, scen, seeds)
        results[scen.name] = (m_idc, m_of)
        lines.append(
            f"| {scen.name} | {cell(m_idc)} | {cell(m_fidc)} | "
            f"{cell(fd_idc)} ({'/'.join(f'{c:g}' for c in c_idc)} Hz) | "
            f"{cell(fd_fidc)} ({'/'.join(f'{c:g}' for c in c_fidc)} Hz) | "
            f"{cell(m_of)} |"
        )
        print(lines[-1], flush=True)
    lines += [
        "",
        "Targets:",
        "",
        "| target | measured | met |",
        "|---|---|---|",
    ]
    for name, (rest_max, ratio_max) in PAPER_TARGETS.items():
        m_idc, m_of = results[name]
        ratio = m_of[2] / m_idc[2]
        lines.append(
            f"| {name}: rest <= {rest_max:g} rad | {fmt(m_of[0])} | "
            f"{'yes' if m_of[0] <= rest_max else 'NO'} |"
        )
        lines.append(
            f"| {name}: rough <= {ratio_max:.2g} x IDC's ({fmt(m_idc[2], 3)}) "
            f"| {ratio:.3f} x ({fmt(m_of[2], 3)}) | "
            f"{'yes' if ratio <= ratio_max else 'NO'} |"
        )
    # Exact positions: finite time, and roughness against IDC's (0-2 s).
    for name in ("mass +20 %", "constant 2 N m"):
        scen = next(s for s in PAPER_SCENARIOS if s.name == name)
        _, ros = run(arm, law, scen, seeds[:1], t_final=3.5, full=True)
        t9 = settled_by(ros[0], 1e-9)
        m_idc, m_of = results[name]
        lines.append(
            f"| exact positions, {name}: \\|e\\| < 1e-9 within 3 s | from "
            f"{t9:.3g} s | {'yes' if t9 <= 3.0 else 'NO'} |"
        )
        ratio = m_of[2] / m_idc[2]
        lines.append(
            f"| exact positions, {name}: rough within 10 % of IDC's "
            f"({fmt(m_idc[2], 3)}) | {ratio:.3f} x | "
            f"{'yes' if ratio <= 1.1 else 'NO'} |"
        )
    m_idc, m_of = results["constant 2 N m"]
    lines.append(
        f"| stretch: move error under 2 N m from t = 0 <= 1e-2 rad | "
        f"{fmt(m_of[1])} (IDC {fmt(m_idc[1])}) | "
        f"{'yes' if m_of[1] <= 1e-2 else 'NO'} |"
    )
    lines.append("")


# ----------------------------------------------------------------------
ARM_SCENARIOS = [
    Scenario("16-bit encoders", counts=65536),
    Scenario("noise 1e-5 rad", noise=1e-5),
    Scenario("mass +20 %", plant="mass"),
    Scenario("1 kg payload", plant="payload"),
    Scenario("all combined", plant="mass+payload", counts=65536, noise=1e-5),
]
#: The design's inputs: the arms' sensors and the uncertainty of the
#: scenarios, and the paper's arm's settling time (its tuning settles
#: its 0.05 rad start to 1e-3 rad in 0.642 s).
DESIGN = {
    "settling_time": 0.6416117591808395,
    "noise": 1e-5,
    "counts": 65536,
    "mass_uncertainty": 0.2,
    "payload": 1.0,
}


def arms_part(seeds, lines, degrees=(-0.1, -0.05)):
    met_total = {d: 0 for d in degrees}
    cells = 0
    for name in ("panda", "ur5"):
        arm = Arm(name)
        r = arm.robot
        idc = ftc.IDC(r, **ftc.IDC.default_gains)
        laws = {}
        for d in degrees:
            design = output_feedback_gains_for(
                r, arm.traj, arm.q0, degree=d, **DESIGN
            )
            laws[d] = design.controller(r)
            g = design.gains
            lines.append(
                f"{name}, designed at degree {d:g}: Kp = {g['Kp'][0]:.4g}, "
                f"Kd = {g['Kd'][0]:.4g}, omega = "
                f"{', '.join(f'{w:.3g}' for w in g['omega'])} rad/s, rho = "
                f"{g['rho'][0]:.3g} rad (inertia ratios "
                f"{', '.join(f'{b:.3f}' for b in design.inertia_ratio)})."
            )
        lines += [
            "",
            f"### {name}",
            "",
            "rest / move / rough; IDC's each metric the best of its "
            "filters (which in brackets); 'met': rest below IDC's and "
            "rough not above it.",
            "",
            "| scenario | IDC, finite difference | "
            + " | ".join(f"ofidc d = {d:g} | met" for d in degrees)
            + " |",
            "|---|---|" + "---|---|" * len(degrees),
        ]
        for scen in ARM_SCENARIOS:
            fd, cut, _ = best_of_cutoffs(arm, idc, scen, seeds)
            filters = "/".join(f"{c:g}" for c in cut)
            row = f"| {scen.name} | {cell(fd)} ({filters} Hz) |"
            cells += 1
            for d in degrees:
                m = run(arm, laws[d], scen, seeds)
                ok = m[0] < fd[0] and m[2] <= fd[2]
                met_total[d] += ok
                row += (
                    f" {cell(m)} | {'yes' if ok else 'NO'} (rough "
                    f"{m[2] / fd[2]:.3f} x) |"
                )
            lines.append(row)
            print(row, flush=True)
        lines.append("")
    for d in degrees:
        lines.append(f"Degree {d:g}: met in {met_total[d]} of {cells} cells.")
    lines.append("")


# ----------------------------------------------------------------------
OBSERVERS = [
    ("d = 0 (linear ESO)", dict(degree=0.0)),
    ("d = -0.1, explicit", dict(degree=-0.1)),
    ("d = -0.1, omega = 15 rad/s", dict(degree=-0.1, omega=15.0)),
    ("d = -0.1, omega = 25 rad/s", dict(degree=-0.1, omega=25.0)),
    ("d = -0.1, implicit", dict(degree=-0.1, discretization="implicit")),
    ("d = -0.1, no disturbance channel", dict(degree=-0.1, disturbance=False)),
    ("d = -0.25, explicit", dict(degree=-0.25)),
    ("d = -0.25, implicit", dict(degree=-0.25, discretization="implicit")),
    ("d = -1/3 (Levant), explicit", dict(degree=-1.0 / 3.0)),
    (
        "d = -1/3 (Levant), implicit",
        dict(degree=-1.0 / 3.0, discretization="implicit"),
    ),
]


def observers_part(seeds, lines):
    arm = Arm("paper_2dof")
    base = dict(ftc.OutputFeedbackFIDC.default_gains)
    scens = [PAPER_SCENARIOS[i] for i in (2, 1, 5)] + [PAPER_SCENARIOS[3]]
    lines += [
        "## Observers compared (the paper's arm)",
        "",
        "`ofidc` at its defaults but for the observer (the law's a1 follows "
        "the degree). rest / move / rough:",
        "",
        "| observer | " + " | ".join(s.name for s in scens) + " |",
        "|---|" + "---|" * len(scens),
    ]
    untied = ftc.Pipeline(
        ftc.FIDC(arm.robot, Kp=base["Kp"], Kd=base["Kd"], a1=0.5),
        estimator=HomogeneousObserver(
            arm.robot, base["omega"], degree=-0.1, rho=base["rho"]
        ),
    )
    rows = [
        (label, ftc.OutputFeedbackFIDC(arm.robot, **{**base, **change}))
        for label, change in OBSERVERS
    ]
    rows.append(
        ("FIDC a1 = 0.5 with the d = -0.1 observer (not tied)", untied)
    )
    for label, law in rows:
        row = f"| {label} |"
        for scen in scens:
            row += f" {cell(run(arm, law, scen, seeds))} |"
        lines.append(row)
        print(row, flush=True)
    lines.append("")


def header():
    commit = subprocess.run(
        ["git", "rev-parse", "--short", "HEAD"],
        capture_output=True,
        text=True,
        cwd=Path(__file__).parent,
    ).stdout.strip()
    import pinocchio

    cpu = platform.processor() or platform.machine()
    try:
        with open("/proc/cpuinfo") as f:
            cpu = next(
                line.split(":", 1)[1].strip()
                for line in f
                if line.startswith("model name")
            )
    except (OSError, StopIteration):
        pass
    now = datetime.datetime.now(datetime.timezone.utc)
    load = os.getloadavg()
    return now, [
        f"<!-- python benchmarks/bench_real_sensors.py at commit {commit}, "
        f"{now:%Y-%m-%dT%H:%MZ} -->",
        f"# On real sensors, {now:%Y-%m-%d}",
        "",
        f"{cpu}, {os.cpu_count()} cores (load {load[0]:.1f} at the start), "
        f"Python {platform.python_version()}, NumPy {np.__version__}, "
        f"pin {pinocchio.__version__}, finite_time_ctrl {ftc.__version__}.",
        "",
        __doc__.split("\n\n", 2)[2].strip(),
        "",
    ]


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--quick", action="store_true")
    p.add_argument("--only", choices=("paper", "arms", "observers"))
    p.add_argument("--out", type=Path, default=None)
    args = p.parse_args(argv)
    seeds = (0,) if args.quick else (0, 1, 2)
    now, lines = header()
    lines.append(f"Seeds {', '.join(map(str, seeds))}.")
    lines.append("")
    start = time.perf_counter()
    if args.only in (None, "paper"):
        paper_part(seeds, lines)
    if args.only in (None, "observers"):
        observers_part(seeds, lines)
    if args.only in (None, "arms") and not args.quick:
        lines += ["## Panda and UR5", ""]
        arms_part(seeds, lines)
    lines.append(
        f"Wall time {time.perf_counter() - start:.0f} s "
        f"(load {os.getloadavg()[0]:.1f} at the end)."
    )
    text = "\n".join(lines) + "\n"
    out = args.out or RESULTS / f"real_sensors-{now:%Y-%m-%dT%H%M}.md"
    out.write_text(text)
    print(f"wrote {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
