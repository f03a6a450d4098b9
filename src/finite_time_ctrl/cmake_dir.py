"""Print the CMAKE_PREFIX_PATH of the C++ library: ``python -m`` this.

::

    cmake -DCMAKE_PREFIX_PATH="$(python -m finite_time_ctrl.cmake_dir)" ..

It prints the package directory of ``finite_time_ctrl`` and the prefix of
the ``pin`` wheel's Pinocchio it is built against, as one CMake list
(``;``-separated). See :func:`finite_time_ctrl.engine.cmake_dir`.
"""

from __future__ import annotations

import sys

from .engine import cmake_dir, cmeel_prefix
from .exceptions import SettingError


def main() -> int:
    """Print the prefixes, or why the library is not installed."""
    try:
        print(f"{cmake_dir()};{cmeel_prefix()}")
    except SettingError as err:
        print(f"finite_time_ctrl.cmake_dir: {err}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
