"""The front doors under hostile but fair input: one small regression input (or a few) for
each way an importer, the study spec or the study command used to take a file or an
option wrongly. Each bad input must give the project's error naming the file and line,
the field or the option with its value (exit 2 and one line on the command line); each
good one must be read as the format says. docs/testing.md (Fuzzing) lists the classes."""

from __future__ import annotations

import json
import re
import subprocess
import sys
from pathlib import Path
from typing import Any

import bumpsurf_rs as bs
import pytest
from bumpsurf_rs import study
from bumpsurf_rs.study import trials as study_trials

ROOT = Path(__file__).resolve().parents[2]
DATA = ROOT / "data"
SMALL = Path(__file__).parent / "studies" / "small.toml"
TUTORIAL = DATA / "commonroad" / "ZAM_Tutorial-1_2_T-1.xml"
MAP = "type octile\nheight 3\nwidth 4\nmap\n....\n.@@.\n....\n"
SCEN_LINE = "0\tm.map\t4\t3\t0\t0\t3\t2\t4.5\n"
YAML = "image: m.pgm\nresolution: 0.5\norigin: [0.0, 0.0, 0.0]\n"
PGM = b"P2\n4 3\n255\n255 255 255 255\n255 0 0 255\n255 255 255 255\n"


def write(folder: Path, name: str, text: str | bytes) -> Path:
    path = folder / name
    if isinstance(text, bytes):
        path.write_bytes(text)
    else:
        path.write_text(text)
    return path


def cli(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "bumpsurf_rs", *args], capture_output=True, text=True, check=False
    )


def refused(r: subprocess.CompletedProcess[str], pattern: str) -> None:
    """Exit 2, one line on stderr matching ``pattern``, no traceback."""
    lines = r.stderr.strip().splitlines()
    assert r.returncode == 2, r.stderr
    assert len(lines) == 1, r.stderr
    assert re.search(pattern, lines[0]), lines[0]


def spec_dict(**changes: Any) -> dict[str, Any]:
    d = study.load_spec(SMALL).to_dict()
    for key, value in changes.items():
        section, _, field = key.partition("__")
        if field:
            d[section][field] = value
        else:
            d[key] = value
    return d


# --- 1. a study that lies ------------------------------------------------------------------


def test_seeds_past_the_integer_range_are_refused_when_the_spec_is_read() -> None:
    # each value in range, their combination beyond int64 for every derived seed
    with pytest.raises(study.SpecError, match=r"^worlds\.seed: must be at most \d+ .* got "):
        study.StudySpec.from_dict(spec_dict(worlds__seed=2**62))
    with pytest.raises(study.SpecError, match=r"^worlds\.kind_stride: "):
        study.StudySpec.from_dict(spec_dict(worlds__kind_stride=2**60))
    # the largest seed it allows gives trial and placement seeds within int64
    message = ""
    try:
        study.StudySpec.from_dict(spec_dict(worlds__seed=2**62))
    except study.SpecError as e:
        message = str(e)
    largest = int(re.findall(r"at most (\d+)", message)[0])
    spec = study.StudySpec.from_dict(spec_dict(worlds__seed=largest))
    last = spec.trial(spec.total - 1)
    assert study.encounters.placement_seed(last.trial_seed, 1, 5) <= 2**63 - 1


def test_a_mover_that_cannot_be_placed_fails_its_trial_counted_apart(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    def refuse(*args: Any, **kwargs: Any) -> bs.Scenario:
        raise bs.ArgumentError("head_on: no straight stretch (refused for the test)")

    spec = study.StudySpec.from_dict(spec_dict(trials_per_world=2, movers={"count": [1, 1]}))
    monkeypatch.setattr(bs, "place_mover", refuse)
    rows = study.run_trials(spec, [0, 1])
    feasible = [r for r in rows if r["outcome"] != "no_path"]
    assert feasible, "the test's world has a path"
    for r in feasible:
        assert r["outcome"] == "placement_failed" and r["movers"] == 0
        assert not r["reached_goal"]
    text = study.summarize(spec, rows)
    assert "movers not placed" in text
    assert f"{len(feasible)} whose movers could not all be placed" in text
    with pytest.raises(
        study.PlacementFailed, match=r"^mover 0 of [234] \(seed 3\): every kind drawn was refused"
    ):
        base = bs.random_scenario("sparse", 40)
        study.add_movers(base, bs.plan(base.replace({"planner": {"generations": 5}})), 3)


# --- 2. declared sizes trusted -------------------------------------------------------------


def test_a_declared_size_is_capped_by_its_cells_before_anything_is_allocated(
    tmp_path: Path,
) -> None:
    scen = write(tmp_path, "m.scen", "version 1\n" + SCEN_LINE)
    huge = write(tmp_path, "m.map", "type octile\nheight 16384\nwidth 16384\nmap\n")
    with pytest.raises(bs.FormatError, match=r"m\.map: line 3: a 16384 x 16384 map has"):
        bs.io.from_movingai(huge, scen, 0)
    write(tmp_path, "m.pgm", b"P5 16384 16384 255\n")
    yaml = write(tmp_path, "m.yaml", YAML)
    with pytest.raises(bs.FormatError, match=r"m\.pgm: header: a 16384 x 16384 map has"):
        bs.io.from_grid(yaml, (0.5, 0.5, 0), (1.5, 0.5, 0))
    side = 512  # a checkerboard: 131,072 rectangles, over the scenario's vertex cap
    rows = "".join(
        "".join("@" if (r + c) % 2 == 0 else "." for c in range(side)) + "\n" for r in range(side)
    )
    board = write(tmp_path, "b.map", f"type octile\nheight {side}\nwidth {side}\nmap\n{rows}")
    scen = write(tmp_path, "b.scen", f"version 1\n0\tb.map\t{side}\t{side}\t1\t0\t3\t0\t2\n")
    with pytest.raises(bs.FormatError, match=r"b\.map: map: .*more than 62500 rectangles"):
        bs.io.from_movingai(board, scen, 0)


def test_one_far_away_pedestrian_makes_a_world_of_bounded_size(tmp_path: Path) -> None:
    tracks = write(tmp_path, "t.txt", "0 1 0 0\n10 1 0.4 0\n0 2 1e12 0\n10 2 1e12 0.4\n")
    s = bs.io.from_ethucy(tracks, (0, 0, 0), (1, 0, 0))
    assert s.world["xmax"] > 1e12
    world = bs.World(s)  # its distance field within its node cap, not terabytes
    assert world.clearance([[0.0, 0.0, 0.0]], False)[0] > 0


# --- 3. values checked one at a time -------------------------------------------------------


def test_ros_thresholds_are_checked_against_each_other(tmp_path: Path) -> None:
    write(tmp_path, "m.pgm", PGM)
    for extra, pattern in [
        ("free_thresh: 1.5\n", r"m\.yaml: line 4: free_thresh must be in \[0, 1\].*got 1\.5"),
        (
            "occupied_thresh: 0.2\nfree_thresh: 0.5\n",
            r"m\.yaml: line 5: free_thresh must be <= occupied_thresh",
        ),
        ("occupied_thresh: -0.1\n", r"m\.yaml: line 4: occupied_thresh must be in \[0, 1\]"),
    ]:
        yaml = write(tmp_path, "m.yaml", YAML + extra)
        with pytest.raises(bs.FormatError, match=pattern):
            bs.io.from_grid(yaml, (0.25, 0.25, 0), (1.75, 0.25, 0))


def test_every_parameter_set_of_a_large_grid_is_checked_when_the_spec_is_read() -> None:
    # 2 x 1 x 2,050 = 4,100 sets: one bad pairing (20 control points, at most 10) among them
    grid = {
        "planner.control_points": [4, 20],
        "planner.max_control_points": [10],
        "decision.ttc_critical": [0.5 + i / 10_000 for i in range(2050)],
    }
    with pytest.raises(
        study.SpecError, match=r"^grid: the parameter set .*planner\.max_control_points"
    ):
        study.StudySpec.from_dict(spec_dict(grid=grid))
    too_many = {"decision.ttc_critical": [0.5 + i / 1e6 for i in range(100_001)]}
    with pytest.raises(study.SpecError, match=r"^grid: must hold at most 100000 parameter sets"):
        study.StudySpec.from_dict(spec_dict(grid=too_many))


# --- 4. tracebacks -------------------------------------------------------------------------


def test_the_study_command_reports_a_bad_folder_or_part_on_one_line(tmp_path: Path) -> None:
    spec = write(tmp_path, "s.json", json.dumps(spec_dict(trials_per_world=1)))
    afile = write(tmp_path, "afile", "")
    refused(cli("study", str(spec), "--out", str(afile), "--quiet"), r"afile: cannot make")
    refused(
        cli("study", str(spec), "--out", str(afile / "sub"), "--quiet"), r"afile/sub: cannot make"
    )
    out = tmp_path / "run"
    folder = study.store.StudyFolder(out, study.StudySpec.from_dict(spec_dict(trials_per_world=1)))
    folder.claim()
    write(out / "parts", "part-000000000-000000000.parquet", b"PAR1\x00\x01truncated")
    refused(cli("study", str(spec), "--out", str(out), "--quiet"), r"unreadable part")
    big = write(tmp_path, "big.json", json.dumps(spec_dict(worlds__seed=2**63)))
    refused(cli("study", str(big), "--out", str(tmp_path / "b"), "--quiet"), r"worlds\.seed")
    refused(cli("study", str(spec), "--limit", "x", "--out", "o"), r"study: argument --limit")


def test_commonroad_failures_are_the_projects_errors(tmp_path: Path) -> None:
    pytest.importorskip("commonroad")
    with pytest.raises(bs.FileError, match=r"none\.xml"):
        bs.io.from_commonroad(tmp_path / "none.xml")
    text = TUTORIAL.read_text()
    no_problem = re.sub(r"<planningProblem .*?</planningProblem>", "", text, flags=re.S)
    with pytest.raises(bs.FormatError, match=r"no planning problem"):
        bs.io.from_commonroad(write(tmp_path, "p.xml", no_problem))
    first_x = re.search(r"<leftBound>\s*<point>\s*<x>([^<]*)</x>", text)
    assert first_x is not None
    nan = text[: first_x.start(1)] + "nan" + text[first_x.end(1) :]
    with pytest.raises(
        bs.FormatError, match=r'n\.xml: <lanelet id="\d+">: left_vertices: .*finite'
    ):
        bs.io.from_commonroad(write(tmp_path, "n.xml", nan))
    refused(cli("import", "commonroad", str(tmp_path / "none.xml"), "-o", "x"), r"none\.xml")
    # commonroad-io's own warnings about the NaN are not printed: one line, the error
    refused(cli("import", "commonroad", str(tmp_path / "n.xml"), "-o", "x"), r"left_vertices")


# --- 5. input repaired silently ------------------------------------------------------------


def test_files_are_read_as_their_format_says_or_refused_naming_the_line(tmp_path: Path) -> None:
    m = write(tmp_path, "m.map", MAP)
    cases = [
        ("b.scen", "version 1\n4294967296" + SCEN_LINE[1:], r"b\.scen: line 2: bucket must be"),
        (
            "o.scen",
            "version 1\n" + SCEN_LINE + SCEN_LINE.replace("m.map", "other.map"),
            r'o\.scen: line 3: the problem is for the map "other\.map", not "m\.map"',
        ),
        (
            "l.scen",
            "version 1\n\n" + SCEN_LINE + "\n\n" + SCEN_LINE.replace("\t3\t2", "\t9\t9"),
            r"l\.scen: line 6: the start cell|l\.scen: line 6: the goal cell",
        ),
    ]
    for name, text, pattern in cases:
        scen = write(tmp_path, name, text)
        with pytest.raises(bs.FormatError, match=pattern):
            bs.io.from_movingai(m, scen, 1 if name == "l.scen" else 0)
    write(tmp_path, "m.pgm", PGM)
    yaml = write(tmp_path, "m.yaml", YAML.replace("[0.0, 0.0, 0.0]", "[1, x, 2, 0]"))
    with pytest.raises(bs.FormatError, match=r"m\.yaml: line 3: origin must be .* 4 entries"):
        bs.io.from_grid(yaml, (0.25, 0.25, 0), (1.75, 0.25, 0))
    write(tmp_path, "m #2.pgm", PGM)
    quoted = YAML.replace("m.pgm", '"m #2.pgm"  # the image').replace("0.5", "2.0")
    s = bs.io.from_grid(write(tmp_path, "q.yaml", quoted), (1, 5, 0), (7, 5, 0))
    assert len(s.static_obstacles) == 1
    tracks = write(tmp_path, "t.txt", "0 1 0 0\n10 1 1 0\n0 1.5 5 5\n10 1.5 6 5\n")
    with pytest.raises(bs.FormatError, match=r"t\.txt: line 3: id must be a whole number"):
        bs.io.from_ethucy(tracks, (0, 0, 0), (1, 0, 0))


# --- 6. messages that name the wrong thing -------------------------------------------------


def test_an_extreme_size_or_a_negative_option_is_refused_by_its_own_rule(tmp_path: Path) -> None:
    m = write(tmp_path, "m.map", MAP)
    scen = write(tmp_path, "m.scen", "version 1\n" + SCEN_LINE)
    for cell in (1e-300, 1e300):
        with pytest.raises(bs.ArgumentError, match=r"^cell_size: must "):
            bs.io.from_movingai(m, scen, 0, cell_size=cell)
    write(tmp_path, "m.pgm", PGM)
    yaml = write(tmp_path, "m.yaml", YAML.replace("0.5", "1e-300"))
    with pytest.raises(bs.FormatError, match=r"m\.yaml: line 2: resolution must be at least"):
        bs.io.from_grid(yaml, (0, 0, 0), (0, 0, 0))
    out = str(tmp_path / "o.json")
    for option, value, rule in [
        ("--cell-size", "-1", "must be a number > 0"),
        ("--problem", "-1", "must be a whole number >= 0"),
    ]:
        r = cli("import", "movingai", str(m), "--scen", str(scen), option, value, "-o", out)
        refused(r, f"invalid value '{value}' for '{option} <[A-Z_]+>': {rule}")
    tracks = write(tmp_path, "t.txt", "0 1 0 0\n10 1 1 0\n")
    r = cli("import", "ethucy", str(tracks), "--start", "0,0,0", "--goal", "1,0,0")
    refused(r, "required")
    r = cli(
        "import", "ethucy", str(tracks), "--start", "0,0,0", "--goal", "1,0,0",
        "--time-offset", "-2", "-o", out,
    )  # fmt: skip
    refused(r, "'--time-offset <TIME_OFFSET>': must be a number >= 0")


# --- 7. numerics ---------------------------------------------------------------------------


def test_recorded_coordinates_near_the_largest_float_are_refused_at_validation() -> None:
    base = json.loads((ROOT / "scenarios" / "crossing.json").read_text())
    far = sys.float_info.max / 2
    base["moving_obstacles"] = [
        {
            "trajectory": [
                {"t": 0, "x": far, "y": 0, "theta": 0},
                {"t": 1, "x": far, "y": 1, "theta": 0},
            ]
        }
    ]
    with pytest.raises(
        bs.ScenarioError,
        match=r"moving_obstacles\[0\]\.trajectory\[0\]: must be at a finite distance",
    ):
        bs.Scenario.from_dict(base)


def test_not_run_outcomes_are_those_the_summary_counts_apart() -> None:
    assert study_trials.NOT_RUN == ("no_path", "world_refused", "placement_failed")
