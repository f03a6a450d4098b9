"""Sampled-data closed-loop simulation: ZOH torque, fixed-step RK4 plant."""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin

from . import _fast
from .controllers.base import Controller
from .exceptions import SettingError, ShapeError, SimulationError
from .limits import check_reference
from .robot import Robot
from .rollout import DIVERGENCE_REMEDY, Rollout
from .trajectories.base import Trajectory


def simulate(
    plant: Robot,
    controller: Controller,
    trajectory: Trajectory,
    q0,
    v0=None,
    *,
    t_final: float,
    dt: float,
    substeps: int = 1,
    throw: bool = True,
    saturate: bool = False,
    check_limits: str | None = None,
) -> Rollout:
    r"""Simulate a sampled-data tracking loop.

    The controller is evaluated at :math:`t_k = k\,dt` on the plant's state
    and its torque is held (zero-order hold) over :math:`[t_k, t_{k+1})`,
    as with the sampling period T of Section 5 of [SuZheng2011]_. The plant,
    Eq. (1), is integrated by ``substeps`` classical fourth-order
    Runge–Kutta steps of ``dt / substeps`` per interval; configurations move
    on the joints' Lie groups (Pinocchio's ``integrate``) where nq != nv.

    Args:
        plant: The simulated robot (may differ from ``controller.robot``).
        controller: The control law.
        trajectory: The reference.
        q0: Initial configuration, shape (nq,).
        v0: Initial velocity, shape (nv,); zero if omitted.
        t_final: Duration [s], a positive multiple of ``dt``.
        dt: Control period [s], > 0.
        substeps: RK4 steps per control period, an integer >= 1.
        throw: If True, a diverging plant raises :class:`SimulationError`
            (its ``rollout`` attribute holds the samples computed so far);
            if False the partial rollout is returned with ``success=False``.
        saturate: If True the controller's torque is clipped to the plant's
            URDF effort limits before it is applied (joints whose limit is
            0, unset or infinite are not clipped); ``Rollout.tau`` is then
            the applied torque and ``Rollout.saturated`` marks the clipped
            samples.
        check_limits: ``None``, ``"warn"`` or ``"error"``: check the
            sampled reference against the plant's position and velocity
            limits first (:func:`~finite_time_ctrl.limits.check_limits`).

    Returns:
        The :class:`Rollout` of the ``t_final / dt + 1`` samples.

    Raises:
        ShapeError: If ``q0``, ``v0``, the trajectory or the controller's
            robot do not match the plant's sizes.
        SettingError: If ``dt``, ``t_final`` or ``substeps`` are invalid.
        SimulationError: If the plant diverges and ``throw`` is True.
        TrajectoryError: If ``check_limits="error"`` and the reference
            leaves the limits.
    """
    n_steps = _check_inputs(
        plant, controller, trajectory, t_final, dt, substeps
    )
    q = plant._vector(q0, plant.nq, "q0", "nq").copy()
    v = (
        np.zeros(plant.nv)
        if v0 is None
        else plant._vector(v0, plant.nv, "v0", "nv").copy()
    )
    t = np.arange(n_steps + 1) * dt
    ref = trajectory.sample(t)
    if check_limits is not None:
        check_reference(plant, ref, t, on_violation=check_limits)
    limit = _saturation_limit(plant) if saturate else None
    SAT = np.zeros((n_steps + 1, plant.nv), dtype=bool) if saturate else None
    Q = np.empty((n_steps + 1, plant.nq))
    V = np.empty((n_steps + 1, plant.nv))
    TAU = np.empty((n_steps + 1, plant.nv))
    torque = controller.compute_torque
    # The plant's cheapest forward dynamics (a bare ABA where it can be).
    fd = plant._fd
    step = (
        _euclidean_step(plant.nv, fd) if plant.is_euclidean else _rk4_lie_group
    )
    # A diverging plant is detected below and reported by joint and time;
    # NumPy's overflow warnings on the way there would only repeat it.
    loop = (
        _compiled_loop
        if _fast.kernels is not None and plant.is_euclidean and limit is None
        else _loop
    )
    with np.errstate(over="ignore", invalid="ignore"):
        n_done, failure = loop(
            plant,
            torque,
            step,
            fd,
            q,
            v,
            ref,
            Q,
            V,
            TAU,
            n_steps,
            substeps,
            dt,
            limit,
            SAT,
        )
    rollout = _make_rollout(
        plant,
        controller,
        trajectory,
        t,
        ref,
        Q,
        V,
        TAU,
        n_done,
        settings={
            "dt": float(dt),
            "substeps": int(substeps),
            "t_final": float(n_steps * dt),
            "q0": np.asarray(q0, dtype=float).tolist(),
            "v0": None if v0 is None else np.asarray(v0, float).tolist(),
            "saturate": bool(saturate),
        },
    )
    if SAT is not None:
        rollout.saturated = SAT[:n_done]
    if failure is not None:
        rollout.success = False
        rollout.status = 1
        rollout.message = f"{failure}; {DIVERGENCE_REMEDY}"
        if throw:
            raise SimulationError(rollout.message, rollout)
    return rollout


def _loop(
    plant,
    torque,
    step,
    fd,
    q,
    v,
    ref,
    Q,
    V,
    TAU,
    n_steps,
    substeps,
    dt,
    limit=None,
    SAT=None,
):
    """Run the sampled-data loop; return (samples done, failure or None).

    ``limit``: None, or the per-joint bound (nv,) the held torque is clipped
    to, ``[-limit, limit]``, right after the law; ``SAT[k]`` then records
    which joints were clipped at sample k.
    """
    h = dt / substeps
    ref_q, ref_v, ref_a = ref
    # np.clip(tau, -limit, limit) costs 1.9 us on a 7-vector (it negates the
    # limit on every call); min(max(.)) with the bound made once, 0.6 us.
    lower = None if limit is None else -limit
    for k in range(n_steps + 1):
        tau = torque(q, v, ref_q[k], ref_v[k], ref_a[k])
        if limit is not None:
            SAT[k] = np.abs(tau) > limit
            tau = np.minimum(np.maximum(tau, lower), limit)
        Q[k] = q
        V[k] = v
        TAU[k] = tau
        if k == n_steps:
            break
        try:
            for _ in range(substeps):
                q, v = step(plant, fd, q, v, tau, h)
        except np.linalg.LinAlgError:
            return k + 1, (
                f"the plant's mass matrix stopped being positive definite "
                f"between t={k * dt:.6g} s and t={(k + 1) * dt:.6g} s"
            )
        # A non-finite q can only come from a non-finite velocity or
        # acceleration, which reaches v in the same RK4 step: v alone is
        # checked (and v @ v also overflows once |v| > 1e154).
        if not math.isfinite(v @ v):
            return k + 1, _divergence_message(plant, q, v, (k + 1) * dt)
    return n_steps + 1, None


def _compiled_loop(
    plant,
    torque,
    step,
    fd,
    q,
    v,
    ref,
    Q,
    V,
    TAU,
    n_steps,
    substeps,
    dt,
    limit=None,
    SAT=None,
):
    """:func:`_loop` in C (``_kernels.run_loop``), for nq == nv, no clip.

    The same calls and operations in the same order, hence the same
    rollout bit for bit: the controller at each sample (called with row
    views ``Q[k]``, ``V[k]`` of the state, each sample its own array), the
    torque held over ``substeps`` RK4 steps of :func:`_rk4_euclidean`
    calling the plant's forward dynamics back (or, for a 2-DOF mimic
    plant, CRBA and the nonlinear effects, the 2x2 solve in C). ``step``,
    ``limit`` and ``SAT`` are unused (the clip runs in :func:`_loop`).
    """
    n = plant.nv
    Q[0] = q
    V[0] = v
    plant_fd = getattr(fd, "mimic2_parts", None) or fd
    work = [np.empty(n) for _ in range(4)]
    ref_q, ref_v, ref_a = ref
    h = dt / substeps
    n_done, status = _fast.kernels.run_loop(
        torque,
        plant_fd,
        np.linalg.LinAlgError,
        ref_q,
        ref_v,
        ref_a,
        Q,
        V,
        TAU,
        *work,
        n_steps,
        substeps,
        h,
        _as_float_vector,
    )
    if status == 1:
        k = n_done - 1
        return n_done, (
            f"the plant's mass matrix stopped being positive definite "
            f"between t={k * dt:.6g} s and t={(k + 1) * dt:.6g} s"
        )
    if status == 2:
        return n_done, _divergence_message(
            plant, Q[n_done], V[n_done], n_done * dt
        )
    return n_done, None


def _as_float_vector(x):
    return np.ascontiguousarray(x, dtype=float)


def _saturation_limit(plant):
    """Return the effort limits to clip to, inf where none is stated."""
    limit = plant.effort_limit
    # URDF exporters write effort="0" for "no limit given"; a zero limit
    # would hold the joint torque at zero.
    return np.where(np.isfinite(limit) & (limit > 0), limit, np.inf)


def _check_inputs(plant, controller, trajectory, t_final, dt, substeps):
    if not isinstance(plant, Robot):
        raise TypeError(
            f"plant must be a finite_time_ctrl.Robot; got "
            f"{type(plant).__name__} (use finite_time_ctrl.load_robot)"
        )
    if not isinstance(controller, Controller):
        raise TypeError(
            f"controller must be a finite_time_ctrl Controller; got "
            f"{type(controller).__name__}"
        )
    if not isinstance(trajectory, Trajectory):
        raise TypeError(
            f"trajectory must be a finite_time_ctrl Trajectory; got "
            f"{type(trajectory).__name__}"
        )
    c = controller.robot
    if (c.nq, c.nv) != (plant.nq, plant.nv):
        raise ShapeError(
            f"the controller's robot has nq={c.nq}, nv={c.nv} but the plant "
            f"has nq={plant.nq}, nv={plant.nv}"
        )
    if (trajectory.nq, trajectory.nv) != (plant.nq, plant.nv):
        raise ShapeError(
            f"the trajectory has nq={trajectory.nq}, nv={trajectory.nv} but "
            f"the plant has nq={plant.nq}, nv={plant.nv}"
        )
    if not (isinstance(dt, (int, float)) and math.isfinite(dt) and dt > 0):
        raise SettingError(
            f"dt must be a finite number > 0 [s]; got dt={dt!r}"
        )
    if not (
        isinstance(t_final, (int, float))
        and math.isfinite(t_final)
        and t_final > 0
    ):
        raise SettingError(
            f"t_final must be a finite number > 0 [s]; got t_final={t_final!r}"
        )
    if isinstance(substeps, bool) or not isinstance(substeps, int):
        raise SettingError(
            f"substeps must be an integer >= 1; got substeps={substeps!r}"
        )
    if substeps < 1:
        raise SettingError(
            f"substeps must be an integer >= 1; got substeps={substeps}"
        )
    n_steps = round(t_final / dt)
    if n_steps < 1 or abs(n_steps * dt - t_final) > 1e-9 * t_final:
        raise SettingError(
            f"t_final must be a positive integer multiple of dt; got "
            f"t_final={t_final!r}, dt={dt!r} (ratio {t_final / dt:.6g})"
        )
    return n_steps


# NumPy converts a Python float operand into an array on every call (0.15
# us, half the cost of the operation on a short vector); the RK4 constants
# are therefore kept as 0-d arrays, made once per step size. Same doubles,
# same products: the results are unchanged bit for bit.
_RK4_CONSTANTS: dict = {}


def _rk4_constants(h):
    """Return (h/2, h, h/6, 2) as 0-d arrays, cached by ``h``."""
    c = _RK4_CONSTANTS.get(h)
    if c is None:
        if len(_RK4_CONSTANTS) > 64:
            _RK4_CONSTANTS.clear()
        c = tuple(np.array(x) for x in (0.5 * h, h, h / 6.0, 2.0))
        _RK4_CONSTANTS[h] = c
    return c


def _rk4_euclidean(plant, fd, q, v, tau, h):
    """One RK4 step of (q, v) for nq == nv, where q moves by addition.

    The textbook tableau, operation for operation: a folded form (the
    stage slopes of q are the stage velocities) saves two NumPy calls but
    rounds differently, and the finite-time laws amplify round-off near
    zero error (docs/performance.md), so rollouts would no longer match the
    textbook loop to 1e-12.
    """
    hh, h, h6, two = _rk4_constants(h)
    a1 = fd(q, v, tau)
    v2 = v + hh * a1
    a2 = fd(q + hh * v, v2, tau)
    v3 = v + hh * a2
    a3 = fd(q + hh * v2, v3, tau)
    v4 = v + h * a3
    a4 = fd(q + h * v3, v4, tau)
    q_next = q + h6 * (v + two * (v2 + v3) + v4)
    v_next = v + h6 * (a1 + two * (a2 + a3) + a4)
    return q_next, v_next


def _euclidean_step(n, fd):
    """Return the RK4 step for nq == nv: compiled where it can be.

    With ``_fast.kernels``, :func:`_rk4_euclidean` as one C call
    (``_kernels.rk4_step``: the same operations in the same order, hence
    the same bits) that calls the plant's forward dynamics ``fd`` back four
    times; for a 2-DOF mimic plant (``fd.mimic2_parts``) the C call also
    does the forward dynamics' solve, calling back only CRBA and the
    nonlinear effects. Without the kernels, :func:`_rk4_euclidean` itself.
    (:func:`_compiled_loop` runs these steps inside its own C loop; this
    one serves the loop with saturation.)
    """
    kernels = _fast.kernels
    if kernels is None:
        return _rk4_euclidean
    empty = np.empty
    # Seen only by the plant's forward dynamics, which keeps no reference;
    # the returned state is new arrays every step (a controller may keep
    # the state it was given).
    qs, v2, v3, v4 = (np.empty(n) for _ in range(4))
    errors = _fast.KERNEL_INPUT_ERRORS
    plant_fd = getattr(fd, "mimic2_parts", None) or fd
    step = kernels.rk4_step

    def rk4_compiled(plant, fd, q, v, tau, h):
        q_next, v_next = empty(n), empty(n)
        try:
            vv = step(plant_fd, q, v, tau, qs, v2, v3, v4, q_next, v_next, h)
        except errors:
            return _rk4_euclidean(plant, fd, q, v, tau, h)
        if vv is None:
            raise np.linalg.LinAlgError("Matrix is not positive definite")
        return q_next, v_next

    return rk4_compiled


def _rk4_lie_group(plant, fd, q, v, tau, h):
    """One RK4 step with every stage's configuration on the Lie group."""
    model, integrate = plant.model, pin.integrate
    hh, h, h6, two = _rk4_constants(h)
    a1 = fd(q, v, tau)
    v2 = v + hh * a1
    a2 = fd(integrate(model, q, hh * v), v2, tau)
    v3 = v + hh * a2
    a3 = fd(integrate(model, q, hh * v2), v3, tau)
    v4 = v + h * a3
    a4 = fd(integrate(model, q, h * v3), v4, tau)
    q_next = integrate(model, q, h6 * (v + two * (v2 + v3) + v4))
    v_next = v + h6 * (a1 + two * (a2 + a3) + a4)
    return q_next, v_next


def _divergence_message(plant, q, v, t):
    """Name the joint of a non-finite (or overflowing, > 1e150) state."""
    names = plant.joint_names
    with np.errstate(invalid="ignore"):
        bad_v = ~np.isfinite(v) | (np.abs(v) > 1e150)
        bad_q = ~np.isfinite(q) | (np.abs(q) > 1e150)
    if bad_v.any():
        i = int(np.argmax(bad_v))
        name = names[i] if i < len(names) else f"#{i}"
        return (
            f"the plant diverged at t={t:.6g} s: the velocity of joint "
            f"{name!r} (index {i}) is {float(v[i])!r}"
        )
    i = int(np.argmax(bad_q))
    return (
        f"the plant diverged at t={t:.6g} s: configuration entry {i} is "
        f"{float(q[i])!r}"
    )


def _make_rollout(
    plant, controller, trajectory, t, ref, Q, V, TAU, n, settings
):
    t, Q, V, TAU = t[:n], Q[:n], V[:n], TAU[:n]
    q_d, v_d, a_d = ref.q[:n], ref.v[:n], ref.a[:n]
    if plant.is_euclidean:
        e = Q - q_d
    else:
        e = np.array([plant.difference(q_d[k], Q[k]) for k in range(n)])
        e = e.reshape(n, plant.nv)
    settings.update(
        controller=type(controller).__name__,
        controller_repr=repr(controller),
        plant=plant.name,
        plant_urdf=None if plant.urdf_path is None else str(plant.urdf_path),
        plant_package_dirs=list(plant.package_dirs),
        trajectory=repr(trajectory),
        joint_names=plant.joint_names,
    )
    return Rollout(
        t=t,
        q=Q,
        v=V,
        tau=TAU,
        q_d=q_d,
        v_d=v_d,
        a_d=a_d,
        e=e,
        de=V - v_d,
        settings=settings,
    )
