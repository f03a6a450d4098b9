"""``ftc track --frame NAME --path FILE``: a Cartesian target from the shell.

The path file (timed poses, CSV or ``.npz``:
:meth:`~finite_time_ctrl.cartesian.PoseSamples.from_file`) is turned into
the joint reference by the differential IK
(:func:`~finite_time_ctrl.cartesian.joint_reference`), from the centre
configuration (``--center``) as the first guess and the posture of a
redundant arm. Any ``--controller`` then tracks that reference;
``task_fidc`` tracks the frame's pose itself. The run adds the frame's
pose errors to ``metrics.json`` and two figures, and the viewer traces
the frame.
"""

from __future__ import annotations

from pathlib import Path

#: Figures of pose errors: after this fraction of the run the transient
#: from the initial offset is over (``metrics.json``'s ``after_settling``).
SETTLED_FRACTION = 0.5


def add_cartesian_options(p) -> None:
    """Add ``--frame``, ``--path`` and ``--ik-dt``."""
    p.add_argument(
        "--frame",
        default=None,
        help="frame of a Cartesian target (--path) and of task_fidc "
        "(default: the arm's tip)",
    )
    p.add_argument(
        "--path",
        type=Path,
        default=None,
        metavar="FILE",
        help="timed poses of --frame, CSV 't,x,y,z,qx,qy,qz,qw' or .npz "
        "(t, pose): the reference is their differential IK "
        '(pip install "finite_time_ctrl[cartesian]")',
    )
    p.add_argument(
        "--ik-dt",
        type=float,
        default=5e-3,
        help="knot spacing of the IK reference [s] (default 5e-3)",
    )


def cartesian_reference(args, robot, center):
    """Return ``(trajectory, target)`` for ``--path``, or ``(None, None)``.

    ``target`` holds the frame, the path and the IK's fit, for
    :func:`cartesian_outputs`.

    Raises:
        FileNotFoundError: If the path file does not exist.
        TrajectoryError: If it is not a path of poses.
        ModelError: If the robot has no such frame.
        SingularityError: If the path runs near a singularity.
        IKError: If the path cannot be followed within the limits.
    """
    if args.path is None:
        return None, None
    from ..cartesian import PoseSamples, joint_reference
    from ..tip_frame import tip_frame

    frame = args.frame or tip_frame(robot)
    path = PoseSamples.from_file(args.path)
    ik = joint_reference(
        robot, frame, path, center, t_final=args.t_final, dt=args.ik_dt
    )
    return ik.trajectory, {"frame": frame, "path": path, "ik": ik}


def cartesian_outputs(out, args, robot, rollout, target, report) -> None:
    """Record the target in the rollout, the report and two figures."""
    from ..cartesian import cartesian_figures, frame_errors
    from ..metrics_document import rounded

    frame, path, ik = target["frame"], target["path"], target["ik"]
    errors = frame_errors(rollout, robot, frame, path)
    late = rollout.t >= SETTLED_FRACTION * rollout.t[-1]
    rollout.settings["cartesian"] = {
        "frame": frame,
        "path": str(args.path),
        "ik_dt": args.ik_dt,
    }
    report["cartesian"] = rounded(
        {
            "frame": frame,
            "path": str(args.path),
            "units": {"position": "m", "orientation": "rad"},
            "ik": {
                "knots": int(ik.times.size),
                "max_position_error": float(ik.position_error.max()),
                "max_orientation_error": float(ik.orientation_error.max()),
                "min_manipulability": float(ik.manipulability.min()),
            },
            "final_position_error": float(errors.position_norm[-1]),
            "final_orientation_error": float(errors.orientation_norm[-1]),
            "after_settling": {
                "from_t": float(rollout.t[late][0]),
                "max_position_error": float(errors.position_norm[late].max()),
                "max_orientation_error": float(
                    errors.orientation_norm[late].max()
                ),
            },
        },
        where="metrics.json.cartesian",
    )
    if not args.no_figures:
        for p in cartesian_figures(
            rollout,
            robot,
            frame,
            out.staging,
            path=path,
            fmt=args.format,
            dpi=args.dpi,
        ):
            out.add(p.name)
