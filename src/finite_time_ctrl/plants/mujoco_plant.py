"""MuJoCo as a plant: the same URDF simulated by another engine.

Optional: ``pip install "finite_time_ctrl[mujoco]"``.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET

import numpy as np

from ..exceptions import ModelError, SettingError
from ..robot import MIMIC_JOINT, Robot
from .pinocchio_plant import check_substeps

#: MuJoCo integrators by the name ``MuJoCoPlant`` takes.
INTEGRATORS = ("rk4", "euler", "implicit", "implicitfast")


def _mujoco():
    from .._optional import require

    return require("mujoco", "MuJoCoPlant (ftc track --plant mujoco)")


class MuJoCoPlant:
    r"""A :class:`~finite_time_ctrl.Robot`'s URDF simulated by MuJoCo.

    The MuJoCo model's kinematics is compiled from the robot's URDF with
    every ``<visual>`` and ``<collision>`` removed (MuJoCo cannot read every
    mesh format, and the plant has no contact) and static bodies kept apart
    (``fusestatic="false"``); its inertias are then the robot's own, from
    its Pinocchio model: each moving body carries the inertia Pinocchio
    gives its joint (links welded to it, locked joints and a payload
    included), so a robot whose masses differ from its file
    (:func:`~finite_time_ctrl.mismatch.perturbed`) is simulated as it is. A
    robot whose joint placements differ from the file's is refused.
    Joints are mapped to the robot's velocity coordinates by name; URDF
    joints the robot does not have (locked by ``locked_joints``) are welded
    at 0. The robot's damping, armature and gravity are written into the
    MuJoCo model; its Coulomb friction becomes MuJoCo's ``frictionloss``,
    MuJoCo's own (constraint-based) friction model, not the tanh model of
    :class:`~finite_time_ctrl.plants.PinocchioPlant`. Contact is disabled.

    The torque is applied as ``qfrc_applied``, held over the period, and
    each period is ``substeps`` calls of ``mj_step`` with MuJoCo's
    integrator (``"rk4"``: classical RK4, as ``PinocchioPlant``'s;
    ``"euler"``, MuJoCo's default, semi-implicit in the damping;
    ``"implicit"``, ``"implicitfast"``).

    Args:
        robot: The simulated robot, loaded from a URDF.
        substeps: ``mj_step`` calls per control period, in
            [1, MAX_SUBSTEPS] (default 1).
        integrator: One of :data:`INTEGRATORS`.

    Raises:
        MissingPackageError: If MuJoCo is not installed (an ImportError;
            the message says how to install it).
        SettingError: If ``substeps`` or ``integrator`` is invalid.
        ModelError: If the robot has no URDF, has joints whose
            configuration is not a plain coordinate (continuous, mimic), or
            MuJoCo cannot compile it.
    """

    #: Name of ``ftc track --plant``.
    cli_name = "mujoco"

    def __init__(self, robot: Robot, substeps: int = 1, *, integrator="rk4"):
        """Compile the MuJoCo model (see the class docstring)."""
        mujoco = _mujoco()
        if not isinstance(robot, Robot):
            raise TypeError(
                f"MuJoCoPlant simulates a finite_time_ctrl.Robot; got "
                f"{type(robot).__name__}"
            )
        if integrator not in INTEGRATORS:
            raise SettingError(
                f"integrator must be one of {', '.join(INTEGRATORS)}; got "
                f"integrator={integrator!r}"
            )
        if robot.urdf_path is None:
            raise ModelError(
                f"MuJoCoPlant builds its model from a URDF; {robot.name!r} "
                "has none (load it with load_robot(path))"
            )
        if not robot.is_euclidean or robot.has_mimic:
            joints = _unmapped_joints(robot)
            names = ", ".join(f"{n!r} ({kind})" for n, kind in joints)
            locks = " ".join(f"--lock {n}" for n, _ in joints)
            raise ModelError(
                f"MuJoCoPlant maps revolute and prismatic joints one to one; "
                f"{robot.name!r} has {names}: lock them (locked_joints="
                f"{[n for n, _ in joints]!r}; ftc: {locks}; a mimic joint is "
                f"locked with the joint it follows), or use PinocchioPlant "
                f"(ftc: --plant pinocchio)"
            )
        self.robot = robot
        self.integrator = integrator
        self._substeps = check_substeps(substeps)
        self.model = _compile(mujoco, robot)
        self.data = mujoco.MjData(self.model)
        self._mj_step = mujoco.mj_step
        self._qadr, self._vadr = _map_joints(mujoco, self.model, robot)
        m = self.model
        _write_inertias(mujoco, m, robot)
        mujoco.mj_setConst(m, self.data)
        _check_kinematics(mujoco, m, self.data, robot, self._qadr)
        m.opt.integrator = getattr(
            mujoco.mjtIntegrator, f"mjINT_{integrator.upper()}"
        )
        m.opt.disableflags |= mujoco.mjtDisableBit.mjDSBL_CONTACT
        m.opt.gravity[:] = robot.model.gravity.linear
        m.dof_damping[:] = 0.0
        m.dof_damping[self._vadr] = robot.damping
        m.dof_armature[:] = 0.0
        m.dof_armature[self._vadr] = robot.armature
        m.dof_frictionloss[:] = 0.0
        m.dof_frictionloss[self._vadr] = robot.coulomb_friction

    @property
    def nq(self) -> int:
        """Size of the configuration."""
        return self.robot.nq

    @property
    def nv(self) -> int:
        """Size of the velocity."""
        return self.robot.nv

    def step(self, q, v, tau, dt):
        """Return (q, v) one period ``dt`` later, shapes (N, nq), (N, nv)."""
        m, d, n = self.model, self.data, self._substeps
        m.opt.timestep = dt / n
        qadr, vadr = self._qadr, self._vadr
        actuated = self.robot.actuated  # no torque where no actuator
        q_out, v_out = np.empty(q.shape), np.empty(v.shape)
        for i in range(q.shape[0]):
            d.qpos[:] = 0.0
            d.qvel[:] = 0.0
            d.qacc_warmstart[:] = 0.0
            d.qfrc_applied[:] = 0.0
            d.qpos[qadr] = q[i]
            d.qvel[vadr] = v[i]
            d.qfrc_applied[vadr] = np.where(actuated, tau[i], 0.0)
            for _ in range(n):
                self._mj_step(m, d)
            q_out[i], v_out[i] = d.qpos[qadr], d.qvel[vadr]
        return q_out, v_out

    def describe(self, dt: float) -> dict:
        """Return what the plant is at period ``dt`` (a rollout's provenance).

        Args:
            dt: The control period [s].
        """
        return {
            "class": "finite_time_ctrl.plants.MuJoCoPlant",
            "robot": self.robot.name,
            "integrator": self.integrator,
            "substeps": self._substeps,
            "timestep": dt / self._substeps,
        }

    def __repr__(self) -> str:
        """Show the robot, substeps and integrator."""
        return (
            f"MuJoCoPlant({self.robot!r}, substeps={self._substeps}, "
            f"integrator={self.integrator!r})"
        )


def _mujoco_urdf(robot: Robot) -> str:
    """The robot's URDF without geometry, with locked joints welded."""
    root = ET.parse(robot.urdf_path).getroot()
    for link in root.iter("link"):
        for tag in ("visual", "collision"):
            for el in link.findall(tag):
                link.remove(el)
    keep = set(robot.joint_names)
    for joint in root.iter("joint"):
        if joint.get("type") != "fixed" and joint.get("name") not in keep:
            joint.set("type", "fixed")
            for tag in ("mimic", "limit", "axis", "dynamics"):
                for el in joint.findall(tag):
                    joint.remove(el)
    for el in root.findall("mujoco"):
        root.remove(el)
    extension = ET.SubElement(root, "mujoco")
    ET.SubElement(
        extension,
        "compiler",
        discardvisual="true",
        fusestatic="false",
        inertiafromgeom="false",
        balanceinertia="false",
    )
    return ET.tostring(root, encoding="unicode")


def _unmapped_joints(robot: Robot) -> list:
    """Return ``(name, kind)`` of the continuous and mimic joints.

    A mimic joint is named by the joint it follows, which locks both.
    """
    model = robot.model
    out = []
    for i in range(1, model.njoints):
        joint = model.joints[i]
        if joint.shortname() == MIMIC_JOINT:
            primary = next(
                model.names[k]
                for k in range(1, model.njoints)
                if model.joints[k].nq > 0
                and model.joints[k].idx_q == joint.idx_q
            )
            entry = (primary, f"followed by the mimic joint {model.names[i]}")
        elif joint.nq != joint.nv:
            entry = (model.names[i], "continuous")
        else:
            continue
        if entry[0] not in [n for n, _ in out]:
            out.append(entry)
    return out


#: MuJoCo's smallest mass and principal moment of inertia (mjMINVAL).
_MJ_MINVAL = 1e-15


def _check_inertias(robot: Robot, root: ET.Element) -> None:
    """Refuse, by link, the inertias MuJoCo would not compile.

    The loader accepts what is physical: a rod or a disc (a zero
    principal moment) and a point mass (zero inertia). MuJoCo needs every
    given inertia to be positive definite, and a link moved by a joint to
    have mass and inertia; it said so in its own terms ("mass and inertia
    of moving bodies must be larger than mjMINVAL").

    Raises:
        ModelError: Naming the file, the link and its principal moments,
            with what to do.
    """
    moved = {
        j.find("child").get("link")
        for j in root.iter("joint")
        if j.get("type") != "fixed" and j.find("child") is not None
    }
    advice = (
        "give it a small positive one, lock the joint that moves it, or "
        "use PinocchioPlant (ftc: --plant pinocchio), which takes it"
    )
    for link in root.iter("link"):
        inertial = link.find("inertial")
        name = link.get("name")
        if inertial is None:
            if name in moved:
                raise ModelError(
                    f"{robot.urdf_path}: link {name!r} is moved by a joint "
                    f"but has no <inertial>; MuJoCo needs mass and inertia "
                    f"there: {advice}"
                )
            continue
        mass = float(inertial.find("mass").get("value"))
        el = inertial.find("inertia")
        ixx, ixy, ixz, iyy, iyz, izz = (
            float(el.get(k))
            for k in ("ixx", "ixy", "ixz", "iyy", "iyz", "izz")
        )
        moments = np.linalg.eigvalsh(
            np.array([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]])
        )
        shown = np.round(moments, 12).tolist()
        if np.any(moments != 0.0) and moments[0] <= _MJ_MINVAL:
            raise ModelError(
                f"{robot.urdf_path}: link {name!r} has principal moments of "
                f"inertia {shown} kg m^2: MuJoCo needs each above "
                f"{_MJ_MINVAL:g} (a rod or a disc of zero thickness is not "
                f"accepted); {advice}"
            )
        if name in moved and (mass <= _MJ_MINVAL or moments[0] <= _MJ_MINVAL):
            raise ModelError(
                f"{robot.urdf_path}: link {name!r} is moved by a joint and "
                f"has mass {mass:g} kg and principal moments {shown} "
                f"kg m^2: MuJoCo needs a moving link's mass and moments "
                f"above {_MJ_MINVAL:g} (a point mass is not accepted); "
                f"{advice}"
            )


def _compile(mujoco, robot):
    text = _mujoco_urdf(robot)
    _check_inertias(robot, ET.fromstring(text))
    try:
        return mujoco.MjModel.from_xml_string(text)
    except ValueError as err:
        raise ModelError(
            f"{robot.urdf_path}: MuJoCo cannot compile {robot.name!r}: "
            f"{' '.join(str(err).split())}"
        ) from err


def _write_inertias(mujoco, m, robot):
    """Give each moving body the inertia Pinocchio gives its joint.

    A MuJoCo body compiled from a URDF link has the link's frame, which is
    its joint's frame; Pinocchio's ``model.inertias[j]`` is everything
    rigidly attached to joint j, in that frame. Bodies without a joint
    (links welded to another, locked joints) are in their joint's inertia
    already and are emptied.
    """
    pin_model = robot.model
    m.body_mass[1:] = 0.0
    m.body_inertia[1:] = 0.0
    m.body_ipos[1:] = 0.0
    m.body_iquat[1:] = (1.0, 0.0, 0.0, 0.0)
    for name in robot.joint_names:
        jid = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, name)
        body = m.jnt_bodyid[jid]
        inertia = pin_model.inertias[pin_model.getJointId(name)]
        moments, axes = np.linalg.eigh(np.asarray(inertia.inertia))
        if np.linalg.det(axes) < 0:
            axes[:, 0] = -axes[:, 0]
        quat = np.empty(4)
        mujoco.mju_mat2Quat(quat, np.ascontiguousarray(axes).ravel())
        m.body_mass[body] = inertia.mass
        m.body_ipos[body] = inertia.lever
        m.body_iquat[body] = quat
        m.body_inertia[body] = np.maximum(moments, 0.0)


def _check_kinematics(mujoco, m, d, robot, qadr):
    """Refuse a robot whose joint placements are not its file's.

    At a configuration with every joint moved, each joint's origin must be
    where Pinocchio puts it (to 1e-9 m, the file's numbers parsed twice).

    Raises:
        ModelError: Naming the first joint that differs.
    """
    import pinocchio as pin

    rng = np.random.default_rng(0)
    q = rng.uniform(-1.0, 1.0, robot.nq)
    data = robot.model.createData()
    pin.forwardKinematics(robot.model, data, q)
    d.qpos[:] = 0.0
    d.qpos[qadr] = q
    mujoco.mj_kinematics(m, d)
    for name in robot.joint_names:
        jid = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, name)
        where = d.xanchor[jid]
        pin_where = data.oMi[robot.model.getJointId(name)].translation
        if np.max(np.abs(where - pin_where)) > 1e-9:
            raise ModelError(
                f"MuJoCoPlant takes its kinematics from {robot.urdf_path}, "
                f"but the joint {name!r} of {robot.name!r} is not where that "
                f"file puts it ({np.round(pin_where, 6).tolist()} m against "
                f"{np.round(where, 6).tolist()} m); simulate this robot with "
                "PinocchioPlant"
            )
    d.qpos[:] = 0.0


def _map_joints(mujoco, model, robot):
    """Return MuJoCo's qpos and dof addresses of each robot velocity."""
    qadr = np.empty(robot.nv, dtype=int)
    vadr = np.empty(robot.nv, dtype=int)
    pin_model = robot.model
    for name in robot.joint_names:
        jid = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, name)
        if jid < 0:
            raise ModelError(
                f"MuJoCo's model of {robot.name!r} has no joint {name!r}"
            )
        k = pin_model.joints[pin_model.getJointId(name)].idx_v
        qadr[k] = model.jnt_qposadr[jid]
        vadr[k] = model.jnt_dofadr[jid]
    return qadr, vadr
