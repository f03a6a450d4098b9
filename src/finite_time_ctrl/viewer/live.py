"""Live viewing: show a robot, stream rollouts to a browser in real time."""

from __future__ import annotations

import time

from ..exceptions import SettingError
from ..robot import Robot
from ..rollout import Rollout
from . import _layout
from .server import DEFAULT_PORT, MeshcatServer

_DEFAULT_SERVER: MeshcatServer | None = None


def default_server(port: int = DEFAULT_PORT) -> MeshcatServer:
    """Return the server :func:`play` and :func:`show` use by default.

    Started on first use (on ``port``, or the next free one) and closed
    when the interpreter exits.
    """
    global _DEFAULT_SERVER
    if _DEFAULT_SERVER is None or _DEFAULT_SERVER.closed:
        _DEFAULT_SERVER = MeshcatServer(port)
    return _DEFAULT_SERVER


def pace(
    n_frames: int,
    fps: float,
    show,
    *,
    clock=time.perf_counter,
    sleep=time.sleep,
) -> list[int]:
    """Call ``show(k)`` for frames ``0 .. n_frames - 1`` at ``fps``.

    Frame ``k`` is due at ``k / fps`` seconds after the start. When drawing
    falls behind, the frames already overdue are skipped rather than
    shown late, so the motion keeps to the clock; the last frame is always
    shown.

    Args:
        n_frames: Number of frames.
        fps: Frames per second, > 0.
        show: Called with each frame index shown.
        clock: Monotonic clock in seconds.
        sleep: Sleeps for a number of seconds.

    Returns:
        The frame indices shown, increasing.
    """
    shown = []
    start = clock()
    k = 0
    while k < n_frames:
        due = int((clock() - start) * fps)
        if due > k:
            k = min(due, n_frames - 1)
        show(k)
        shown.append(k)
        k += 1
        wait = start + k / fps - clock()
        if wait > 0 and k < n_frames:
            sleep(wait)
    return shown


def show(
    robot: Robot,
    q=None,
    *,
    server: MeshcatServer | None = None,
    label: str = "robot",
):
    """Draw ``robot`` at ``q`` in a live meshcat page and return the viewer.

    Args:
        robot: The robot (built from a URDF, for its geometry).
        q: Configuration, shape (nq,); the neutral one if omitted.
        server: Where to draw; :func:`default_server` if omitted.
        label: Scene path of the robot.

    Returns:
        Pinocchio's ``MeshcatVisualizer`` of the robot; its ``viewer``
        attribute is the ``meshcat.Visualizer``.

    Raises:
        ModelError: If the robot has no drawable geometry.
        ShapeError: If ``q`` does not have shape (nq,).
    """
    from . import _scene

    server = server or default_server()
    q = robot.neutral() if q is None else robot.configuration_vector(q)
    actor = _scene.add_actor(server.visualizer(), robot, label, ghost=False)
    actor.display(q)
    return actor.viz


def play(
    robot: Robot,
    rollouts,
    *,
    server: MeshcatServer | None = None,
    speed: float = 1.0,
    fps: float = 30.0,
    ghost: bool = True,
    traces: bool = True,
    ee_frame: str | None = None,
    wait_for_browser: float | None = 0.0,
    repeat: int = 1,
):
    """Stream rollouts of ``robot`` to a live meshcat page.

    The page (``server.url``) shows the robot, a translucent ghost at the
    desired configuration and the end-effector paths; several rollouts
    play side by side. Frames are drawn ``fps`` times per second, each
    showing the sample nearest to its time, so a 1 kHz rollout is never
    drawn one control step at a time; playback keeps to the wall clock,
    ``speed`` simulation seconds per second.

    Args:
        robot: The robot the rollouts were simulated on.
        rollouts: A :class:`Rollout`, ``{label: Rollout}`` or a sequence.
        server: Where to draw; :func:`default_server` if omitted.
        speed: Simulation seconds per wall-clock second, > 0.
        fps: Frames drawn per second, > 0 (30 to 60 is smooth).
        ghost: Draw the ghost at ``q_d``.
        traces: Draw the end-effector paths, desired and actual.
        ee_frame: Frame whose path is traced.
        wait_for_browser: Seconds to wait for a page to connect before
            playing (``None``: for ever; 0: do not wait).
        repeat: How many times to play.

    Returns:
        The layout: ``actors`` (each with Pinocchio's visualizers),
        ``frames`` and the camera.

    Raises:
        ShapeError: If a rollout does not match the robot.
        ModelError: If the robot cannot be drawn.
        SettingError: If ``speed``, ``fps`` or ``repeat`` is invalid.
    """
    if not (isinstance(repeat, int) and repeat >= 0):
        raise SettingError(f"repeat must be an integer >= 0; got {repeat!r}")
    if isinstance(rollouts, Rollout):
        rollouts = {rollouts.controller_name or "rollout": rollouts}
    server = server or default_server()
    vis = server.visualizer()
    layout = _layout.build(
        vis,
        robot,
        rollouts,
        fps=fps,
        speed=speed,
        ghost=ghost,
        traces=traces,
        ee_frame=ee_frame,
    )
    if wait_for_browser != 0:
        server.wait_for_browser(wait_for_browser)
    for _ in range(repeat):
        pace(layout.n_frames, fps, layout.show_frame)
    return layout


def serve(
    robot: Robot,
    rollouts,
    *,
    port: int = DEFAULT_PORT,
    speed: float = 1.0,
    fps: float = 30.0,
    ghost: bool = True,
    traces: bool = True,
    ee_frame: str | None = None,
    once: bool = False,
    wait: bool = True,
    echo=print,
) -> None:
    """Serve a live replay until interrupted: the ``ftc view`` loop.

    Starts a :class:`MeshcatServer` on ``port`` (or the next free port),
    prints the URL that serves, waits for a page to connect (unless
    ``wait`` is False), plays the rollouts and replays them until Ctrl-C
    (or, under ``ftc``, SIGTERM, which the command line raises as an
    interrupt too), after which the server is closed and its port
    released.

    Args:
        robot: The robot the rollouts were simulated on.
        rollouts: A :class:`Rollout`, ``{label: Rollout}`` or a sequence.
        port: First port tried; 0 picks any free one.
        speed: Simulation seconds per wall-clock second.
        fps: Frames drawn per second.
        ghost: Draw the ghost at ``q_d``.
        traces: Draw the end-effector paths.
        ee_frame: Frame whose path is traced.
        once: Play once and return instead of looping.
        wait: Wait for a page before playing.
        echo: Called with the lines to show the user.

    Raises:
        KeyboardInterrupt: On Ctrl-C, after cleaning up.
        ViewerError: If no port could be bound.
    """
    with MeshcatServer(port) as server:
        if port and server.port != port:
            echo(f"port {port} is in use; serving on {server.port}")
        echo(f"Open {server.url} in a browser (Ctrl-C to stop)")
        layout = play(
            robot,
            rollouts,
            server=server,
            speed=speed,
            fps=fps,
            ghost=ghost,
            traces=traces,
            ee_frame=ee_frame,
            wait_for_browser=None if wait else 0,
        )
        while not once:
            time.sleep(1.0)  # hold the last pose a moment, then replay
            pace(layout.n_frames, fps, layout.show_frame)
