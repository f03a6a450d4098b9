"""Build a CMake project against the installed C++ library, for the tests.

The project is configured with ``python -m finite_time_ctrl.cmake_dir``'s
prefixes (the wheel's ``finite_time_ctrlConfig.cmake`` and the pin wheel's
Pinocchio), with Ninja where there is one and compile commands exported,
and built on two jobs with the system compiler.
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys

import pytest

from finite_time_ctrl.engine import available

#: Skip a test module that builds C++ where it cannot, saying why.
needs_cmake = [
    pytest.mark.skipif(
        shutil.which("cmake") is None
        or (shutil.which("c++") or shutil.which("g++")) is None,
        reason="needs cmake and a C++ compiler on PATH (CI has both)",
    ),
    pytest.mark.skipif(
        not available(), reason="the C++ library was not built here"
    ),
]


def run(cmd) -> str:
    """Run ``cmd``; return its output, or fail the test with it."""
    done = subprocess.run(
        [str(c) for c in cmd],
        capture_output=True,
        text=True,
        timeout=600,
        env={**os.environ, "CMAKE_BUILD_PARALLEL_LEVEL": "2"},
    )
    if done.returncode != 0:
        pytest.fail(
            f"{' '.join(map(str, cmd))} failed ({done.returncode}):\n"
            f"{done.stdout}\n{done.stderr}"
        )
    return done.stdout


def build(source, build_dir) -> list:
    """Configure and build ``source`` in ``build_dir``; return its commands.

    Returns:
        The compile commands (``compile_commands.json``).
    """
    prefix = run([sys.executable, "-m", "finite_time_ctrl.cmake_dir"])
    generator = ["-G", "Ninja"] if shutil.which("ninja") else []
    run(
        [
            "cmake",
            "-S",
            source,
            "-B",
            build_dir,
            *generator,
            f"-DCMAKE_PREFIX_PATH={prefix.strip()}",
            "-DCMAKE_EXPORT_COMPILE_COMMANDS=ON",
        ]
    )
    run(["cmake", "--build", build_dir, "-j", "2"])
    return json.loads((build_dir / "compile_commands.json").read_text())
