"""The engine tests need the compiled engine: CI fails without it.

Outside CI (a source tree run without ``pip install .``) they are skipped
with the reason the engine gives; in CI (``CI=true``) a missing engine is
a failure, so a green CI run means the engine was built and ran.
"""

from __future__ import annotations

import os

import pytest

from finite_time_ctrl import engine


@pytest.fixture(autouse=True)
def _engine_built():
    if not engine.available():
        reason = engine.why_unavailable()
        if os.environ.get("CI"):
            pytest.fail(f"the compiled engine is not available: {reason}")
        pytest.skip(f"the compiled engine is not available: {reason}")
