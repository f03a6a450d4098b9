"""Reading a TOML file the user wrote: bounded, named, its keys checked.

``ftc study`` specs and ``ftc compare`` scenario files are both read here.
"""

from __future__ import annotations

import sys
from pathlib import Path

from .exceptions import SettingError

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover - Python 3.10
    import tomli as tomllib

#: Largest file read [bytes]: pages of text, never a stray binary.
MAX_BYTES = 1 << 20


def read_toml(path, what: str, keys) -> dict:
    """Return the top-level table of a TOML file.

    Args:
        path: The file.
        what: What it is, for messages (``"study spec"``).
        keys: The top-level keys it may have.

    Raises:
        FileNotFoundError: If the file does not exist (the message names
            it).
        SettingError: If it is larger than :data:`MAX_BYTES`, is not
            TOML, or has a key outside ``keys``.
    """
    path = Path(path)
    try:
        size = path.stat().st_size
    except FileNotFoundError:
        raise FileNotFoundError(f"{what} not found: {path}") from None
    if size > MAX_BYTES:
        raise SettingError(
            f"{path}: a {what} is at most {MAX_BYTES} bytes; got {size}"
        )
    try:
        spec = tomllib.loads(path.read_text(encoding="utf-8"))
    except (tomllib.TOMLDecodeError, UnicodeDecodeError) as err:
        raise SettingError(f"{path} is not a TOML {what}: {err}") from None
    unknown = sorted(set(spec) - set(keys))
    if unknown:
        raise SettingError(
            f"{path}: unknown keys {unknown}; a {what} takes {sorted(keys)}"
        )
    return spec


def table(spec: dict, key: str, path) -> dict:
    """Return ``spec[key]`` (empty if absent), which must be a table."""
    value = spec.get(key, {})
    if not isinstance(value, dict):
        raise SettingError(f"{path}: {key} must be a table; got {value!r}")
    return value
