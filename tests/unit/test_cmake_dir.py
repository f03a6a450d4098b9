"""finite_time_ctrl.cmake_dir names the installed C++ library's package."""

from __future__ import annotations

import subprocess
import sys
import types
from pathlib import Path

import pytest

from finite_time_ctrl import engine
from finite_time_ctrl.exceptions import SettingError


@pytest.mark.skipif(not engine.available(), reason="the engine is not built")
def test_it_prints_the_package_and_pinocchios_prefix():
    out = subprocess.run(
        [sys.executable, "-m", "finite_time_ctrl.cmake_dir"],
        check=True,
        capture_output=True,
        text=True,
    ).stdout.strip()
    package, prefix = (Path(p) for p in out.split(";"))
    assert (package / "finite_time_ctrlConfig.cmake").is_file()
    assert (package / "finite_time_ctrlTargets.cmake").is_file()
    assert (package.parents[1] / "libfinite_time_ctrl.so").is_file()
    header = package.parents[2] / "include/finite_time_ctrl/control_loop.hpp"
    assert header.is_file()
    assert list(prefix.glob("lib/cmake/pinocchio/pinocchioConfig.cmake"))


def test_without_the_engine_it_says_why(monkeypatch):
    info = types.SimpleNamespace(BUILT=False, REASON="no compiler was found")
    real = engine.importlib.import_module
    monkeypatch.setattr(
        engine.importlib,
        "import_module",
        lambda name: info if name.endswith("_build_info") else real(name),
    )
    with pytest.raises(SettingError, match="no compiler was found"):
        engine.cmake_dir()
    from finite_time_ctrl import cmake_dir

    assert cmake_dir.main() == 1
