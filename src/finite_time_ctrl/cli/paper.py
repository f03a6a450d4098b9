"""``ftc paper``: reproduce Section 5 of [SuZheng2011]_."""

from __future__ import annotations

import argparse
from pathlib import Path

from ._options import add_figure_options, positive_float


def add_parser(sub) -> None:
    """Register ``ftc paper``."""
    p = sub.add_parser(
        "paper",
        help="reproduce Section 5 of Su & Zheng (2011): four controllers",
        description=(
            "Run FIDC, IDC, CTSM and CFPD+ on the paper's 2-DOF arm "
            "(Eq. 15) tracking Eq. (16) from q(0) = (2, -1) for 5 s at "
            "1 ms; print a table and write metrics.json, Figs 1-10 (PNG, "
            "PDF or SVG) and each rollout as .npz."
        ),
    )
    p.add_argument(
        "--out",
        type=str,
        default=Path("out"),
        help="output directory (default: out/)",
    )
    p.add_argument(
        "--no-figures",
        action="store_true",
        help="skip the PNG figures (no matplotlib needed)",
    )
    add_figure_options(p)
    p.add_argument(
        "--html",
        type=Path,
        metavar="DIR",
        help="also write pages that play the rollouts in a browser, from "
        "disk: DIR/<controller>.html and DIR/all.html (all four side by "
        "side)",
    )
    # Hidden: the paper's horizon is 5 s; a shorter run exists for the
    # tests of interrupted outputs (docs/guarantees.md).
    p.add_argument(
        "--t-final", type=positive_float, default=None, help=argparse.SUPPRESS
    )
    p.add_argument(
        "--sampled-data",
        type=Path,
        metavar="DIR",
        help="also run the sampled-data laws (SD-FIDC, I-CTSM; beyond the "
        "paper) and write their table beside FIDC and CTSM, and a figure, "
        "to DIR (its own manifest; about 6 s more)",
    )
    p.add_argument(
        "--quiet", action="store_true", help="no progress bar on stderr"
    )
    p.set_defaults(func=run)


def run(args) -> int:
    """Run the paper's comparison and write its outputs."""
    from ..paper import T_FINAL, run_paper

    rollouts = run_paper(
        args.out,
        t_final=T_FINAL if args.t_final is None else args.t_final,
        figures=not args.no_figures,
        echo=print,
        fmt=args.format,
        dpi=args.dpi,
        progress=False if args.quiet else None,
    )
    if args.sampled_data is not None:
        _sampled_data(rollouts, args)
    if args.html is not None:
        _write_pages(rollouts, args.html)
    return 0


def _sampled_data(rollouts, args) -> None:
    """Add the sampled-data laws' table and figure (beyond the paper)."""
    from ..loading import load_robot
    from ..paper import T_FINAL
    from ..paper_sampled import sampled_data_comparison

    out = args.sampled_data
    written = sampled_data_comparison(
        rollouts,
        load_robot("paper_2dof"),
        out,
        figures=not args.no_figures,
        echo=print,
        fmt=args.format,
        dpi=args.dpi,
        t_final=T_FINAL if args.t_final is None else args.t_final,
    )
    print(f"wrote {', '.join(p.name for p in written)} to {out}/")


def _write_pages(rollouts, directory) -> None:
    """Write the viewer pages of the paper's rollouts."""
    from ..viewer import export_paper_html

    export_paper_html(rollouts, directory, echo=print)
