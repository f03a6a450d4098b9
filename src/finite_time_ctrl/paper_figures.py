"""Figs 1–10 of [SuZheng2011]_ drawn from rollouts, on the paper's axes.

Each figure has one panel per link, like the paper's. The y-limits are the
paper's axis ranges, so a curve that leaves a panel is a visible
disagreement; the paper's velocity axes say "[rad]" and mean rad/s.
"""

from __future__ import annotations

from pathlib import Path

from .outputs import atomic_write

#: (figure number, kind, controllers drawn, title, paper's y-ranges per link)
PAPER_FIGURES = (
    (
        1,
        "e",
        ("IDC", "FIDC"),
        "Position tracking errors vs. IDC",
        ((-0.5, 2.0), (-1.0, 0.5)),
    ),
    (
        2,
        "de",
        ("IDC", "FIDC"),
        "Velocity tracking errors vs. IDC",
        ((-4.0, 1.0), (-1.0, 3.0)),
    ),
    (
        3,
        "tau",
        ("IDC",),
        "Input torques of IDC",
        ((-1000.0, 500.0), (-80.0, 20.0)),
    ),
    (
        4,
        "tau",
        ("FIDC",),
        "Input torques of FIDC",
        ((-600.0, 200.0), (-60.0, 20.0)),
    ),
    (
        5,
        "e",
        ("CTSM", "FIDC"),
        "Position tracking errors vs. CTSM",
        ((-0.5, 2.0), (-1.0, 0.5)),
    ),
    (
        6,
        "de",
        ("CTSM", "FIDC"),
        "Velocity tracking errors vs. CTSM",
        ((-4.0, 1.0), (-1.0, 3.0)),
    ),
    (
        7,
        "tau",
        ("CTSM",),
        "Input torques of CTSM",
        ((-600.0, 200.0), (-60.0, 20.0)),
    ),
    (
        8,
        "e",
        ("CFPD+", "FIDC"),
        "Position tracking errors vs. CFPD+",
        ((-0.5, 2.0), (-1.0, 0.5)),
    ),
    (
        9,
        "de",
        ("CFPD+", "FIDC"),
        "Velocity tracking errors vs. CFPD+",
        ((-4.0, 1.0), (-1.0, 3.0)),
    ),
    (
        10,
        "tau",
        ("CFPD+",),
        "Input torques of CFPD+",
        ((-150.0, 100.0), (-50.0, 150.0)),
    ),
)

_YLABEL = {
    "e": "position error [rad]",
    "de": "velocity error [rad/s]",
    "tau": "input torque [N m]",
}
_STYLE = {
    "FIDC": {"color": "tab:red", "lw": 1.4},
    "IDC": {"color": "tab:blue", "lw": 1.2, "ls": "--"},
    "CTSM": {"color": "tab:green", "lw": 1.2, "ls": "--"},
    "CFPD+": {"color": "tab:purple", "lw": 1.2, "ls": "--"},
}


#: Figure file formats offered by ``--format``.
FORMATS = ("png", "pdf", "svg")


def paper_figures(
    rollouts: dict, out_dir, *, fmt: str = "png", dpi: float = 110
) -> list[Path]:
    """Draw Figs 1–10 and write them as ``fig01.png`` … ``fig10.png``.

    Args:
        rollouts: Rollouts keyed by ``"FIDC"``, ``"IDC"``, ``"CTSM"``,
            ``"CFPD+"``.
        out_dir: Output directory.
        fmt: File format, one of :data:`FORMATS`.
        dpi: Resolution of raster formats [dots per inch].

    Returns:
        The paths written.

    Raises:
        ImportError: If matplotlib is not installed, with the fix.
    """
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError as err:  # pragma: no cover - a dependency
        raise ImportError(
            "the figures need matplotlib: pip install matplotlib"
        ) from err
    out_dir = Path(out_dir)
    paths = []
    for number, *_ in PAPER_FIGURES:
        fig = paper_figure(number, rollouts)
        path = out_dir / f"fig{number:02d}.{fmt}"
        atomic_write(path, lambda f: fig.savefig(f, format=fmt, dpi=dpi))
        plt.close(fig)
        paths.append(path)
    return paths


def paper_figure(number: int, rollouts: dict):
    """Return Fig. ``number`` of [SuZheng2011]_ drawn from ``rollouts``.

    One panel per link on the paper's y-range; the legend sits below the
    panels, outside them, so it covers no curve.

    Args:
        number: 1 to 10.
        rollouts: As for :func:`paper_figures`.

    Returns:
        The matplotlib figure (close it with ``plt.close``).

    Raises:
        KeyError: If ``number`` is not a figure of the paper.
    """
    import matplotlib.pyplot as plt

    spec = {f[0]: f for f in PAPER_FIGURES}
    _, kind, names, title, ylims = spec[number]
    fig, axes = plt.subplots(
        2, 1, figsize=(6.4, 5.8), sharex=True, layout="constrained"
    )
    for j, ax in enumerate(axes):
        for name in names:
            ro = rollouts[name]
            ax.plot(ro.t, getattr(ro, kind)[:, j], label=name, **_STYLE[name])
        ax.set_ylim(*ylims[j])
        ax.set_xlim(0.0, float(rollouts[names[0]].t[-1]))
        ax.set_ylabel(_YLABEL[kind])
        ax.set_title(f"link {j + 1}", fontsize=10)
        ax.grid(True, alpha=0.3)
    axes[-1].set_xlabel("time [s]")
    fig.suptitle(f"Fig. {number}. {title}", fontsize=11)
    handles, labels = axes[0].get_legend_handles_labels()
    fig.legend(
        handles,
        labels,
        loc="outside lower center",
        ncols=len(names),
        fontsize=8,
        frameon=False,
    )
    return fig
