"""A study from a TOML file (the input of ``ftc study SPEC.toml``).

.. code-block:: toml

    name = "panda_fidc_payload"
    t_final = 1.0        # [s]
    dt = 1e-3            # [s]
    seeds = 2            # Monte-Carlo seeds per point
    seed = 2011
    initial_offset = 0.05  # [rad]
    payload_frame = "panda_hand"  # where payloads sit (default: the tip)

    [robot]
    name = "panda"
    locked_joints = ["panda_finger_joint1"]

    [controllers.fidc]
    Kp = 50.0
    Kd = 25.0
    a1 = 0.5

    [trajectory]
    kind = "quintic"
    duration = 1.0

    [factors]
    "gain.a1" = { values = [0.3, 0.5, 0.7] }
    "plant.payload_mass" = { uniform = [0.0, 2.0] }

    [stages]            # every member's, beside condition factors
    sensor = [{ name = "encoders", counts = 65536 }]

    [figures]
    metric = "rms_e"
"""

from __future__ import annotations

from pathlib import Path

from .._user_files import read_toml
from .._user_files import table as _table
from ..exceptions import SettingError
from .factor import Factor
from .study import Study

_TOP = {
    "name",
    "t_final",
    "dt",
    "seeds",
    "samples",
    "seed",
    "initial_offset",
    "saturate",
    "payload_frame",
    "chunk_size",
    "robot",
    "controllers",
    "trajectory",
    "factors",
    "figures",
    "stages",
}


def load_study(path) -> Study:
    """Return the :class:`Study` a TOML spec file describes.

    Raises:
        FileNotFoundError: If the file does not exist.
        SettingError: If it is not TOML, has unknown keys, or describes
            an invalid study (the message names the file and the key).
    """
    return read_spec(path)[0]


def read_spec(path):
    """Return ``(study, options)``: options are ``figures`` and ``chunk_size``.

    Raises:
        FileNotFoundError: If the file does not exist.
        SettingError: As :func:`load_study`.
    """
    path = Path(path)
    spec = read_toml(path, "study spec", _TOP)
    robot = dict(_table(spec, "robot", path))
    if "name" not in robot:
        raise SettingError(f"{path}: [robot] needs name (a name or a URDF)")
    name = robot.pop("name")
    local = path.parent / str(name)
    if str(name).endswith(".urdf") and local.is_file():
        name = str(local.resolve())  # relative to the spec, not the cwd
    factors = []
    for fname, law in _table(spec, "factors", path).items():
        if not isinstance(law, dict):
            raise SettingError(
                f"{path}: factor {fname!r} must be a table such as "
                f"{{ values = [...] }}; got {law!r}"
            )
        try:
            factors.append(Factor(fname, **law))
        except TypeError:
            raise SettingError(
                f"{path}: factor {fname!r} takes one of values, uniform, "
                f"loguniform, normal; got {sorted(law)}"
            ) from None
    keys = ("name", "t_final", "dt", "seeds", "samples", "seed")
    keys = (*keys, "initial_offset", "payload_frame")
    kwargs = {k: spec[k] for k in keys if k in spec}
    try:
        study = Study(
            robot=name,
            robot_options=robot,
            controllers=_table(spec, "controllers", path),
            factors=tuple(factors),
            trajectory=dict(_table(spec, "trajectory", path))
            or {"kind": "quintic"},
            saturate=bool(spec.get("saturate", False)),
            stages=dict(_table(spec, "stages", path)),
            **kwargs,
        )
    except SettingError as err:
        raise SettingError(f"{path}: {err}") from None
    options = {
        "figures": dict(_table(spec, "figures", path)),
        "chunk_size": spec.get("chunk_size"),
    }
    return study, options
