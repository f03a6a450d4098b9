"""Target 4: the same computed-torque rollout in MuJoCo and in plain floats.

* MuJoCo (``pip install mujoco``, optional): the Panda of example-robot-data
  compiled from its URDF with the meshes stripped and the finger joints
  fixed, RK4 at 1 ms, contacts off. Each step computes FIDC's ``a_cmd`` in
  NumPy, the torque by ``mj_inverse`` (M a + bias + D v, the same
  computed-torque law) and holds it over ``mj_step``.
* The same MuJoCo rollout with the loop in C (``peers/mujoco_loop.c``,
  built at benchmark time against the wheel's libmujoco by
  ``_mujoco_c.py``; needs a C compiler): what MuJoCo costs without
  Python in the loop.
* A closed-form model of the paper's arm, Eq. (15), FIDC and RK4 in plain
  Python floats: what a hand-written 2-DOF simulation costs.

Both are compared with ``simulate`` on the same robot, 5 s at 1 ms.
"""

from __future__ import annotations

import math
import re

import _models
import numpy as np

T_FINAL = 5.0  # [s]
DT = 1e-3  # [s]
N_STEPS = round(T_FINAL / DT)


def mujoco_available() -> bool:
    try:
        import mujoco  # noqa: F401
    except ImportError:
        return False
    return True


def _panda_urdf() -> str:
    """Panda URDF text with meshes stripped and the fingers fixed.

    The fingers become fixed joints at their zero, where ``_models`` locks
    them; the mimic tag goes with them. The Drake peer parses this text too.
    """
    case = _models.load("panda")
    text = case.urdf.read_text()
    text = re.sub(r"<visual>.*?</visual>", "", text, flags=re.S)
    text = re.sub(r"<collision>.*?</collision>", "", text, flags=re.S)
    for finger in ("panda_finger_joint1", "panda_finger_joint2"):
        text = re.sub(
            rf'(<joint name="{finger}"[^>]*type=")prismatic(")',
            r"\1fixed\2",
            text,
        )
    return re.sub(r"<mimic[^>]*/>", "", text)


def _panda_mjcf_urdf() -> str:
    """:func:`_panda_urdf` with MuJoCo's compiler options."""
    return _panda_urdf().replace(
        "</robot>",
        '<mujoco><compiler discardvisual="true" fusestatic="false"/>'
        "</mujoco></robot>",
    )


class MujocoPanda:
    """MuJoCo's Python loop for the computed-torque (FIDC) rollout."""

    params = (["panda"],)
    param_names = ("robot",)
    per = N_STEPS

    def setup(self, robot):
        import mujoco

        self.mj = mujoco
        m = mujoco.MjModel.from_xml_string(_panda_mjcf_urdf())
        m.opt.timestep = DT
        m.opt.integrator = mujoco.mjtIntegrator.mjINT_RK4
        # Pinocchio enforces neither contacts nor joint limits.
        m.opt.disableflags |= mujoco.mjtDisableBit.mjDSBL_CONTACT
        m.opt.disableflags |= mujoco.mjtDisableBit.mjDSBL_LIMIT
        self.m = m
        self.d = mujoco.MjData(m)
        case = _models.load(robot)
        assert m.nv == case.robot.nv, (m.nv, case.robot.nv)
        # MuJoCo's joint order is the URDF's tree order, as Pinocchio's.
        self.q0 = case.q0
        ref = case.trajectory.sample(np.arange(N_STEPS + 1) * DT)
        self.ref = ref
        ctrl = _models.paper_gains(case.robot)["FIDC"]
        self.Kp, self.Kd, self.a1, self.a2 = ctrl.Kp, ctrl.Kd, ctrl.a1, ctrl.a2

    def time_mujoco(self, robot):
        self.run()

    def run(self):
        mj, m, d = self.mj, self.m, self.d
        mj.mj_resetData(m, d)
        d.qpos[:] = self.q0
        Kp, Kd, a1, a2 = self.Kp, self.Kd, self.a1, self.a2
        rq, rv, ra = self.ref
        copysign, fabs = np.copysign, np.fabs
        Q = np.empty((N_STEPS + 1, m.nq))
        for k in range(N_STEPS + 1):
            q, v = d.qpos, d.qvel
            e = q - rq[k]
            de = v - rv[k]
            d.qacc[:] = (
                ra[k]
                - copysign(Kp * fabs(e) ** a1, e)
                - copysign(Kd * fabs(de) ** a2, de)
            )
            mj.mj_inverse(m, d)
            Q[k] = q
            if k == N_STEPS:
                break
            d.qfrc_applied[:] = d.qfrc_inverse
            mj.mj_step(m, d)
        return Q


class MujocoPandaC:
    """MuJoCo's C loop for the same rollout, called once per rollout."""

    params = (["panda"],)
    param_names = ("robot",)
    per = N_STEPS

    def setup(self, robot):
        import _mujoco_c

        reason = _mujoco_c.why_unavailable()
        if reason is not None:
            raise NotImplementedError(reason)  # asv: skip the case
        diff = _mujoco_c.agreement()
        assert diff <= _mujoco_c.TOLERANCE, diff
        self.loop = _mujoco_c.CLoop()

    def time_mujoco_c(self, robot):
        self.loop.rollout()


# ----------------------------------------------------------------------
_P = (8.77, 0.51, 0.76, 0.62, 74.48, 6.174)  # Eq. (15)


def closed_form_rollout():
    """Paper arm, FIDC, RK4, ZOH: everything in Python floats."""
    p1, p2, p3, p4, p5, p6 = _P
    kp1, kp2, kd1, kd2, a1 = 50.0, 40.0, 25.0, 20.0, 0.5
    a2 = 2.0 * a1 / (1.0 + a1)
    sin, cos, copysign = math.sin, math.cos, math.copysign
    case = _models.load("paper_2dof")
    ref = case.trajectory.sample(np.arange(N_STEPS + 1) * DT)
    rq, rv, ra = (x.tolist() for x in ref)
    h = DT
    hh, h6 = 0.5 * h, h / 6.0

    def accel(q1, q2, v1, v2, t1, t2):
        c2, s2 = cos(q2), sin(q2)
        m11 = p1 + 2.0 * p2 * c2
        m12 = p3 + p2 * c2
        m22 = p4
        b1 = (
            t1
            - (-p2 * s2 * v2 * v1 - p2 * s2 * (v1 + v2) * v2)
            - (p5 * sin(q1) + p6 * sin(q1 + q2))
        )
        b2 = t2 - p2 * s2 * v1 * v1 - p6 * sin(q1 + q2)
        det = m11 * m22 - m12 * m12
        return (m22 * b1 - m12 * b2) / det, (m11 * b2 - m12 * b1) / det

    q1, q2, v1, v2 = 2.0, -1.0, 0.0, 0.0
    out = []
    for k in range(N_STEPS + 1):
        (qd1, qd2), (vd1, vd2), (ad1, ad2) = rq[k], rv[k], ra[k]
        e1, e2, de1, de2 = q1 - qd1, q2 - qd2, v1 - vd1, v2 - vd2
        u1 = (
            ad1
            - copysign(kp1 * abs(e1) ** a1, e1)
            - copysign(kd1 * abs(de1) ** a2, de1)
        )
        u2 = (
            ad2
            - copysign(kp2 * abs(e2) ** a1, e2)
            - copysign(kd2 * abs(de2) ** a2, de2)
        )
        c2, s2 = cos(q2), sin(q2)
        t1 = (
            (p1 + 2 * p2 * c2) * u1
            + (p3 + p2 * c2) * u2
            - p2 * s2 * v2 * v1
            - p2 * s2 * (v1 + v2) * v2
            + p5 * sin(q1)
            + p6 * sin(q1 + q2)
        )
        t2 = (
            (p3 + p2 * c2) * u1
            + p4 * u2
            + p2 * s2 * v1 * v1
            + p6 * sin(q1 + q2)
        )
        out.append((q1, q2))
        if k == N_STEPS:
            break
        k1a, k1b = accel(q1, q2, v1, v2, t1, t2)
        w1, w2 = v1 + hh * k1a, v2 + hh * k1b
        k2a, k2b = accel(q1 + hh * v1, q2 + hh * v2, w1, w2, t1, t2)
        x1, x2 = v1 + hh * k2a, v2 + hh * k2b
        k3a, k3b = accel(q1 + hh * w1, q2 + hh * w2, x1, x2, t1, t2)
        y1, y2 = v1 + h * k3a, v2 + h * k3b
        k4a, k4b = accel(q1 + h * x1, q2 + h * x2, y1, y2, t1, t2)
        q1, q2 = (
            q1 + h6 * (v1 + 2 * (w1 + x1) + y1),
            q2 + h6 * (v2 + 2 * (w2 + x2) + y2),
        )
        v1, v2 = (
            v1 + h6 * (k1a + 2 * (k2a + k3a) + k4a),
            v2 + h6 * (k1b + 2 * (k2b + k3b) + k4b),
        )
    return np.array(out)


class ClosedForm2Dof:
    """Eq. (15) in plain Python floats, the paper's FIDC rollout."""

    params = (["paper_2dof"],)
    param_names = ("robot",)
    per = N_STEPS

    def setup(self, robot):
        pass

    def time_closed_form(self, robot):
        closed_form_rollout()
