"""A study's folder: its spec, the finished chunks, the merged rows and the summary.

    DIR/spec.json         the spec the folder's trials belong to
    DIR/parts/part-*.parquet   one file per finished chunk of trials
    DIR/trials.parquet    every trial asked for, sorted by trial id (written at the end)
    DIR/summary.md        the summary tables

A chunk's rows are written to a hidden temporary file, flushed to disk and renamed into
``parts/``: a part is either whole or absent, so a study killed at any moment restarts
with the trials of its parts done and the others to run, none twice, none lost.
"""

from __future__ import annotations

import json
import os
from collections.abc import Iterable, Sequence
from pathlib import Path
from typing import Any

import bumpsurf_rs as bs
from bumpsurf_rs.study.spec import StudySpec
from bumpsurf_rs.study.table import schema

__all__ = ["StudyFolder"]


def _write_atomically(path: Path, write: Any) -> None:
    """Calls ``write(tmp_path)``, flushes the file to disk and renames it to ``path``; a
    write the system refuses (a full disk, no permission) is a :class:`bumpsurf_rs.FileError`."""
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    try:
        write(tmp)
        with open(tmp, "rb+") as f:
            os.fsync(f.fileno())
        os.replace(tmp, path)
        directory = os.open(path.parent, os.O_RDONLY)
        try:
            os.fsync(directory)
        finally:
            os.close(directory)
    except OSError as e:
        raise bs.FileError(f"{path}: cannot write it: {e.strerror or e}") from e


class StudyFolder:
    """The folder ``out`` of the study ``spec``."""

    def __init__(self, out: str | Path, spec: StudySpec) -> None:
        self.out = Path(out)
        self.spec = spec
        self.parts = self.out / "parts"
        self.trials = self.out / "trials.parquet"
        self.summary = self.out / "summary.md"
        self.schema = schema(spec)

    def claim(self) -> None:
        """Makes the folder, or checks that it holds this study (its ``spec.json``), and
        removes the temporary files of a write that was cut off. A folder that cannot be
        made (a file in its place, no permission) is a :class:`bumpsurf_rs.FileError`."""
        try:
            self.parts.mkdir(parents=True, exist_ok=True)
        except OSError as e:
            raise bs.FileError(
                f"{self.out}: cannot make the study's folder: {e.strerror or e}"
            ) from e
        spec_file = self.out / "spec.json"
        mine = self.spec.to_dict()
        if spec_file.exists():
            try:
                theirs = json.loads(spec_file.read_text())
            except (OSError, json.JSONDecodeError) as e:
                raise bs.FileError(f"{spec_file}: unreadable ({e}); remove the folder") from e
            if theirs != mine:
                raise bs.ArgumentError(
                    f"out: {self.out} holds the trials of another spec ({spec_file} differs); "
                    "choose another folder or remove it"
                )
        else:
            text = json.dumps(mine, indent=2) + "\n"
            _write_atomically(spec_file, lambda p: p.write_text(text))
        try:
            for stale in self.parts.glob(".*.tmp"):
                stale.unlink()
        except OSError as e:
            raise bs.FileError(f"{self.parts}: cannot tidy the folder: {e.strerror or e}") from e

    def part_files(self) -> list[Path]:
        return sorted(self.parts.glob("part-*.parquet"))

    def done_ids(self) -> set[int]:
        """The ids of every trial in a part."""

        done: set[int] = set()
        for part in self.part_files():
            done.update(self._read(part, columns=["trial_id"]).column(0).to_pylist())
        return done

    def _read(self, part: Path, **options: Any) -> Any:
        """A part's table; a part that is not a whole Parquet file of this study's rows
        (cut off by a disk that filled, edited by hand) is a :class:`bumpsurf_rs.FileError`
        naming it: its trials are run again once it is removed."""
        import pyarrow as pa
        import pyarrow.parquet as pq

        try:
            return pq.read_table(part, **options)
        except (OSError, pa.ArrowException, ValueError) as e:
            why = " ".join(str(e).split())
            raise bs.FileError(
                f"{part}: unreadable part ({why}); remove it to run its trials again"
            ) from e

    def write_part(self, rows: Sequence[dict[str, Any]]) -> Path:
        """Writes one finished chunk's rows as a part, atomically."""
        import pyarrow as pa
        import pyarrow.parquet as pq

        ids = [r["trial_id"] for r in rows]
        table = pa.Table.from_pylist(list(rows), schema=self.schema)
        path = self.parts / f"part-{min(ids):09d}-{max(ids):09d}.parquet"
        if path.exists():
            raise bs.InternalError(f"{path}: a part of these trials exists already")
        _write_atomically(path, lambda p: pq.write_table(table, p))
        return path

    def merge(self, ids: Iterable[int]) -> Any:
        """The rows of trials ``ids`` from the parts, sorted by trial id, written to
        ``trials.parquet``; returns the ``pyarrow.Table``."""
        import pyarrow as pa
        import pyarrow.compute as pc
        import pyarrow.parquet as pq

        wanted = sorted(set(ids))
        parts = [self._read(p, schema=self.schema) for p in self.part_files()]
        table = pa.concat_tables(parts) if parts else self.schema.empty_table()
        table = table.filter(pc.is_in(table["trial_id"], pa.array(wanted, pa.int64())))
        table = table.sort_by("trial_id")
        found = table["trial_id"].to_pylist()
        if found != wanted:
            missing = sorted(set(wanted) - set(found))[:5]
            raise bs.InternalError(
                f"{self.parts}: expected {len(wanted)} trials once each, found {len(found)} "
                f"(missing {missing}, twice {len(found) - len(set(found))})"
            )
        _write_atomically(self.trials, lambda p: pq.write_table(table, p))
        return table

    def write_summary(self, text: str) -> None:
        _write_atomically(self.summary, lambda p: p.write_text(text))
