"""What the engine can run, decided in one place.

A rollout runs on the engine when its plant is a
:class:`~finite_time_ctrl.plants.PinocchioPlant` with one of the built-in
integrators (RK4, midpoint, semi-implicit Euler) taking explicit steps
(not the exponential RK4 of stiff damping,
:meth:`~finite_time_ctrl.plants.PinocchioPlant.steps_exponentially`),
and every member's controller is of a built-in class with a C++ twin
(the class itself declares ``_engine_law``, so a subclass that may
override the law does not inherit it), on one nominal robot.
Anything else (a user's own controller, a wrapper such as NoisySensors,
another plant or integrator) runs on NumPy.
"""

from __future__ import annotations

import numpy as np

from ..exceptions import SettingError
from ..integrators import RK4, Midpoint, SemiImplicitEuler
from ..plants.pinocchio_plant import PinocchioPlant
from . import core, mode, why_unavailable

#: Most gains a law with an engine twin has (CTSM's five).
MAX_GAINS = 5
#: The integrators with a C++ twin (src/engine/integrator.hpp), by index.
INTEGRATORS = (RK4, Midpoint, SemiImplicitEuler)


def engine_law(controller) -> int | None:
    """Return the index of the controller's C++ twin, or None."""
    return type(controller).__dict__.get("_engine_law")


def dynamics(robot):
    """Return the engine's handle on a Robot's dynamics (cached on it)."""
    handle = robot._engine_dynamics
    if handle is None:
        handle = core().Dynamics(
            robot.model,
            robot.damping,
            robot.coulomb_friction,
            robot.coulomb_velocity,
            robot.has_mimic,
        )
        robot._engine_dynamics = handle
    return handle


def gains(controller) -> np.ndarray:
    """Return the controller's gains as rows (MAX_GAINS, nv), zero-padded.

    The rows follow ``gain_names``, the order the C++ twin reads them in.
    """
    nv = controller.robot.nv
    out = np.zeros((MAX_GAINS, nv))
    for j, name in enumerate(controller.gain_names):
        out[j] = np.broadcast_to(np.asarray(getattr(controller, name)), nv)
    return out


def single_state_law(controller):
    """Return the engine's torque for one state, or None (NumPy path).

    Returns:
        ``(handle, into)``: the robot's dynamics handle it was built on
        and ``into(q, v, q_d, v_d, a_d, state, out) -> bool``.
    """
    law = engine_law(controller)
    if law is None or mode() == "numpy":
        return None
    if core() is None:
        return None
    handle = dynamics(controller.robot)
    return handle, core().Law(handle, law, gains(controller)).into


def why_not(plant, controllers, dt) -> str | None:
    """Return why the engine cannot run this rollout at period ``dt``.

    Returns:
        The reason, or None if the engine can run it.
    """
    if type(plant) is not PinocchioPlant:
        return f"the plant is a {type(plant).__name__}, not a PinocchioPlant"
    if type(plant.integrator) not in INTEGRATORS:
        return (
            f"the plant integrates with {plant.integrator!r}; the engine "
            f"has {', '.join(cls.name for cls in INTEGRATORS)}"
        )
    if not plant.robot.fully_actuated:
        return (
            f"joints {', '.join(plant.robot.unactuated)} have no actuator; "
            f"the engine applies every torque"
        )
    if plant.steps_exponentially(dt):
        return (
            "the plant integrates its stiff damping and friction with "
            "exponential RK4 (dissipation="
            f"{plant.dissipation!r}); the engine has the explicit steps"
        )
    robot = controllers[0].robot
    for c in {id(c): c for c in controllers}.values():
        if engine_law(c) is None:
            return f"{type(c).__name__} has no C++ twin in the engine"
        if c.robot is not robot:
            return "the members' controllers are built on different robots"
    if core() is None:
        return f"the engine is not available: {why_unavailable()}"
    return None


def choose(plant, controllers, dt, engine="auto"):
    """Return the engine's Plan for this rollout at ``dt``, or None (NumPy).

    Raises:
        SettingError: If ``engine="cpp"`` and the engine cannot run it.
    """
    wanted = mode(engine)
    if wanted == "numpy":
        return None
    reason = why_not(plant, controllers, dt)
    if reason is None:
        from ._loop import Plan

        return Plan(plant, controllers)
    if wanted == "cpp":
        raise SettingError(
            f"engine='cpp' cannot run this rollout: {reason}; use "
            f"engine='auto' to fall back to NumPy"
        )
    return None
