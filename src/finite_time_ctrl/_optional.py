"""Optional packages: what needs each, and the command that installs it.

A feature that needs one imports it through :func:`require`, which raises
a :class:`~finite_time_ctrl.exceptions.MissingPackageError` naming the
feature and the ``pip install`` command; ``ftc`` prints it as one line
(exit status 2). :func:`missing_package` recognises the same absence in an
``ImportError`` raised elsewhere, so that ``ftc`` never reports a missing
optional package as a bug of the library.
"""

from __future__ import annotations

import importlib

from .exceptions import MissingPackageError

#: Each optional package (its import name) and the extra that installs it.
OPTIONAL = {
    "mujoco": "mujoco",
    "distributed": "cluster",
    "playwright": "test",
    "line_profiler": "bench",
    "pink": "cartesian",
    "qpsolvers": "cartesian",
    "IPython": "notebook",
}


def install_command(package: str) -> str:
    """Return the command that installs an optional package.

    Args:
        package: Its import name, a key of :data:`OPTIONAL`.
    """
    return f'pip install "finite_time_ctrl[{OPTIONAL[package]}]"'


def require(package: str, feature: str):
    """Import an optional package, or say how to install it.

    Args:
        package: Its import name, a key of :data:`OPTIONAL`.
        feature: What needs it, for the message (``"--plant mujoco"``).

    Returns:
        The module.

    Raises:
        MissingPackageError: If it is not installed.
    """
    try:
        return importlib.import_module(package)
    except ImportError as err:
        raise MissingPackageError(
            f"{feature} needs {package}, which is not installed: "
            f"{install_command(package)}"
        ) from err


def missing_package(err: BaseException) -> str | None:
    """Return the one-line message for a missing optional package, or None.

    Args:
        err: An exception; it and its causes are searched for the
            ``ModuleNotFoundError`` of a package in :data:`OPTIONAL`.
    """
    seen = err
    while seen is not None:
        if isinstance(seen, ModuleNotFoundError):
            top = (seen.name or "").split(".")[0]
            if top in OPTIONAL:
                text = " ".join(str(err).split())
                if "pip install" in text:
                    return text
                return f"{top} is not installed: {install_command(top)}"
        seen = seen.__cause__ or seen.__context__
    return None
