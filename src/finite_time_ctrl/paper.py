"""Section 5 of [SuZheng2011]_: the setup, the four rollouts, the outputs.

The setup is the paper's: the 2-DOF arm of Eq. (15) (``paper_2dof``), the
reference of Eq. (16), ``q(0) = (2, -1)``, ``v(0) = 0``, a sampling period
of 1 ms, 5 s, and the gains of Section 5.
"""

from __future__ import annotations

import json
from pathlib import Path

from .controllers import CTSM, FIDC, IDC, CFPDPlus
from .loading import load_robot
from .metrics_document import metrics_document
from .progress import progress_bar
from .simulate import simulate
from .trajectories import PaperTrajectory

#: Initial configuration of Section 5 [rad].
Q0 = (2.0, -1.0)
#: Sampling period of Section 5 [s].
DT = 1e-3
#: Duration of the figures of Section 5 [s].
T_FINAL = 5.0

#: The gains of Section 5, keyed by the controllers' registered names.
GAINS = {
    "fidc": {"Kp": (50.0, 40.0), "Kd": (25.0, 20.0), "a1": 0.5},
    "idc": {"Kp": (50.0, 40.0), "Kd": (25.0, 20.0)},
    "ctsm": {
        "beta": (0.5, 0.5),
        "gamma": (1.5, 1.5),
        "k1": (25.0, 25.0),
        "k2": (20.0, 20.0),
        "r": 0.2,
    },
    "cfpd": {"Kp": (50.0, 40.0), "Kd": (25.0, 20.0), "a1": 0.5},
}


#: The four laws of Section 5, by the names of GAINS.
_PAPER_LAWS = {c.cli_name: c for c in (FIDC, IDC, CTSM, CFPDPlus)}


def paper_controllers(robot=None) -> dict:
    """Return the four controllers of Section 5 with the paper's gains.

    Args:
        robot: The controllers' nominal model; the bundled ``paper_2dof``
            if omitted. The four controllers share this one robot.

    Returns:
        ``{"FIDC": FIDC, "IDC": IDC, "CTSM": CTSM, "CFPD+": CFPDPlus}``,
        keyed by the controllers' labels.
    """
    robot = load_robot("paper_2dof") if robot is None else robot
    controllers = {}
    for name, gains in GAINS.items():
        cls = _PAPER_LAWS[name]
        controllers[cls.label] = cls(robot, **gains)
    return controllers


def paper_rollouts(plant=None, *, dt=DT, t_final=T_FINAL, controllers=None):
    """Run the four controllers of Section 5.

    Args:
        plant: The simulated arm; the bundled ``paper_2dof`` if omitted.
        dt: Sampling period [s].
        t_final: Duration [s].
        controllers: The controllers by label; :func:`paper_controllers`
            on their own bundled arm if omitted.

    Returns:
        Rollouts keyed by controller label, in the paper's order.
    """
    plant = load_robot("paper_2dof") if plant is None else plant
    controllers = paper_controllers() if controllers is None else controllers
    trajectory = PaperTrajectory()
    return {
        name: simulate(plant, ctrl, trajectory, Q0, t_final=t_final, dt=dt)
        for name, ctrl in controllers.items()
    }


__all__ = [
    "DT",
    "GAINS",
    "Q0",
    "T_FINAL",
    "format_table",
    "metrics_document",
    "paper_controllers",
    "paper_rollouts",
    "run_paper",
]


def format_table(document: dict) -> str:
    """Return the metrics document as a plain-text table."""
    head = (
        f"{'controller':<10} {'joint':>5} {'tau(0)':>9} {'max|tau|':>9} "
        f"{'T(1e-2)':>8} {'T(1e-3)':>8} {'T(1e-4)':>8} {'|e(5s)|':>9} "
        f"{'rms e':>8} {'d2 tau':>8}"
    )
    lines = [head, "-" * len(head)]
    for name, entry in document["controllers"].items():
        for j, m in enumerate(entry["joints"], start=1):
            st = [
                "never" if s is None else f"{s:.3f}"
                for s in m["settling_time"].values()
            ]
            lines.append(
                f"{name:<10} {j:>5} {m['tau0']:>9.2f} "
                f"{m['peak_abs_tau']:>9.2f} {st[0]:>8} {st[1]:>8} "
                f"{st[2]:>8} {m['final_abs_e']:>9.2e} {m['rms_e']:>8.4f} "
                f"{m['tau_rms_second_difference']:>8.4f}"
            )
    lines.append(
        "T(tol): settling time [s], the first time after which |e| < tol "
        "[rad] to the end;\nd2 tau: RMS of the torque's second difference "
        "[N m] (smoothness)."
    )
    return "\n".join(lines)


def run_paper(
    out,
    *,
    figures=True,
    echo=print,
    fmt="png",
    dpi=110,
    t_final=T_FINAL,
    progress=None,
):
    """Reproduce Section 5 and write its outputs to ``out``.

    Writes ``metrics.json``, one ``<name>.npz`` rollout per controller
    (``CFPD+`` is written ``CFPD+.npz``), with ``figures`` Figs 1–10, and
    last ``manifest.json`` (:mod:`finite_time_ctrl.outputs`): the output
    directory is locked for the run and its files replaced together, so a
    run that fails leaves the previous output intact.

    An interrupt (Ctrl-C, or SIGTERM through ``ftc``) keeps the controllers
    already finished: their rollouts and ``metrics.json`` are published
    with a manifest marked ``"complete": false`` that lists what is
    ``"done"`` and what is ``"missing"``, and the ``KeyboardInterrupt``
    is re-raised with a message saying so. If no controller had finished,
    the previous output is left as it was.

    Args:
        out: Output directory, created if missing.
        figures: Whether to draw the figures (needs matplotlib).
        echo: Called with the table and the paths written; ``None`` for
            silence.
        fmt: Figure format: ``"png"``, ``"pdf"`` or ``"svg"``.
        dpi: Resolution of raster figures [dots per inch].
        t_final: Duration [s]; the paper's 5 s by default (shorter runs
            are for tests of the outputs, the figures keep the paper's
            axes).
        progress: A progress bar on stderr: ``None`` on a terminal only,
            True or False always or never.

    Returns:
        The rollouts keyed by controller label.

    Raises:
        OutputError: If ``out`` is the empty path, is a file, or another
            run holds its lock.
        SimulationError: If a rollout fails; nothing is published.
        KeyboardInterrupt: If interrupted, after keeping what was done.
    """
    from .outputs import MANIFEST, OutputDir

    controllers = paper_controllers()
    plant = load_robot("paper_2dof")
    trajectory = PaperTrajectory()
    settings = {
        "dt": DT,
        "t_final": t_final,
        "q0": list(Q0),
        "controllers": list(controllers),
        "figures": bool(figures),
        "format": fmt,
        "dpi": dpi,
    }
    rollouts = {}
    with OutputDir(out, "ftc paper", settings) as staged:
        # Made once the output is taken: a busy or unwritable --out must
        # not leave a progress thread printing.
        bar = progress_bar(
            len(controllers) + bool(figures),
            desc="ftc paper",
            unit="step",
            show=progress,
        )
        try:
            for name, ctrl in controllers.items():
                bar.set_postfix_str(name)
                ro = simulate(
                    plant, ctrl, trajectory, Q0, t_final=t_final, dt=DT
                )
                ro.save(staged.path(f"{name}.npz"))
                staged.add(f"{name}.npz")
                rollouts[name] = ro
                bar.update(1)
            document = metrics_document(rollouts, controllers)
            staged.write_text("metrics.json", _dumps(document))
            if figures:
                from .paper_figures import paper_figures

                bar.set_postfix_str("figures")
                for path in paper_figures(
                    rollouts, staged.staging, fmt=fmt, dpi=dpi
                ):
                    staged.add(path.name)
                bar.update(1)
        except KeyboardInterrupt as err:
            bar.close()
            _keep_what_is_done(staged, rollouts, controllers, figures, err)
        finally:
            bar.close()  # also on an error: its thread stops printing
        staged.commit()
    if echo is not None:
        echo(format_table(document))
        echo(f"wrote {len(staged.names)} files and {MANIFEST} to {Path(out)}/")
    return rollouts


def _keep_what_is_done(staged, rollouts, controllers, figures, err):
    """Publish the finished controllers as a partial output; re-raise.

    The interrupt is re-raised as its own type (``ftc`` tells SIGINT from
    SIGTERM by it) with a message saying what was kept and what was not.
    """
    interrupt = type(err)
    missing = [n for n in controllers if n not in rollouts]
    if figures:
        missing.append("figures")
    if not rollouts:
        raise interrupt(
            f"no controller had finished; {staged.directory} is unchanged"
        ) from None
    document = metrics_document(rollouts, controllers)
    staged.write_text("metrics.json", _dumps(document))
    staged.commit(complete=False, done=list(rollouts), missing=missing)
    raise interrupt(
        f"kept {', '.join(rollouts)} (finished; manifest.json marks "
        f"{staged.directory} partial); not done: {', '.join(missing)}"
    ) from None


def _dumps(document) -> str:
    return json.dumps(document, indent=2) + "\n"
