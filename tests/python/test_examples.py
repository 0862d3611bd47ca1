"""The scripts in examples/ run in --quick mode and write what they say they write.

Each example is imported by path and its ``main(["--quick", "--out", DIR])`` called once
per module (the fixtures); the tests then check the files it wrote against the API.
Pictures are checked only when matplotlib is installed.
"""

from __future__ import annotations

import contextlib
import csv
import importlib.util
import io
import json
import subprocess
import sys
from pathlib import Path
from types import ModuleType
from typing import Any

import bumpsurf_rs as bs
import numpy as np
import pytest
from conftest import ROOT
from continuous_oracle import assert_feasible_everywhere

# one worker runs this module: its tests share a module fixture that is expensive to build
pytestmark = pytest.mark.xdist_group("examples")

EXAMPLES = ROOT / "examples"
NAMES = ["quick_start", "custom_world", "score_external_path", "monte_carlo_study"]


def load(name: str) -> ModuleType:
    spec = importlib.util.spec_from_file_location(f"examples_{name}", EXAMPLES / f"{name}.py")
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module  # dataclasses look their module up here
    spec.loader.exec_module(module)
    return module


def run(name: str, out: Path) -> str:
    """Runs an example's main in --quick mode into `out`; returns what it printed."""
    printed = io.StringIO()
    with contextlib.redirect_stdout(printed):
        code = load(name).main(["--quick", "--out", str(out)])
    assert code == 0, printed.getvalue()
    return printed.getvalue()


def read_json(path: Path) -> Any:
    assert path.is_file() and path.stat().st_size > 100, path
    return json.loads(path.read_text())


def assert_png(path: Path) -> None:
    assert path.is_file(), path
    data = path.read_bytes()
    assert data.startswith(b"\x89PNG\r\n\x1a\n") and len(data) > 5_000, path


def run_in_tmp(example: str, factory: pytest.TempPathFactory) -> tuple[Path, str]:
    """Runs an example with --quick into a fresh folder: the folder and what it printed."""
    out = factory.mktemp(example)
    return out, run(example, out)


@pytest.fixture(scope="module")
def quick_start(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, str]:
    return run_in_tmp("quick_start", tmp_path_factory)


@pytest.fixture(scope="module")
def custom_world(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, str]:
    return run_in_tmp("custom_world", tmp_path_factory)


@pytest.fixture(scope="module")
def scores(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, str]:
    return run_in_tmp("score_external_path", tmp_path_factory)


@pytest.fixture(scope="module")
def monte_carlo(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, str]:
    return run_in_tmp("monte_carlo_study", tmp_path_factory)


def test_quick_start_plans_and_reaches_the_goal(quick_start: tuple[Path, str]) -> None:
    out, printed = quick_start
    plan = read_json(out / "plan.json")
    assert plan["status"] == "exact" and plan["feasible"]
    assert plan["min_clearance"] >= plan["d_safe"]
    scenario = bs.Scenario.load(ROOT / "scenarios" / "paper_like.json")
    assert_feasible_everywhere(scenario, np.array(plan["control_points"]))
    assert plan["max_curvature"] <= plan["curvature_limit"]
    scenario = bs.Scenario.load(ROOT / "scenarios" / "paper_like.json")
    start, goal = scenario.start, scenario.goal
    assert plan["control_points"][0] == pytest.approx([start["x"], start["y"]])
    assert plan["control_points"][-1] == pytest.approx([goal["x"], goal["y"]])
    # the quick budget, not the file's
    assert plan["generations"] == 100 < scenario.planner["generations"]
    sim = read_json(out / "sim.json")
    assert sim["outcome"] == "reached_goal" and not sim["collided"]
    assert len(sim["obstacles"]) == len(scenario.moving_obstacles) == 2
    assert sim["events"] and sim["events"][-1]["kind"] == "goal"
    assert "outcome       reached_goal" in printed
    assert f"length        {plan['length']:.3f}" in printed


def test_quick_start_pictures(quick_start: tuple[Path, str]) -> None:
    pytest.importorskip("matplotlib")
    out, _ = quick_start
    assert_png(out / "world.png")
    assert_png(out / "speed.png")


def test_custom_world_scenario_round_trips_and_keeps_clearance(
    custom_world: tuple[Path, str],
) -> None:
    out, printed = custom_world
    scenario = bs.Scenario.load(out / "scenario.json")  # written by the example, loadable
    assert scenario.name == "warehouse" and len(scenario.static_obstacles) == 4
    assert scenario.moving_obstacles == []
    assert scenario.world == {"xmin": 0.0, "ymin": 0.0, "xmax": 12.0, "ymax": 8.0}
    plan = read_json(out / "plan.json")
    assert plan["feasible"]
    assert_feasible_everywhere(scenario, np.array(plan["control_points"]))
    # the clearance the example printed, recomputed from the saved files
    clearance = bs.World(scenario).clearance(np.array(plan["poses"]))
    assert clearance.min() >= scenario.planner["d_safe"]
    assert f"clearance along the path: min {clearance.min():.4f}" in printed
    assert "kept at every sample: True" in printed
    assert "validation at work: robot.width" in printed
    sim = read_json(out / "sim.json")
    assert len(sim["obstacles"]) == 1  # the mover place_mover added
    assert sim["outcome"] == "reached_goal" and not sim["collided"]


def test_custom_world_picture(custom_world: tuple[Path, str]) -> None:
    pytest.importorskip("matplotlib")
    assert_png(custom_world[0] / "world.png")


def test_score_external_path_tells_feasible_from_infeasible(scores: tuple[Path, str]) -> None:
    out, printed = scores
    by_name = {e["name"]: e for e in read_json(out / "scores.json")}
    assert set(by_name) == {"straight_line", "hand_drawn", "sharp_kink", "stops_short", "planned"}

    straight = by_name["straight_line"]  # through obstacles: clearance violated
    assert not straight["feasible"]
    assert straight["violations"]["clearance_stretches"] > 0
    assert straight["violations"]["curvature_excess"] == 0
    assert straight["min_clearance"] < straight["d_safe"]
    assert "straight_line  INFEASIBLE" in printed

    kink = by_name["sharp_kink"]  # clear of obstacles, but too sharp
    assert not kink["feasible"]
    assert kink["violations"]["curvature_excess"] > 0
    assert kink["violations"]["clearance_stretches"] == 0
    assert kink["max_curvature"] > kink["curvature_limit"]

    for name in ("hand_drawn", "planned"):
        assert by_name[name]["feasible"], name
        scenario = bs.Scenario.load(ROOT / "scenarios" / "paper_like.json")
        assert_feasible_everywhere(scenario, np.array(by_name[name]["control_points"]))
        assert by_name[name]["min_clearance"] >= by_name[name]["d_safe"]
    # not a path to the goal: evaluate_path refuses it, naming the control point
    assert by_name["stops_short"]["refused"].startswith("control_points[-1]: must be the goal")
    assert "usable paths: hand_drawn, planned" in printed
    assert "two points are refused: control_points" in printed


def test_score_external_path_pictures(scores: tuple[Path, str]) -> None:
    pytest.importorskip("matplotlib")
    for name in ("straight_line", "hand_drawn", "sharp_kink", "planned"):
        assert_png(scores[0] / f"path_{name}.png")
    assert not (scores[0] / "path_stops_short.png").exists()


def test_monte_carlo_study_tabulates_every_placement(monte_carlo: tuple[Path, str]) -> None:
    out, printed = monte_carlo
    summary = read_json(out / "summary.json")
    budget, table = summary["budget"], summary["table"]
    assert budget["worlds"] == 5 and budget["movers"] == 3  # the --quick numbers
    assert set(table) == {"crossing", "head_on", "overtaking"}
    with (out / "runs.csv").open(newline="") as stream:
        rows = list(csv.DictReader(stream))
    planned_worlds = budget["worlds"] - summary["unplanned_worlds"]
    assert planned_worlds > 0
    for kind, row in table.items():
        # every placement was either run or refused, one per kind per planned world
        assert row["runs"] + row["refused"] == planned_worlds * budget["movers"] // 3, kind
        assert row["runs"] == sum(r["kind"] == kind for r in rows)
        assert row["reached_goal"] == sum(
            r["kind"] == kind and r["outcome"] == "reached_goal" for r in rows
        )
        assert row["detours"] == sum(r["kind"] == kind and int(r["detours"]) > 0 for r in rows)
        assert row["collisions"] == 0, rows  # the project's claim: avoidable encounters
    # crossing and overtaking placements always exist; only head-on ones may be refused
    assert table["crossing"]["refused"] == table["overtaking"]["refused"] == 0
    assert table["crossing"]["runs"] > 0 and table["overtaking"]["runs"] > 0
    total = sum(row["runs"] for row in table.values())
    assert len(rows) == total and f"{total} runs written" in printed


@pytest.mark.parametrize("name", NAMES)
def test_examples_run_as_scripts(name: str, tmp_path: Path) -> None:
    """The ``if __name__ == "__main__"`` wiring: --help documents the two common flags."""
    done = subprocess.run(
        [sys.executable, str(EXAMPLES / f"{name}.py"), "--help"],
        capture_output=True,
        text=True,
        timeout=600,
        cwd=tmp_path,
    )
    assert done.returncode == 0, done.stderr
    assert "--quick" in done.stdout and "--out" in done.stdout


def test_a_script_exits_with_mains_code(tmp_path: Path) -> None:
    done = subprocess.run(
        [
            sys.executable,
            str(EXAMPLES / "monte_carlo_study.py"),
            "--quick",
            "--worlds",
            "1",
            "--out",
            str(tmp_path),
        ],
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert done.returncode == 0, done.stderr
    assert (tmp_path / "runs.csv").is_file() and (tmp_path / "summary.json").is_file()
