"""Quick start: load a scenario file, plan the global path, drive it among moving obstacles.

    python examples/quick_start.py [--quick] [--out DIR]

The two phases of the method (Xidias 2021) in a dozen lines of API:

1. ``bs.plan`` searches a smooth path over the Bump-Surface of the *static* world with a
   genetic algorithm; the result says whether the path is feasible (curvature within the
   robot's steering limit, clearance at least ``d_safe`` everywhere) and how long it is.
2. ``bs.simulate`` drives that path among the scenario's *moving* obstacles; at every step
   the decision algorithm assesses each obstacle in sensor range (time to collision,
   probability of collision) and speeds up, slows down, brakes or plans a detour.

Writes ``plan.json`` and ``sim.json`` (the same JSON as the ``bumpsurf`` CLI) and, when
matplotlib is installed (the ``plot`` extra), ``world.png`` and ``speed.png``.
"""

from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path

import bumpsurf_rs as bs

ROOT = Path(__file__).resolve().parent.parent
SCENARIO = ROOT / "scenarios" / "paper_like.json"

# The scenario file asks for the paper's budget (250 chromosomes x 500 generations, about
# two seconds on two cores). --quick uses a tenth of it, still enough for this world.
QUICK_PLANNER = {"population": 100, "generations": 100}


def parse_args(argv: list[str] | None) -> argparse.Namespace:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="a small GA budget (seconds)")
    parser.add_argument(
        "--out",
        type=Path,
        default=ROOT / "examples_out" / "quick_start",
        help="directory for the JSON results and pictures (default: %(default)s)",
    )
    return parser.parse_args(argv)


def print_plan(result: bs.PlanResult) -> None:
    """The planner's verdict and the figures of the path it returns."""
    print(f"status        {result.status}" + (f" ({result.reason})" if result.reason else ""))
    print(f"feasible      {result.feasible}")
    print(f"length        {result.length:.3f}  (on the surface {result.surface_length:.3f})")
    limit, d_safe = result.curvature_limit, result.d_safe
    bends = "<=" if result.max_curvature <= limit else "> "
    clears = ">=" if result.min_clearance >= d_safe else "< "
    print(f"curvature     max {result.max_curvature:.3f} {bends} limit {limit:.3f}")
    print(f"clearance     min {result.min_clearance:.4f} {clears} d_safe {d_safe}")
    print(
        f"search        {result.generations} generations, {result.evaluations} paths "
        f"evaluated in {result.elapsed_s:.2f} s on {result.threads} thread(s)"
    )
    for warning in result.warnings:
        print(f"warning       {warning}")


def print_sim(sim: bs.SimResult) -> None:
    """The simulation's event log and outcome."""
    for e in sim.events:
        # obstacle is None for the robot's own events (decelerate, resume, goal, ...)
        who = "robot" if e["obstacle"] is None else f"obstacle {e['obstacle']}"
        ttc = "" if e["ttc"] is None else f"ttc {e['ttc']:.2f} s "
        p = "" if e["probability"] is None else f"P {e['probability']:.2f} "
        print(f"  t {e['t']:6.2f}  {who:<11} {e['kind']:<16} {ttc}{p}{e['detail']}")
    arrival = "never" if sim.time_to_goal is None else f"{sim.time_to_goal:.2f} s"
    print(
        f"outcome       {sim.outcome}: collided {sim.collided}, time to goal {arrival}, "
        f"min separation {sim.min_separation:.3f}, {len(sim.local_paths)} detour(s)"
    )
    if sim.unavoidable:
        print(f"unavoidable   {sim.unavoidable['detail']}")


def save_pictures(
    scenario: bs.Scenario, result: bs.PlanResult, sim: bs.SimResult, out: Path
) -> list[Path]:
    """world.png and speed.png, or nothing when matplotlib is not installed."""
    os.environ.setdefault("MPLBACKEND", "Agg")  # no display needed
    try:
        from bumpsurf_rs import plot  # needs matplotlib, the optional "plot" extra
    except ImportError:
        print("matplotlib is not installed: no pictures (pip install 'bumpsurf_rs[plot]')")
        return []
    return [
        plot.save(plot.world(scenario, result), out / "world.png"),
        plot.save(plot.speed_profile(sim), out / "speed.png"),
    ]


def main(argv: list[str] | None = None) -> int:
    args = parse_args(argv)
    out: Path = args.out
    out.mkdir(parents=True, exist_ok=True)

    # Scenario.load validates the whole file: a bad value raises bs.ScenarioError whose
    # message starts with the field's path, e.g. "robot.width: must be > 0, got -1".
    scenario = bs.Scenario.load(SCENARIO)
    if args.quick:
        # replace() merges a partial dict into the scenario (and validates again); the
        # original is left as it is: Scenario objects are immutable.
        scenario = scenario.replace({"planner": QUICK_PLANNER})
    print(f"{scenario.name}: {scenario.description}")
    print(
        f"{len(scenario.static_obstacles)} static obstacles, "
        f"{len(scenario.moving_obstacles)} moving obstacles"
    )

    # Phase 1: the global path. The optional progress callback sees every generation
    # (generation, best fitness, feasible chromosomes); raising in it stops the search.
    # Fitness is 1 / (length on the surface) for a feasible path, so higher is better.
    every = max(1, scenario.planner["generations"] // 4)

    def progress(generation: int, best: float, feasible: int) -> None:
        if generation % every == 0:
            print(f"  generation {generation:4d}: best {best:.3f}, {feasible} feasible")

    result = bs.plan(scenario, progress=progress)
    print_plan(result)
    (out / "plan.json").write_text(result.to_json())
    if not result.feasible:
        print("no feasible path: try a larger budget (drop --quick)")
        return 1

    # Phase 2: drive it. Passing the plan avoids planning a second time; without it
    # simulate() plans the scenario itself.
    sim = bs.simulate(scenario, result)
    print_sim(sim)
    (out / "sim.json").write_text(sim.to_json())

    written = [out / "plan.json", out / "sim.json", *save_pictures(scenario, result, sim, out)]
    print("wrote " + ", ".join(str(p) for p in written))
    return 0 if sim.reached_goal else 1


if __name__ == "__main__":
    sys.exit(main())
