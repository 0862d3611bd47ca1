"""``python -m bumpsurf_rs``: the ``bumpsurf`` command line, with pictures.

Every subcommand of ``bumpsurf`` is here, run by the same Rust code and printing the same
text (``bumpsurf --help`` lists them); ``demo`` also draws the experiment's pictures, and
``plot`` draws a scenario's. The pictures need the ``plot`` extra (matplotlib, pillow).
``study`` runs a study (``bumpsurf_rs.study``, docs/studies.md; the ``study`` extra).

    python -m bumpsurf_rs demo [--out demo] [--seed N]
    python -m bumpsurf_rs plot scenarios/head_on.json [--out DIR]
    python -m bumpsurf_rs info scenarios/paper_like.json
    python -m bumpsurf_rs study studies/safety.toml --out runs/safety [--limit N] [--ray]
    python -m bumpsurf_rs import commonroad data/commonroad/USA_US101-4_1_T-1.xml -o us101.json

``import commonroad`` is read here, through commonroad-io (the ``commonroad`` extra); the
other importers run in the core.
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

PROG = "python -m bumpsurf_rs"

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


def plot_command(argv: list[str]) -> int:
    """``plot FILE [--out DIR]``: the run's report (as ``simulate`` prints it, with the plan
    line first) and its pictures."""
    parser = OneLineParser(prog=f"{PROG} plot", description=PYTHON_COMMANDS["plot"])
    parser.add_argument("file", type=Path, help="The scenario file (JSON).")
    parser.add_argument("--out", type=Path, default=Path("."), help="Folder for the pictures.")
    args = parser.parse_args(argv)
    try:
        import bumpsurf_rs.plot  # noqa: F401
    except ImportError:
        print(f"bumpsurf: {NO_MATPLOTLIB}", file=sys.stderr)
        return 2
    try:
        scenario = bs.Scenario.load(args.file)
        sim = bs.simulate(scenario)
    except bs.BumpsurfError as e:
        print(f"bumpsurf: {e}", file=sys.stderr)
        return 2
    print(sim.report())
    try:
        args.out.mkdir(parents=True, exist_ok=True)
        written = draw(scenario, sim.global_plan, sim, args.out, animate=False)
    except OSError as e:
        print(f"bumpsurf: {args.out}: {e.strerror or e}", file=sys.stderr)
        return 2
    print(f"wrote {', '.join(written)} to {args.out}")
    return 0 if sim.reached_goal and not sim.collided else 1


def import_commonroad(argv: list[str], prog: str = PROG) -> int:
    """``import commonroad FILE -o OUT [--planning-problem ID]``: a CommonRoad scenario as
    a scenario file (``bumpsurf_rs.io.from_commonroad``); ``prog`` names the command in
    its usage text."""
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
        print(f"bumpsurf: {' '.join(str(e).split())}", file=sys.stderr)
        return 2
    try:
        args.output.write_text(scenario.to_json() + "\n")
    except OSError as e:
        print(f"bumpsurf: {args.output}: {e.strerror}", file=sys.stderr)
        return 2
    print(
        f"{args.output}: {len(scenario.static_obstacles)} static and "
        f"{len(scenario.moving_obstacles)} moving obstacles"
    )
    return 0


def demo(out: Path, seed: int = bs.DEMO_SEED) -> int:
    """``demo --out OUT --seed SEED``: the paper's experiment, its report, files and
    pictures; returns the exit code."""
    return main(["demo", "--out", str(out), "--seed", str(seed)])


def main(argv: list[str] | None = None) -> int:
    """Runs ``python -m bumpsurf_rs ARGS...``; returns the exit code."""
    argv = sys.argv[1:] if argv is None else list(argv)
    try:
        if argv and argv[0] == "plot":
            return plot_command(argv[1:])
        if argv and argv[0] == "study":
            return study_command(argv[1:], prog=PROG)
        if argv[:2] == ["import", "commonroad"]:
            return import_commonroad(argv[2:])
        sys.stdout.flush()  # the core writes to the same stdout, unbuffered by Python
        return cli_main(
            argv,
            prog=PROG,
            extra_commands=list(PYTHON_COMMANDS.items()),
            demo_pictures=_demo_pictures,
        )
    except KeyboardInterrupt:
        print(f"{PROG}: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    signal.signal(signal.SIGINT, signal.SIG_DFL)
    sys.exit(main())
