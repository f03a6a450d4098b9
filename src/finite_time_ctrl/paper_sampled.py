"""``ftc paper --sampled-data DIR``: the sampled-data laws beside FIDC, CTSM.

Beyond [SuZheng2011]_: SampledFIDC and ImplicitCTSM on Section 5's setup
(same gains, 1 ms), with plain FIDC's and CTSM's rollouts, as one table
(floors and smoothness side by side), ``sampled_data.json`` and one
figure, written as their own output directory (with its manifest,
:mod:`finite_time_ctrl.outputs`). The paper's four rollouts, its table,
Figs 1-10 and its output directory are unchanged.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from .controllers import ImplicitCTSM, SampledFIDC
from .metrics import settling_time, torque_rms_second_difference
from .metrics_document import rounded
from .outputs import atomic_write
from .paper import DT, GAINS, Q0, T_FINAL
from .simulate import simulate
from .trajectories import PaperTrajectory

#: (new law, the paper's law it is compared with).
PAIRS = (("SD-FIDC", "FIDC"), ("I-CTSM", "CTSM"))


def sampled_rollouts(robot, *, dt=DT, t_final=T_FINAL) -> dict:
    """Return the rollouts of SampledFIDC and ImplicitCTSM on Section 5.

    Args:
        robot: The paper's arm (model and plant).
        dt: Sampling period [s].
        t_final: Duration [s].
    """
    laws = {
        "SD-FIDC": SampledFIDC(robot, **GAINS["fidc"]),
        "I-CTSM": ImplicitCTSM(robot, **GAINS["ctsm"]),
    }
    traj = PaperTrajectory()
    return {
        name: simulate(robot, law, traj, Q0, t_final=t_final, dt=dt)
        for name, law in laws.items()
    }


def comparison(rollouts: dict) -> dict:
    """Return floors, smoothness and settling times of the four laws."""
    out = {}
    for name in ("FIDC", "SD-FIDC", "CTSM", "I-CTSM"):
        ro = rollouts[name]
        late = ro.t >= ro.t[-1] - 1.0
        out[name] = {
            "final_abs_e": np.abs(ro.e[-1]).tolist(),
            "floor_last_second": np.abs(ro.e[late]).max(axis=0).tolist(),
            "tau_rms_second_difference": (
                torque_rms_second_difference(ro).tolist()
            ),
            "settling_time_1e-3": [
                None if np.isnan(x) else float(x)
                for x in settling_time(ro, 1e-3)
            ],
        }
    return out


def format_comparison(table: dict) -> str:
    """Return the comparison as a plain-text table."""
    head = (
        f"{'controller':<10} {'joint':>5} {'|e(5s)|':>9} {'floor':>9} "
        f"{'d2 tau':>8} {'T(1e-3)':>8}"
    )
    lines = ["sampled-data laws at the paper's 1 ms (beyond the paper):"]
    lines += [head, "-" * len(head)]
    for name, m in table.items():
        for j in range(len(m["final_abs_e"])):
            st = m["settling_time_1e-3"][j]
            lines.append(
                f"{name:<10} {j + 1:>5} {m['final_abs_e'][j]:>9.2e} "
                f"{m['floor_last_second'][j]:>9.2e} "
                f"{m['tau_rms_second_difference'][j]:>8.4f} "
                f"{'never' if st is None else f'{st:.3f}':>8}"
            )
    lines.append(
        "floor: max |e| over the last second [rad]; d2 tau: RMS of the "
        "torque's second difference [N m]."
    )
    return "\n".join(lines)


def sampled_data_comparison(
    rollouts,
    robot,
    out,
    *,
    figures=True,
    echo=print,
    fmt="png",
    dpi=110,
    t_final=T_FINAL,
) -> list[Path]:
    """Run the two sampled-data laws and write the extra table and figure.

    Args:
        rollouts: The paper's rollouts by label (``FIDC`` and ``CTSM`` are
            used).
        robot: The paper's arm.
        out: Output directory of the extra, created if missing; its files
            are replaced together (:class:`~finite_time_ctrl.outputs.
            OutputDir`).
        figures: Whether to draw ``sampled_data.<fmt>``.
        echo: Called with the table; None for silence.
        fmt: Figure format.
        dpi: Resolution of raster figures.
        t_final: Duration of the new laws' rollouts [s], that of
            ``rollouts``.

    Returns:
        The paths written.
    """
    from .outputs import OutputDir

    all_rollouts = {**rollouts, **sampled_rollouts(robot, t_final=t_final)}
    table = comparison(all_rollouts)
    settings = {"dt": DT, "t_final": t_final, "laws": list(table)}
    with OutputDir(out, "ftc paper (sampled-data laws)", settings) as staged:
        staged.write_text(
            "sampled_data.json", json.dumps(rounded(table), indent=2) + "\n"
        )
        if figures:
            staged.add(_figure(all_rollouts, staged.staging, fmt, dpi).name)
        staged.commit()
    if echo is not None:
        echo(format_comparison(table))
    return [Path(out) / name for name in staged.names]


def _figure(rollouts, out, fmt, dpi) -> Path:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(2, 2, figsize=(9.6, 6.0), sharex=True)
    for j in range(2):
        ax = axes[0, j]
        for name in ("FIDC", "SD-FIDC"):
            ro = rollouts[name]
            ax.semilogy(
                ro.t, np.maximum(np.abs(ro.e[:, j]), 1e-17), label=name
            )
        ax.set_ylim(1e-17, 10)
        ax.set_ylabel("|e| [rad]")
        ax.set_title(f"link {j + 1}: position error", fontsize=10)
        ax = axes[1, j]
        for name in ("CTSM", "I-CTSM"):
            ro = rollouts[name]
            ax.plot(ro.t, ro.tau[:, j], label=name, lw=0.8)
        ax.set_ylabel("tau [N m]")
        ax.set_xlabel("time [s]")
        ax.set_title(f"link {j + 1}: torque", fontsize=10)
    for ax in axes.flat:
        ax.grid(True, alpha=0.3)
        ax.legend(loc="upper right", fontsize=8)
    fig.suptitle(
        "Sampled-data FIDC and implicit CTSM at T = 1 ms (beyond the paper)",
        fontsize=11,
    )
    fig.tight_layout()
    path = out / f"sampled_data.{fmt}"
    atomic_write(path, lambda f: fig.savefig(f, format=fmt, dpi=dpi))
    plt.close(fig)
    return path
