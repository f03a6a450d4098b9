"""The compiled rollout engine: whole rollouts, batches and single torques.

``pip install .`` compiles ``finite_time_ctrl.engine._core`` (C++, against
the C++ library of the exact ``pin`` wheel installed). It runs a whole
rollout of the built-in stages (every law, sensor, estimator, actuator
and disturbance the library ships) on a
:class:`~finite_time_ctrl.plants.PinocchioPlant` with a built-in
integrator (RK4, midpoint, semi-implicit Euler, and the exponential RK4
of stiff dissipation), with no Python call per step, and a batch in
parallel threads that release the GIL. The NumPy stages and loop stay the
readable reference: the engine is their twin, held to them by
``tests/unit/engine`` under the agreement contract of
``docs/performance.md``. Each twin is found by the name its Python class
declares (``engine_name``) in the engine's tables (``law_table()``,
``stage_table()``), which list the parameters it reads by name.

:func:`~finite_time_ctrl.simulate` and ``simulate_batch`` use it whenever
every part of the rollout is one it knows, and NumPy otherwise (a user's
own controller, plant, wrapper or integrator); ``Rollout.engine`` says
which ran. ``engine="numpy"`` (an argument of both) or the environment
variable ``FTC_ENGINE=numpy`` forces the NumPy path.

Where the engine was not built (no compiler at install time, or
``FTC_BUILD_ENGINE=0``), or was built against another ``pin`` than the one
installed, the library says so once, with an
:class:`~finite_time_ctrl.exceptions.EngineUnavailableWarning`, and runs
on NumPy.
"""

from __future__ import annotations

import importlib
import os
import warnings
import weakref

import numpy as np

from ..exceptions import EngineUnavailableWarning, SettingError

#: The environment variable that forces the NumPy path: ``FTC_ENGINE=numpy``.
ENV = "FTC_ENGINE"
#: Values of ``engine=``: ``"auto"`` (the engine where it can run),
#: ``"cpp"`` (the engine, or a SettingError saying why not), ``"numpy"``.
MODES = ("auto", "cpp", "numpy")

_state: dict = {}


def _load():
    """Import the compiled module, or say why it cannot be used."""
    try:
        info = importlib.import_module(f"{__name__}._build_info")
    except ImportError:
        return None, (
            "it is not installed: finite_time_ctrl was imported from a "
            "source tree, not from an installed wheel (pip install .)"
        )
    if not info.BUILT:
        return None, info.REASON
    import pinocchio

    if pinocchio.__version__ != info.PINOCCHIO_VERSION:
        # The library names carry no version: loading against another
        # libpinocchio would load and then crash.
        return None, (
            f"it was built against pin {info.PINOCCHIO_VERSION} but pin "
            f"{pinocchio.__version__} is installed; reinstall "
            f"finite_time_ctrl (pip install --force-reinstall .) or "
            f"install pin=={info.PINOCCHIO_VERSION}"
        )
    try:
        core = importlib.import_module(f"{__name__}._core")
    except ImportError as err:
        return None, f"its module does not load: {err}"
    return core, None


def core():
    """Return the compiled module, or None (warned once) if unavailable."""
    if "core" not in _state:
        _state["core"], _state["reason"] = _load()
    if _state["core"] is None and not _state.get("warned"):
        _state["warned"] = True
        warnings.warn(
            f"finite_time_ctrl runs without its compiled engine, on NumPy "
            f"alone (slower, same results): {_state['reason']}",
            EngineUnavailableWarning,
            stacklevel=3,
        )
    return _state["core"]


def build_info() -> dict:
    """Return how the installed engine was built.

    Returns:
        ``{"built": bool, "pin": the version it was compiled against or
        None}``; not built when finite_time_ctrl runs from a source tree.
    """
    try:
        info = importlib.import_module(f"{__name__}._build_info")
    except ImportError:
        return {"built": False, "pin": None}
    built = bool(info.BUILT)
    return {"built": built, "pin": info.PINOCCHIO_VERSION if built else None}


def cmake_dir() -> str:
    """Return the CMake package directory of the C++ library.

    The wheel installs ``libfinite_time_ctrl`` (the engine's stages and
    laws, the library this package's module links), its public header
    ``finite_time_ctrl/control_loop.hpp`` and
    ``finite_time_ctrlConfig.cmake`` under ``finite_time_ctrl/lib``; the
    library needs the Pinocchio of the ``pin`` wheel beside it
    (``site-packages/cmeel.prefix``). ``python -m
    finite_time_ctrl.cmake_dir`` prints both, as a CMAKE_PREFIX_PATH.

    Raises:
        SettingError: If the engine (and so the library) was not built,
            saying why.
    """
    try:
        info = importlib.import_module(f"{__name__}._build_info")
    except ImportError:
        info = None
    if info is None or not info.BUILT:
        reason = (
            "finite_time_ctrl was imported from a source tree"
            if info is None
            else info.REASON
        )
        raise SettingError(
            f"the C++ library is not installed: {reason}; install the "
            f"package with a C++ compiler present (pip install .)"
        )
    here = os.path.dirname(os.path.abspath(info.__file__))
    return os.path.join(
        os.path.dirname(here), "lib", "cmake", "finite_time_ctrl"
    )


def cmeel_prefix() -> str:
    """Return the prefix of the pin wheel's C++ Pinocchio the library uses.

    Raises:
        SettingError: As :func:`cmake_dir`.
    """
    site = os.path.dirname(os.path.dirname(os.path.dirname(cmake_dir())))
    return os.path.join(os.path.dirname(site), "cmeel.prefix")


def available() -> bool:
    """Return whether the compiled engine is built and loads here."""
    if "core" not in _state:
        _state["core"], _state["reason"] = _load()
    return _state["core"] is not None


def why_unavailable() -> str | None:
    """Return why the engine cannot run here, or None if it can."""
    available()
    return _state["reason"]


def mode(engine="auto") -> str:
    """Return the engine mode: the argument, overridden by FTC_ENGINE=numpy.

    Args:
        engine: ``"auto"``, ``"cpp"`` or ``"numpy"``.

    Raises:
        SettingError: If ``engine`` or ``FTC_ENGINE`` is not one of them.
    """
    if engine not in MODES:
        raise SettingError(
            f"engine must be one of {', '.join(map(repr, MODES))}; got "
            f"engine={engine!r}"
        )
    env = os.environ.get(ENV, "")
    if env and env not in MODES:
        raise SettingError(
            f"the environment variable {ENV} must be one of "
            f"{', '.join(map(repr, MODES))} or unset; got {ENV}={env!r}"
        )
    if env == "numpy" or engine == "numpy":
        return "numpy"
    return engine if env in ("", "auto") else env


_HANDLES: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()


def dynamics(robot, kernels=None):
    """Return the engine's handle on a Robot's dynamics.

    Kept per robot and rebuilt when its damping or friction changed
    (:attr:`~finite_time_ctrl.Robot.revision`).

    Args:
        robot: The Robot.
        kernels: Its compiled kernels (:mod:`finite_time_ctrl.codegen`),
            or None for Pinocchio's generic code (only that handle is
            kept).
    """
    if kernels is not None:
        handle = _new_handle(robot)
        handle.use_kernels(kernels)
        return handle
    kept = _HANDLES.get(robot)
    if kept is not None and kept[0] == robot.revision:
        return kept[1]
    handle = _new_handle(robot)
    _HANDLES[robot] = (robot.revision, handle)
    return handle


def _new_handle(robot):
    return core().Dynamics(
        robot.model,
        np.ascontiguousarray(robot.damping, float),
        np.ascontiguousarray(robot.coulomb_friction, float),
        robot.coulomb_velocity,
        robot.has_mimic,
    )


def parameters(stage, specs, nv: int, nested=None, dt=None) -> dict:
    """Return what an engine twin reads of a stage, by name.

    The engine's table entry of the twin lists its parameters as ``(name,
    kind, optional)``; each is the stage's attribute of that name, given
    by kind: ``"joint"`` a float64 vector (nv,) (a scalar broadcast),
    ``"scalar"`` one float, ``"numbers"`` a flat float64 vector, ``"word"``
    a string; ``"per_period"`` the stage's method of that name called at
    the period ``dt``, as a flat float64 vector (constants the stage
    derives from the period, made by the stage itself); ``"law"`` and
    ``"plant"`` are described by ``nested(kind, value)``. An optional
    parameter that is None is left out.

    Args:
        stage: The law or stage.
        specs: The entry's parameters, ``[(name, kind, optional), ...]``.
        nv: The robot's velocity size.
        nested: ``nested(kind, value)`` describes a law or a plant.
        dt: The control period [s] the ``"per_period"`` parameters are
            made at.
    """
    out = {}
    for name, kind, optional in specs:
        value = getattr(stage, name)
        if kind == "per_period":
            value = value(dt)
        if value is None and optional:
            continue
        if kind == "joint":
            value = np.ascontiguousarray(
                np.broadcast_to(np.asarray(value, float), nv)
            )
        elif kind == "scalar":
            value = np.array([float(value)])
        elif kind in ("numbers", "per_period"):
            value = np.ascontiguousarray(np.asarray(value, float).ravel())
        elif kind == "word":
            value = str(value)
        else:
            value = nested(kind, value)
        out[name] = value
    return out


def single_state(controller):
    """Return the engine's torque of a law for one state, if it has one.

    Returns:
        ``(revision, into)``: the revision of the law's robot it was built
        at, and ``into(q, v, q_d, v_d, a_d, state, out) -> bool``, or None
        where the NumPy law runs (no twin with a one-state call: a
        sampled-data law needs the loop's period; the engine unavailable,
        or ``FTC_ENGINE=numpy``).
    """
    robot = controller.robot
    name = type(controller).__dict__.get("engine_name")
    if name is None or mode() == "numpy" or core() is None:
        return robot.revision, None
    entry = core().law_table().get(name)
    if entry is None or not entry["one_state"]:
        return robot.revision, None
    given = parameters(controller, entry["parameters"], robot.nv)
    law = core().Law(dynamics(robot), name, given)
    return robot.revision, law.into


__all__ = [
    "ENV",
    "MODES",
    "available",
    "build_info",
    "cmake_dir",
    "cmeel_prefix",
    "core",
    "dynamics",
    "mode",
    "parameters",
    "single_state",
    "why_unavailable",
]
