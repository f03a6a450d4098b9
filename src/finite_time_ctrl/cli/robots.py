"""``ftc robots``: list the robots ``load_robot`` knows by name."""

from __future__ import annotations

import json


def add_parser(sub) -> None:
    """Register ``ftc robots``."""
    p = sub.add_parser(
        "robots",
        help="list the robots loadable by name",
        description=(
            "List every robot load_robot accepts by name: the bundled URDFs "
            "and the fixed-base arms of example-robot-data, with nq, nv, "
            "the number of joints and where each comes from. Each is "
            "loaded and checked; a robot failing the checks is shown with "
            "its error."
        ),
    )
    p.add_argument(
        "--json", action="store_true", help="print JSON instead of a table"
    )
    p.set_defaults(func=run)


def run(args) -> int:
    """Print the table (or JSON) of known robots."""
    from ..exceptions import FiniteTimeCtrlError
    from ..loading import load_robot
    from ..robot_names import known_robots

    rows = []
    for name, entry in known_robots().items():
        row = {"name": name, "source": entry.source, "urdf": str(entry.urdf)}
        try:
            robot = load_robot(name)
        except FiniteTimeCtrlError as err:
            row.update(nq=None, nv=None, joints=None, error=str(err))
        else:
            row.update(
                nq=robot.nq,
                nv=robot.nv,
                joints=robot.model.njoints - 1,
                error=None,
            )
        rows.append(row)
    if args.json:
        print(json.dumps(rows, indent=2))
        return 0
    header = f"{'name':28s} {'nq':>3s} {'nv':>3s} {'joints':>6s}  source"
    print(header)
    print("-" * len(header))
    for r in rows:
        if r["error"]:
            print(
                f"{r['name']:28s} {'-':>3s} {'-':>3s} {'-':>6s}  "
                f"{r['source']}  [fails: {r['error']}]"
            )
        else:
            print(
                f"{r['name']:28s} {r['nq']:3d} {r['nv']:3d} "
                f"{r['joints']:6d}  {r['source']}"
            )
    return 0
