"""How long the README's install takes on a machine that downloaded nothing.

Usage (from a clone)::

    python benchmarks/bench_install.py [--extra test] [--out DIR]

Clones this checkout's HEAD into a temporary folder, makes a fresh virtual
environment there and times ``pip install --no-cache-dir .`` (or
``".[EXTRA]"``) in it: no wheel or source archive is taken from pip's
cache, so every package is fetched from the index as on a fresh machine,
and the compiled engine is built from scratch (no build folder is
reused). Writes ``results/install-<date>T<time>.md`` with the wall clock,
the load average before and after (a shared machine makes it longer) and
the number of packages installed.
"""

from __future__ import annotations

import argparse
import datetime as _dt
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent


def _run(cmd, **kw) -> subprocess.CompletedProcess:
    return subprocess.run(cmd, check=True, text=True, **kw)


def measure(extra: str | None) -> dict:
    """Clone, make a venv, time the install; return what was measured."""
    target = "." if extra is None else f".[{extra}]"
    with tempfile.TemporaryDirectory(prefix="ftc-install-") as tmp:
        clone = Path(tmp) / "clone"
        _run(["git", "clone", "-q", str(ROOT), str(clone)])
        commit = _run(
            ["git", "-C", str(clone), "rev-parse", "--short", "HEAD"],
            capture_output=True,
        ).stdout.strip()
        venv = Path(tmp) / "venv"
        _run([sys.executable, "-m", "venv", str(venv)])
        pip = [str(venv / "bin" / "python"), "-m", "pip"]
        env = {**os.environ, "PIP_NO_CACHE_DIR": "1"}
        env.pop("PIP_CACHE_DIR", None)
        load_before = os.getloadavg()
        start = time.perf_counter()
        _run(
            [*pip, "install", "-q", "--no-cache-dir", target],
            cwd=clone,
            env=env,
        )
        seconds = time.perf_counter() - start
        load_after = os.getloadavg()
        packages = _run(
            [*pip, "list", "--format=freeze"], capture_output=True
        ).stdout.split()
    return {
        "target": target,
        "commit": commit,
        "seconds": seconds,
        "packages": len(packages),
        "load_before": load_before,
        "load_after": load_after,
    }


def markdown(r: dict) -> str:
    """Return the report."""
    now = _dt.datetime.now(_dt.timezone.utc).strftime("%Y-%m-%d %H:%M UTC")
    load = ", ".join(f"{x:.2f}" for x in r["load_before"])
    after = ", ".join(f"{x:.2f}" for x in r["load_after"])
    return (
        f"# Install from an empty download cache, {now}\n\n"
        f"- `pip install --no-cache-dir {r['target']}` in a fresh virtual "
        f"environment, from a fresh clone at commit {r['commit']}; "
        f"{os.cpu_count()} cores\n"
        f"- load average before / after: {load} / {after} (a shared "
        f"machine: other processes may have been running)\n\n"
        f"| what | wall clock [s] | packages installed |\n"
        f"|---|---|---|\n"
        f"| `pip install {r['target']}` | {r['seconds']:.0f} | "
        f"{r['packages']} |\n"
    )


def main(argv=None) -> int:
    """Measure and write the report."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--extra", default=None, help="an extra, e.g. test")
    parser.add_argument("--out", type=Path, default=HERE / "results")
    args = parser.parse_args(argv)
    text = markdown(measure(args.extra))
    print(text)
    stamp = _dt.datetime.now(_dt.timezone.utc).strftime("%Y-%m-%dT%H%M")
    name = "install" if args.extra is None else f"install-{args.extra}"
    path = args.out / f"{name}-{stamp}.md"
    tmp = path.with_suffix(".md.tmp")
    tmp.write_text(text)
    tmp.replace(path)
    print(f"wrote {path}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
