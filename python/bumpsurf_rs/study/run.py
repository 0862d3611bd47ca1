"""Running a study into its folder, resuming where an earlier run stopped."""

from __future__ import annotations

import os
import statistics
import sys
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Literal

import bumpsurf_rs as bs
from bumpsurf_rs.study.backends import run_local, run_ray
from bumpsurf_rs.study.spec import StudySpec, load_spec
from bumpsurf_rs.study.store import StudyFolder
from bumpsurf_rs.study.summary import summarize
from bumpsurf_rs.study.trials import chunks

__all__ = ["RUN_HEADING", "StudyRun", "run_study"]

#: the heading of the summary's last section, the only one with wall-clock figures
RUN_HEADING = "## This run"


@dataclass(frozen=True)
class StudyRun:
    """What :func:`run_study` did."""

    #: every trial asked for, sorted by trial id (a ``pyarrow.Table``)
    table: Any
    #: the summary tables (deterministic: the same rows give the same text)
    summary: str
    #: ``summary`` and the run's wall-clock figures: what ``summary.md`` holds
    text: str
    ran: int
    resumed: int
    seconds: float
    backend: str
    workers: int
    #: trials per second of one worker: this run's trials over the summed seconds of its
    #: chunks (what sizes a cluster)
    per_core: float | None
    #: the median over this run's chunks of trials / seconds (a chunk of a world without a
    #: path, or of quick encounters, runs faster than the mean)
    median_chunk_rate: float | None


def _progress(total: int, initial: int, enabled: bool) -> Any:
    if not enabled:
        return None
    try:
        from tqdm import tqdm
    except ImportError:
        return None
    return tqdm(
        total=total,
        initial=initial,
        unit="trial",
        file=sys.stderr,
        smoothing=0.05,
        dynamic_ncols=True,
    )


def run_study(
    spec: StudySpec | str | Path,
    out: str | Path,
    *,
    limit: int | None = None,
    backend: Literal["local", "ray"] = "local",
    workers: int | None = None,
    address: str | None = None,
    chunk_size: int | None = None,
    progress: bool = True,
) -> StudyRun:
    """Runs the first ``limit`` trials of ``spec`` (all without a limit) into the folder
    ``out``: trials already in its parts are skipped, each finished chunk is written as a
    part at once, and at the end ``trials.parquet`` and ``summary.md`` are written.

    ``workers`` processes (or Ray CPUs) default to the machine's cores; ``chunk_size``
    trials go to one call (default: one world's trials under one parameter set)."""
    if not isinstance(spec, StudySpec):
        spec = load_spec(spec)
    if limit is not None and limit < 1:
        raise bs.ArgumentError(f"limit: must be >= 1, got {limit}")
    workers = workers if workers is not None else os.cpu_count() or 1
    if workers < 1:
        raise bs.ArgumentError(f"workers: must be >= 1, got {workers}")
    size = chunk_size if chunk_size is not None else spec.trials_per_world
    if size < 1:
        raise bs.ArgumentError(f"chunk_size: must be >= 1, got {size}")
    if backend not in ("local", "ray"):
        raise bs.ArgumentError(f"backend: must be 'local' or 'ray', got {backend!r}")
    total = spec.total if limit is None else min(limit, spec.total)

    folder = StudyFolder(out, spec)
    folder.claim()
    done_before = folder.done_ids()
    pending = [i for i in range(total) if i not in done_before]
    bar = _progress(total, total - len(pending), progress)
    timed: list[tuple[int, float]] = []

    def done(rows: list[dict[str, Any]], seconds: float) -> None:
        folder.write_part(rows)
        timed.append((len(rows), seconds))
        if bar is not None:
            bar.update(len(rows))

    started = time.perf_counter()
    try:
        work = chunks(pending, size)
        if backend == "ray" or address:
            run_ray(spec, work, workers, address, done)
        else:
            run_local(spec, work, workers, done)
    finally:
        if bar is not None:
            bar.close()
    seconds = time.perf_counter() - started

    table = folder.merge(range(total))
    summary = summarize(spec, table.to_pylist())
    busy = sum(s for _, s in timed)
    per_core = sum(n for n, _ in timed) / busy if busy > 0 else None
    median_rate = statistics.median(n / s for n, s in timed if s > 0) if busy > 0 else None
    used = "ray" if backend == "ray" or address else "local"
    ran = len(pending)
    lines = [
        f"{ran} trials run now in {seconds:.1f} s on the {used} backend with {workers} "
        f"worker(s), {total - ran} found done in {folder.parts}.",
    ]
    if per_core is not None and median_rate is not None and ran:
        lines.append(
            f"Throughput: {ran / seconds:.2f} trials/s in all; per core {per_core:.2f} "
            f"trials/s (the trials over the chunks' summed seconds), the median chunk "
            f"{median_rate:.2f} trials/s."
        )
    text = summary + f"\n{RUN_HEADING}\n\n" + " ".join(lines) + "\n"
    folder.write_summary(text)
    return StudyRun(
        table=table,
        summary=summary,
        text=text,
        ran=ran,
        resumed=total - ran,
        seconds=seconds,
        backend=used,
        workers=workers,
        per_core=per_core,
        median_chunk_rate=median_rate,
    )
