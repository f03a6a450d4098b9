"""MuJoCo's C loop for bench_peers' computed-torque rollout.

``peers/mujoco_loop.c`` runs :class:`bench_peers.MujocoPanda`'s rollout
(the same Panda URDF text, reference, FIDC gains, ``mj_inverse`` torque
held over ``mj_step``, RK4 at 1 ms, 5 s) with the loop in C, against the
``libmujoco`` and headers of the installed ``mujoco`` wheel. It is
compiled here at benchmark time with the system ``cc`` (``-O2``, no
``-march=native``), into ``benchmarks/.build/<hash>/`` (gitignored), once
per source, wheel and compiler.

* :func:`us_per_step` runs the compiled program: the median microseconds
  per control step over several rollouts timed inside C, after checking
  that its final state agrees with MuJoCo's Python loop.
* :class:`CLoop` is the same rollout from the shared-library build,
  called through ctypes (one call per rollout), for runners that time it
  round-robin with other cases (``bench_peers.MujocoPandaC``).
* :func:`agreement` is the check: the largest difference of the final
  ``qpos``/``qvel`` between the C and the Python loop.

Run ``python benchmarks/_mujoco_c.py`` for the figures.
"""

from __future__ import annotations

import ctypes
import functools
import hashlib
import json
import os
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

import bench_peers
import numpy as np

HERE = Path(__file__).resolve().parent
SOURCE = HERE / "peers" / "mujoco_loop.c"
BUILD = HERE / ".build"
#: No -march=native: the figure should not depend on the build host's ISA
#: extensions any more than the wheel's own libmujoco does.
CFLAGS = ("-O2", "-std=c11", "-Wall")
#: The C and the Python loop run the same MuJoCo calls; only the law's
#: ``pow`` differs (libm against NumPy's), by an ulp or so per step.
TOLERANCE = 1e-9


class Unavailable(RuntimeError):
    """The C loop cannot be built here; the message says why."""


def _mujoco_dir() -> Path:
    try:
        import mujoco
    except ImportError as exc:
        raise Unavailable("mujoco is not installed") from exc
    return Path(mujoco.__file__).resolve().parent


def _compiler() -> str:
    cc = shutil.which(os.environ.get("CC", "cc"))
    if cc is None:
        raise Unavailable("no C compiler (cc, or $CC) on PATH")
    return cc


def _library(mjdir: Path) -> Path:
    libs = sorted(mjdir.glob("libmujoco.so*"))
    if not libs:
        raise Unavailable(f"the mujoco wheel has no libmujoco.so in {mjdir}")
    return libs[0]


@functools.lru_cache(maxsize=None)
def build() -> tuple[Path, Path]:
    """Compile (or reuse) the program and the shared library.

    Returns:
        The paths of the program and of the shared library.

    Raises:
        Unavailable: no mujoco, no compiler, no headers, or the build
            failed (the compiler's output is in the message).
    """
    mjdir = _mujoco_dir()
    include = mjdir / "include"
    if not (include / "mujoco" / "mujoco.h").is_file():
        raise Unavailable(f"the mujoco wheel has no headers in {include}")
    lib = _library(mjdir)
    cc = _compiler()
    try:
        cc_version = subprocess.run(
            [cc, "--version"], capture_output=True, text=True, check=True
        ).stdout
    except (OSError, subprocess.CalledProcessError) as exc:
        raise Unavailable(f"{cc} --version failed: {exc}") from exc
    key = hashlib.sha256(
        "\0".join(
            (SOURCE.read_text(), str(lib), cc, cc_version, *CFLAGS)
        ).encode()
    ).hexdigest()[:16]
    out = BUILD / key
    program, shared = out / "mujoco_loop", out / "libmujoco_loop.so"
    if program.is_file() and shared.is_file():
        return program, shared
    BUILD.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(dir=BUILD, prefix="tmp-"))
    link = [
        f"-L{mjdir}",
        f"-l:{lib.name}",
        f"-Wl,-rpath,{mjdir}",
        "-lm",
    ]
    common = [cc, *CFLAGS, f"-I{include}", str(SOURCE)]
    for cmd in (
        [*common, "-o", str(tmp / program.name), *link],
        [
            *common,
            "-DMJL_NO_MAIN",
            "-shared",
            "-fPIC",
            "-o",
            str(tmp / shared.name),
            *link,
        ],
    ):
        res = subprocess.run(cmd, capture_output=True, text=True)
        if res.returncode != 0:
            shutil.rmtree(tmp, ignore_errors=True)
            raise Unavailable(
                f"compiling {SOURCE.name} failed:\n{' '.join(cmd)}\n"
                f"{res.stderr}"
            )
    try:
        tmp.rename(out)
    except OSError:  # another process built it meanwhile
        shutil.rmtree(tmp, ignore_errors=True)
    return program, shared


def why_unavailable() -> str | None:
    """Return why the C loop cannot run here, or None if it can."""
    try:
        build()
    except Unavailable as exc:
        return str(exc)
    return None


@functools.lru_cache(maxsize=None)
def _case() -> bench_peers.MujocoPanda:
    case = bench_peers.MujocoPanda()
    case.setup("panda")
    return case


@functools.lru_cache(maxsize=None)
def _inputs() -> tuple[Path, Path]:
    """Write the model and the rollout's inputs for the program."""
    case = _case()
    program, _ = build()
    model = program.parent / "panda_stripped.urdf"
    model.write_text(bench_peers._panda_mjcf_urdf())
    rq, rv, ra = (np.ascontiguousarray(x, dtype=np.float64) for x in case.ref)
    data = program.parent / "panda_fidc.bin"
    with open(data, "wb") as f:
        f.write(np.array([bench_peers.N_STEPS, case.m.nv], np.int32))
        f.write(np.array([bench_peers.DT, case.a1, case.a2], np.float64))
        for x in (case.q0, case.Kp, case.Kd, rq, rv, ra):
            f.write(np.ascontiguousarray(x, dtype=np.float64).tobytes())
    return model, data


def run_program(repeats: int = 21) -> dict:
    """Run the compiled program; return its JSON report.

    The program times ``repeats`` rollouts (after one untimed), each with
    ``clock_gettime`` around the whole rollout, and reports the median,
    min and max microseconds per control step and the final state.
    """
    program, _ = build()
    model, data = _inputs()
    res = subprocess.run(
        [str(program), str(model), str(data), str(int(repeats))],
        capture_output=True,
        text=True,
    )
    if res.returncode != 0:
        raise RuntimeError(f"{program.name} failed: {res.stderr}")
    return json.loads(res.stdout)


def _python_final_state() -> np.ndarray:
    case = _case()
    case.run()
    return np.concatenate([case.d.qpos, case.d.qvel])


def agreement() -> float:
    """Largest |difference| of the final qpos, qvel: C against Python.

    Both run the whole 5 s rollout once (about 0.1 s for the Python loop).
    """
    c = np.array(run_program(repeats=1)["state"])
    return float(np.max(np.abs(c - _python_final_state())))


def us_per_step(repeats: int = 21, check: bool = True) -> float | None:
    """Median microseconds per control step of MuJoCo's C loop.

    Args:
        repeats: timed 5 s rollouts, inside one run of the program.
        check: first require that the C loop's final state agrees with
            MuJoCo's Python loop to :data:`TOLERANCE`.

    Returns:
        The median, or None when the loop cannot be built here (the
        reason is printed on stderr; :func:`why_unavailable` returns it).
    """
    reason = why_unavailable()
    if reason is not None:
        print(f"MuJoCo C loop skipped: {reason}", file=sys.stderr)
        return None
    if check:
        diff = agreement()
        if not diff <= TOLERANCE:
            raise AssertionError(
                f"MuJoCo's C loop ends {diff:.3g} away from its Python "
                f"loop (tolerance {TOLERANCE:g})"
            )
    return run_program(repeats)["us_per_step_median"]


class CLoop:
    """The C rollout through ctypes: one call per 5 s rollout."""

    def __init__(self):
        """Load the shared library and the model; copy the inputs."""
        _, shared = build()
        model, _ = _inputs()
        case = _case()
        lib = ctypes.CDLL(str(shared))
        lib.mjl_load.restype = ctypes.c_void_p
        lib.mjl_load.argtypes = [
            ctypes.c_char_p,
            ctypes.c_double,
            ctypes.c_char_p,
            ctypes.c_int,
        ]
        lib.mjl_free.argtypes = [ctypes.c_void_p]
        lib.mjl_nv.argtypes = [ctypes.c_void_p]
        dp = ctypes.POINTER(ctypes.c_double)
        lib.mjl_rollout.restype = None
        lib.mjl_rollout.argtypes = [
            ctypes.c_void_p,
            ctypes.c_int,
            *([dp] * 6),
            ctypes.c_double,
            ctypes.c_double,
            dp,
            dp,
        ]
        err = ctypes.create_string_buffer(1000)
        sim = lib.mjl_load(str(model).encode(), bench_peers.DT, err, 1000)
        if not sim:
            raise RuntimeError(f"mj_loadXML: {err.value.decode()}")
        self._lib, self._sim = lib, ctypes.c_void_p(sim)
        nv = lib.mjl_nv(self._sim)
        assert nv == case.m.nv, (nv, case.m.nv)
        n = bench_peers.N_STEPS
        self._keep = [
            np.ascontiguousarray(x, dtype=np.float64)
            for x in (case.q0, *case.ref, case.Kp, case.Kd)
        ]
        self.Q = np.empty((n + 1, nv))
        self.state = np.empty(2 * nv)
        ptr = [x.ctypes.data_as(dp) for x in self._keep]
        self._args = (
            self._sim,
            n,
            *ptr,
            case.a1,
            case.a2,
            self.Q.ctypes.data_as(dp),
            self.state.ctypes.data_as(dp),
        )

    def rollout(self) -> np.ndarray:
        """Run the 5 s rollout; return the positions at every step."""
        self._lib.mjl_rollout(*self._args)
        return self.Q

    def close(self):
        """Free the model and data."""
        if getattr(self, "_sim", None):
            self._lib.mjl_free(self._sim)
            self._sim = None

    def __del__(self):
        """Free the model and data."""
        self.close()


def main():
    """Print the agreement and both loops' medians, interleaved."""
    import statistics
    import time

    reason = why_unavailable()
    if reason is not None:
        print(f"unavailable: {reason}")
        return
    print(f"final-state agreement, C vs Python: {agreement():.3g}")
    case, loop = _case(), CLoop()
    n = bench_peers.N_STEPS
    diff_q = float(np.max(np.abs(loop.rollout() - case.run())))
    print(f"max |Q_C - Q_Python| over the rollout: {diff_q:.3g}")
    py, ct, prog = [], [], []
    for _ in range(9):
        t0 = time.perf_counter()
        case.run()
        py.append((time.perf_counter() - t0) / n * 1e6)
        t0 = time.perf_counter()
        for _ in range(10):
            loop.rollout()
        ct.append((time.perf_counter() - t0) / (10 * n) * 1e6)
        prog.append(run_program(repeats=10)["us_per_step_median"])
    med = statistics.median
    print(f"MuJoCo, loop in Python:          {med(py):7.2f} us/step")
    print(f"MuJoCo, loop in C (ctypes):      {med(ct):7.2f} us/step")
    print(f"MuJoCo, loop in C (program):     {med(prog):7.2f} us/step")
    print(f"Python / C:                      {med(py) / med(ct):7.2f}")


if __name__ == "__main__":
    main()
