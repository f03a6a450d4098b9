"""Axis labels with units for the figures of tables: metrics and factors.

The comparison and study figures plot table columns; a reader of the
figure should not have to know that ``rms_e`` is the root mean square of
the position error in radians. :func:`metric_label` and
:func:`factor_label` turn a column name into words and a unit, from the
units of :mod:`finite_time_ctrl.units` (a prismatic joint's errors are in
metres, its efforts in newtons). A column we have no words for keeps its
name, so a new metric is still drawn, only less kindly.
"""

from __future__ import annotations

from .units import ROTARY, JointUnits

#: Words and unit kind of each metric column. The unit kind is a field of
#: :class:`~finite_time_ctrl.units.JointUnits` (``position``, ``velocity``
#: or ``effort``), or a unit written out (``"s"``, ``"-"``).
_METRICS = {
    "rms_e": ("RMS position error", "position"),
    "final_abs_e": ("final |position error|", "position"),
    "final_abs_de": ("final |velocity error|", "velocity"),
    "rms_tau": ("RMS torque", "effort"),
    "peak_abs_tau": ("peak |torque|", "effort"),
    "t_peak_abs_tau": ("time of peak |torque|", "s"),
    "tau0": ("initial torque", "effort"),
    "tau_rms_second_difference": (
        "torque roughness (RMS 2nd difference)",
        "effort",
    ),
    "saturation_fraction": ("share of samples saturated", "-"),
}
_SETTLING = "settling_time_"

#: Words and unit of each factor of a study, by full name or by target
#: prefix (``gain.``: the gains of Section 5's laws; rad is taken as
#: dimensionless, so FIDC's ``Kp`` is in 1/s^2 whatever ``a1``).
_FACTORS = {
    "plant.payload_mass": ("payload mass", "kg"),
    "plant.mass_scale": ("mass scale", "-"),
    "plant.viscous_friction": ("added viscous friction", "N m s/rad"),
    "plant.coulomb_friction": ("added Coulomb friction", "N m"),
    "initial.offset": ("initial offset", "rad"),
    "gain.Kp": ("gain Kp", "1/s²"),
    "gain.Kd": ("gain Kd", "1/s"),
    "gain.a1": ("exponent a1", "-"),
    "trajectory.duration": ("reference duration", "s"),
    "trajectory.start": ("reference start", "rad"),
    "trajectory.offset": ("reference offset", "rad"),
    "trajectory.center": ("reference centre", "rad"),
    "trajectory.amplitude": ("reference amplitude", "rad"),
    "trajectory.frequency": ("reference frequency", "rad/s"),
    "trajectory.phase": ("reference phase", "rad"),
    "condition.noise": ("position noise (std)", "rad"),
    "condition.velocity_noise": ("velocity noise (std)", "rad/s"),
    "condition.quantization": ("encoder counts per revolution", "-"),
    "condition.velocity_from_positions": ("velocity filter cutoff", "Hz"),
    "condition.measurement_delay": ("measurement delay", "periods"),
    "condition.delay": ("torque delay", "periods"),
    "condition.disturbance": ("torque disturbance amplitude", "N m"),
}


def _unit(kind: str, units) -> str:
    if kind not in JointUnits._fields:
        return kind
    seen = []
    for u in units:
        name = getattr(u, kind)
        if name not in seen:
            seen.append(name)
    return " or ".join(seen)


def metric_label(column: str, units=(ROTARY,)) -> str:
    """Return the axis label of a metric column, with its unit.

    Args:
        column: A metric column of a study's or comparison's table, such
            as ``rms_e`` or ``settling_time_1e-3``.
        units: The :class:`~finite_time_ctrl.units.JointUnits` of the
            joints the metric is taken over (default: rotary joints).

    Returns:
        For example ``"RMS position error [rad]"``,
        ``"settling time to 1e-3 rad [s]"``; an unknown column is returned
        as it is.
    """
    if column.startswith(_SETTLING):
        tol = column[len(_SETTLING) :]
        return f"settling time to {tol} {_unit('position', units)} [s]"
    if column not in _METRICS:
        return column
    words, kind = _METRICS[column]
    return f"{words} [{_unit(kind, units)}]"


def factor_label(name: str) -> str:
    """Return the axis label of a study factor, with its unit if known.

    Args:
        name: The factor's name, ``<target>.<parameter>``.

    Returns:
        For example ``"payload mass [kg]"``; a factor whose unit depends
        on a law we do not know (a plugin's gain) is named without one:
        ``"gain k1"``.
    """
    if name in _FACTORS:
        words, unit = _FACTORS[name]
        return f"{words} [{unit}]"
    target, _, parameter = name.partition(".")
    return f"{target} {parameter}" if parameter else name
