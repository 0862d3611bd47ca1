"""Records what the dynamic phase does, to compare two revisions run for run.

    python benches/kept_behaviour.py record DIR [--study-out STUDY_DIR]
    python benches/kept_behaviour.py compare OLD_DIR NEW_DIR

``record`` writes into DIR one JSON line per run of the Monte-Carlo batch
(``benches/monte_carlo.py``: 16 sparse worlds, 21 placements each) and of the paper's
experiment (the demo's run), each with its outcome, time to goal, separation, deviation,
detours, the kinds, times and movers of its events, and a SHA-256 of its trajectory arrays
(``t, x, y, theta, v, steer``: bit for bit); and, with ``--study-out``, the rows of that
study folder's ``trials.parquet`` without the timing columns (``study.TIMING``).
``compare`` prints every row that differs between two such folders and exits 1 if any
does. Timings (wall times, planning times in the event text) are left out: they are the
only part of a run that is not determined by its inputs.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import sys
from pathlib import Path
from typing import Any

import bumpsurf_rs as bs
import numpy as np


def run_row(label: str, run: bs.SimResult) -> dict[str, Any]:
    """What a run did, without its timings."""
    tr = run.trajectory
    digest = hashlib.sha256()
    for key in ("t", "x", "y", "theta", "v", "steer"):
        digest.update(np.ascontiguousarray(tr[key], dtype=np.float64).tobytes())
    return {
        "label": label,
        "outcome": run.outcome,
        "time_to_goal": run.time_to_goal,
        "min_separation": run.min_separation if np.isfinite(run.min_separation) else None,
        "max_path_deviation": run.max_path_deviation,
        "detours": len(run.local_paths),
        "unavoidable": run.unavoidable is not None,
        "events": [[e["t"], e["obstacle"], e["kind"]] for e in run.events],
        "trajectory_sha256": digest.hexdigest(),
    }


def monte_carlo_rows() -> list[dict[str, Any]]:
    """The runs of ``benches/monte_carlo.py`` with its defaults, in its order."""
    rows = []
    for world_seed in range(16):
        base = bs.random_scenario("sparse", world_seed, static_count=2).replace(
            {"planner": {"population": 80, "generations": 60}, "robot": {"sensor_range": 7.0}}
        )
        plan = bs.plan(base)
        if not plan.feasible:
            continue
        for k in range(21):
            kind = ("crossing", "head_on", "overtaking")[k % 3]
            try:
                s = bs.place_mover(base, plan, kind, seed=1000 * world_seed + k)
            except bs.ArgumentError:
                rows.append({"label": f"mc {world_seed} {k} {kind}", "outcome": "refused"})
                continue
            rows.append(run_row(f"mc {world_seed} {k} {kind}", bs.simulate(s, plan=plan)))
    return rows


def study_rows(folder: Path) -> list[dict[str, Any]]:
    """The study's rows without the timing columns."""
    import pyarrow.parquet as pq
    from bumpsurf_rs import study

    table = pq.read_table(folder / "trials.parquet")
    keep = [c for c in table.column_names if c not in study.TIMING]
    return [{"label": f"study {row['trial_id']}", **row} for row in table.select(keep).to_pylist()]


def record(out: Path, study_out: Path | None) -> None:
    out.mkdir(parents=True, exist_ok=True)
    scenario, plan = bs.paper_experiment()
    rows = [run_row("demo paper experiment", bs.simulate(scenario, plan))]
    rows += monte_carlo_rows()
    if study_out is not None:
        rows += study_rows(study_out)
    with (out / "runs.jsonl").open("w") as f:
        for row in rows:
            f.write(json.dumps(row, sort_keys=True) + "\n")
    print(f"{len(rows)} rows in {out / 'runs.jsonl'}")


def compare(old: Path, new: Path) -> int:
    def load(folder: Path) -> dict[str, dict[str, Any]]:
        lines = (folder / "runs.jsonl").read_text().splitlines()
        return {r["label"]: r for r in map(json.loads, lines)}

    a, b = load(old), load(new)
    # a column the old record does not have is new, not changed: left out
    added = sorted({k for r in b.values() for k in r} - {k for r in a.values() for k in r})
    if added:
        print("new columns, left out: " + ", ".join(added))
        b = {label: {k: v for k, v in r.items() if k not in added} for label, r in b.items()}
    differ = 0
    for label in sorted(set(a) | set(b)):
        if a.get(label) != b.get(label):
            differ += 1
            ra, rb = a.get(label) or {}, b.get(label) or {}
            keys = sorted(k for k in set(ra) | set(rb) if ra.get(k) != rb.get(k))
            print(f"{label}: " + "; ".join(f"{k} {ra.get(k)!r} -> {rb.get(k)!r}" for k in keys))
    print(f"{len(set(a) | set(b))} rows compared, {differ} differ")
    return 1 if differ else 0


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    sub = parser.add_subparsers(dest="command", required=True)
    rec = sub.add_parser("record")
    rec.add_argument("out", type=Path)
    rec.add_argument("--study-out", type=Path)
    cmp_ = sub.add_parser("compare")
    cmp_.add_argument("old", type=Path)
    cmp_.add_argument("new", type=Path)
    args = parser.parse_args()
    if args.command == "record":
        record(args.out, args.study_out)
        return 0
    return compare(args.old, args.new)


if __name__ == "__main__":
    sys.exit(main())
