"""Studies on a real Dask cluster: `dask scheduler` and `dask worker`.

The same table on a cluster, a lost worker survived, and what a user
who outgrew one machine meets: edited
robot files on warm workers, recipes from the user's own script, workers
without the client's file system, errors that name the worker.
"""

from __future__ import annotations

import os
import signal
import socket
import subprocess
import sys

import pytest

from finite_time_ctrl.exceptions import RobotNotFoundError
from finite_time_ctrl.study import Study, run_study

from ._cluster import DaskCluster
from ._studies import assert_same_table, small_study, urdf_study

distributed = pytest.importorskip("distributed")


@pytest.fixture(scope="module")
def cluster(tmp_path_factory):
    """A scheduler and two one-thread workers, each its own process."""
    cluster = DaskCluster(tmp_path_factory.mktemp("cluster"))
    try:
        cluster.add_worker()
        cluster.add_worker()
        yield cluster
    finally:
        cluster.stop()


@pytest.fixture
def client(cluster):
    with cluster.client(2) as c:
        yield c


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


def test_an_edited_urdf_is_a_new_robot_on_warm_workers(client, tmp_path):
    """Observed: edit a link mass, rerun on the same cluster into a new
    --out: the table reproduced the pre-edit numbers exactly."""
    urdf = tmp_path / "arm.urdf"
    before = urdf_study(urdf, mass=1.0)
    first = run_study(before, client, out=tmp_path / "a")
    after = urdf_study(urdf, mass=3.0)  # the same path, edited
    second = run_study(after, client, out=tmp_path / "b")
    # What a fresh process makes of the edited file: the same URDF at a
    # path no worker has seen.
    fresh = urdf_study(tmp_path / "copy.urdf", mass=3.0)
    assert_same_table(second, run_study(fresh, "in-process"))
    # Tripling link 2's mass moves rms_tau by tens of percent; a stale
    # robot gives exactly the old numbers (identical inputs agree to the
    # last bit): any difference far above 1e-12 tells them apart.
    assert abs(second["rms_tau"] - first["rms_tau"]).max() > 1e-6  # [N m]


def test_a_robot_of_the_users_script_reaches_the_workers(cluster, tmp_path):
    """Observed: every member "not run: PicklingError" for a recipe
    defined in the user's script (the docs allow any picklable
    callable); the local processes failed the same way for a lambda."""
    script = tmp_path / "sweep.py"
    script.write_text(
        "import sys\n"
        "import finite_time_ctrl as ftc\n"
        "from finite_time_ctrl.study import Factor, Study, run_study\n"
        "from finite_time_ctrl.study.executors import ProcessExecutor\n"
        "def my_arm():\n"
        "    return ftc.load_robot('paper_2dof')\n"
        "def study(robot):\n"
        "    return Study(robot=robot, controllers={'idc': {'Kp': 50.0, "
        "'Kd': 25.0}}, factors=(Factor('gain.Kp', values=(40.0, 60.0)),),"
        " trajectory={'kind': 'paper'}, t_final=0.05)\n"
        "if __name__ == '__main__':\n"
        "    for robot, where in ((my_arm, sys.argv[1]),\n"
        "                         (lambda: my_arm(), ProcessExecutor(2))):\n"
        "        table = run_study(study(robot), where)\n"
        "        print(sorted(set(table['status'])), "
        "sorted(set(table['message'])))\n"
    )
    done = subprocess.run(
        [sys.executable, str(script), cluster.address],
        capture_output=True,
        text=True,
        cwd=tmp_path,
        timeout=600,
        check=False,
    )
    assert done.returncode == 0, done.stderr
    lines = done.stdout.strip().splitlines()
    assert len(lines) == 2
    for line in lines:
        assert line.startswith("[0]"), line  # every member reached t_final


def test_workers_without_the_clients_files_get_its_urdf(
    client, tmp_path, monkeypatch
):
    """Observed: "URDF file not found: ..." from workers that cannot see
    the client's file system. The client reads the URDF (and its meshes)
    and the file is then removed: only the shipped bytes remain."""
    from finite_time_ctrl.study import _run

    urdf = tmp_path / "mesh_arm" / "arm.urdf"
    study = urdf_study(urdf, mass=2.0, mesh=True)
    expected = run_study(study, "in-process")
    real = _run.robot_source

    def read_then_remove(recipe, **kwargs):
        source = real(recipe, **kwargs)
        assert kwargs["with_files"] and len(source.files) == 2  # + a mesh
        for path in source.paths:
            os.unlink(path)  # gone for every process but the client's bytes
        return source

    monkeypatch.setattr(_run, "robot_source", read_then_remove)
    table = run_study(study, client)
    assert (table["status"] == 0).all(), table["message"].iloc[0]
    assert_same_table(table, expected)


def _refuse_on_a_worker(client_pid):
    if os.getpid() != client_pid:
        raise RobotNotFoundError("no arm on this machine")
    raise AssertionError("the client never builds the robot")


def test_a_worker_that_cannot_build_the_robot_names_itself(client):
    import functools

    import cloudpickle

    # The recipe travels by value, as one defined in a user's script does.
    cloudpickle.register_pickle_by_value(sys.modules[__name__])

    study = Study(
        robot=functools.partial(_refuse_on_a_worker, os.getpid()),
        controllers={"idc": {"Kp": 50.0, "Kd": 25.0}},
        trajectory={"kind": "paper"},
        t_final=0.01,
    )
    try:
        with pytest.raises(RobotNotFoundError) as info:
            run_study(study, client)
    finally:
        cloudpickle.unregister_pickle_by_value(sys.modules[__name__])
    message = str(info.value)
    assert "no arm on this machine" in message
    assert "worker PID" in message and socket.gethostname() in message
