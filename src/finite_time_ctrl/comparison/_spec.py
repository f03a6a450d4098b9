"""Scenarios (and gains) from a TOML file: ``ftc compare --scenarios-file``.

.. code-block:: toml

    [scenarios.heavy_payload]
    description = "1.5 kg in the gripper, noisy tachometers"
    "plant.payload_mass" = 1.5                  # [kg]
    "condition.velocity_noise" = 0.005          # [rad/s]

    [scenarios.wind]
    disturbance = { kind = "sine", amplitude = 2.0, joints = [0] }

    [scenarios.encoders]   # stages by name, built in or of another package
    sensor = [{ name = "encoders", counts = 4096 },
              { name = "velocity_from_positions", cutoff = 30.0 }]

    [controllers.fidc]     # optional: gains instead of the defaults
    Kp = 30.0
    Kd = 15.0
    a1 = 0.6
"""

from __future__ import annotations

from pathlib import Path

from .._user_files import read_toml
from .._user_files import table as _table
from ..exceptions import SettingError
from .scenario import Scenario

_TOP = {"scenarios", "controllers"}


def read_scenarios(path):
    """Return ``(scenarios, gains)`` of a TOML file.

    Returns:
        The :class:`Scenario` objects in file order, and the gains by
        controller CLI name (empty if the file sets none).

    Raises:
        FileNotFoundError: If the file does not exist.
        SettingError: If it is not TOML or a scenario is invalid; the
            message names the file and the scenario or key.
    """
    path = Path(path)
    spec = read_toml(path, "scenario file", _TOP)
    tables = _table(spec, "scenarios", path)
    gains = _table(spec, "controllers", path)
    for name, value in gains.items():
        if not isinstance(value, dict):
            raise SettingError(
                f"{path}: controllers.{name} must be a table of gains; got "
                f"{value!r}"
            )
    scenarios = []
    for name, table in tables.items():
        if not isinstance(table, dict):
            raise SettingError(
                f"{path}: scenarios.{name} must be a table; got {table!r}"
            )
        table = dict(table)
        description = table.pop("description", "")
        disturbance = table.pop("disturbance", None)
        frame = table.pop("payload_frame", None)
        stages = {
            kind: table.pop(kind)
            for kind in ("sensor", "estimator", "actuator")
            if kind in table
        }
        try:
            scenarios.append(
                Scenario(
                    name,
                    factors=table,
                    disturbance=disturbance,
                    description=str(description),
                    payload_frame=frame,
                    stages=stages,
                )
            )
        except SettingError as err:
            raise SettingError(f"{path}: {err}") from None
    if not scenarios and not gains:
        raise SettingError(
            f"{path} defines no [scenarios.<name>] table (and no gains)"
        )
    return scenarios, gains
