"""Every fixed-base arm of example-robot-data loads, checks and tracks."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

import finite_time_ctrl as ftc
from finite_time_ctrl.controllers import SampledDampingCompensation
from finite_time_ctrl.robot_names import ERD_ARMS, erd_robots_dir, known_robots
from finite_time_ctrl.trajectories import Sinusoid

ARMS = sorted(ERD_ARMS)


def test_example_robot_data_is_found_through_its_metadata():
    root = erd_robots_dir()
    assert root is not None and root.name == "robots"
    assert (root / ERD_ARMS["panda"]).is_file()


def test_every_listed_arm_is_known_by_name():
    known = known_robots()
    assert set(ARMS) <= set(known)
    assert known["paper_2dof"].source == "bundled"
    assert known["panda"].source.startswith("example-robot-data ")


def test_unknown_name_lists_close_matches():
    with pytest.raises(ftc.RobotNotFoundError, match=r"did you mean ur5"):
        ftc.load_robot("ur_5")
    with pytest.raises(LookupError, match="Known names: .*panda"):
        ftc.load_robot("no_such_robot_at_all")


def test_package_uris_of_a_named_arm_resolve_to_mesh_files():
    robot = ftc.load_robot("panda")
    geom = pin.buildGeomFromUrdf(
        robot.model,
        str(robot.urdf_path),
        pin.VISUAL,
        package_dirs=list(robot.package_dirs),
    )
    files = {g.meshPath for g in geom.geometryObjects}
    assert files and all(
        f.endswith((".dae", ".stl", ".STL", ".obj")) for f in files
    )
    from pathlib import Path

    assert all(Path(f).is_file() for f in files)


@pytest.mark.parametrize("name", ARMS)
def test_dynamics_equal_pinocchio_called_directly(name, rng):
    robot = ftc.load_robot(name)
    model = pin.buildModelFromUrdf(str(robot.urdf_path), mimic=True)
    data = model.createData()
    q = pin.randomConfiguration(model, -np.ones(model.nq), np.ones(model.nq))
    v = rng.normal(size=model.nv)
    M = pin.crba(model, data, q)
    M = np.triu(M) + np.triu(M, 1).T
    # Same calls on the same model: equal to round-off of one evaluation.
    np.testing.assert_allclose(robot.mass_matrix(q), M, rtol=1e-12, atol=1e-14)
    np.testing.assert_allclose(
        robot.coriolis_matrix(q, v),
        pin.computeCoriolisMatrix(model, data, q, v),
        rtol=1e-12,
        atol=1e-12,
    )
    np.testing.assert_allclose(
        robot.gravity(q),
        pin.computeGeneralizedGravity(model, data, q),
        rtol=1e-12,
        atol=1e-12,
    )
    # Independent cross-check: column i of M is rnea(q, 0, e_i) - g(q);
    # rnea sums O(nv) terms of size ~|M|, so round-off is ~1e-13 |M|.
    g = pin.rnea(model, data, q, np.zeros(model.nv), np.zeros(model.nv))
    cols = np.column_stack(
        [
            pin.rnea(model, data, q, np.zeros(model.nv), e) - g
            for e in np.eye(model.nv)
        ]
    )
    np.testing.assert_allclose(cols, M, atol=1e-11 * np.abs(M).max())


def _floor_error(robot, dt):
    """Max |e| over the last 0.1 s of 1 s of FIDC tracking at period dt.

    FIDC is wrapped in SampledDampingCompensation, which is the plain law
    on an arm without damping or friction.
    """
    center = robot.neutral()
    traj = Sinusoid(robot, 0.3, 2.0, center=center)
    q0 = robot.integrate(center, np.full(robot.nv, 0.1))
    fidc = ftc.FIDC(robot, Kp=50.0, Kd=25.0, a1=0.5)
    law = SampledDampingCompensation(fidc)
    rollout = ftc.simulate(robot, law, traj, q0, t_final=1.0, dt=dt)
    assert rollout.success
    return np.abs(rollout.e[-int(round(0.1 / dt)) :]).max()


@pytest.mark.parametrize("name", ["paper_2dof", *ARMS])
def test_fidc_tracks_every_arm_down_to_the_sampling_floor(name):
    """At 1 ms, URDF damping and friction as given.

    xarm7, z1 and talos_arm relax velocities at up to 1.5e4 1/s (damping)
    and 7.5e5 1/s (friction at rest); with the torque compensated for the
    hold, what is left at 1 ms is the sampling floor, as on the arms
    without damping (measured 7e-8 to 1.4e-7 rad on those three).
    """
    robot = ftc.load_robot(name)
    dt = 1e-3
    e_dt, e_half = _floor_error(robot, dt), _floor_error(robot, dt / 2)
    # From a 0.1 rad offset, FIDC settles in finite time (well under the
    # 0.9 s before the window for Kp=50, Kd=25, a1=0.5); what is left is
    # the sampling floor. It must be tiny against the offset ...
    assert e_dt < 1e-4
    # ... and a floor of sampling: halving dt at least halves it (the
    # homogeneous floor scales as a power of dt above 1; a model error, a
    # wrong damping or Coriolis term, would leave a floor independent of
    # dt). Observed ratios are 2.9 (xarm7) to 16.
    assert e_half < 0.5 * e_dt
