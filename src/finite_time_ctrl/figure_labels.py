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

#: Words and unit of each factor of a study by its name; a gain's unit is
#: the one its laws declare (``Controller.gain_units``).
_FACTORS = {
    "plant.payload_mass": ("payload mass", "kg"),
    "plant.mass_scale": ("mass scale", "-"),
    "plant.viscous_friction": ("added viscous friction", "N m s/rad"),
    "plant.coulomb_friction": ("added Coulomb friction", "N m"),
    "initial.offset": ("initial offset", "rad"),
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


def factor_label(name: str, controllers=()) -> str:
    """Return the axis label of a study factor, with its unit if known.

    Args:
        name: The factor's name, ``<target>.<parameter>``.
        controllers: The registered names of the laws a ``gain.`` factor
            sets (a study's controllers); its unit is the one they all
            declare in :attr:`~finite_time_ctrl.Controller.gain_units`.

    Returns:
        For example ``"payload mass [kg]"``, ``"gain Kp [1/s²]"`` (FIDC),
        ``"gain Kp [fidc: 1/s², cfpd: N m]"`` (laws that disagree); a
        factor whose unit is not known (no laws given, a law that does
        not declare it) is named without one: ``"gain k1"``.
    """
    if name in _FACTORS:
        words, unit = _FACTORS[name]
        return f"{words} [{unit}]"
    target, _, parameter = name.partition(".")
    words = f"{target} {parameter}" if parameter else name
    if target != "gain" or not controllers:
        return words
    units = _gain_units(parameter, controllers)
    if units is None:
        return words
    if len(set(units.values())) == 1:
        return f"{words} [{next(iter(units.values()))}]"
    return f"{words} [{', '.join(f'{k}: {u}' for k, u in units.items())}]"


def _gain_units(gain: str, controllers) -> dict[str, str] | None:
    """Return each law's unit of ``gain``, or None if one is not known."""
    from . import registry

    laws = registry.of("law").classes()
    units = {}
    for name in controllers:
        unit = getattr(laws.get(name), "gain_units", {}).get(gain)
        if unit is None:
            return None
        units[name] = unit
    return units
