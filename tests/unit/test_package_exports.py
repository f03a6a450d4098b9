"""The package's public names, imported on first use."""

from __future__ import annotations

import finite_time_ctrl as ftc


def test_every_public_name_resolves_and_is_listed_once():
    assert set(ftc.__all__) == set(ftc._EXPORTS) | {"__version__"}
    assert len(ftc.__all__) == len(set(ftc.__all__))
    for name in ftc.__all__:
        assert getattr(ftc, name) is not None, name
    assert ftc.FIDC is ftc.controllers.FIDC
    assert set(ftc.__all__) <= set(dir(ftc))


def test_an_unknown_name_is_an_attribute_error():
    try:
        ftc.no_such_name  # noqa: B018
    except AttributeError as err:
        assert "no_such_name" in str(err)
    else:
        raise AssertionError("no AttributeError")


def test_a_submodule_never_hides_the_public_name_it_shares():
    """``finite_time_ctrl.simulate`` is the function, imported or not."""
    import importlib
    import subprocess
    import sys

    importlib.import_module("finite_time_ctrl.simulate")
    assert callable(ftc.simulate) and ftc.simulate.__name__ == "simulate"
    # In a fresh interpreter, the submodule imported first.
    code = (
        "import finite_time_ctrl.simulate, finite_time_ctrl as f; "
        "print(f.simulate.__name__, type(f.simulate).__name__)"
    )
    done = subprocess.run(
        [sys.executable, "-c", code],
        capture_output=True,
        text=True,
        check=True,
        timeout=120,
    )
    assert done.stdout.split() == ["simulate", "function"]
