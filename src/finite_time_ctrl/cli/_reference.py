"""The reference and the start that ``ftc track`` and ``ftc design`` build.

The reference q_d(t) is an offset about the centre configuration (the
middle of each limited joint's range, the neutral value of the others),
with amplitudes capped at 0.4 of each range.
"""

from __future__ import annotations

import math
from pathlib import Path

#: Values of ``--trajectory``.
TRAJECTORIES = ("sinusoid", "quintic", "spline", "file")


def add_reference_options(p) -> None:
    """Add ``--trajectory`` and the options of its kinds but the sinusoid.

    The sinusoid's ``--amplitude`` and ``--frequency`` are tracking options
    (:func:`._options.add_tracking_options`), shared with ``ftc design``.
    """
    p.add_argument("--trajectory", choices=TRAJECTORIES, default="sinusoid")
    p.add_argument(
        "--offset",
        default="0.5",
        help="quintic displacement per joint [rad] (default 0.5)",
    )
    p.add_argument(
        "--duration",
        type=float,
        default=None,
        help="quintic duration [s] (default: t-final / 2)",
    )
    p.add_argument(
        "--file",
        type=Path,
        default=None,
        help="CSV/.npz of (t, q): samples for --trajectory file, "
        "waypoints for --trajectory spline",
    )
    p.add_argument(
        "--center",
        default=None,
        help="centre configuration, nq comma-separated values",
    )


def center_and_span(robot):
    """Return the default centre (mid-range) and each velocity's range.

    Joints with finite position limits are centred in their range, the
    others at their neutral value; the span is the range width per velocity
    (inf without limits), used to keep default amplitudes inside it.
    """
    import numpy as np

    from ..limits import position_limited_joints

    center = robot.neutral()
    span = np.full(robot.nv, np.inf)
    model = robot.model
    for name, k, lo, hi in position_limited_joints(robot):
        center[k] = 0.5 * (lo + hi)
        span[model.joints[model.getJointId(name)].idx_v] = hi - lo
    return center, span


def numbers(text, name, error=None, size=None):
    """Return a number or a list of numbers from ``"x"`` or ``"x,y,..."``.

    Raises:
        ``error`` (SettingError by default): If the text is not numbers.
        ShapeError: If ``size`` is given and a list has another length.
    """
    from ..exceptions import SettingError, ShapeError

    error = SettingError if error is None else error
    try:
        values = [float(x) for x in str(text).split(",") if x.strip()]
    except ValueError:
        raise error(
            f"{name} must be a number or a comma-separated list of numbers; "
            f"got {text!r}"
        ) from None
    if not values:
        raise error(f"{name} is empty")
    if not all(math.isfinite(x) for x in values):
        raise error(f"{name} must be finite; got {text!r}")
    if len(values) == 1:
        return values[0]
    if size is not None and len(values) != size:
        raise ShapeError(
            f"{name} has {len(values)} values but the robot has "
            f"{size} joints; give one value or {size}"
        )
    return values


def reference(args, robot, default_center, span):
    """Return the trajectory the options ask for.

    Raises:
        ShapeError: If ``--center`` or a per-joint list has the wrong size.
        TrajectoryError: If a file kind is asked without ``--file``, the
            file is not a trajectory, or its samples' times meet none of
            the run ``[0, --t-final]``
            (:func:`~finite_time_ctrl.trajectories.check_coverage`, which
            also warns when the run leaves them for a while).
    """
    import numpy as np

    from ..exceptions import ShapeError, TrajectoryError
    from ..trajectories import (
        Quintic,
        SampledTrajectory,
        Sinusoid,
        Spline,
        check_coverage,
    )

    center = default_center
    if args.center is not None:
        center = np.atleast_1d(numbers(args.center, "--center", size=robot.nq))
        if center.shape != (robot.nq,):
            raise ShapeError(
                f"--center has {center.size} values but the robot has "
                f"nq={robot.nq}"
            )
    kind = args.trajectory
    if kind in ("file", "spline"):
        if args.file is None:
            raise TrajectoryError(f"--trajectory {kind} needs --file PATH")
        sampled = SampledTrajectory.from_file(robot, args.file)
        check_coverage(sampled, args.t_final, str(args.file))
        if kind == "file":
            return sampled
        return Spline(robot, sampled.times, sampled.sample(sampled.times).q)
    if kind == "quintic":
        duration = (
            args.t_final / 2.0 if args.duration is None else args.duration
        )
        offset = np.minimum(
            numbers(args.offset, "--offset", size=robot.nv), 0.4 * span
        )
        # Start below the centre so the motion stays inside the range.
        start = robot.integrate(center, -0.5 * offset)
        return Quintic(robot, start, offset=offset, duration=duration)
    amplitude = np.minimum(
        numbers(args.amplitude, "--amplitude", size=robot.nv), 0.4 * span
    )
    return Sinusoid(
        robot,
        amplitude,
        numbers(args.frequency, "--frequency", size=robot.nv),
        center=center,
    )
