"""Studies (``bumpsurf_rs.study``, docs/studies.md): the spec's errors, the Wilson bound
against scipy's, the rows of a 60-trial study on the local backend and on Ray, and a
study killed mid-run and resumed."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

import bumpsurf_rs as bs
import pytest
from bumpsurf_rs import study
from bumpsurf_rs.study import contacts
from bumpsurf_rs.study import trials as study_trials
from bumpsurf_rs.study.store import StudyFolder
from conftest import ROOT, SCENARIOS

pa = pytest.importorskip("pyarrow")
pq = pytest.importorskip("pyarrow.parquet")

SMALL = Path(__file__).parent / "studies" / "small.toml"

# one worker runs this module: its tests share a module fixture that is expensive to build
pytestmark = pytest.mark.xdist_group("study")


def small_spec(**changes: Any) -> dict[str, Any]:
    """The test study's spec as a dict, with top-level sections replaced."""
    d = study.load_spec(SMALL).to_dict()
    d.update(changes)
    return d


def deterministic(table: Any) -> list[dict[str, Any]]:
    """The rows without their timing columns."""
    return table.drop_columns(list(study.TIMING)).to_pylist()


def summary_part(text: str) -> str:
    """``summary.md`` without the run's wall-clock section."""
    return text.split(f"\n{study.RUN_HEADING}\n")[0]


# --- the Wilson bound -------------------------------------------------------------------


@pytest.mark.parametrize(
    ("k", "n"), [(0, 1), (1, 1), (0, 10), (3, 10), (10, 10), (0, 2080), (17, 280), (398, 2080)]
)
def test_the_wilson_bound_is_scipys(k: int, n: int) -> None:
    from scipy.stats import binomtest

    expected = binomtest(k, n).proportion_ci(confidence_level=0.95, method="wilson")
    lo, hi = study.wilson(k, n)
    assert lo == pytest.approx(expected.low, abs=1e-12)
    assert hi == pytest.approx(expected.high, abs=1e-12)


def test_the_wilson_bound_refuses_more_successes_than_trials() -> None:
    with pytest.raises(bs.ArgumentError, match=r"^successes: .*got 11"):
        study.wilson(11, 10)


# --- the spec -------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("changes", "message"),
    [
        ({"grids": {}}, r"^grids: unknown field"),
        ({"trials_per_world": 0}, r"^trials_per_world: must be an integer in \[1, 1000\], got 0"),
        ({"worlds": {"kinds": ["sparse", "maze"], "count": 2}}, r"^worlds.kinds\[1\]: .*'maze'"),
        ({"worlds": {"kinds": ["sparse"], "count": -1}}, r"^worlds.count: .*got -1"),
        ({"worlds": {"kinds": ["sparse"], "count": 2, "sed": 1}}, r"^worlds.sed: unknown field"),
        ({"movers": {"count": [3, 2]}}, r"^movers.count\[1\]: must be .*\[3, 20\], got 2"),
        ({"movers": {"kinds": ["crossing", "teleport"]}}, r"^movers.kinds\[1\]: .*'teleport'"),
        (
            {"grid": {"decision.detour_population": [30, -3]}},
            r"^grid.decision.detour_population\[1\] = -3: invalid value",
        ),
        ({"grid": {"planner.popluation": [30]}}, r"^grid.planner.popluation\[0\] = 30: unknown"),
        ({"grid": {"decision.mode": "paper"}}, r"^grid.decision.mode: must be a non-empty list"),
        ({"grid": {"decision.delta": [1.0, "2"]}}, r"^grid.decision.delta: .*one type"),
        (
            {"grid": {"decision": {"delta": [1.0]}, "decision.delta": [2.0]}},
            r"^grid.decision.delta: given twice",
        ),
        (
            {"scenario": {"decision": {"delta": "soon"}}},
            r"^scenario.decision.delta = 'soon': invalid type",
        ),
        ({"scenario": {"robot.sensor_range": -7}}, r"^scenario.robot.sensor_range = -7: "),
    ],
)
def test_a_bad_spec_field_is_named_with_its_value(changes: dict[str, Any], message: str) -> None:
    with pytest.raises(study.SpecError, match=message) as e:
        study.StudySpec.from_dict(small_spec(**changes))
    # a ScenarioError, so a ValueError and a BumpsurfError too
    assert isinstance(e.value, bs.ScenarioError) and isinstance(e.value, bs.BumpsurfError)


def test_a_spec_file_with_a_syntax_error_is_named_with_its_line(tmp_path: Path) -> None:
    bad = tmp_path / "bad.toml"
    bad.write_text('trials_per_world = 3\n[worlds]\nkinds = ["sparse"]\ncount = = 2\n')
    with pytest.raises(study.SpecError, match=r"bad.toml: not a valid TOML file: .*line 4"):
        study.load_spec(bad)
    with pytest.raises(bs.FileError, match=r"missing.toml"):
        study.load_spec(tmp_path / "missing.toml")


def test_the_command_line_names_the_bad_field_on_one_line(tmp_path: Path) -> None:
    spec = tmp_path / "bad.json"
    spec.write_text(json.dumps(small_spec(grid={"decision.ttc_critical": [1.0, -2.0]})))
    out = subprocess.run(
        [sys.executable, "-m", "bumpsurf_rs", "study", str(spec), "--out", str(tmp_path / "o")],
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert out.returncode == 2, out.stderr
    assert out.stderr.count("\n") == 1
    assert "grid.decision.ttc_critical[1] = -2.0: " in out.stderr


def test_the_safety_study_holds_10000_trials_in_the_documented_order() -> None:
    spec = study.load_spec(ROOT / "studies" / "safety.toml")
    assert spec.total == 10_000
    first = [spec.trial(i) for i in range(40)]
    # world index slowest, then kind, then trial: the first 40 are world 0 of every kind
    assert [t.world_kind for t in first[::10]] == list(study.WORLD_KINDS)
    assert {t.world_index for t in first} == {0}
    assert [t.trial_index for t in first[:10]] == list(range(10))
    assert len({(t.world_kind, t.world_seed) for t in map(spec.trial, range(10_000))}) == 1000


def test_simulate_many_gives_what_simulate_gives() -> None:
    base, plan = study.base_world("sparse", 3)
    scenarios = [study.add_movers(base, plan, seed)[0] for seed in (1, 2)]
    many = bs.simulate_many(scenarios, [plan, None])
    for scenario, run in zip(scenarios, many, strict=True):
        alone = bs.simulate(scenario, plan=plan).to_dict()
        got = run.to_dict()
        for d in (alone, got, alone["global_path"], got["global_path"]):
            d.pop("elapsed_s")  # wall-clock times
        assert got == alone
    with pytest.raises(bs.ArgumentError, match=r"^plans: .*2 of them, got 1"):
        bs.simulate_many(scenarios, [plan])


# --- the judge ------------------------------------------------------------------------


def test_the_contacts_are_the_steps_where_shapely_sees_the_rectangles_meet() -> None:
    # a robot that senses nothing drives into its movers; the judge, which builds and
    # tests every step's rectangles at once, finds the steps that shapely finds testing
    # the rectangles of each step one by one
    shapely_geometry = pytest.importorskip("shapely.geometry")
    met = 0
    for name in ["head_on.json", "crossing.json", "paper_like.json"]:
        scenario = bs.Scenario.load(SCENARIOS / name).replace({"robot": {"sensor_range": 0.3}})
        run = bs.simulate(scenario)
        robot = dict(scenario.robot)
        statics = [shapely_geometry.Polygon(o["polygon"]) for o in scenario.static_obstacles]
        tr = run.trajectory
        expected = []
        for t, x, y, th in zip(tr["t"], tr["x"], tr["y"], tr["theta"], strict=True):
            footprint = contacts.footprint_polygon((x, y, th), robot)
            if any(footprint.intersects(s) for s in statics):
                expected.append((float(t), -1))
            for i, m in enumerate(scenario.moving_obstacles):
                mover = contacts.mover_polygon(dict(m), robot, float(t))
                if mover is not None and footprint.intersects(mover):
                    expected.append((float(t), i))
        assert contacts.shapely_collisions(scenario, run) == expected, name
        met += len(expected)
    assert met > 0, "a blind robot meets a mover somewhere"


# --- running studies ----------------------------------------------------------------


@pytest.fixture(scope="module")
def local_run(tmp_path_factory: pytest.TempPathFactory) -> study.StudyRun:
    """The 60-trial study on the local process pool, its default chunks."""
    out = tmp_path_factory.mktemp("local")
    return study.run_study(SMALL, out, workers=2, progress=False)


def test_a_study_writes_one_row_per_trial_judged_by_shapely(local_run: study.StudyRun) -> None:
    table = local_run.table
    assert table.num_rows == 60 and local_run.ran == 60
    assert table.column_names == [name for name, _ in study.columns(study.load_spec(SMALL))]
    rows = table.to_pylist()
    assert [r["trial_id"] for r in rows] == list(range(60))
    assert {r["decision.mode"] for r in rows} == {"paper", "path_aware"}
    assert {r["judged_by"] for r in rows} == {"shapely"}
    runs = [r for r in rows if r["outcome"] != "no_path"]
    assert runs and all(1 <= r["movers"] <= 2 for r in runs)
    for r in runs:
        # shapely saw a contact exactly when the simulation reported one
        assert (r["contacts_moving"] + r["contacts_standing"] > 0) == r["collided"], r
        assert r["reached_goal"] == (r["time_to_goal"] is not None)
        if r["reached_goal"] and r["free_time_to_goal"] is not None:
            assert r["time_lost"] == pytest.approx(r["time_to_goal"] - r["free_time_to_goal"])
    assert "| all | 60 |" in local_run.summary


def test_the_files_hold_the_rows_and_the_summary(local_run: study.StudyRun, tmp_path: Path) -> None:
    spec = study.load_spec(SMALL)
    again = study.run_study(spec, tmp_path, limit=20, workers=1, progress=False)
    assert deterministic(again.table) == deterministic(local_run.table.slice(0, 20))
    assert deterministic(pq.read_table(tmp_path / "trials.parquet")) == deterministic(again.table)
    assert summary_part((tmp_path / "summary.md").read_text()) == again.summary
    assert again.summary == study.summarize(spec, again.table.to_pylist())


def test_trials_plan_on_one_thread_and_two_give_the_same_rows(
    local_run: study.StudyRun, tmp_path: Path
) -> None:
    # a trial's plans run on one thread unless the spec says otherwise; two are the same
    spec = small_spec()
    spec["scenario"]["planner"]["threads"] = 2
    two = study.run_study(
        study.StudySpec.from_dict(spec), tmp_path, limit=10, workers=1, progress=False
    )
    assert deterministic(two.table) == deterministic(local_run.table.slice(0, 10))


@pytest.mark.long  # Ray's start-up alone outlasts the rest of this module's tests
def test_ray_gives_the_identical_rows_and_summary(
    local_run: study.StudyRun, tmp_path: Path
) -> None:
    ray = pytest.importorskip("ray")
    ray.init(num_cpus=2, include_dashboard=False, _node_ip_address="127.0.0.1")
    try:
        on_ray = study.run_study(SMALL, tmp_path, backend="ray", chunk_size=7, progress=False)
    finally:
        ray.shutdown()
    assert on_ray.backend == "ray"
    assert deterministic(on_ray.table) == deterministic(local_run.table)
    assert on_ray.summary == local_run.summary
    assert summary_part((tmp_path / "summary.md").read_text()) == local_run.summary


def test_without_shapely_the_contacts_are_the_simulations_and_the_summary_says_so(
    local_run: study.StudyRun, monkeypatch: pytest.MonkeyPatch
) -> None:
    spec = study.load_spec(SMALL)
    rows = local_run.table.to_pylist()
    # a group with a contact where there is one (active avoidance may leave none)
    hit = next((r["trial_id"] for r in rows if r["collided"]), 0)
    group = range(hit - hit % 10, hit - hit % 10 + 10)
    monkeypatch.setattr(study_trials, "have_shapely", lambda: False)
    fallback = study.run_trials(spec, list(group))
    for got, want in zip(fallback, (rows[i] for i in group), strict=True):
        assert got["judged_by"] == "simulation"
        assert got["outcome"] == want["outcome"]
        # the first contact, told apart by the robot's speed, is the same
        assert bool(got["contacts_moving"]) == bool(want["contacts_moving"])
        assert bool(got["contacts_standing"]) == bool(want["contacts_standing"])
    assert "the simulation's own (shapely is not installed)" in study.summarize(spec, fallback)


def test_a_killed_study_resumes_where_it_stopped(local_run: study.StudyRun, tmp_path: Path) -> None:
    out = tmp_path / "study"
    command = [sys.executable, "-m", "bumpsurf_rs", "study", str(SMALL), "--out", str(out)]
    command += ["--limit", "30", "--workers", "2", "--quiet"]
    running = subprocess.Popen(command, start_new_session=True, stderr=subprocess.PIPE)
    # until two parts are written; a study that ends first fails here (no clock decides)
    while len(list((out / "parts").glob("part-*.parquet"))) < 2:
        assert running.poll() is None, running.stderr.read() if running.stderr else ""
        time.sleep(0.02)
    os.killpg(running.pid, signal.SIGKILL)  # the command and its workers, mid-run
    running.wait()
    kept = StudyFolder(out, study.load_spec(SMALL)).done_ids()
    assert 10 <= len(kept) < 30, len(kept)  # two parts of a world (5 trials) or more
    assert not (out / "trials.parquet").exists()

    resumed = subprocess.run(command, capture_output=True, text=True, timeout=1800)
    assert resumed.returncode == 0, resumed.stderr
    summary = (out / "summary.md").read_text()
    assert f"{30 - len(kept)} trials run now" in summary
    assert f"{len(kept)} found done" in summary
    # each trial in exactly one part, and the rows those of the uninterrupted run
    ids = [
        i
        for p in sorted((out / "parts").glob("part-*.parquet"))
        for i in pq.read_table(p, columns=["trial_id"]).column(0).to_pylist()
    ]
    assert sorted(ids) == list(range(30))
    rows = deterministic(pq.read_table(out / "trials.parquet"))
    assert rows == deterministic(local_run.table.slice(0, 30))


def test_a_folder_of_another_study_is_refused(tmp_path: Path) -> None:
    spec = study.load_spec(SMALL)
    study.run_study(spec, tmp_path, limit=1, workers=1, progress=False)
    other = study.StudySpec.from_dict(small_spec(trials_per_world=3))
    with pytest.raises(bs.ArgumentError, match=r"^out: .* another spec"):
        study.run_study(other, tmp_path, limit=1, workers=1, progress=False)


# --- a fleet study ----------------------------------------------------------------------


def fleet_spec(**changes: Any) -> dict[str, Any]:
    """A small fleet study: fleets of 2 or 3 robots in two world kinds."""
    d: dict[str, Any] = {
        "name": "fleets",
        "trials_per_world": 2,
        "worlds": {"kinds": ["sparse", "cluttered"], "count": 1, "seed": 3},
        "fleet": {"robots": [2, 3], "scales": [1.0, 1.6]},
        "movers": {"count": [0, 1]},
        "scenario": {"planner": {"population": 40, "generations": 30}},
    }
    d.update(changes)
    return d


@pytest.mark.parametrize(
    ("changes", "message"),
    [
        ({"fleet": {"robots": [3, 2]}}, r"^fleet.robots\[1\]: must be an integer in \[3, 30\]"),
        ({"fleet": {"robots": 0}}, r"^fleet.robots\[0\]: must be an integer in \[1, 30\], got 0"),
        ({"fleet": {"scales": [1.0, -2]}}, r"^fleet.scales\[1\]: must be a number in \(0, 10\]"),
        ({"fleet": {"robot": 2}}, r"^fleet.robot: unknown field"),
        ({"movers": {"kinds": ["crossing"]}}, r"^movers.kinds: a fleet study places its movers"),
    ],
)
def test_a_bad_fleet_spec_field_is_named_with_its_value(
    changes: dict[str, Any], message: str
) -> None:
    with pytest.raises(study.SpecError, match=message):
        study.StudySpec.from_dict(fleet_spec(**changes))


def test_the_fleet_study_holds_2004_trials() -> None:
    spec = study.load_spec(ROOT / "studies" / "fleet.toml")
    assert spec.fleet is not None and spec.fleet.robots == (2, 8)
    assert spec.total == 2004 and set(spec.worlds.kinds) == set(bs.random_kinds())
    # read back from what a study's folder keeps, the same study
    assert study.StudySpec.from_dict(spec.to_dict()) == spec


def test_a_fleet_study_writes_one_judged_row_per_fleet_and_resumes(tmp_path: Path) -> None:
    spec = study.StudySpec.from_dict(fleet_spec())
    first = study.run_study(spec, tmp_path / "a", limit=2, workers=1, progress=False)
    done = study.run_study(spec, tmp_path / "a", workers=1, progress=False)
    assert (first.ran, done.ran, done.resumed) == (2, 2, 2)
    rows = done.table.to_pylist()
    assert [r["trial_id"] for r in rows] == [0, 1, 2, 3]
    assert set(done.table.column_names) == {name for name, _ in study.columns(spec)}
    for r in rows:
        assert r["outcome"] in ("all_at_goal", "deadlock", "contact", "not_all_at_goal")
        assert 2 <= r["robots"] <= 3 and r["scale"] in (1.0, 1.6) and r["movers"] <= 1
        # shapely finds no two robots touching, and every other contact flagged
        assert r["robot_contacts_moving"] == 0 and r["robot_contacts_standing"] == 0
        assert r["unflagged"] == 0
        assert r["at_goal"] + r["no_path"] <= r["robots"]
        assert (r["outcome"] == "deadlock") == r["deadlock"] == (r["deadlock_why"] is not None)
    # the same trials in one run give the same rows: a trial depends on its id alone
    again = study.run_study(spec, tmp_path / "b", workers=1, progress=False)
    assert deterministic(again.table) == deterministic(done.table)
    assert "| all | 4 |" in done.summary
