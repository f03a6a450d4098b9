"""The bundled URDFs go into the wheel; everything else is pyproject.toml.

``robots/*.urdf`` at the repository root (where a checkout finds them) is
copied into the package as ``finite_time_ctrl/robots`` when the wheel is
built.
"""

import shutil
from pathlib import Path

from setuptools import setup
from setuptools.command.build_py import build_py


class BuildPyWithRobots(build_py):
    """Copy the repository's robots/*.urdf into the package as robots/."""

    def run(self):
        """Build the Python files, then add the URDFs."""
        super().run()
        target = Path(self.build_lib) / "finite_time_ctrl" / "robots"
        target.mkdir(parents=True, exist_ok=True)
        for urdf in sorted(Path("robots").glob("*.urdf")):
            shutil.copy2(urdf, target / urdf.name)


setup(cmdclass={"build_py": BuildPyWithRobots})
