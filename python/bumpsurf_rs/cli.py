"""The command line of the Python package: the ``bumpsurf`` command that ``pip install``
puts on PATH, and ``python -m bumpsurf_rs``. Both are :func:`run`, with the same
subcommands, the same text and the same exit codes (0 success, 1 a run that did not
succeed, 2 bad input with one line on stderr, 130 interrupted); only the program name in
usage lines and messages differs.

Every subcommand of the standalone Rust binary (``cargo build --release`` gives
``target/release/bumpsurf``) runs in the core, printing what the binary prints. Three are
Python's own, since what they need is Python: ``plot`` and the demo's pictures
(matplotlib, the ``plot`` extra), ``study`` (``bumpsurf_rs.study``, docs/studies.md, the
``study`` extra) and ``import commonroad`` (commonroad-io, the ``commonroad`` extra).

    bumpsurf demo [--out demo] [--seed N]
    bumpsurf plot scenarios/head_on.json [--out DIR]
    bumpsurf info scenarios/paper_like.json
    bumpsurf study studies/safety.toml --out runs/safety [--limit N] [--ray]
    bumpsurf import commonroad data/commonroad/USA_US101-4_1_T-1.xml -o us101.json
"""

from __future__ import annotations

import signal
import sys
import warnings
from pathlib import Path

import bumpsurf_rs as bs
from bumpsurf_rs._bumpsurf_rs import cli_main
from bumpsurf_rs._usage import OneLineParser
from bumpsurf_rs.study.command import HELP as STUDY_HELP
from bumpsurf_rs.study.command import main as study_command

__all__ = ["PYTHON_COMMANDS", "draw", "main", "run"]

#: The subcommands implemented here, with their one-line help for ``--help``.
PYTHON_COMMANDS = {
    "plot": "Plan and drive a scenario, and draw its world, Bump-Surface, convergence, "
    "speed and TTC profiles as PNG files (matplotlib)",
    "study": STUDY_HELP,
}

NO_MATPLOTLIB = "matplotlib is missing: no pictures (pip install 'bumpsurf_rs[plot]')"


def _moments(sim: bs.SimResult) -> list[float]:
    """Snapshot times: each change of speed, each obstacle cleared, two moments of each
    detour, and the end; six at most."""
    kinds = ("accelerate", "decelerate", "replan", "emergency_brake", "cleared")
    times = [e["t"] for e in sim.events if e["kind"] in kinds]
    times += [lp["t"] + dt for lp in sim.local_paths for dt in (1.0, 2.0)]
    end = float(sim.trajectory["t"][-1])
    picked = sorted({round(t, 2) for t in times if t < end})
    return [*picked[:5], end]


def draw(
    scenario: bs.Scenario, plan: bs.PlanResult, sim: bs.SimResult, out: Path, animate: bool
) -> list[str]:
    """Writes the pictures of a run into ``out``; returns their file names."""
    from bumpsurf_rs import plot

    out = Path(out)
    figures = {
        "world.png": plot.world(scenario, plan),
        "bump_surface.png": plot.bump_surface(scenario, plan),
        "convergence.png": plot.convergence(plan),
        "speed_profile.png": plot.speed_profile(sim),
    }
    if scenario.moving_obstacles:
        figures["ttc_profile.png"] = plot.ttc_profile(sim, scenario)
        figures["snapshots.png"] = plot.snapshots(sim, scenario, _moments(sim))
    for name, fig in figures.items():
        plot.save(fig, out / name)
    written = list(figures)
    if animate:
        plot.animate(sim, scenario, out / "animation.gif")
        written.append("animation.gif")
    return written


def _demo_pictures(
    scenario: bs.Scenario, plan: bs.PlanResult, sim: bs.SimResult, out: Path
) -> list[str]:
    """The demo's pictures (called by the core's ``demo`` after it wrote the JSON files)."""
    try:
        import bumpsurf_rs.plot  # noqa: F401
    except ImportError:
        print(NO_MATPLOTLIB, file=sys.stderr)
        return []
    return draw(scenario, plan, sim, Path(out), animate=True)


def plot_command(argv: list[str], prog: str) -> int:
    """``plot FILE [--out DIR]``: the run's report (as ``simulate`` prints it, with the plan
    line first) and its pictures."""
    parser = OneLineParser(prog=f"{prog} plot", description=PYTHON_COMMANDS["plot"])
    parser.add_argument("file", type=Path, help="The scenario file (JSON).")
    parser.add_argument("--out", type=Path, default=Path("."), help="Folder for the pictures.")
    args = parser.parse_args(argv)
    try:
        import bumpsurf_rs.plot  # noqa: F401
    except ImportError:
        print(f"{prog}: {NO_MATPLOTLIB}", file=sys.stderr)
        return 2
    try:
        scenario = bs.Scenario.load(args.file)
        sim = bs.simulate(scenario)
    except bs.BumpsurfError as e:
        print(f"{prog}: {e}", file=sys.stderr)
        return 2
    print(sim.report())
    try:
        args.out.mkdir(parents=True, exist_ok=True)
        written = draw(scenario, sim.global_plan, sim, args.out, animate=False)
    except OSError as e:
        print(f"{prog}: {args.out}: {e.strerror or e}", file=sys.stderr)
        return 2
    print(f"wrote {', '.join(written)} to {args.out}")
    return 0 if sim.reached_goal and not sim.collided else 1


def import_commonroad(argv: list[str], prog: str) -> int:
    """``import commonroad FILE -o OUT [--planning-problem ID]``: a CommonRoad scenario as
    a scenario file (``bumpsurf_rs.io.from_commonroad``)."""
    parser = OneLineParser(
        prog=f"{prog} import commonroad",
        description="A CommonRoad scenario (XML) as a scenario file: the road, the "
        "obstacles with their recorded trajectories, the planning problem (commonroad-io).",
    )
    parser.add_argument("file", type=Path, help="The CommonRoad file (XML).")
    parser.add_argument("-o", "--output", type=Path, required=True, help="Write it here (JSON).")
    parser.add_argument(
        "--planning-problem", type=int, default=None, help="The problem's id (default: the first)."
    )
    args = parser.parse_args(argv)
    try:
        # the reader's own warnings are not the command's output: what is wrong with the
        # file is the one line of the error below
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            scenario = bs.io.from_commonroad(args.file, planning_problem=args.planning_problem)
    except (ImportError, bs.BumpsurfError) as e:
        print(f"{prog}: {' '.join(str(e).split())}", file=sys.stderr)
        return 2
    try:
        args.output.write_text(scenario.to_json() + "\n")
    except OSError as e:
        print(f"{prog}: {args.output}: {e.strerror}", file=sys.stderr)
        return 2
    print(
        f"{args.output}: {len(scenario.static_obstacles)} static and "
        f"{len(scenario.moving_obstacles)} moving obstacles"
    )
    return 0


def run(argv: list[str], prog: str = "bumpsurf") -> int:
    """Runs the command line ``argv`` (without the program name) in this process and
    returns its exit code. Ctrl-C stops a long plan or simulation within a scored piece or
    a step and raises ``KeyboardInterrupt`` (which :func:`main` and ``python -m
    bumpsurf_rs`` turn into exit 130)."""
    if argv and argv[0] == "plot":
        return plot_command(argv[1:], prog)
    if argv and argv[0] == "study":
        return study_command(argv[1:], prog=prog)
    if argv[:2] == ["import", "commonroad"]:
        return import_commonroad(argv[2:], prog)
    sys.stdout.flush()  # the core writes to the same stdout, unbuffered by Python
    return cli_main(
        argv,
        prog=prog,
        extra_commands=list(PYTHON_COMMANDS.items()),
        demo_pictures=_demo_pictures,
    )


def main() -> int:
    """The console script: ``bumpsurf ARGS...``. Ctrl-C ends it at once, as it ends the
    binary."""
    signal.signal(signal.SIGINT, signal.SIG_DFL)
    return run(sys.argv[1:])


if __name__ == "__main__":
    sys.exit(main())
