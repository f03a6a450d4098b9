"""A meshcat server inside this process, listening on localhost only.

meshcat's own ``Visualizer()`` starts ``meshcat-server`` as a child
process in a new session, bound to every interface for HTTP, and relies on
``atexit`` to kill it: a ``SIGTERM`` or a crash leaves the child running
with its ports held. This server is a thread of the calling process
instead: tornado serves meshcat's browser client and its websocket on
``127.0.0.1``, and Python calls reach it directly (no ZeroMQ socket, no
second port). When the process ends, for whatever reason, the server and
its port go with it: there is nothing to orphan.

Listening on 127.0.0.1 is not enough against DNS rebinding: a page from
``evil.example`` whose name is then re-pointed at 127.0.0.1 reaches the
server with ``Host: evil.example:PORT`` (and a matching ``Origin``) and
would receive the whole scene. Every request must carry the server's own
``Host`` (``127.0.0.1:PORT`` or ``localhost:PORT``), and a websocket
opened by a page (one that sends ``Origin``) must come from such a page;
anything else is answered 403. A browser's request for ``/favicon.ico``
gets an empty answer, and tornado's access log is not printed.
"""

from __future__ import annotations

import asyncio
import atexit
import errno
import socket
import threading
from pathlib import Path

import meshcat
import tornado.httpserver
import tornado.ioloop
import tornado.web
import tornado.websocket

from ..exceptions import SettingError, ViewerError
from ._tree import SceneState

_CLIENT_DIR = Path(meshcat.__file__).parent / "viewer" / "dist"
#: The port tried first, as meshcat does.
DEFAULT_PORT = 7000
#: How many successive ports are tried when one is in use.
PORT_TRIES = 100
HOST = "127.0.0.1"


def bind_localhost(port: int, tries: int = PORT_TRIES):
    """Bind a listening socket on 127.0.0.1, from ``port`` upwards.

    Args:
        port: First port tried; 0 lets the system choose a free one.
        tries: Ports tried, ``port`` to ``port + tries - 1``.

    Returns:
        ``(sockets, port)``: the bound sockets and the port they hold.

    Raises:
        ViewerError: If every port tried is in use.
        SettingError: If ``port`` is not in [0, 65535] or ``tries`` < 1.
    """
    if not (isinstance(port, int) and 0 <= port <= 65535):
        raise SettingError(
            f"port must be an integer in [0, 65535]; got {port!r}"
        )
    if tries < 1:
        raise SettingError(f"tries must be >= 1; got {tries!r}")
    last = min(65535, port + tries - 1) if port else 0
    for p in range(port, last + 1):
        sock = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
        try:
            # Lets a restarted viewer reuse a port whose last connections
            # are in TIME_WAIT; Linux still refuses a port someone listens
            # on.
            sock.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
            sock.bind((HOST, p))
            sock.listen(128)
            sock.setblocking(False)
        except OSError as err:
            sock.close()
            if err.errno in (errno.EADDRINUSE, errno.EACCES):
                continue
            raise ViewerError(f"cannot listen on {HOST}:{p}: {err}") from err
        return [sock], sock.getsockname()[1]
    raise ViewerError(
        f"ports {port} to {last} on {HOST} are all in use; pass another "
        "port (port=0 picks any free one)"
    )


def own_hosts(port: int) -> frozenset:
    """Return the ``Host`` values that name this server at ``port``."""
    return frozenset({f"{HOST}:{port}", f"localhost:{port}"})


class _OwnHostOnly:
    """Answer 403 to a request whose ``Host`` is not the server's own."""

    def prepare(self):
        if self.request.host not in own_hosts(self.application.port):
            raise tornado.web.HTTPError(403)


class _NoCache(_OwnHostOnly, tornado.web.StaticFileHandler):
    def set_extra_headers(self, path):
        self.set_header("Cache-Control", "no-store")


class _NoIcon(_OwnHostOnly, tornado.web.RequestHandler):
    def get(self):
        self.set_status(204)  # no favicon, and no 404 to report


class _Socket(_OwnHostOnly, tornado.websocket.WebSocketHandler):
    def initialize(self, server):
        self.server = server

    def check_origin(self, origin):
        """Accept a page of this server only.

        Tornado's own check compares the Origin with the Host, which a
        rebinding page controls.
        """
        scheme, _, host = origin.partition("://")
        return scheme == "http" and host in own_hosts(self.application.port)

    def open(self):
        self.server._opened(self)

    def on_message(self, message):
        pass  # image captures are not supported

    def on_close(self):
        self.server._closed(self)


def _no_access_log(handler) -> None:
    """Print nothing per request (tornado logs 4xx answers as warnings)."""


class MeshcatServer:
    """Serve meshcat's client on localhost and push a scene to it.

    Use it as a context manager, or call :meth:`close`; it is also closed
    at interpreter exit. ``visualizer()`` gives a ``meshcat.Visualizer``
    that draws into this server, for Pinocchio's ``MeshcatVisualizer``.

    Attributes:
        port: The port actually listened on.
        url: The page to open, ``http://127.0.0.1:<port>/static/``.
    """

    def __init__(self, port: int = DEFAULT_PORT, *, tries: int = PORT_TRIES):
        """Start serving.

        Args:
            port: First port tried; if it is in use the next ones are, up
                to ``tries`` in all. 0 lets the system choose.
            tries: How many ports to try.

        Raises:
            ViewerError: If no port could be bound.
        """
        sockets, self.port = bind_localhost(port, tries)
        self.url = f"http://{HOST}:{self.port}/static/"
        self.state = SceneState()
        self._lock = threading.Lock()
        self._clients: set = set()
        self._connected = threading.Event()
        self._closed_flag = False
        started = threading.Event()
        self._thread = threading.Thread(
            target=self._run,
            args=(sockets, started),
            name=f"meshcat-server-{self.port}",
            daemon=True,
        )
        self._thread.start()
        started.wait()
        atexit.register(self.close)

    # -- the server thread ------------------------------------------------
    def _run(self, sockets, started):
        asyncio.set_event_loop(asyncio.new_event_loop())
        self._loop = tornado.ioloop.IOLoop.current()
        app = tornado.web.Application(
            [
                (
                    r"/static/(.*)",
                    _NoCache,
                    {
                        "path": str(_CLIENT_DIR),
                        "default_filename": "index.html",
                    },
                ),
                (r"/favicon.ico", _NoIcon),
                (r"/", _Socket, {"server": self}),
            ],
            log_function=_no_access_log,
        )
        app.port = self.port
        self._http = tornado.httpserver.HTTPServer(app)
        self._http.add_sockets(sockets)
        started.set()
        try:
            self._loop.start()
        finally:
            self._http.stop()
            for ws in list(self._clients):
                ws.close()
            self._loop.close(all_fds=True)

    def _opened(self, ws):
        self._clients.add(ws)
        with self._lock:
            commands = self.state.commands()
        for data in commands:
            ws.write_message(data, binary=True)
        self._connected.set()

    def _closed(self, ws):
        self._clients.discard(ws)

    def _broadcast(self, data):
        for ws in list(self._clients):
            try:
                ws.write_message(data, binary=True)
            except tornado.websocket.WebSocketClosedError:
                self._clients.discard(ws)

    # -- the calling thread -----------------------------------------------
    def send(self, command) -> None:
        """Apply a meshcat command and push it to every open page.

        This is the ``window`` protocol of ``meshcat.Visualizer``.

        Raises:
            ViewerError: If the server is closed.
        """
        if self._closed_flag:
            raise ViewerError(
                f"the meshcat server on port {self.port} is closed; start "
                "a new MeshcatServer"
            )
        with self._lock:
            data = self.state.record(command)
        self._loop.add_callback(self._broadcast, data)

    def visualizer(self) -> meshcat.Visualizer:
        """Return a ``meshcat.Visualizer`` drawing into this server."""
        return meshcat.Visualizer(window=self)

    @property
    def web_url(self) -> str:
        """The page URL (the name meshcat's windows use)."""
        return self.url

    @property
    def closed(self) -> bool:
        """Whether :meth:`close` has been called."""
        return self._closed_flag

    @property
    def n_clients(self) -> int:
        """Pages connected now."""
        return len(self._clients)

    def wait_for_browser(self, timeout: float | None = None) -> bool:
        """Block until a page has connected; return whether one did.

        Args:
            timeout: Seconds to wait; ``None`` waits for ever.
        """
        if timeout is not None:
            return self._connected.wait(timeout)
        # Short waits, so that Ctrl-C is handled promptly.
        while not self._connected.wait(0.2):
            pass
        return True

    def close(self) -> None:
        """Stop serving and release the port; safe to call twice."""
        if self._closed_flag:
            return
        self._closed_flag = True
        atexit.unregister(self.close)
        self._loop.add_callback(self._loop.stop)
        self._thread.join(timeout=5.0)

    def __enter__(self) -> MeshcatServer:
        """Return the running server."""
        return self

    def __exit__(self, *exc) -> None:
        """Close the server."""
        self.close()

    def __repr__(self) -> str:
        """Show the URL and state."""
        state = "closed" if self._closed_flag else "serving"
        return f"MeshcatServer(url={self.url!r}, {state})"
