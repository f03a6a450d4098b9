"""The architecture is checked, not only described.

The import-linter contracts of ``pyproject.toml`` (the loop's layers, from
the command line down to the model) run here, and a scan of the source
checks that no module reaches into another's private names: what a module
uses of another is that module's public API (private submodules of a
package are its own business).
"""

from __future__ import annotations

import ast
import subprocess
import sys
from pathlib import Path

import finite_time_ctrl

ROOT = Path(__file__).resolve().parents[2]
PACKAGE = Path(finite_time_ctrl.__file__).resolve().parent
#: Underscored attributes of the standard library's types (NamedTuple).
PUBLIC_UNDERSCORED = {"_replace", "_asdict", "_fields", "_make"}


def test_the_import_contracts_hold():
    run = subprocess.run(
        [
            sys.executable,
            "-c",
            "import sys; from importlinter.cli import lint_imports_command;"
            " sys.argv = ['lint-imports', '--config', sys.argv[1],"
            " '--no-cache']; lint_imports_command()",
            str(ROOT / "pyproject.toml"),
        ],
        capture_output=True,
        text=True,
        cwd=ROOT,
        timeout=300,
    )
    assert run.returncode == 0, run.stdout + run.stderr
    assert "Contracts: 1 kept, 0 broken." in run.stdout


def _sources():
    return sorted(PACKAGE.rglob("*.py"))


def _private(name: str) -> bool:
    return name.startswith("_") and not name.startswith("__")


def _defined_names(tree) -> set[str]:
    """Names a module defines: functions, classes, attributes it sets."""
    out = set()
    for node in ast.walk(tree):
        if isinstance(node, (ast.FunctionDef, ast.ClassDef)):
            out.add(node.name)
        elif isinstance(node, ast.Attribute) and isinstance(
            node.ctx, ast.Store
        ):
            out.add(node.attr)
        elif isinstance(node, ast.Name) and isinstance(node.ctx, ast.Store):
            out.add(node.id)
        elif isinstance(node, ast.arg):
            out.add(node.arg)
    return out


def _package_of(path, node):
    """The folder a ``from ... import`` reads from (None: not ours)."""
    if node.level == 0:
        parts = (node.module or "").split(".")
        if parts[0] != "finite_time_ctrl":
            return None
        base = PACKAGE.joinpath(*parts[1:])
    else:
        base = path.parent
        for _ in range(node.level - 1):
            base = base.parent
        if node.module:
            base = base.joinpath(*node.module.split("."))
    return base


def test_no_module_imports_a_private_name_of_another():
    """``from .x import _helper`` ties a module to another's internals.

    A private submodule imported from within its own package (``from .
    import _scene`` in the viewer, ``from .. import _sizing`` in the
    study's executors) is allowed: that is what it is for.
    """
    found = []
    for path in _sources():
        tree = ast.parse(path.read_text())
        for node in ast.walk(tree):
            if not isinstance(node, ast.ImportFrom):
                continue
            base = _package_of(path, node)
            if base is None:
                continue
            for alias in node.names:
                if not _private(alias.name):
                    continue
                is_module = (base / f"{alias.name}.py").is_file() or (
                    base / alias.name
                ).is_dir()
                if is_module and path.is_relative_to(base):
                    continue  # a package's private module, used inside it
                where = path.relative_to(PACKAGE)
                found.append(f"{where}:{node.lineno}: {alias.name}")
    assert not found, found


def test_no_module_reads_a_private_attribute_defined_elsewhere():
    """``robot._inverse_dynamics(...)`` from a law was the extension API.

    An underscored attribute read on anything but ``self`` or ``cls``,
    whose name this library defines only in other modules, is another
    module's internals (third-party private names are not ours to judge
    here, and a module's own private classes are its own).
    """
    trees = {path: ast.parse(path.read_text()) for path in _sources()}
    defined = {path: _defined_names(tree) for path, tree in trees.items()}
    everywhere = set().union(*defined.values())
    found = []
    for path, tree in trees.items():
        for node in ast.walk(tree):
            if not (
                isinstance(node, ast.Attribute)
                and isinstance(node.ctx, ast.Load)
                and _private(node.attr)
                and node.attr not in PUBLIC_UNDERSCORED
            ):
                continue
            owner = node.value
            if isinstance(owner, ast.Name) and owner.id in ("self", "cls"):
                continue
            if node.attr in everywhere and node.attr not in defined[path]:
                where = path.relative_to(PACKAGE)
                found.append(f"{where}:{node.lineno}: {ast.unparse(node)}")
    assert not found, found


#: The one module outside the command line that may touch signals: the
#: process pool's initializer, which leaves Ctrl-C of its own worker
#: processes to their parent.
SIGNALS_ALLOWED = {"study/executors/process_pool.py"}


def _imports_signal(tree) -> bool:
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            if any(a.name.split(".")[0] == "signal" for a in node.names):
                return True
        elif isinstance(node, ast.ImportFrom) and node.level == 0:
            if (node.module or "").split(".")[0] == "signal":
                return True
    return False


def test_only_the_command_line_handles_signals():
    """Library functions never install process-wide handlers: a step that
    must not be cut short is marked (``_critical.critical``) and ``ftc``'s
    handlers (``cli._signals``) wait for it; a user's own script keeps the
    handlers it set."""
    offenders = []
    for path in _sources():
        rel = path.relative_to(PACKAGE).as_posix()
        if rel.startswith("cli/") or rel in SIGNALS_ALLOWED:
            continue
        if _imports_signal(ast.parse(path.read_text(), str(path))):
            offenders.append(rel)
    assert offenders == [], offenders
    # The scan sees an import where there is one.
    assert _imports_signal(ast.parse("import os, signal"))
    assert _imports_signal(ast.parse("from signal import SIGINT"))
    assert not _imports_signal(ast.parse("from .cli import _signals"))
