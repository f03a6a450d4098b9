"""A study on a Dask cluster: the same table, and a lost worker survived."""

from __future__ import annotations

import os
import signal

import pytest

from finite_time_ctrl.study import run_study

from ._studies import assert_same_table, small_study

distributed = pytest.importorskip("distributed")


@pytest.fixture(scope="module")
def client():
    """Two one-thread worker processes on 127.0.0.1, as issue 13 asks.

    ``dashboard_address=None`` still starts the scheduler's HTTP server on
    its default port 8787 (distributed's ``start_http_server``), and a
    test sharing the machine with anything on 8787 then failed on Dask's
    "port in use" warning: a port the system picks is never taken.
    """
    cluster = distributed.LocalCluster(
        n_workers=2,
        threads_per_worker=1,
        host="127.0.0.1",
        processes=True,
        dashboard_address="127.0.0.1:0",
    )
    with distributed.Client(cluster) as c:
        yield c
    cluster.close()


def test_dask_gives_the_in_process_table(client):
    study = small_study()
    here = run_study(study, "in-process", chunk_size=3)
    there = run_study(study, client, chunk_size=3)
    assert_same_table(here, there)
    # The client is the caller's: run_study leaves it open.
    assert client.status == "running"
    # By address (ftc study --scheduler): a client of its own, closed after.
    by_address = run_study(study, client.scheduler.address, chunk_size=3)
    assert_same_table(here, by_address)


def test_a_worker_killed_mid_study_loses_nothing(client):
    """SIGKILL a worker after the first chunk; Dask reruns its chunk."""
    study = small_study(t_final=0.5)
    here = run_study(study, "in-process", chunk_size=2)
    killed = []

    def kill_one_worker(done, total):
        if killed:
            return
        pids = client.run(os.getpid)
        busy = [a for a, keys in client.processing().items() if keys]
        assert busy, "no chunk left running: the study is too short"
        victim = pids[sorted(busy)[0]]
        os.kill(victim, signal.SIGKILL)  # mid-chunk: no chance to clean up
        killed.append(victim)

    there = run_study(study, client, chunk_size=2, progress=kill_one_worker)
    assert killed
    assert (there.groupby("member")["status"].first() == 0).all()
    assert_same_table(here, there)


def test_the_cluster_holds_no_fixed_port(client):
    """Issue 22: the scheduler's HTTP server listened on 8787."""
    scheduler = client.cluster.scheduler
    ports = [
        s.getsockname()[1] for s in scheduler.http_server._sockets.values()
    ]
    assert ports and 8787 not in ports
