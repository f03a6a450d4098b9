r"""Finite-time tracking of a frame's pose: FIDC in the task space.

The task-space counterpart of Eq. (7) of [SuZheng2011]_: the signed-power
law acts on the error of a frame's pose, through the operational-space
inertia, and a PD posture term acts in the null space of the task.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from .._sig import sig
from ..cartesian import kinematics as kin
from ..cartesian.singularity import MIN_MANIPULABILITY, singularity_report
from ..exceptions import GainError, SettingError, SingularityError
from ..gains import diagonal_gain, signed_power_pd
from .base import Controller

_WHERE = "the task-space Eq. (7) of [SuZheng2011], docs/cartesian.md"


class TaskSpaceFIDC(Controller):
    r"""Finite-time inverse dynamics control of a frame's pose.

    The desired pose is the frame's pose at the reference :math:`q_d`
    (with its velocity and acceleration from :math:`\dot q_d, \ddot q_d`):
    the joint reference that
    :func:`~finite_time_ctrl.cartesian.joint_reference` makes of a
    Cartesian path, or any joint reference. The task error is
    :math:`e = (p - p_d,\ \log_3(R_d^T R))` (position in the world frame,
    orientation in the frame) on the chosen ``axes``, with the rate
    :math:`\dot e = (\dot p - \dot p_d,\ \omega - R_e^T\omega_d)`,
    :math:`R_e = R_d^T R`. The commanded task acceleration

    .. math::
        \ddot x^* = \ddot x_d^e - K_p \mathrm{Sig}(e)^{a_1}
                    - K_d \mathrm{Sig}(\dot e)^{a_2},\qquad
        \ddot x_d^e = (\ddot p_d,\ R_e^T \dot\omega_d
                      - \dot e_\omega \times R_e^T \omega_d)

    is realised through the operational-space inertia
    :math:`\Lambda = (J M^{-1} J^T)^{-1}` and the dynamically consistent
    inverse :math:`\bar J = M^{-1} J^T \Lambda`:

    .. math::
        \tau = M(q)\,[\bar J(\ddot x^* - \dot J \dot q) + N u_0]
               + C(q,\dot q)\dot q + D\dot q + g(q), \qquad
        N = I - \bar J J,

    i.e. :math:`\tau = J^T\Lambda(\ddot x^* - \dot J\dot q) + N^T M u_0
    + h`, with the posture acceleration
    :math:`u_0 = \ddot q_d - K_{p,0}(q \ominus q_d) - K_{d,0}(\dot q -
    \dot q_d)` acting in the null space only. With an exact model
    :math:`J\ddot q + \dot J\dot q = \ddot x^*`: each position axis obeys
    Eq. (9) exactly, and the orientation error obeys
    :math:`\ddot e_\omega = -K_p\mathrm{Sig}(e_R)^{a_1} -
    K_d\mathrm{Sig}(\dot e_\omega)^{a_2}` with
    :math:`\dot e_R = J_r^{-1}(e_R)\,\dot e_\omega` (the inverse right
    Jacobian of SO(3), :math:`I + O(|e_R|)`).

    Declarations (checked by ``tests/theory/test_task_space.py``): the
    task error dynamics has the homogeneous approximation of Eq. (9),
    degree :math:`a_1 - 1` with weights :math:`(2, a_1 + 1)` when
    :math:`a_2 = 2a_1/(1+a_1)`; it is exact for the position axes, and the
    orientation's :math:`J_r^{-1}` term is of higher degree, so the error
    settles in finite time locally (globally for position-only tasks).
    Where we depart from the paper: the paper's law is in joint space;
    this one is its task-space form, and its finite-time claim for the
    orientation is local.

    Args:
        robot: Nominal robot model.
        frame: The frame tracked; the arm's tip
            (:func:`~finite_time_ctrl.tip_frame.tip_frame`) if omitted.
        Kp: Task proportional gain, positive: scalar or one per axis
            [1/s^2 in units of m^(1-a1) or rad^(1-a1)].
        Kd: Task derivative gain, same forms.
        a1: Position exponent, ``0 < a1 < 1``.
        a2: Velocity exponent; ``2 a1 / (1 + a1)`` if omitted.
        Kp_null: Posture stiffness in the null space, positive, scalar or
            (nv,) [1/s^2].
        Kd_null: Posture damping in the null space, same forms [1/s].
        axes: The task axes, a subset of ``("x", "y", "z", "rx", "ry",
            "rz")`` (a comma-separated string too); all six if omitted.
        min_manipulability: Below this :math:`\sqrt{\det(J J^T)}` the law
            raises :class:`~finite_time_ctrl.exceptions.SingularityError`
            (naming the time, the lost direction and the joint) instead of
            computing a torque that blows up; >= 0.

    Raises:
        GainError: If a gain is not positive of the task's (or the
            robot's) size, ``a1`` or ``a2`` is outside (0, 1).
        ModelError: If the robot has no such frame.
        SettingError: If ``axes`` is invalid, has more axes than the robot
            has joints, or ``min_manipulability`` is not a number >= 0.
    """

    finite_time = True
    gain_names = ("Kp", "Kd", "a1", "a2", "Kp_null", "Kd_null")
    cli_name = "task_fidc"
    label = "task-FIDC"
    tracks = "frame"
    default_gains = {
        "Kp": 50.0,
        "Kd": 25.0,
        "a1": 0.5,
        "Kp_null": 25.0,
        "Kd_null": 10.0,
    }
    gain_help = (
        "Kp=50 Kd=25 a1=0.5 on the frame's pose (--frame), posture "
        "Kp_null=25 Kd_null=10"
    )

    def __init__(
        self,
        robot,
        *,
        frame=None,
        Kp,
        Kd,
        a1,
        a2=None,
        Kp_null=25.0,
        Kd_null=10.0,
        axes=None,
        min_manipulability=MIN_MANIPULABILITY,
    ):
        """Validate the gains (see the class docstring)."""
        super().__init__(robot)
        from ..tip_frame import tip_frame

        self.frame = tip_frame(robot) if frame is None else str(frame)
        self._keep("_fid", kin.frame_id(robot, self.frame))
        rows = kin.axis_rows(kin.AXES if axes is None else axes)
        m = rows.size
        if m > robot.nv:
            names = ", ".join(kin.AXES[r] for r in rows)
            raise SettingError(
                f"the task has {m} axes ({names}) but {robot.name!r} has "
                f"nv={robot.nv} joints; choose at "
                f"most {robot.nv} with axes=, e.g. axes=('x', 'y')"
            )
        self.axes = tuple(kin.AXES[r] for r in rows)
        self._keep("_rows", rows)
        try:
            self.Kp, self.Kd, self.a1, self.a2 = signed_power_pd(
                Kp, Kd, a1, a2, m, _WHERE
            )
        except GainError as err:
            raise GainError(
                str(err).replace(f"the robot has nv={m}", f"the task has {m}")
            ) from None
        self.Kp_null = diagonal_gain(Kp_null, robot.nv, "Kp_null", _WHERE)
        self.Kd_null = diagonal_gain(Kd_null, robot.nv, "Kd_null", _WHERE)
        try:
            w = float(min_manipulability)
        except (TypeError, ValueError):
            w = float("nan")
        if not (np.isfinite(w) and w >= 0):
            raise SettingError(
                f"min_manipulability must be a finite number >= 0; got "
                f"{min_manipulability!r}"
            )
        self.min_manipulability = w
        if np.isclose(self.a2, 2 * self.a1 / (1 + self.a1), rtol=1e-12):
            self.homogeneity_degree = self.a1 - 1.0
            self.homogeneity_weights = (2.0, self.a1 + 1.0)
        else:
            self.finite_time = False

    @classmethod
    def default_gains_for(cls, robot, q):
        """Return the defaults, with the axes the robot can move along.

        All six axes for a robot of six joints or more; for a smaller arm,
        the position axes along which its tip moves most (one per joint,
        by the Jacobian's rows at ``q`` and at eight configurations about
        it, seeded, so that a singular ``q`` cannot hide an axis): the
        plane of a planar arm.
        """
        from ..tip_frame import tip_frame

        gains = dict(cls.default_gains)
        if robot.nv >= 6:
            return gains
        model, data = robot.model, robot.model.createData()
        fid = kin.frame_id(robot, tip_frame(robot))
        rng = np.random.default_rng(0)
        q = robot.configuration_vector(q, "q")
        spread = np.zeros(3)
        for k in range(9):
            dv = rng.uniform(-1.0, 1.0, robot.nv) if k else 0.0 * q[:0]
            qk = robot.integrate(q, dv) if k else q
            spread += np.sum(kin.jacobian(model, data, fid, qk)[:3] ** 2, 1)
        best = sorted(np.argsort(-spread)[: robot.nv].tolist())
        gains["axes"] = tuple(kin.AXES[i] for i in best)
        return gains

    @classmethod
    def stack(cls, controllers):
        """Return None: members run one by one (the law loops over them)."""
        return None

    def __getstate__(self):
        """Pickle the description, not the Pinocchio workspaces."""
        state = super().__getstate__()
        state.pop("_data", None)
        return state

    def task_acceleration(self, e, de, a_task):
        r"""Return the commanded task acceleration, shape (..., m).

        .. math:: \ddot x^* = \ddot x_d^e - K_p\mathrm{Sig}(e)^{a_1}
                  - K_d\mathrm{Sig}(\dot e)^{a_2}

        Args:
            e: Task error on the axes, shape (..., m) [m, rad].
            de: Its rate, shape (..., m) [m/s, rad/s].
            a_task: The desired acceleration in error coordinates
                :math:`\ddot x_d^e`, shape (..., m).
        """
        return a_task - self.Kp * sig(e, self.a1) - self.Kd * sig(de, self.a2)

    def task_errors(self, q, v, q_d, v_d, a_d):
        """Return one state's task error, rate and desired acceleration.

        Args:
            q: The configuration, shape (nq,).
            v: The velocity, shape (nv,).
            q_d: The desired configuration, shape (nq,).
            v_d: The desired velocity, shape (nv,).
            a_d: The desired acceleration, shape (nv,).

        Returns:
            ``(e, de, a_task)`` on all six axes, each shape (6,).
        """
        return self._task_state(q, v, q_d, v_d, a_d)[:3]

    def _task_state(self, q, v, q_d, v_d, a_d):
        """Return ``(e, de, a_task, drift)``, drift = dJ/dt v (6,)."""
        model, fid = self.robot.model, self._fid
        data = self._workspace()
        zero = np.zeros(self.robot.nv)
        p, R, dp, w, ddp0, dw0 = kin.state(model, data, fid, q, v, zero)
        p_d, R_d, dp_d, w_d, ddp_d, dw_d = kin.state(
            model, data, fid, q_d, v_d, a_d
        )
        Re = R_d.T @ R
        w_d_here = Re.T @ w_d
        e_w = w - w_d_here
        e = np.concatenate([p - p_d, pin.log3(Re)])
        de = np.concatenate([dp - dp_d, e_w])
        a_task = np.concatenate([ddp_d, Re.T @ dw_d - np.cross(e_w, w_d_here)])
        return e, de, a_task, np.concatenate([ddp0, dw0])

    def batch_torques(
        self, q, v, q_d, v_d, a_d, state=None, *, t=0.0, dt=None, w=None
    ) -> np.ndarray:
        """Return the torques of a batch, shape (N, nv) [N m].

        One member at a time (Pinocchio's frame kinematics per state),
        then one batched inverse dynamics call.

        Raises:
            SingularityError: If a member's manipulability is below
                ``min_manipulability``.
        """
        rows, model, fid = self._rows, self.robot.model, self._fid
        data = self._workspace()
        U = np.empty((q.shape[0], self.robot.nv))
        for i in range(q.shape[0]):
            e, de, a_task, drift = self._task_state(
                q[i], v[i], q_d[i], v_d[i], a_d[i]
            )
            x_cmd = self.task_acceleration(e[rows], de[rows], a_task[rows])
            drift = drift[rows]
            J = kin.jacobian(model, data, fid, q[i])[rows]
            self._check_rank(J, q[i], t)
            M = pin.crba(model, data, q[i])
            M = np.triu(M) + np.triu(M, 1).T
            Minv_Jt = np.linalg.solve(M, J.T)
            Lam = np.linalg.inv(J @ Minv_Jt)
            Jbar = Minv_Jt @ Lam
            e_q = self.robot.difference(q_d[i], q[i])
            u0 = a_d[i] - self.Kp_null * e_q - self.Kd_null * (v[i] - v_d[i])
            U[i] = Jbar @ (x_cmd - drift) + u0 - Jbar @ (J @ u0)
        return self.robot.inverse_dynamics(q, v, U)

    def _check_rank(self, J, q, t):
        if self.min_manipulability == 0:
            return
        if kin.manipulability(J) >= self.min_manipulability:
            return
        report = singularity_report(
            self.robot,
            self.frame,
            q,
            rows=self._rows,
            threshold=self.min_manipulability,
            t=t,
        )
        raise SingularityError(f"{self.label}: {report.message}", report)

    def _workspace(self):
        data = self.__dict__.get("_data")
        if data is None:
            data = self._keep("_data", self.robot.model.createData())
        return data


TaskSpaceFIDC.parameter_names = (
    "frame",
    "axes",
    *TaskSpaceFIDC.gain_names,
    "min_manipulability",
)
