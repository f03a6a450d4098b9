"""The compiled rollout engine: whole rollouts, batches and single torques.

``pip install .`` compiles ``finite_time_ctrl.engine._core`` (C++, against
the C++ library of the exact ``pin`` wheel installed). It runs a whole
rollout of the built-in laws (FIDC, IDC, CTSM, CFPD+, PID) on a
:class:`~finite_time_ctrl.plants.PinocchioPlant` with a built-in
integrator (RK4, midpoint, semi-implicit Euler), with no Python call per
step, and a batch in parallel threads that release the GIL. The
NumPy laws and loop stay the readable reference: the engine is their twin,
held to them to 1e-12 by ``tests/unit/engine``.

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


__all__ = ["ENV", "MODES", "available", "core", "mode", "why_unavailable"]
