"""Drake peers of the engine's Panda rollout (``pip install drake``, optional).

* :class:`DrakePython`: the library's rollout on Drake, loop in Python. A
  continuous ``MultibodyPlant`` (``time_step=0``) built from the same
  Panda URDF text as the MuJoCo peer (meshes stripped, fingers fixed at
  zero, as ``_models`` locks them), FIDC's ``a_cmd`` in NumPy, the torque
  by ``CalcInverseDynamics`` with the plant's force elements (gravity and
  the URDF's joint damping, so ``M a + C v + g + D v``, the library's
  ``rnea + D v``) held over one classical RK4 step of 1 ms on
  ``EvalTimeDerivatives`` (Drake's forward dynamics). Same reference,
  gains and initial state as ``simulate``; :func:`agreement` checks the
  final state against the library's own rollout.
* :class:`DrakeDiagram`: an all-C++ Drake diagram, what Drake costs
  without Python in the loop. A discrete ``MultibodyPlant``
  (``time_step=1e-3``) under Drake's ``InverseDynamicsController`` (a
  computed-torque PD: IDC with the same Kp, Kd, since FIDC is not in
  Drake), fed the same reference by a ``TrajectorySource`` (first-order
  hold of the reference's samples at the control instants), run by
  ``Simulator.AdvanceTo`` for 5 s. Not the same rollout: another law and
  Drake's discrete (implicit) step instead of RK4. :func:`diagram_check`
  compares it with the library's IDC rollout, as a sanity figure only.
"""

from __future__ import annotations

import functools
import re

import _models
import bench_peers
import numpy as np

T_FINAL = 5.0  # [s]
DT = 1e-3  # [s]
N_STEPS = round(T_FINAL / DT)
#: The drake_python and library rollouts are the same arithmetic on the
#: same rigid-body model up to the order of floating-point operations
#: (Drake's RNEA and ABA against Pinocchio's), which differ by some 1e-14
#: in acceleration at one state. :func:`agreement` measures that figure
#: ``delta`` along the library's rollout, runs drake_python again with
#: random velocity kicks of ``h * delta`` per step (the roundoff of one
#: model against the other, as the closed loop sees it; FIDC's fractional
#: powers are not Lipschitz at zero error, so it can amplify it), and
#: allows ``_SLACK`` times the largest final spread so caused.
_SLACK = 10.0
_SEEDS = (1, 2)


def why_unavailable() -> str | None:
    """Why the Drake cases cannot run here, or None if they can."""
    try:
        import pydrake  # noqa: F401
    except ImportError as exc:
        return f"pydrake is not importable ({exc}); pip install drake"
    return None


def _panda_urdf() -> str:
    """The MuJoCo peer's Panda URDF text, minus what Drake does not parse.

    Drake ignores ``<safety_controller>`` with a warning per joint; the
    soft limits it holds play no part in either dynamics.
    """
    text = bench_peers._panda_urdf()
    return re.sub(r"<safety_controller[^>]*/>", "", text)


def _plant(time_step: float, actuated: bool = False):
    """A finalized Drake Panda on a fixed base, joint order checked."""
    from pydrake.multibody.parsing import Parser
    from pydrake.multibody.plant import MultibodyPlant

    case = _models.load("panda")
    plant = MultibodyPlant(time_step)
    Parser(plant).AddModelsFromString(_panda_urdf(), "urdf")
    plant.WeldFrames(plant.world_frame(), plant.GetFrameByName("panda_link0"))
    model = case.robot.model
    names = [model.names[i] for i in range(1, model.njoints)]
    if actuated:  # InverseDynamicsController wants a fully actuated model
        for name in names:
            plant.AddJointActuator(name, plant.GetJointByName(name))
    plant.Finalize()
    assert plant.num_velocities() == case.robot.nv, plant.num_velocities()
    # Drake orders the chain's coordinates as Pinocchio does; check it.
    starts = [plant.GetJointByName(n).position_start() for n in names]
    assert starts == list(range(len(names))), (names, starts)
    return plant


def _reference():
    case = _models.load("panda")
    return case.trajectory.sample(np.arange(N_STEPS + 1) * DT)


class DrakePython:
    """The library's FIDC rollout on Drake's continuous plant, Python loop."""

    params = (["panda"],)
    param_names = ("robot",)
    per = N_STEPS

    def setup(self, robot):
        reason = why_unavailable()
        if reason is not None:
            raise NotImplementedError(reason)  # asv: skip the case
        from pydrake.multibody.tree import MultibodyForces

        self.plant = plant = _plant(0.0)
        self.context = plant.CreateDefaultContext()
        self.forces = MultibodyForces(plant)
        self.tau_port = plant.get_applied_generalized_force_input_port()
        case = _models.load(robot)
        self.nv = case.robot.nv
        self.x0 = np.concatenate([case.q0, np.zeros(self.nv)])
        self.ref = _reference()
        ctrl = _models.paper_gains(case.robot)["FIDC"]
        self.Kp, self.Kd, self.a1, self.a2 = ctrl.Kp, ctrl.Kd, ctrl.a1, ctrl.a2

    def time_drake_python(self, robot):
        self.run()

    def run(self, kicks=None):
        """Return the states [q, v] at every control instant, (N+1, 2 nv).

        ``kicks`` (N, 2 nv), if given, is added to the state after each step.
        """
        plant, ctx, forces = self.plant, self.context, self.forces
        n = self.nv
        Kp, Kd, a1, a2 = self.Kp, self.Kd, self.a1, self.a2
        rq, rv, ra = self.ref
        copysign, fabs = np.copysign, np.fabs
        set_x = plant.SetPositionsAndVelocities
        derivs = plant.EvalTimeDerivatives
        inverse = plant.CalcInverseDynamics
        elements = plant.CalcForceElementsContribution
        tau_in = self.tau_port.FixValue(ctx, np.zeros(n))
        h = DT
        hh, h6 = 0.5 * h, h / 6.0

        def f(x):
            set_x(ctx, x)
            return derivs(ctx).CopyToVector()

        X = np.empty((N_STEPS + 1, 2 * n))
        x = self.x0.copy()
        for k in range(N_STEPS + 1):
            X[k] = x
            if k == N_STEPS:
                break
            e = x[:n] - rq[k]
            de = x[n:] - rv[k]
            a_cmd = (
                ra[k]
                - copysign(Kp * fabs(e) ** a1, e)
                - copysign(Kd * fabs(de) ** a2, de)
            )
            set_x(ctx, x)
            elements(ctx, forces)  # gravity and joint damping at (q, v)
            tau_in.GetMutableData().get_mutable_value().SetFromVector(
                inverse(ctx, a_cmd, forces)
            )
            # Classical RK4 on x = (q, v), qdot = v: the library's stages.
            k1 = f(x)
            k2 = f(x + hh * k1)
            k3 = f(x + hh * k2)
            k4 = f(x + h * k3)
            x = x + h6 * (k1 + 2.0 * (k2 + k3) + k4)
            if kicks is not None:
                x += kicks[k]
        return X


def _library_rollout(law: str):
    import finite_time_ctrl as ftc

    case = _models.load("panda")
    ctrl = _models.paper_gains(case.robot)[law]
    return ftc.simulate(
        case.robot,
        ctrl,
        case.trajectory,
        case.q0,
        t_final=T_FINAL,
        dt=DT,
        engine="cpp",
    )


def _final(ro) -> np.ndarray:
    return np.concatenate([ro.q[-1], ro.v[-1]])


def _model_delta(peer: DrakePython, ro) -> float:
    """Largest |Drake's forward dynamics of Pinocchio's inverse - a|.

    At every 50th state of the library's rollout ``ro``, for a random
    acceleration a: the two models' disagreement in one state [rad/s^2].
    """
    import pinocchio as pin

    robot = _models.load("panda").robot
    model, data = robot.model, robot.model.createData()
    plant, ctx = peer.plant, peer.context
    tau_in = peer.tau_port.FixValue(ctx, np.zeros(peer.nv))
    rng = np.random.default_rng(0)
    delta = 0.0
    for q, v in zip(ro.q[::50], ro.v[::50]):
        a = rng.standard_normal(peer.nv)
        tau = pin.rnea(model, data, q, v, a) + robot.damping * v
        tau_in.GetMutableData().get_mutable_value().SetFromVector(tau)
        plant.SetPositionsAndVelocities(ctx, np.concatenate([q, v]))
        xdot = plant.EvalTimeDerivatives(ctx).CopyToVector()
        delta = max(delta, float(np.max(np.abs(xdot[peer.nv :] - a))))
    return delta


@functools.lru_cache(maxsize=None)
def agreement() -> tuple[float, float, float]:
    """drake_python's final state against the library's, and the bound.

    Returns:
        The largest difference of the final (q, v) between
        :class:`DrakePython` and ``simulate`` on the engine [rad, rad/s];
        the tolerance, ``_SLACK`` times the largest final spread of
        drake_python under per-step kicks of the models' one-state
        disagreement; and that disagreement [rad/s^2].
    """
    peer = DrakePython()
    peer.setup("panda")
    ro = _library_rollout("FIDC")
    drake = peer.run()[-1]
    diff = float(np.max(np.abs(drake - _final(ro))))
    delta = _model_delta(peer, ro)
    n = peer.nv
    spread = 0.0
    for seed in _SEEDS:
        kicks = np.zeros((N_STEPS, 2 * n))
        rng = np.random.default_rng(seed)
        kicks[:, n:] = DT * delta * rng.standard_normal((N_STEPS, n))
        final = peer.run(kicks)[-1]
        spread = max(spread, float(np.max(np.abs(final - drake))))
    return diff, _SLACK * max(spread, DT * delta), delta


class DrakeDiagram:
    """Drake's IDC on a discrete plant, all in C++ under the Simulator."""

    params = (["panda"],)
    param_names = ("robot",)
    per = N_STEPS

    def setup(self, robot):
        reason = why_unavailable()
        if reason is not None:
            raise NotImplementedError(reason)  # asv: skip the case
        from pydrake.systems.analysis import Simulator
        from pydrake.systems.controllers import InverseDynamicsController
        from pydrake.systems.framework import DiagramBuilder
        from pydrake.systems.primitives import Demultiplexer, TrajectorySource
        from pydrake.trajectories import PiecewisePolynomial

        case = _models.load(robot)
        n = case.robot.nv
        ctrl = _models.paper_gains(case.robot)["IDC"]
        builder = DiagramBuilder()
        plant = builder.AddSystem(_plant(DT))
        # The controller's model: the same Panda, continuous, actuated.
        self._control_plant = _plant(0.0, actuated=True)
        idc = builder.AddSystem(
            InverseDynamicsController(
                self._control_plant,
                kp=np.asarray(ctrl.Kp, dtype=float),
                ki=np.zeros(n),
                kd=np.asarray(ctrl.Kd, dtype=float),
                has_reference_acceleration=True,
            )
        )
        rq, rv, ra = _reference()
        t = np.arange(N_STEPS + 1) * DT
        # Exact at the control instants, where the discrete plant samples.
        ref = PiecewisePolynomial.FirstOrderHold(t, np.hstack([rq, rv, ra]).T)
        source = builder.AddSystem(TrajectorySource(ref))
        demux = builder.AddSystem(Demultiplexer([2 * n, n]))
        builder.Connect(source.get_output_port(), demux.get_input_port())
        builder.Connect(
            demux.get_output_port(0), idc.get_input_port_desired_state()
        )
        builder.Connect(
            demux.get_output_port(1),
            idc.get_input_port_desired_acceleration(),
        )
        builder.Connect(
            plant.get_state_output_port(),
            idc.get_input_port_estimated_state(),
        )
        builder.Connect(
            idc.get_output_port_generalized_force(),
            plant.get_applied_generalized_force_input_port(),
        )
        self.diagram = builder.Build()
        self.plant = plant
        self.simulator = Simulator(self.diagram)
        self.context = self.simulator.get_mutable_context()
        self.plant_context = plant.GetMyMutableContextFromRoot(self.context)
        self.x0 = np.concatenate([case.q0, np.zeros(n)])

    def time_drake_diagram(self, robot):
        self.run()

    def run(self) -> np.ndarray:
        """Simulate 5 s from the initial state; return the final [q, v]."""
        self.context.SetTime(0.0)
        self.plant.SetPositionsAndVelocities(self.plant_context, self.x0)
        self.simulator.Initialize()
        self.simulator.AdvanceTo(T_FINAL)
        return self.plant.GetPositionsAndVelocities(self.plant_context)


def diagram_check() -> tuple[float, float]:
    """drake_diagram's final state against the library's IDC rollout.

    Returns:
        The largest difference of the final (q, v) from ``simulate`` with
        IDC (a different integrator, so a sanity figure, not a tolerance),
        and the diagram's largest final tracking error |q - q_d| [rad].
    """
    peer = DrakeDiagram()
    peer.setup("panda")
    x = peer.run()
    n = len(x) // 2
    rq = _reference()[0]
    diff = float(np.max(np.abs(x - _final(_library_rollout("IDC")))))
    return diff, float(np.max(np.abs(x[:n] - rq[-1])))


if __name__ == "__main__":
    import sys
    import time

    reason = why_unavailable()
    if reason is not None:
        sys.exit(reason)
    diff, tol, delta = agreement()
    print(
        f"drake_python vs simulate: {diff:.3g} (tolerance {tol:.3g}; "
        f"one-state model difference {delta:.3g} rad/s^2)"
    )
    d_idc, err = diagram_check()
    print(f"drake_diagram vs simulate(IDC): {d_idc:.3g}; |e|: {err:.3g}")
    for cls in (DrakePython, DrakeDiagram):
        peer = cls()
        peer.setup("panda")
        t0 = time.perf_counter()
        peer.run()
        us = (time.perf_counter() - t0) / N_STEPS * 1e6
        print(f"{cls.__name__}: {us:.2f} us/step")
