"""MeshcatServer: localhost only, a port in use handled, nothing left held."""

from __future__ import annotations

import asyncio
import socket
import threading
import urllib.request
from pathlib import Path

import numpy as np
import pytest
import tornado.websocket
import umsgpack

from finite_time_ctrl import ViewerError
from finite_time_ctrl.viewer import MeshcatServer
from finite_time_ctrl.viewer.server import bind_localhost


def _port_is_free(port):
    with socket.socket() as s:
        try:
            s.bind(("127.0.0.1", port))
        except OSError:
            return False
        return True


def _listening_addresses(port):
    """Local addresses listening on ``port``, from /proc/net/tcp{,6}."""
    found = []
    for table in ("/proc/net/tcp", "/proc/net/tcp6"):
        try:
            lines = Path(table).read_text().splitlines()[1:]
        except FileNotFoundError:
            continue
        for line in lines:
            local, state = line.split()[1], line.split()[3]
            addr, hexport = local.split(":")
            if state == "0A" and int(hexport, 16) == port:  # 0A: LISTEN
                found.append(addr)
    return found


def test_serves_meshcat_on_localhost_only():
    with MeshcatServer(0) as server:
        assert server.url == f"http://127.0.0.1:{server.port}/static/"
        # 0100007F is 127.0.0.1 in /proc's little-endian hex.
        assert _listening_addresses(server.port) == ["0100007F"]
        with urllib.request.urlopen(server.url, timeout=10) as resp:
            page = resp.read().decode()
        assert resp.status == 200 and "MeshCat.Viewer" in page


def test_port_in_use_moves_to_the_next_free_one():
    with socket.socket() as blocker:
        blocker.bind(("127.0.0.1", 0))
        blocker.listen()
        taken = blocker.getsockname()[1]
        with MeshcatServer(taken) as server:
            assert server.port != taken
            # The URL given is the one that answers.
            with urllib.request.urlopen(server.url, timeout=10) as resp:
                assert resp.status == 200


def test_every_port_in_use_is_a_viewer_error():
    with socket.socket() as blocker:
        blocker.bind(("127.0.0.1", 0))
        blocker.listen()
        taken = blocker.getsockname()[1]
        with pytest.raises(
            ViewerError,
            match=rf"ports {taken} to {taken} "
            r"on 127.0.0.1 are all in use",
        ):
            bind_localhost(taken, tries=1)
    assert issubclass(ViewerError, OSError)


@pytest.mark.parametrize("port", [-1, 70000, 1.5])
def test_port_must_be_valid(port):
    with pytest.raises(
        ValueError,
        match=r"port must be an integer in "
        r"\[0, 65535\]",
    ):
        MeshcatServer(port)


def test_close_releases_the_port_and_refuses_more_commands():
    server = MeshcatServer(0)
    port = server.port
    assert not _port_is_free(port)
    server.close()
    server.close()  # twice is fine
    assert _port_is_free(port)
    assert not server._thread.is_alive()
    with pytest.raises(ViewerError, match="is closed"):
        server.visualizer()["a"].set_transform(np.eye(4))


def test_a_page_that_connects_late_gets_the_current_scene():
    async def first_messages(url, n):
        ws = await tornado.websocket.websocket_connect(url)
        msgs = [await ws.read_message() for _ in range(n)]
        ws.close()
        return msgs

    with MeshcatServer(0) as server:
        vis = server.visualizer()
        for x in (1.0, 2.0):
            T = np.eye(4)
            T[0, 3] = x
            vis["robot"].set_transform(T)
        assert not server.wait_for_browser(0.01)
        # In a thread of its own: Playwright's sync API may hold an event
        # loop in this one.
        msgs = []
        reader = threading.Thread(
            target=lambda: msgs.extend(
                asyncio.run(
                    first_messages(f"ws://127.0.0.1:{server.port}/", 1)
                )
            )
        )
        reader.start()
        reader.join(timeout=20)
        cmd = umsgpack.unpackb(msgs[0])
        assert cmd["type"] == "set_transform" and cmd["matrix"][12] == 2.0
        assert server.wait_for_browser(5.0)


def _request(port, path, headers):
    """Send a GET with exactly these headers; return the status code."""
    lines = [
        f"GET {path} HTTP/1.1",
        *(f"{k}: {v}" for k, v in headers.items()),
    ]
    with socket.create_connection(("127.0.0.1", port), timeout=10) as s:
        s.sendall(("\r\n".join(lines) + "\r\n\r\n").encode())
        reply = s.recv(4096).decode(errors="replace")
    return int(reply.split()[1])


_UPGRADE = {
    "Upgrade": "websocket",
    "Connection": "Upgrade",
    "Sec-WebSocket-Key": "dGhlIHNhbXBsZSBub25jZQ==",
    "Sec-WebSocket-Version": "13",
}


def test_a_foreign_host_or_origin_is_refused():
    """Observed: DNS rebinding got 101 and the whole scene.

    A page of evil.example whose name now points at 127.0.0.1 sends its
    own name as Host and as Origin.
    """
    with MeshcatServer(0) as server:
        p = server.port
        own = f"127.0.0.1:{p}"
        evil = f"evil.example:{p}"
        assert (
            _request(
                p, "/", {"Host": evil, "Origin": f"http://{evil}", **_UPGRADE}
            )
            == 403
        )
        assert (
            _request(
                p, "/", {"Host": own, "Origin": f"http://{evil}", **_UPGRADE}
            )
            == 403
        )
        assert _request(p, "/static/", {"Host": evil}) == 403
        # The server's own pages still work, under either name.
        assert (
            _request(
                p, "/", {"Host": own, "Origin": f"http://{own}", **_UPGRADE}
            )
            == 101
        )
        assert _request(p, "/", {"Host": f"localhost:{p}", **_UPGRADE}) == 101
        assert _request(p, "/static/", {"Host": own}) == 200


def test_the_favicon_is_answered_and_nothing_is_logged(caplog):
    """Observed: every page load printed tornado's favicon 404."""
    with caplog.at_level("DEBUG", logger="tornado.access"):
        with MeshcatServer(0) as server:
            own = f"127.0.0.1:{server.port}"
            assert _request(server.port, "/favicon.ico", {"Host": own}) == 204
            assert _request(server.port, "/nothing", {"Host": own}) == 404
    assert [r for r in caplog.records if r.name == "tornado.access"] == []
