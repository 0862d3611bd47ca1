"""Values that pass validation must not crash, hang or lie.

Every case runs in a child process under a 6 GB address-space limit and a time limit, so an
abort, a segfault, a runaway allocation or an endless loop fails the test instead of taking
pytest with it. From Python a case must end in a value or a project error; from the CLI in
exit 0, 1 or 2 with one line on stderr.
"""

from __future__ import annotations

import json
import subprocess
import sys
import textwrap
from pathlib import Path
from typing import Any

import pytest
from conftest import ROOT, SCENARIOS

MEMORY = 6 * 1024**3
#: A guard against hangs only, never a verdict: several times what the slowest case needs
#: on a slow machine with one core (about 90 s), so a slow machine passes what a fast one
#: does. Speed is measured in benchmarks (docs/benchmarks.md).
SECONDS = 900

PRELUDE = f"""
import resource, sys
resource.setrlimit(resource.RLIMIT_AS, ({MEMORY}, {MEMORY}))
import numpy as np
import bumpsurf_rs as bs
ROOT = {str(ROOT)!r}
def outcome(call):
    try:
        value = call()
    except bs.BumpsurfError as e:
        print("project-error", type(e).__name__, str(e).splitlines()[0][:300])
        return
    print("value", repr(value)[:300])
"""


def run_python(body: str) -> str:
    code = PRELUDE + textwrap.dedent(body)
    done = subprocess.run(
        [sys.executable, "-c", code],
        capture_output=True,
        text=True,
        timeout=SECONDS,
        cwd=ROOT,
        check=False,
    )
    assert done.returncode == 0, (done.returncode, done.stderr[-2000:])
    return done.stdout


def bumpsurf(args: list[str], tmp_path: Path) -> subprocess.CompletedProcess[str]:
    script = (
        f"import resource; resource.setrlimit(resource.RLIMIT_AS, ({MEMORY}, {MEMORY}));"
        "import sys; from bumpsurf_rs.cli import main; sys.exit(main())"
    )
    done = subprocess.run(
        [sys.executable, "-c", script, *args],
        capture_output=True,
        text=True,
        timeout=SECONDS,
        cwd=tmp_path,
        check=False,
    )
    assert done.returncode in (0, 1, 2), (done.returncode, done.stderr[-2000:])
    if done.returncode == 2:
        assert len(done.stderr.strip().splitlines()) == 1, done.stderr
    return done


def edited(tmp_path: Path, name: str, change: dict[str, object]) -> Path:
    data = json.loads((SCENARIOS / f"{name}.json").read_text())
    for key, value in change.items():
        section, _, field = key.partition(".")
        if field:
            data.setdefault(section, {})[field] = value
        else:
            data[section] = value
    out = tmp_path / f"{name}-edited.json"
    out.write_text(json.dumps(data))
    return out


@pytest.mark.parametrize(
    "flag,value",
    [
        ("--generations", "1000000000"),
        ("--population", str(2**63)),
        ("--control-points", str(2**63)),
    ],
)
def test_huge_counts_on_the_command_line_are_refused(flag: str, value: str, tmp_path: Path) -> None:
    done = bumpsurf(
        ["plan", str(SCENARIOS / "paper_like.json"), flag, value, "--time-limit", "2"], tmp_path
    )
    assert done.returncode == 2
    assert flag.lstrip("-").replace("-", "_") in done.stderr


@pytest.mark.parametrize(
    "change",
    [
        {"planner.samples": 2**62},
        {"planner.generations": 2**62},
        {"decision.detour_population": 10**9},
        {"decision.detour_control_points": 10**6},
        {"sim.dt": 1e-9, "sim.t_max": 40.0},
        {"robot.speed": 0.0},
        {"world": {"xmin": -1e308, "ymin": 0.0, "xmax": 1e308, "ymax": 10.0}},
    ],
)
def test_values_that_would_exhaust_memory_or_time_are_refused(
    change: dict[str, object], tmp_path: Path
) -> None:
    done = bumpsurf(["validate", str(edited(tmp_path, "paper_like", change))], tmp_path)
    assert done.returncode == 2
    field = next(iter(change)).split(".")[0]
    assert done.stderr.startswith("bumpsurf: ") and field in done.stderr


def test_a_coarse_time_step_cannot_tunnel_through_a_mover(tmp_path: Path) -> None:
    """At dt = 3 the head-on mover would jump over the robot between two steps; the check
    between steps finds the contact (the same run at dt = 0.05 detours)."""
    done = bumpsurf(
        ["simulate", str(edited(tmp_path, "head_on", {"sim.dt": 3.0, "decision.mode": "paper"}))],
        tmp_path,
    )
    outcome = [line for line in done.stdout.splitlines() if "reached goal" in line]
    assert outcome and "collided true" in outcome[-1], done.stdout


@pytest.mark.parametrize(
    "make",
    [
        "d = {'name': 'x'}; d['description'] = d",
        "l = []; l.append(l); d = {'static_obstacles': l}",
        "d = {}\ncur = d\nfor _ in range(100000):\n    cur['a'] = {}\n    cur = cur['a']",
    ],
)
def test_self_containing_or_deep_objects_are_a_scenario_error(make: str) -> None:
    out = run_python(
        f"""
{make}
outcome(lambda: bs.Scenario.from_dict(d))
"""
    )
    assert out.startswith("project-error ScenarioError"), out


def test_integer_rules_are_the_same_from_a_dict_and_from_text() -> None:
    out = run_python(
        """
base = bs.Scenario.load(ROOT + "/scenarios/paper_like.json").to_dict()
base["robot"]["sensor_range"] = 2**64
text = __import__("json").dumps(base)
outcome(lambda: bs.Scenario.from_dict(base).robot["sensor_range"])
outcome(lambda: bs.Scenario.from_json(text).robot["sensor_range"])
"""
    )
    first, second = out.strip().splitlines()
    assert first == second and first.startswith("value"), out


@pytest.mark.parametrize(
    "call",
    [
        "c.resample(2**62)",
        "c.resample(-3)",
        "c.resample_parameters(2**62)",
        "bs.BSplineCurve(np.zeros((3, 2)), degree=-1)",
        "bs.random_scenario('sparse', -1)",
        "bs.random_scenario('sparse', 1, static_count=2**40)",
        "bs.paper_experiment(2**70)",
    ],
)
def test_out_of_range_integers_are_argument_errors(call: str) -> None:
    out = run_python(
        f"""
c = bs.BSplineCurve(np.array([[0.0, 0.0], [1.0, 0.0], [2.0, 1.0]]))
outcome(lambda: {call})
"""
    )
    assert out.startswith("project-error ArgumentError"), out


@pytest.mark.parametrize(
    "points",
    [
        "[[0.7, 0.7], [1e154, 1e154], [9.3, 9.3]]",
        "np.linspace([0.7, 0.7], [9.3, 9.3], 3000)",
    ],
)
def test_evaluate_path_refuses_polygons_it_cannot_score_quickly(points: str) -> None:
    out = run_python(
        f"""
s = bs.Scenario.load(ROOT + "/scenarios/paper_like.json")
outcome(lambda: bs.evaluate_path(s, np.array({points}, dtype=float)))
"""
    )
    assert out.startswith("project-error ArgumentError") and "control_points" in out, out


def test_a_plan_of_another_scenario_is_not_driven() -> None:
    out = run_python(
        """
paper = bs.Scenario.load(ROOT + "/scenarios/paper_like.json")
other = bs.Scenario.load(ROOT + "/scenarios/head_on.json").replace(
    {"planner": {"population": 30, "generations": 10}}
)
outcome(lambda: bs.simulate(paper, plan=bs.plan(other)))
"""
    )
    assert out.startswith("project-error ArgumentError") and "plan" in out, out


def test_output_is_checked_before_the_work_and_written_whole(tmp_path: Path) -> None:
    done = bumpsurf(
        ["plan", str(SCENARIOS / "crossing.json"), "-o", str(tmp_path / "missing" / "p.json")],
        tmp_path,
    )
    assert done.returncode == 2 and "missing" in done.stderr
    target = tmp_path / "plan.json"
    target.write_text("old")
    done = bumpsurf(
        ["plan", str(SCENARIOS / "crossing.json"), "--generations", "5", "-o", str(target)],
        tmp_path,
    )
    assert json.loads(target.read_text())["generations"] == 5
    assert [p.name for p in tmp_path.iterdir()] == ["plan.json"]  # no temporary left


def test_ctrl_c_stops_a_long_simulation() -> None:
    """A run of nine million steps (hours) heeds Ctrl-C: it is interrupted, not finished."""
    script = """
import os, signal, threading
import bumpsurf_rs as bs
s = bs.Scenario.load(ROOT + "/scenarios/head_on.json").replace(
    {"sim": {"dt": 1e-5, "t_max": 90.0}, "planner": {"population": 30, "generations": 10}}
)
signal.signal(signal.SIGINT, signal.default_int_handler)
threading.Timer(1.0, os.kill, (os.getpid(), signal.SIGINT)).start()
try:
    bs.simulate(s)
    print("finished")
except KeyboardInterrupt:
    print("interrupted")
"""
    assert run_python(script).split() == ["interrupted"]


def test_ctrl_c_stops_a_plan_inside_a_heavy_generation() -> None:
    """Ctrl-C is heard between scored pieces, not at a generation's end: the signal is sent
    as the first generation is reported, and the second (3 x 10^4 paths to score, far longer
    than the 20 ms in which the waiting thread looks for a signal) is never reported."""
    script = """
import os, signal
import bumpsurf_rs as bs
s = bs.Scenario.load(ROOT + "/scenarios/paper_like.json").replace(
    {"planner": {"population": 30000, "generations": 3}}
)
signal.signal(signal.SIGINT, signal.default_int_handler)
reported = []
def progress(g, f, n):
    reported.append(g)
    if len(reported) == 1:
        os.kill(os.getpid(), signal.SIGINT)  # from the worker: Python hears it on the main thread
try:
    bs.plan(s, progress=progress)
    print("finished", len(reported))
except KeyboardInterrupt:
    print("interrupted", len(reported))
"""
    assert run_python(script).split() == ["interrupted", "1"]


@pytest.mark.parametrize(
    "world",
    [
        {"xmin": 0.0, "ymin": 0.0, "xmax": 1e4, "ymax": 1e4},
        {"xmin": 0.0, "ymin": 0.0, "xmax": 2000.0, "ymax": 2000.0},
        {"xmin": 0.0, "ymin": 0.0, "xmax": 1e9, "ymax": 1e9},
    ],
)
def test_a_huge_world_is_built_within_memory_and_time(
    world: dict[str, float], tmp_path: Path
) -> None:
    done = bumpsurf(["info", str(edited(tmp_path, "paper_like", {"world": world}))], tmp_path)
    assert done.returncode in (0, 2), done.stderr


def test_a_tiny_robot_plans_within_memory_and_ends(tmp_path: Path) -> None:
    """paper_like with robot.width = 0.001: the distance field is coarsened to its cap and
    the samples follow the robot's size; a plan of a few generations ends (exact or not)."""
    scenario = edited(
        tmp_path,
        "paper_like",
        {"robot.width": 0.001, "robot.length": 0.002, "robot.rear_overhang": 0.0005},
    )
    done = bumpsurf(["plan", str(scenario), "--generations", "5", "--quiet"], tmp_path)
    assert done.returncode in (0, 1), done.stderr


def test_an_automatic_run_too_long_for_its_step_is_refused(tmp_path: Path) -> None:
    scenario = edited(tmp_path, "crossing", {"sim": {"dt": 1e-9}, "planner.generations": 5})
    done = bumpsurf(["simulate", str(scenario)], tmp_path)
    assert done.returncode == 2 and "sim.dt" in done.stderr, done.stderr


def ring(n: int, r: float, cx: float, cy: float) -> list[list[float]]:
    import math

    return [
        [cx + r * math.cos(2 * math.pi * k / n), cy + r * math.sin(2 * math.pi * k / n)]
        for k in range(n)
    ]


@pytest.mark.parametrize("vertices", [20_000, pytest.param(100_000, marks=pytest.mark.long)])
def test_big_polygons_validate_and_plan(vertices: int, tmp_path: Path) -> None:
    scenario = edited(
        tmp_path, "paper_like", {"static_obstacles": [{"polygon": ring(vertices, 2.0, 5.0, 5.0)}]}
    )
    done = bumpsurf(["validate", str(scenario)], tmp_path)
    assert done.returncode == 0, done.stderr
    done = bumpsurf(["plan", str(scenario), "--generations", "20", "--quiet"], tmp_path)
    assert done.returncode in (0, 1), done.stderr


def crowded_star(n: int) -> list[list[float]]:
    """n vertices alternating between radii 1.5 and 2.2 about (5, 5): n / 2 long, thin
    spikes, every one crossing the cells of a grid that its neighbours cross too."""
    import math

    return [
        [
            5 + (1.5 if k % 2 == 0 else 2.2) * math.cos(2 * math.pi * k / n),
            5 + (1.5 if k % 2 == 0 else 2.2) * math.sin(2 * math.pi * k / n),
        ]
        for k in range(n)
    ]


@pytest.mark.parametrize(
    "vertices",
    [
        20_000,
        pytest.param(100_000, marks=pytest.mark.long),
        pytest.param(250_000, marks=pytest.mark.long),
    ],
)
def test_a_polygon_of_crowded_spikes_is_built_in_n_log_n(vertices: int, tmp_path: Path) -> None:
    """Simplicity, convex pieces and narrow passages of up to 250,000 crowded vertices (the
    cap) within the memory limit and without a hang; a pair of obstacles makes the passages
    search."""
    scenario = edited(
        tmp_path,
        "paper_like",
        {
            "static_obstacles": [
                {"polygon": crowded_star(vertices - 4)},
                {"polygon": [[7.3, 4.8], [7.6, 4.8], [7.6, 5.2], [7.3, 5.2]]},
            ]
        },
    )
    done = bumpsurf(["info", str(scenario)], tmp_path)
    assert done.returncode == 0, done.stderr
    assert "narrow" in done.stdout or "virtual" in done.stdout, done.stdout


def test_more_vertices_than_the_cap_are_refused(tmp_path: Path) -> None:
    scenario = edited(
        tmp_path, "paper_like", {"static_obstacles": [{"polygon": ring(250_001, 2.0, 5.0, 5.0)}]}
    )
    done = bumpsurf(["validate", str(scenario)], tmp_path)
    assert done.returncode == 2
    assert "static_obstacles: must have at most 250000 vertices in all, got 250001" in done.stderr


def test_two_thousand_obstacles_are_mapped_quickly(tmp_path: Path) -> None:
    import math
    import random

    rng = random.Random(5)
    obstacles = []
    while len(obstacles) < 2000:
        x, y = rng.uniform(2, 98), rng.uniform(2, 98)
        if min(math.hypot(x - 1, y - 1), math.hypot(x - 99, y - 99)) < 3:
            continue
        obstacles.append({"polygon": ring(6, 0.2, x, y)})
    scenario = edited(
        tmp_path,
        "paper_like",
        {
            "world": {"xmin": 0, "ymin": 0, "xmax": 100, "ymax": 100},
            "static_obstacles": obstacles,
            "moving_obstacles": [],
            "goal": {"x": 99.0, "y": 99.0, "theta": 0.785},
            "start": {"x": 1.0, "y": 1.0, "theta": 0.785},
        },
    )
    done = bumpsurf(["info", str(scenario)], tmp_path)
    assert done.returncode in (0, 2), done.stderr


LENGTHS = {
    "world": ["xmin", "ymin", "xmax", "ymax"],
    "robot": [
        "length",
        "width",
        "wheelbase",
        "rear_overhang",
        "speed",
        "max_speed",
        "max_accel",
        "max_decel",
        "sensor_range",
    ],
    "start": ["x", "y"],
    "goal": ["x", "y"],
    "planner": ["d_safe"],
    "decision": ["safety_margin"],
}
MOVER_LENGTHS = ["x", "y", "speed", "length", "width", "rear_overhang"]


def scaled(scenario: Any, k: float) -> Any:
    """The same scenario in other units: every length (and speed, acceleration) times k,
    every time and angle as it is."""
    d = scenario.to_dict()
    for section, fields in LENGTHS.items():
        for f in fields:
            if d.get(section, {}).get(f) is not None:
                d[section][f] *= k
    d["static_obstacles"] = [
        {**o, "polygon": [[x * k, y * k] for x, y in o["polygon"]]} for o in d["static_obstacles"]
    ]
    d["moving_obstacles"] = [
        {f: (v * k if f in MOVER_LENGTHS and v is not None else v) for f, v in m.items()}
        for m in d["moving_obstacles"]
    ]
    return type(scenario).from_dict(d)


@pytest.mark.parametrize("k", [1e4, 1e-4])
def test_units_do_not_matter_to_the_planner(k: float) -> None:
    """paper_like in units 10^4 times larger or smaller plans as well: the search works in
    the unit square and every tolerance is relative, so only rounding differs (and a GA
    amplifies rounding into another, equally good, path)."""
    import bumpsurf_rs as bs

    base = bs.Scenario.load(SCENARIOS / "paper_like.json").replace(
        {"planner": {"population": 80, "generations": 60}}
    )
    one, other = bs.plan(base), bs.plan(scaled(base, k))
    assert one.status == other.status == "exact"
    assert other.length == pytest.approx(one.length * k, rel=0.03)
    assert other.min_clearance >= base.planner["d_safe"] * k
    # the same GA runs; the polish's count follows the path it starts from
    assert [a["evaluations"] for a in other.attempts] == [a["evaluations"] for a in one.attempts]


@pytest.mark.parametrize("k", [1e4, 1e-4])
@pytest.mark.parametrize("name", ["crossing", "head_on", "paper_like"])
def test_units_do_not_matter_to_the_dynamic_phase(name: str, k: float) -> None:
    """The example encounters in units 10^4 times larger or smaller: the same outcome and
    the same actions (the detour's buffers and offsets are in robot lengths)."""
    import bumpsurf_rs as bs

    base = bs.Scenario.load(SCENARIOS / f"{name}.json")
    one, other = bs.simulate(base), bs.simulate(scaled(base, k))
    assert other.outcome == one.outcome == "reached_goal"
    actions = {"accelerate", "decelerate", "replan", "emergency_brake"}
    kinds = [{e["kind"] for e in r.events} & actions for r in (one, other)]
    assert kinds[0] == kinds[1], kinds
    assert other.time_to_goal == pytest.approx(one.time_to_goal, rel=0.05)
