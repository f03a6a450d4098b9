"""A time-varying torque disturbance: a step, sinusoidal, impulsive, random."""

from __future__ import annotations

import math
import numbers

import numpy as np

from .._checks import integer_at_least_one
from ..exceptions import SettingError
from ._wrapper import ControllerWrapper, check_period, period

_WHERE = "TorqueDisturbance"
#: The kinds of disturbance and the settings each reads.
KINDS = {
    "step": ("start",),
    "sine": ("frequency", "phase"),
    "impulse": ("start", "width", "every"),
    "random": ("bandwidth", "components"),
}


class TorqueDisturbance(ControllerWrapper):
    r"""Add a time-varying torque d(t) to the wrapped law's, on some joints.

    :math:`\tau_k = \tau^{\text{inner}}_k + d(t_k)`, with
    :math:`t_k = k T`: the disturbance is **sampled at the control
    instant and held with the torque** over :math:`[t_k, t_{k+1})` (the
    plant feels a staircase, not the continuous d(t)); ``Rollout.tau``
    records the sum, the torque the joints receive, and ``saturate=True``
    clips the sum. It models an input disturbance: torque ripple, an
    unmodelled load or contact referred to the actuator. The state is the
    wrapped law's and the step counter k (the loop gives no time). The
    kinds, on the joints ``joints`` (zero on the others), amplitude A:

    - ``"step"``: :math:`d(t) = A` for :math:`t \ge t_0`, else 0 (from
      :math:`t_0 = 0`: a constant load on chosen joints).
    - ``"sine"``: :math:`d(t) = A \sin(2\pi f t + \varphi)`.
    - ``"impulse"``: :math:`d(t) = A` for :math:`t_0 \le t < t_0 + w`
      (and, with ``every`` P, on every :math:`[t_0 + jP, t_0 + jP + w)`),
      else 0.
    - ``"random"``: band-limited noise of standard deviation A, a
      random-phase multisine :math:`d(t) = A \sqrt{2/M} \sum_{i=1}^{M}
      \cos(2\pi f_i t + \varphi_i)` with :math:`f_i \sim U(0, B]`,
      :math:`\varphi_i \sim U[0, 2\pi)`, drawn per joint from ``seed``
      when the wrapper is built: its spectrum lies in (0, B] Hz and it is
      reproducible from the seed.

    d depends on t only: batch members sharing the wrapper feel the same
    disturbance; give each its own seed for independent draws. Beyond
    [SuZheng2011]_, whose model has no disturbance; for a constant torque
    at the joint, not in ``Rollout.tau``, see
    :class:`~finite_time_ctrl.plants.DisturbedPlant`.

    Args:
        inner: The wrapped controller.
        dt: The control period T the loop runs at [s].
        kind: ``"step"``, ``"sine"``, ``"impulse"`` or ``"random"``.
        amplitude: A [N m], finite.
        joints: Velocity indices or joint names disturbed; None: all.
        frequency: f of ``"sine"`` [Hz], > 0 (default 1).
        phase: :math:`\varphi` of ``"sine"`` [rad] (default 0).
        start: :math:`t_0` of ``"step"`` and ``"impulse"`` [s], >= 0
            (default 0.5).
        width: w of ``"impulse"`` [s], >= dt (default 10 dt).
        every: P of ``"impulse"`` [s], > width, or None (one pulse).
        bandwidth: B of ``"random"`` [Hz], > 0 (default 5).
        components: M of ``"random"``, an integer >= 1 (default 32).
        seed: Seed of the ``"random"`` draws.

    Raises:
        SettingError: If a setting is outside its range, or a joint is
            unknown (named, with the valid range).
    """

    def __init__(
        self,
        inner,
        *,
        dt,
        kind,
        amplitude,
        joints=None,
        frequency=1.0,
        phase=0.0,
        start=0.5,
        width=None,
        every=None,
        bandwidth=5.0,
        components=32,
        seed=0,
    ):
        """Check the settings (see the class docstring)."""
        super().__init__(inner)
        self.dt = period(dt, _WHERE)
        if kind not in KINDS:
            raise SettingError(
                f"{_WHERE}: kind must be one of {sorted(KINDS)}; got "
                f"kind={kind!r}"
            )
        self.kind = kind
        self.amplitude = _real(amplitude, "amplitude")
        self.joints = _joint_indices(self.robot, joints)
        self._rows = list(self.joints)
        self.frequency = _real(frequency, "frequency", low=0.0)
        self.phase = _real(phase, "phase")
        self.start = _real(start, "start", low=0.0, closed=True)
        width = 10.0 * self.dt if width is None else width
        self.width = _real(width, "width", low=self.dt, closed=True)
        if every is not None:
            every = _real(every, "every", low=self.width)
        self.every = every
        self.bandwidth = _real(bandwidth, "bandwidth", low=0.0)
        self.components = integer_at_least_one(
            components, "components", _WHERE
        )
        self.seed = int(seed)
        shape = (self.components, len(self.joints))
        rng = np.random.default_rng(self.seed)
        # (1 - U[0, 1)) lies in (0, 1]: no component of frequency zero.
        freqs = self.bandwidth * (1.0 - rng.random(shape))
        phases = 2.0 * math.pi * rng.random(shape)
        for a in (freqs, phases):
            a.flags.writeable = False
        self._freqs, self._phases = freqs, phases

    def _settings(self):
        names = ("dt", "kind", "amplitude", "joints", *KINDS[self.kind])
        out = {k: getattr(self, k) for k in names}
        if self.kind == "random":
            out["seed"] = self.seed
        return out

    def torque_at(self, t: float) -> np.ndarray:
        """Return d(t) per velocity, shape (nv,), [N m].

        Args:
            t: Time [s].
        """
        d = np.zeros(self.robot.nv)
        a = self.amplitude
        if self.kind == "step":
            # Half a nanosecond of slack: t_k = k T is rounded.
            if t - self.start + 5e-10 >= 0:
                d[self._rows] = a
        elif self.kind == "sine":
            w = 2.0 * math.pi * self.frequency
            d[self._rows] = a * math.sin(w * t + self.phase)
        elif self.kind == "impulse":
            # Half a nanosecond of slack: t_k = k T is rounded.
            s = t - self.start + 5e-10
            if self.every is not None and s >= 0:
                s -= self.every * math.floor(s / self.every)
            if 0 <= s < self.width:
                d[self._rows] = a
        else:
            arg = 2.0 * math.pi * self._freqs * t + self._phases
            scale = a * math.sqrt(2.0 / self.components)
            d[self._rows] = scale * np.cos(arg).sum(axis=0)
        return d

    def init_state(self, n):
        """Return (inner state, step 0)."""
        return (self.inner.init_state(n), 0)

    def torques(self, q, v, q_d, v_d, a_d, state=None):
        """Return the wrapped law's torques plus d(t_k)."""
        if state is None:
            state = self.init_state(q.shape[0])
        inner, k = state
        tau = self.inner.torques(q, v, q_d, v_d, a_d, inner)
        return tau + self.torque_at(k * self.dt)

    def update_state(self, state, dt, q, v, q_d, v_d, a_d):
        """Advance the wrapped law and the step counter."""
        check_period(dt, self.dt, _WHERE)
        inner, k = state
        if inner is not None:
            inner = self.inner.update_state(inner, dt, q, v, q_d, v_d, a_d)
        return (inner, k + 1)


def _real(value, name, low=None, closed=False) -> float:
    """Return a finite float; above ``low`` (or at it if ``closed``)."""
    ok = not isinstance(value, bool) and isinstance(value, numbers.Real)
    value = float(value) if ok else math.nan
    if low is not None and ok:
        ok = value >= low if closed else value > low
    if not (ok and math.isfinite(value)):
        bound = "" if low is None else f" {'>=' if closed else '>'} {low:g}"
        raise SettingError(
            f"{_WHERE}: {name} must be a finite number{bound}; got "
            f"{name}={value!r}"
        )
    return value


def _joint_indices(robot, joints) -> tuple:
    """Return velocity indices from indices or joint names."""
    nv = robot.nv
    if joints is None:
        return tuple(range(nv))
    if isinstance(joints, (str, numbers.Integral)):
        joints = [joints]
    names = robot.velocity_names
    out = []
    for j in joints:
        if isinstance(j, str):
            if j not in names:
                raise SettingError(
                    f"{_WHERE}: no joint named {j!r}; the joints are {names}"
                )
            out.append(names.index(j))
        elif (
            isinstance(j, numbers.Integral)
            and not isinstance(j, bool)
            and 0 <= j < nv
        ):
            out.append(int(j))
        else:
            raise SettingError(
                f"{_WHERE}: a joint is a name or an index in [0, {nv - 1}]; "
                f"got {j!r}"
            )
    if not out:
        raise SettingError(f"{_WHERE}: joints is empty; give None for all")
    return tuple(sorted(set(out)))
