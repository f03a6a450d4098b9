"""A time-varying torque on chosen joints: constant, step, sine, impulse."""

from __future__ import annotations

import math
import numbers

import numpy as np

from .._checks import integer_at_least_one, per_joint, seed_value
from ..exceptions import SettingError
from .base import Disturbance

_WHERE = "TorqueDisturbance"
#: The kinds of disturbance and the settings each reads.
KINDS = {
    "constant": (),
    "step": ("start",),
    "sine": ("frequency", "phase"),
    "impulse": ("start", "width", "every"),
    "random": ("bandwidth", "components", "seed"),
}


class TorqueDisturbance(Disturbance):
    r"""A torque :math:`d(t)` on the joints ``joints``, zero on the others.

    A function of time only, sampled at :math:`t_k` and held over the
    period (the plant feels a staircase). The kinds, amplitude :math:`A`
    (per joint, or one for all):

    - ``"constant"``: :math:`d(t) = A`.
    - ``"step"``: :math:`d(t) = A` for :math:`t \ge t_0`, else 0.
    - ``"sine"``: :math:`d(t) = A \sin(2\pi f t + \varphi)`.
    - ``"impulse"``: :math:`d(t) = A` for :math:`t_0 \le t < t_0 + w`
      (and, with ``every`` P, on every :math:`[t_0 + jP, t_0 + jP + w)`),
      else 0; a pulse shorter than the control period may fall between two
      samples, so ``w`` must be at least the period.
    - ``"random"``: band-limited noise of standard deviation A, a
      random-phase multisine :math:`d(t) = A \sqrt{2/M} \sum_{i=1}^{M}
      \cos(2\pi f_i t + \varphi_i)` with :math:`f_i \sim U(0, B]`,
      :math:`\varphi_i \sim U[0, 2\pi)`, drawn per joint from ``seed``
      when the stage is built: its spectrum lies in (0, B] Hz and it is
      reproducible from the seed.

    Batch members sharing the stage feel the same disturbance; give each
    its own seed for independent draws.

    Args:
        robot: The robot.
        kind: One of :data:`KINDS`.
        amplitude: A [N m or N], finite: a number or one per joint.
        joints: Velocity indices or joint names disturbed; None: all.
        frequency: f of ``"sine"`` [Hz], > 0 (default 1).
        phase: :math:`\varphi` of ``"sine"`` [rad] (default 0).
        start: :math:`t_0` of ``"step"`` and ``"impulse"`` [s], >= 0
            (default 0.5).
        width: w of ``"impulse"`` [s], > 0 (default 0.01).
        every: P of ``"impulse"`` [s], > width, or None (one pulse).
        bandwidth: B of ``"random"`` [Hz], > 0 (default 5).
        components: M of ``"random"``, an integer >= 1 (default 32).
        seed: Seed of the ``"random"`` draws, an integer >= 0.

    Raises:
        SettingError: If a setting is outside its range, or a joint is
            unknown (named, with the valid range).
    """

    cli_name = "torque"
    #: Its C++ twin in the engine (src/engine/disturbances.cpp).
    engine_name = "torque"

    def __init__(
        self,
        robot,
        kind,
        amplitude,
        *,
        joints=None,
        frequency=1.0,
        phase=0.0,
        start=0.5,
        width=0.01,
        every=None,
        bandwidth=5.0,
        components=32,
        seed=0,
    ):
        """Check the settings (see the class docstring)."""
        super().__init__(robot)
        if kind not in KINDS:
            raise SettingError(
                f"{_WHERE}: kind must be one of {', '.join(KINDS)}; got "
                f"kind={kind!r}"
            )
        self.kind = kind
        self.amplitude = per_joint(
            amplitude, robot.nv, "amplitude", _WHERE, "[N m]"
        )
        self.joints = joint_indices(robot, joints, _WHERE)
        mask = np.zeros(robot.nv)
        mask[list(self.joints)] = 1.0
        self._scale = self.amplitude * mask
        self.frequency = _real(frequency, "frequency", low=0.0)
        self.phase = _real(phase, "phase")
        self.start = _real(start, "start", low=0.0, closed=True)
        self.width = _real(width, "width", low=0.0)
        if every is not None:
            every = _real(every, "every", low=self.width)
        self.every = every
        self.bandwidth = _real(bandwidth, "bandwidth", low=0.0)
        self.components = integer_at_least_one(
            components, "components", _WHERE
        )
        self.seed = seed_value(seed, _WHERE)
        shape = (self.components, robot.nv)
        rng = np.random.default_rng(self.seed)
        # (1 - U[0, 1)) lies in (0, 1]: no component of frequency zero.
        freqs = self.bandwidth * (1.0 - rng.random(shape))
        phases = 2.0 * math.pi * rng.random(shape)
        for a in (freqs, phases):
            a.flags.writeable = False
        #: The random multisine's f_i [Hz] and phi_i [rad], (M, nv) each,
        #: drawn from ``seed`` (drawn for every kind; read by "random").
        self.multisine_frequencies = freqs
        self.multisine_phases = phases

    @property
    def parameter_names(self):
        """The kind, amplitude, joints and the settings the kind reads."""
        return ("kind", "amplitude", "joints", *KINDS[self.kind])

    def check_period(self, dt):
        """Refuse a pulse shorter than the period (it could be missed).

        Raises:
            SettingError: If ``kind="impulse"`` and ``width < dt``.
        """
        if self.kind == "impulse" and self.width < dt * (1 - 1e-9):
            raise SettingError(
                f"{_WHERE}: an impulse of width={self.width:g} s is shorter "
                f"than the control period dt={dt:g} s and may fall between "
                f"two samples; give width >= dt"
            )

    def torque_at(self, t: float) -> np.ndarray:
        """Return d(t) per velocity, shape (nv,), [N m].

        Args:
            t: Time [s].
        """
        kind = self.kind
        if kind == "constant":
            return self._scale.copy()
        if kind == "step":
            # Half a nanosecond of slack: t_k = k T is rounded.
            on = t - self.start + 5e-10 >= 0
            return self._scale * float(on)
        if kind == "sine":
            w = 2.0 * math.pi * self.frequency
            return self._scale * math.sin(w * t + self.phase)
        if kind == "impulse":
            s = t - self.start + 5e-10
            if self.every is not None and s >= 0:
                s -= self.every * math.floor(s / self.every)
            return self._scale * float(0 <= s < self.width)
        arg = (
            2.0 * math.pi * self.multisine_frequencies * t
            + self.multisine_phases
        )
        return (
            self._scale
            * math.sqrt(2.0 / self.components)
            * np.cos(arg).sum(axis=0)
        )

    def torque(self, q, v, state, *, t, dt):
        """Return d(t), the same for every member."""
        return self.torque_at(t), state


def _real(value, name, low=None, closed=False) -> float:
    """Return a finite float; above ``low`` (or at it if ``closed``)."""
    ok = not isinstance(value, bool) and isinstance(value, numbers.Real)
    value = float(value) if ok else value
    if low is not None and ok:
        ok = value >= low if closed else value > low
    if not (ok and math.isfinite(value)):
        bound = "" if low is None else f" {'>=' if closed else '>'} {low:g}"
        raise SettingError(
            f"{_WHERE}: {name} must be a finite number{bound}; got "
            f"{name}={value!r}"
        )
    return value


def joint_indices(robot, joints, owner) -> tuple:
    """Return velocity indices from indices or joint names; None: all.

    Raises:
        SettingError: If a joint is unknown (naming the valid ones) or the
            selection is empty.
    """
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
                    f"{owner}: no joint named {j!r}; the joints are {names}"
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
                f"{owner}: a joint is a name or an index in [0, {nv - 1}]; "
                f"got {j!r}"
            )
    if not out:
        raise SettingError(f"{owner}: joints is empty; give None for all")
    return tuple(sorted(set(out)))
