"""The built-in scenarios of ``ftc compare``, by name.

Every value is in the units of its study factor (docs/studies.md); they
are one fixed set for every robot, sized for arms whose torques are tens
of N m (the paper's 2-DOF arm, the Panda). Write a TOML file to change
them (docs/compare.md).
"""

from __future__ import annotations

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
