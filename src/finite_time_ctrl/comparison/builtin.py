"""The built-in scenarios of ``ftc compare``, by name.

Every value is in the units of its study factor (docs/studies.md).
:data:`SCENARIOS` are sized for the paper's 2-DOF arm;
:func:`scenarios_for` sizes them for another robot (torques with its
inertia, payloads with its mass): 2 N m on every joint held the Panda's
wrist under every law. Write a TOML file to choose other values
(docs/compare.md).
"""

from __future__ import annotations

import dataclasses
import functools

import numpy as np

from .scenario import Scenario

_ALL = (
    Scenario("nominal", {}, description="exact model, exact sensing"),
    Scenario(
        "mismatch",
        {"plant.mass_scale": 1.2},
        description="every mass and inertia 20 % above the model's",
    ),
    Scenario(
        "payload",
        {"plant.payload_mass": {"uniform": (0.0, 1.0)}},
        description="an unknown payload of 0 to 1 kg at the arm's tip, "
        "drawn per seed",
    ),
    Scenario(
        "friction",
        {"plant.viscous_friction": 1.0, "plant.coulomb_friction": 0.5},
        description="1 N m s/rad viscous and 0.5 N m Coulomb friction the "
        "model does not have",
    ),
    Scenario(
        "noise",
        {"condition.noise": 1e-4},
        description="Gaussian noise of 1e-4 rad on measured positions",
    ),
    Scenario(
        "velocity_noise",
        {"condition.velocity_noise": 0.01},
        description="Gaussian noise of 0.01 rad/s on measured velocities",
    ),
    Scenario(
        "quantization",
        {"condition.quantization": 4096},
        description="12-bit encoders: positions rounded to 2 pi / 4096 rad",
    ),
    Scenario(
        "delay",
        {"condition.delay": 2},
        description="the torque applied 2 periods late",
    ),
    Scenario(
        "measurement_delay",
        {"condition.measurement_delay": 2},
        description="the law sees the state of 2 periods ago",
    ),
    Scenario(
        "disturbance",
        {"condition.disturbance": 2.0},
        description="a constant 2 N m on every joint",
    ),
    Scenario(
        "disturbance_sine",
        {"condition.disturbance_sine": 2.0},
        description="2 N m at 1 Hz on every joint",
    ),
    Scenario(
        "disturbance_impulse",
        disturbance={
            "kind": "impulse",
            "amplitude": 10.0,
            "start": 1.5,
            "width": 0.02,
        },
        description="10 N m for 20 ms at t = 1.5 s, after the move",
    ),
    Scenario(
        "disturbance_random",
        {"condition.disturbance_random": 2.0},
        description="random torque of std 2 N m band-limited to 5 Hz",
    ),
)

#: Cutoff of the filtered finite difference that replaces the tachometer
#: in the encoder scenarios [Hz]: the lowest of the 3, 10 and 30 Hz that
#: IDC was measured with on the paper's arm, its smoothest
#: (docs/real_sensors.md).
VELOCITY_CUTOFF = 3.0
_TWELVE_BIT = {"condition.quantization": 4096}
_NO_TACHOMETER = {"condition.velocity_from_positions": VELOCITY_CUTOFF}
_WHY = (
    "; no tachometer: the velocity is a 3 Hz filtered difference of the "
    "positions (ofidc reads the positions alone)"
)

# The sensors robots have (docs/real_sensors.md): encoders, no tachometer,
# and the model off as well. The law with its own observer (ofidc) meets
# the same measured positions as the others; the laws that read a
# velocity get the finite difference a drive computes.
_ALL += (
    Scenario(
        "encoders",
        {**_TWELVE_BIT, **_NO_TACHOMETER},
        description="12-bit encoders" + _WHY,
    ),
    Scenario(
        "encoders_noise",
        {"condition.noise": 1e-4, **_NO_TACHOMETER},
        description="Gaussian noise of 1e-4 rad on measured positions" + _WHY,
    ),
    Scenario(
        "encoders_mismatch",
        {"plant.mass_scale": 1.2, **_TWELVE_BIT, **_NO_TACHOMETER},
        description="12-bit encoders, every mass and inertia 20 % above "
        "the model's" + _WHY,
    ),
    Scenario(
        "encoders_payload",
        {
            "plant.payload_mass": {"uniform": (0.0, 1.0)},
            **_TWELVE_BIT,
            **_NO_TACHOMETER,
        },
        description="12-bit encoders, a payload of 0 to 1 kg at the tip "
        "drawn per seed" + _WHY,
    ),
    Scenario(
        "encoders_disturbance",
        {**_TWELVE_BIT, **_NO_TACHOMETER, "condition.disturbance": 2.0},
        description="12-bit encoders, a constant 2 N m on every joint" + _WHY,
    ),
    Scenario(
        "encoders_combined",
        {
            "plant.mass_scale": 1.2,
            **_TWELVE_BIT,
            **_NO_TACHOMETER,
            "condition.disturbance": 2.0,
        },
        description="12-bit encoders, masses 20 % above the model's and "
        "2 N m on every joint" + _WHY,
    ),
    Scenario(
        "quantization_combined",
        {
            "plant.mass_scale": 1.2,
            **_TWELVE_BIT,
            "condition.disturbance": 2.0,
        },
        description="encoders_combined with a tachometer: 12-bit encoders, "
        "exact velocities, masses 20 % above the model's, 2 N m",
    ),
)

#: The built-in scenarios by name, in the order ``ftc compare`` runs them.
SCENARIOS = {s.name: s for s in _ALL}


#: Factors of the built-in scenarios that are torques [N m] or torques per
#: velocity [N m s/rad]: scaled with the robot's inertia.
TORQUE_FACTORS = (
    "condition.disturbance",
    "condition.disturbance_sine",
    "condition.disturbance_random",
    "plant.coulomb_friction",
    "plant.viscous_friction",
)
#: Factors that are masses [kg]: scaled with the robot's mass.
MASS_FACTORS = ("plant.payload_mass",)


@functools.cache
def reference_scales() -> tuple[float, float]:
    """The paper's arm's smallest M_jj at neutral [kg m^2] and mass [kg]."""
    from ..loading import load_robot

    return robot_scales(load_robot("paper_2dof"))


def robot_scales(robot) -> tuple[float, float]:
    r"""Return a robot's smallest diagonal of M(q) at neutral and its mass.

    The smallest :math:`M_{jj}` is the inertia of its least inertial
    joint (the last wrist joint of an arm): a torque :math:`\tau` moves
    that joint at about :math:`\tau / M_{jj}`.

    Args:
        robot: A :class:`~finite_time_ctrl.Robot`.

    Returns:
        ``(inertia [kg m^2], mass [kg])``.
    """
    M = robot.mass_matrix(robot.neutral())
    mass = sum(
        robot.model.inertias[i].mass for i in range(1, robot.model.njoints)
    )
    return float(np.diag(M).min()), float(mass)


def scenarios_for(robot) -> dict:
    """Return the built-in scenarios with magnitudes sized for ``robot``.

    :data:`SCENARIOS` are sized for the paper's arm. For another robot,
    torques (disturbances, friction) are scaled by the ratio of its
    smallest :math:`M_{jj}` to the paper's arm's (0.62 kg m^2, its elbow),
    so that they accelerate the robot's least inertial joint as they do
    the paper's elbow (every joint gets the same torque: the stronger
    joints are disturbed less); payloads by the ratio of the robot's mass
    to the paper arm's (10 kg). Noise, quantization and delays are not
    scaled. The descriptions give the values used.

    Args:
        robot: A :class:`~finite_time_ctrl.Robot`.
    """
    inertia, mass = robot_scales(robot)
    ref_inertia, ref_mass = reference_scales()
    torque, weight = inertia / ref_inertia, mass / ref_mass
    out = {}
    for name, s in SCENARIOS.items():
        factors = {}
        for key, value in s.factors.items():
            scale = (
                torque
                if key in TORQUE_FACTORS
                else weight
                if key in MASS_FACTORS
                else 1.0
            )
            factors[key] = _scaled(value, scale)
        disturbance = None
        if s.disturbance is not None:
            disturbance = dict(s.disturbance)
            disturbance["amplitude"] = _scaled(
                disturbance["amplitude"], torque
            )
        out[name] = dataclasses.replace(
            s,
            factors=factors,
            disturbance=disturbance,
            description=_describe(name, factors, disturbance, s.description),
        )
    return out


def _scaled(value, scale):
    if isinstance(value, dict):
        return {k: _scaled(v, scale) for k, v in value.items()}
    if isinstance(value, (tuple, list)):
        return type(value)(_scaled(v, scale) for v in value)
    return float(value) * scale if scale != 1.0 else value


def _describe(name, factors, disturbance, paper):
    """The description with this robot's numbers."""
    f = factors
    templates = {
        "payload": lambda: (
            "an unknown payload of {:.3g} to {:.3g} kg at the arm's tip, "
            "drawn per seed".format(*f["plant.payload_mass"]["uniform"])
        ),
        "friction": lambda: (
            f"{f['plant.viscous_friction']:.3g} N m s/rad viscous and "
            f"{f['plant.coulomb_friction']:.3g} N m Coulomb friction the "
            f"model does not have"
        ),
        "disturbance": lambda: (
            f"a constant {f['condition.disturbance']:.3g} N m on every joint"
        ),
        "disturbance_sine": lambda: (
            f"{f['condition.disturbance_sine']:.3g} N m at 1 Hz on every joint"
        ),
        "disturbance_impulse": lambda: (
            f"{disturbance['amplitude']:.3g} N m for 20 ms at t = 1.5 s, "
            f"after the move"
        ),
        "disturbance_random": lambda: (
            f"random torque of std {f['condition.disturbance_random']:.3g} "
            f"N m band-limited to 5 Hz"
        ),
    }
    return templates[name]() if name in templates else paper
