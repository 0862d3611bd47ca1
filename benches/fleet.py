"""Fleets planned together on the CL-CBS benchmark (data/clcbs, docs/fleet.md).

    python benches/fleet.py [--per-set 30] [--sets map50by50/agents5 ...] [--cap 60]
                            [--workers 1] [--out out/fleet]
    python benches/fleet.py --redraw out/fleet     # report.md and fleet.png from fleet.csv
    python benches/fleet.py --mode alone ...       # every robot deciding alone instead

Each instance of each chosen set (``mapWxH/agentsN``, both ``empty`` and ``obstacle``;
the first ``--per-set`` of each, by instance number) is imported (``bumpsurf_rs.io.from_clcbs``)
and planned together (``bumpsurf_rs.plan_fleet``) in a process of its own, stopped after
``--cap`` seconds. An instance counts as solved when the plan says so within the cap and
shapely finds no two robots closer than ``d_safe`` on their ways sampled every 0.02 s
(``bumpsurf_rs.study.contacts.fleet_least_gap``). An instance whose start or goal car
touches an obstacle disc, or comes within ``d_safe`` of one, is refused by the fleet's
validation and counted apart ("refused"), by that rule on its geometry; the success rate
is given over all instances and over the accepted ones.

With ``--mode alone`` each instance runs with every robot deciding alone
(``bumpsurf_rs.simulate_fleet``) instead, within the same cap for planning and driving
together; it counts as solved when every robot reaches its goal and shapely finds no two
robots' rectangles touching at any recorded moment
(``bumpsurf_rs.study.fleets.judge_fleet_run``).

Writes ``fleet.csv`` (one row per instance), ``report.md`` (the table docs/fleet.md
quotes) and ``fleet.png`` (the share solved and the plan times by set, the figure the
README shows) to ``--out``. The cap is a wall-clock one: run it alone on the machine,
with ``--workers 1`` (the default) so that each plan has both cores.
"""

from __future__ import annotations

import argparse
import csv
import math
import multiprocessing as mp
import re
import statistics
import sys
import time
from pathlib import Path
from typing import Any

import bumpsurf_rs as bs
import numpy as np
from bumpsurf_rs.study.contacts import fleet_least_gap, rectangles, walls
from bumpsurf_rs.study.fleets import judge_fleet_run

ROOT = Path(__file__).resolve().parents[1]
CLCBS = ROOT / "data" / "clcbs"
SETS = [
    "map50by50/agents5",
    "map50by50/agents10",
    "map50by50/agents15",
    "map50by50/agents20",
    "map100by100/agents5",
    "map100by100/agents10",
    "map100by100/agents20",
    "map100by100/agents25",
    "map100by100/agents30",
]


def instances(sets: list[str], per_set: int) -> list[tuple[str, str, Path]]:
    """``(set, kind, file)`` for the first ``per_set`` instances of each set and kind."""
    out = []
    for s in sets:
        for kind in ("empty", "obstacle"):
            files = sorted(
                (CLCBS / s / kind).glob("*.yaml"),
                key=lambda f: int(re.search(r"_ex(\d+)\.yaml$", f.name).group(1)),  # type: ignore[union-attr]
            )
            out += [(s, kind, f) for f in files[:per_set]]
    return out


def drive_alone(fleet: bs.Fleet, row: dict[str, Any]) -> None:
    """Runs `fleet` with every robot deciding alone and fills in `row`."""
    started = time.perf_counter()
    run = bs.simulate_fleet(fleet)
    row["plan_s"] = time.perf_counter() - started
    verdict = judge_fleet_run(fleet, run)
    touching = verdict.robots_moving + verdict.robots_standing
    arrived = sum(r.outcome == "reached_goal" for r in run.robots)
    row["solved"] = run.all_at_goal and not touching and run.first_contact is None
    row["reason"] = (
        f"{arrived} of {len(run.robots)} at their goals"
        + (", deadlock" if run.deadlock is not None else "")
        + (f", {len(touching)} robot contacts (shapely)" if touching else "")
    )
    row["makespan"] = run.makespan
    row["flowtime"] = run.flowtime


def solve(path: Path, queue: Any, mode: str = "together") -> None:
    """Plans (or, `mode` "alone", runs) one instance and puts its row on ``queue``."""
    row: dict[str, Any] = {"refused": "", "solved": False, "reason": ""}
    try:
        fleet = bs.io.from_clcbs(path)
    except bs.ScenarioError as e:
        row["refused"] = str(e)
        queue.put(row)
        return
    if mode == "alone":
        drive_alone(fleet, row)
        queue.put(row)
        return
    started = time.perf_counter()
    result = bs.plan_fleet(fleet)
    row["plan_s"] = time.perf_counter() - started
    row["reason"] = result.reason or ""
    staged = [r.to_dict()["leave"] + r.to_dict()["arrive"] for r in result.robots]
    row["reversing"] = sum(1 for moves in staged if moves)
    row["turning"] = sum(
        1 for moves in staged if any(m["curvature"] != 0.0 or not m["reverse"] for m in moves)
    )
    if result.solved:
        least = fleet_least_gap(fleet, result, 0.02)
        gap = least[0] if least is not None else float("inf")
        row["least_gap"] = gap
        row["least_obstacle_gap"] = least_obstacle_gap(fleet, result, 0.02)
        d_safe = fleet.to_dict()["planner"]["d_safe"]
        row["solved"] = gap >= d_safe - 1e-9
        if not row["solved"]:
            row["reason"] = f"shapely: two robots {gap:.4f} apart, closer than d_safe"
        row["makespan"] = result.makespan
        row["flowtime"] = result.flowtime
    queue.put(row)


def run_one(job: tuple[str, str, Path], cap: float, mode: str = "together") -> dict[str, Any]:
    s, kind, path = job
    queue: Any = mp.get_context("spawn").Queue()
    proc = mp.get_context("spawn").Process(target=solve, args=(path, queue, mode))
    started = time.perf_counter()
    proc.start()
    proc.join(cap + 30.0)  # the import and the judge are not the plan's time
    row: dict[str, Any]
    if proc.is_alive():
        proc.terminate()
        proc.join()
        row = {"refused": "", "solved": False, "reason": f"over the cap of {cap} s"}
    else:
        row = (
            queue.get()
            if not queue.empty()
            else {"refused": "", "solved": False, "reason": "crashed"}
        )
    if row.get("plan_s", 0.0) > cap:
        row["solved"] = False
        row["reason"] = f"over the cap of {cap} s"
    row.update(
        {"set": s, "kind": kind, "instance": path.name, "wall_s": time.perf_counter() - started}
    )
    return row


def median(values: list[float]) -> str:
    return f"{statistics.median(values):.1f}" if values else "-"


def report(rows: list[dict[str, Any]], cap: float, mode: str = "together") -> str:
    header = (
        "| set | kind | instances | refused (a pose within d_safe of a disc) | solved | of all | "
        "of accepted | makespan, median s | flowtime, median s | plan, median s | plan, max s |"
    )
    rule = "|---|---|---|---|---|---|---|---|---|---|---|"
    if mode == "together":
        header += " robots turning in several moves | least gap to an obstacle |"
        rule += "---|---|"
    lines = [header, rule]
    keys = sorted({(r["set"], r["kind"]) for r in rows}, key=lambda k: (SETS.index(k[0]), k[1]))
    for s, kind in keys:
        part = [r for r in rows if (r["set"], r["kind"]) == (s, kind)]
        refused = sum(1 for r in part if r["refused"])
        solved = [r for r in part if r["solved"]]
        accepted = len(part) - refused
        plan = [r["plan_s"] for r in part if "plan_s" in r]
        of_accepted = f"{100 * len(solved) / accepted:.0f}%" if accepted else "-"
        turning = sum(int(r.get("turning") or 0) for r in part)
        gaps = [float(r["least_obstacle_gap"]) for r in solved if r.get("least_obstacle_gap")]
        least = f"{min(gaps):.4f}" if gaps else "-"
        together = f" {turning} | {least} |" if mode == "together" else ""
        lines.append(
            f"| {s} | {kind} | {len(part)} | {refused} | {len(solved)} | "
            f"{100 * len(solved) / len(part):.0f}% | {of_accepted} | "
            f"{median([r['makespan'] for r in solved])} | "
            f"{median([r['flowtime'] for r in solved])} | "
            f"{median(plan)} | {max(plan, default=0.0):.1f} |{together}"
        )
    lines.append("")
    if mode == "alone":
        lines.append(
            f"Each deciding alone. Solved: every robot at its goal within {cap:.0f} s of planning"
        )
        lines.append(
            "and driving (the plan columns), no two robots' rectangles touching (shapely) at any"
        )
        lines.append("recorded moment, no other contact.")
        return "\n".join(lines)
    lines.append(
        f"Solved: every robot scheduled to its goal pose within {cap:.0f} s of planning, no two"
    )
    lines.append("robots closer than d_safe by shapely on their ways sampled every 0.02 s; the")
    lines.append("least gap to an obstacle or the border is shapely's too, over the solved ones.")
    return "\n".join(lines)


def figure(rows: list[dict[str, Any]], path: Path, cap: float) -> None:
    """The share of instances solved (of the accepted ones) and the plan times, by set
    and kind."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    keys = sorted({(r["set"], r["kind"]) for r in rows}, key=lambda k: (SETS.index(k[0]), k[1]))

    def label(s: str, kind: str) -> str:
        size, agents = s.removeprefix("map").split("/agents")
        return f"{size.replace('by', '×')}, {agents}\n{kind}"

    labels = [label(s, k) for s, k in keys]
    shares, times = [], []
    for key in keys:
        part = [r for r in rows if (r["set"], r["kind"]) == key and not r["refused"]]
        shares.append(100 * sum(1 for r in part if r["solved"]) / max(1, len(part)))
        times.append([float(r["plan_s"]) for r in part if r.get("plan_s") not in (None, "")])
    fig, (top, bottom) = plt.subplots(2, 1, figsize=(9, 6.5), sharex=True)
    x = np.arange(len(keys))
    top.bar(x, shares, color="#4878a8")
    top.axhline(90, color="grey", lw=0.8, ls="--")
    top.set_ylim(0, 100)
    top.set_ylabel("solved, % of accepted")
    for xi, v in zip(x, shares, strict=True):
        top.text(xi, v + 1.5, f"{v:.0f}", ha="center", fontsize=8)
    bottom.boxplot(times, positions=x, widths=0.5, showfliers=True)
    bottom.axhline(cap, color="grey", lw=0.8, ls="--")
    bottom.set_yscale("log")
    bottom.set_ylabel("plan time, s")
    bottom.set_xticks(x, labels, fontsize=7)
    fig.suptitle("CL-CBS instances planned together (maps W × H, agents; empty or obstacle)")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def least_obstacle_gap(fleet: bs.Fleet, result: bs.FleetPlan, dt: float) -> float:
    """The least gap (shapely) between any robot's rectangle, its way sampled every
    ``dt``, and the obstacles or the world's border."""
    import shapely

    clear_of = walls(fleet.to_dict())
    least = math.inf
    for i, r in enumerate(result.robots):
        way = r.trajectory(dt)
        if way is None:
            continue
        robot = fleet.member(i).robot
        x, y, th = (np.asarray(way[k], dtype=float) for k in ("x", "y", "theta"))
        shape = (robot["length"], robot["width"], robot["rear_overhang"])
        boxes = rectangles(x, y, np.cos(th), np.sin(th), shape)
        least = min(least, float(shapely.distance(boxes, clear_of).min()))
    return least


def read_rows(csv_path: Path) -> list[dict[str, Any]]:
    """The rows of a ``fleet.csv``, typed as written."""
    rows: list[dict[str, Any]] = []
    with open(csv_path, newline="") as f:
        for r in csv.DictReader(f):
            row: dict[str, Any] = dict(r)
            row["solved"] = r["solved"] == "True"
            numbers = ("plan_s", "wall_s", "makespan", "flowtime", "least_gap")
            for k in (*numbers, "least_obstacle_gap"):
                if r.get(k):
                    row[k] = float(r[k])
                else:
                    row.pop(k, None)
            rows.append(row)
    return rows


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0] if __doc__ else None)
    parser.add_argument("--per-set", type=int, default=30, help="instances per set and kind")
    parser.add_argument("--sets", nargs="*", default=SETS, choices=SETS, help="the sets")
    parser.add_argument("--cap", type=float, default=60.0, help="plan time cap per instance (s)")
    parser.add_argument("--workers", type=int, default=1, help="instances at once")
    parser.add_argument("--out", type=Path, default=Path("out/fleet"))
    parser.add_argument("--redraw", type=Path, help="redraw report.md and fleet.png from DIR")
    parser.add_argument(
        "--mode",
        choices=["together", "alone"],
        default="together",
        help="planned together, or every robot deciding alone",
    )
    args = parser.parse_args(argv)
    if args.redraw is not None:
        rows = read_rows(args.redraw / "fleet.csv")
        text = report(rows, args.cap, args.mode)
        (args.redraw / "report.md").write_text(text + "\n")
        figure(rows, args.redraw / "fleet.png", args.cap)
        print(text)
        return 0
    jobs = instances(args.sets, args.per_set)
    args.out.mkdir(parents=True, exist_ok=True)
    rows: list[dict[str, Any]] = []
    from concurrent.futures import ThreadPoolExecutor

    fields = [
        "set",
        "kind",
        "instance",
        "refused",
        "solved",
        "reason",
        "plan_s",
        "wall_s",
        "makespan",
        "flowtime",
        "least_gap",
        "least_obstacle_gap",
        "reversing",
        "turning",
    ]
    # each row written as it comes: a run stopped early keeps what it measured
    with (
        open(args.out / "fleet.csv", "w", newline="") as f,
        ThreadPoolExecutor(max_workers=max(1, args.workers)) as pool,
    ):
        w = csv.DictWriter(f, fieldnames=fields, extrasaction="ignore")
        w.writeheader()
        for row in pool.map(lambda j: run_one(j, args.cap, args.mode), jobs):
            rows.append(row)
            w.writerow(row)
            f.flush()
            print(
                f"{row['set']:<22} {row['kind']:<8} {row['instance']:<40} "
                f"{'solved' if row['solved'] else 'refused' if row['refused'] else 'unsolved':<9}"
                f"{row.get('plan_s', 0.0):7.1f} s  {(row['refused'] or row['reason'])[:90]}",
                flush=True,
            )
    text = report(rows, args.cap, args.mode)
    (args.out / "report.md").write_text(text + "\n")
    figure(rows, args.out / "fleet.png", args.cap)
    print(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
