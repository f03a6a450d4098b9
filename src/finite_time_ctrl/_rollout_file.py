"""Reading a rollout file without trusting it (``Rollout.load``).

The metadata is read first, then each array's ``.npy`` header: the shapes
must agree with each other and with the metadata (``N`` samples, at most
``t_final / dt + 1`` of them when the settings give both; ``nq`` columns,
``len(q0)`` when given; ``nv`` columns), the dtypes must be real numbers,
and the total must fit in ``max_bytes``. Only then is any array inflated.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np

from ._npz import NpzArchive, check_real
from .exceptions import RolloutFileError

#: Largest rollout :meth:`~finite_time_ctrl.Rollout.load` inflates, all
#: arrays together [bytes]; raise it with ``max_bytes=``. 2 GiB holds
#: 13 million samples of a 2-joint arm.
MAX_ROLLOUT_BYTES = 2 * 2**30
#: Largest metadata record read [bytes] (JSON, as a numpy unicode scalar).
MAX_META_BYTES = 4 * 2**20
#: Arrays with a configuration column per nq; the others have nv.
_NQ_ARRAYS = ("q", "q_d")
_WHAT = "rollout written by Rollout.save"
#: Settings that readers (``ftc view``, ``Rollout.dt``) use, with the JSON
#: types they must have when present (``None`` is always allowed).
_SETTING_TYPES = {
    "dt": (int, float),
    "t_final": (int, float),
    "controller": (str,),
    # A description (dict) since 0.2; earlier files named the robot.
    "plant": (str, dict),
    "robot": (str,),
    "plant_urdf": (str,),
    "plant_package_dirs": (list,),
    "plant_load": (dict,),
    "q0": (list,),
}
#: Entries of ``settings["plant_load"]`` that ``ftc view`` reads, with
#: their JSON types (``None`` is always allowed).
_LOAD_TYPES = {
    "name": (str,),
    "urdf": (str,),
    "locked_joints": (list,),
    "q_locked": (list,),
    "actuation": (str,),
}


def _fail(path, reason: str) -> RolloutFileError:
    return RolloutFileError(f"{path}: {reason}; expected a {_WHAT}")


def _read_meta(path, archive: NpzArchive) -> dict:
    header = archive.header("meta")
    if header.dtype.kind != "U" or header.shape != ():
        raise _fail(
            path,
            f"meta has dtype {header.dtype.str!r} and shape {header.shape}; "
            "it must be one unicode string of JSON",
        )
    if header.nbytes > MAX_META_BYTES:
        raise _fail(
            path,
            f"meta declares {header.nbytes} bytes, more than the limit of "
            f"{MAX_META_BYTES} bytes",
        )
    text = str(archive.read(header))
    try:
        meta = json.loads(text)
    except (ValueError, RecursionError) as err:
        reason = (
            "is nested too deeply"
            if isinstance(err, RecursionError)
            else f"is not JSON ({err})"
        )
        raise _fail(path, f"meta {reason}") from None
    types = {
        "settings": dict,
        "success": bool,
        "status": int,
        "message": str,
    }
    if not isinstance(meta, dict):
        raise _fail(path, f"meta is a JSON {type(meta).__name__}, not object")
    for key, kind in types.items():
        if key not in meta:
            raise _fail(path, f"meta lacks the key {key!r}")
        value = meta[key]
        if not isinstance(value, kind) or (
            kind is int and isinstance(value, bool)
        ):
            raise _fail(
                path,
                f"meta[{key!r}] must be a {kind.__name__}; got "
                f"{type(value).__name__}",
            )
    for key, kinds in _SETTING_TYPES.items():
        value = meta["settings"].get(key)
        if value is None:
            continue
        if not isinstance(value, kinds) or isinstance(value, bool):
            names = " or ".join(k.__name__ for k in kinds)
            raise _fail(
                path,
                f"settings[{key!r}] must be a {names} or null; got "
                f"{type(value).__name__}",
            )
    dirs = meta["settings"].get("plant_package_dirs") or []
    if not all(isinstance(d, str) for d in dirs):
        raise _fail(path, "settings['plant_package_dirs'] must list strings")
    load = meta["settings"].get("plant_load") or {}
    for key, kinds in _LOAD_TYPES.items():
        value = load.get(key)
        if value is not None and not isinstance(value, kinds):
            names = " or ".join(k.__name__ for k in kinds)
            raise _fail(
                path,
                f"settings['plant_load'][{key!r}] must be a {names} or "
                f"null; got {type(value).__name__}",
            )
    if not all(isinstance(j, str) for j in load.get("locked_joints") or []):
        raise _fail(
            path, "settings['plant_load']['locked_joints'] must list strings"
        )
    return meta


def _positive(settings, key):
    value = settings.get(key)
    if isinstance(value, (int, float)) and not isinstance(value, bool):
        if math.isfinite(value) and value > 0:
            return float(value)
    return None


def _check_shapes(path, headers, settings) -> None:
    t = headers["t"]
    if len(t.shape) != 1 or t.shape[0] < 1:
        raise _fail(path, f"t has shape {t.shape}; expected (N,), N >= 1")
    n = t.shape[0]
    dt, t_final = _positive(settings, "dt"), _positive(settings, "t_final")
    ratio = t_final / dt if dt and t_final else math.inf
    if math.isfinite(ratio):
        # t_final / dt + 1 samples for a complete rollout, one more for
        # rounding; a decimated or failed rollout has fewer.
        most = math.floor(ratio + 1e-6) + 2
        if n > most:
            raise _fail(
                path,
                f"t has {n} samples but its settings (dt={dt!r}, "
                f"t_final={t_final!r}) explain at most {most}",
            )
    groups = {"nq": {}, "nv": {}}
    for name, header in headers.items():
        if name == "t":
            continue
        key = "nq" if name in _NQ_ARRAYS else "nv"
        shape = header.shape
        if len(shape) != 2 or shape[0] != n or shape[1] < 1:
            raise _fail(
                path, f"{name} has shape {shape}; expected ({n}, {key})"
            )
        groups[key][name] = shape[1]
    q0 = settings.get("q0")
    for key, widths in groups.items():
        # The width most arrays share (len(q0) for nq, when saved) is the
        # robot's; an array that differs is the one reported.
        counts = list(widths.values())
        width = max(counts, key=counts.count)
        source = f"{key}={width}, the width of most arrays"
        if key == "nq" and isinstance(q0, list):
            width, source = len(q0), f"nq={len(q0)}, len(settings['q0'])"
        for name, got in widths.items():
            if got != width:
                raise _fail(
                    path,
                    f"{name} has shape {headers[name].shape}; expected "
                    f"({n}, {width}) ({source})",
                )


def read_rollout(path, names, max_bytes: int) -> dict:
    """Return the keyword arguments of ``Rollout(...)`` read from ``path``.

    Args:
        path: The ``.npz`` file.
        names: Names of the arrays every rollout holds.
        max_bytes: Largest total size of the arrays once read [bytes].

    Raises:
        FileNotFoundError: If the file does not exist.
        RolloutFileError: If the file is not a rollout: not a zip of
            ``.npy`` arrays, truncated, missing an array or a metadata
            key, with arrays of non-real dtypes, with shapes that disagree
            with each other or with the metadata, larger than
            ``max_bytes``, or a successful rollout holding non-finite
            numbers.
    """
    path = Path(path)
    if not path.exists():
        raise FileNotFoundError(f"rollout file not found: {path}")
    with NpzArchive(path, RolloutFileError, _WHAT) as archive:
        missing = [n for n in (*names, "meta") if n not in archive.names]
        if missing:
            raise RolloutFileError(
                f"{path} is not a finite_time_ctrl rollout: it lacks "
                f"{', '.join(missing)}"
            )
        meta = _read_meta(path, archive)
        optional = [n for n in ("saturated",) if n in archive.names]
        headers = {n: archive.header(n) for n in (*names, *optional)}
        for name, header in headers.items():
            check_real(archive, header, "b" if name == "saturated" else "iuf")
        _check_shapes(path, headers, meta["settings"])
        total = sum(h.nbytes for h in headers.values())
        if total > max_bytes:
            raise _fail(
                path,
                f"its arrays take {total} bytes once read, more than the "
                f"limit of {max_bytes} bytes; pass max_bytes= to read it",
            )
        arrays = {}
        for name, header in headers.items():
            array = archive.read(header)
            arrays[name] = (
                array if name == "saturated" else array.astype(float)
            )
    t = arrays["t"]
    if not np.all(np.isfinite(t)) or np.any(np.diff(t) <= 0):
        raise _fail(path, "t must be finite and strictly increasing")
    if meta["success"]:
        for name in names:
            if not np.all(np.isfinite(arrays[name])):
                raise _fail(
                    path,
                    f"it says success=True but {name} holds non-finite values",
                )
    return dict(
        **arrays,
        settings=meta["settings"],
        success=meta["success"],
        status=meta["status"],
        message=meta["message"],
    )
