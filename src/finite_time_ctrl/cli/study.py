"""``ftc study SPEC.toml --out DIR``: run a sweep, write its table."""

from __future__ import annotations

import time
from pathlib import Path

from ._options import add_figure_options, positive_int


def add_parser(sub) -> None:
    """Register ``ftc study``."""
    p = sub.add_parser(
        "study",
        help="run a sweep of gains, states, references and plants",
        description=(
            "Run every member of the study a TOML spec describes (see "
            "docs/studies.md), streaming one Parquet part per finished "
            "chunk to DIR/parts; then write DIR/table.parquet (one row per "
            "member and joint), DIR/summary.csv, DIR/figures/ and "
            "DIR/manifest.json."
        ),
    )
    p.add_argument("spec", type=Path, help="the study's TOML file")
    p.add_argument(
        "--out",
        type=Path,
        default=Path("study_out"),
        help="output directory (default: study_out/)",
    )
    where = p.add_mutually_exclusive_group()
    where.add_argument(
        "--executor",
        choices=("processes", "in-process"),
        default="processes",
        help="local worker processes, one per core (default), or this "
        "process (for debugging)",
    )
    where.add_argument(
        "--scheduler",
        metavar="ADDRESS",
        help="run on the Dask cluster of this scheduler (tcp://host:8786)",
    )
    p.add_argument(
        "--workers",
        type=positive_int,
        help="local worker processes (default: the usable cores)",
    )
    p.add_argument(
        "--chunk-size",
        type=positive_int,
        help="most members per batch (default: spread over the workers, "
        "at most 256)",
    )
    p.add_argument(
        "--resume",
        action="store_true",
        help="skip the members already in DIR/parts and run the rest",
    )
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.add_argument(
        "--metric",
        help="metric of the summary and figures (default: the spec's "
        "[figures] metric, else rms_e)",
    )
    p.add_argument(
        "--no-figures", action="store_true", help="skip the figures"
    )
    add_figure_options(p)
    p.set_defaults(func=run)


def run(args) -> int:
    """Run the study and write its outputs."""
    from ..exceptions import SettingError
    from ..study import run_study, write_outputs
    from ..study._spec import read_spec
    from ..study.executors import ProcessExecutor, resolve

    study, options = read_spec(args.spec)
    metric = args.metric or options["figures"].get("metric", "rms_e")
    from ..study import METRICS

    if metric not in METRICS and metric != "saturation_fraction":
        raise SettingError(
            f"--metric must be one of {list(METRICS)}; got {metric!r}"
        )
    if args.scheduler is not None:
        try:
            executor, _ = resolve(args.scheduler)
        except ImportError as err:  # distributed is an optional extra
            raise SettingError(str(err)) from None
    elif args.executor == "in-process":
        executor, _ = resolve("in-process")
    else:
        executor = ProcessExecutor(args.workers)
    chunk_size = args.chunk_size or options["chunk_size"]
    start = time.perf_counter()
    try:
        described = executor.describe()
        table = run_study(
            study,
            executor,
            out=args.out,
            resume=args.resume,
            progress=False if args.quiet else None,
            chunk_size=chunk_size,
        )
    finally:
        executor.close()
    seconds = time.perf_counter() - start
    manifest = write_outputs(
        table,
        study,
        args.out,
        metric=metric,
        figures=not args.no_figures,
        fmt=args.format,
        dpi=args.dpi,
        run={**described, "seconds": round(seconds, 3)},
    )
    print(
        f"{manifest['members']} members ({manifest['succeeded']} reached "
        f"t_final, {manifest['failed']} failed, {manifest['not_run']} not "
        f"run) in {seconds:.1f} s; table {args.out / 'table.parquet'}"
    )
    return 0
