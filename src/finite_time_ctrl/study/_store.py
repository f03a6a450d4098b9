"""Results on disk as they finish: one Parquet part file per chunk.

A part is written to a temporary file in the same directory, then moved
into place with ``os.replace`` (atomic on POSIX and Windows), so a part
file on disk is always whole: Ctrl-C, a lost worker or a full disk leave
either the complete part or none. ``resume`` reads back which members
the parts hold.
"""

from __future__ import annotations

import json
from pathlib import Path

from ..exceptions import SettingError
from ..outputs import atomic_write, atomic_write_text

#: The part files' directory inside a study's output directory.
PARTS = "parts"
#: The file recording which study the parts belong to.
STAMP = "study.json"


class PartStore:
    """The part files of one study in ``directory/parts``.

    Args:
        directory: The study's output directory (created if missing).
        fingerprint: :meth:`Study.fingerprint` of the study.
        resume: If False the directory must hold no parts; if True its
            parts must come from the same study.

    Raises:
        SettingError: If parts already exist and ``resume`` is False, or
            they come from another study.
    """

    def __init__(self, directory, fingerprint: str, *, resume: bool):
        """Open (and check) the directory."""
        self.directory = Path(directory)
        self.parts = self.directory / PARTS
        self.parts.mkdir(parents=True, exist_ok=True)
        stamp = self.parts / STAMP
        existing = sorted(self.parts.glob("part-*.parquet"))
        if stamp.exists():
            theirs = json.loads(stamp.read_text()).get("fingerprint")
            if theirs != fingerprint and existing:
                raise SettingError(
                    f"{self.directory} holds the results of another study "
                    f"(fingerprint {theirs}, this one {fingerprint}); choose "
                    "another --out, or delete its parts/ directory"
                )
        if existing and not resume:
            raise SettingError(
                f"{self.directory} already holds {len(existing)} part files;"
                " pass resume=True (--resume) to finish that study, or "
                "choose another --out"
            )
        for leftover in self.parts.glob(".*.tmp"):
            leftover.unlink()  # left by a process killed while writing
        atomic_write_text(stamp, json.dumps({"fingerprint": fingerprint}))

    def done_members(self) -> set[int]:
        """Return the member ids the part files already hold."""
        import pyarrow.parquet as pq

        done: set[int] = set()
        for path in sorted(self.parts.glob("part-*.parquet")):
            column = pq.read_table(path, columns=["member"]).column(0)
            done.update(int(x) for x in column.to_pylist())
        return done

    def write(self, table) -> Path:
        """Write one chunk's rows as a part file; return its path."""
        first = int(table["member"].min())
        path = self.parts / f"part-{first:09d}-{table['member'].nunique()}"
        path = path.with_suffix(".parquet")
        # Through a temporary name, removed if anything (Ctrl-C included)
        # interrupts the write: a part on disk is always whole.
        return atomic_write(path, lambda f: table.to_parquet(f, index=False))

    def read(self):
        """Return every part's rows as one DataFrame, in member order."""
        import pandas as pd

        paths = sorted(self.parts.glob("part-*.parquet"))
        if not paths:
            return None
        table = pd.concat(
            [pd.read_parquet(p) for p in paths], ignore_index=True
        )
        return table.sort_values(["member"], kind="stable", ignore_index=True)
