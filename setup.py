"""Build of the optional C extension and the bundled URDFs.

Everything else is declared in pyproject.toml. ``finite_time_ctrl._kernels``
is optional: where it does not compile the package still installs and runs
its NumPy path (``finite_time_ctrl._fast``).
"""

import shutil
from pathlib import Path

from setuptools import Extension, setup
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


kernels = Extension(
    "finite_time_ctrl._kernels",
    sources=["src/finite_time_ctrl/_kernels.c"],
    # Same bits as NumPy: no fused multiply-add, no fast-math reordering.
    extra_compile_args=["-O2", "-ffp-contract=off", "-fno-fast-math"],
    optional=True,
)

setup(ext_modules=[kernels], cmdclass={"build_py": BuildPyWithRobots})
