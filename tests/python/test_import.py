"""The importers, checked against figures computed here from the files themselves: blocked
area by counting cells (shapely union of the polygons), problems' cells from the ``.scen``
columns, pedestrian positions from the track rows, CommonRoad obstacles from the XML read
with ``xml.etree`` (not commonroad-io)."""

from __future__ import annotations

import json
import math
import random
import re
import subprocess
import sys
import xml.etree.ElementTree as ET
from pathlib import Path
from typing import Any

import bumpsurf_rs as bs
import numpy as np
import pytest
from continuous_oracle import min_continuous_clearance, mover_pose
from shapely.geometry import Point, Polygon, box
from shapely.ops import unary_union

ROOT = Path(__file__).resolve().parents[2]
DATA = ROOT / "data"
MAPS = ["Berlin_0_256", "Boston_0_256", "Paris_1_256", "den312d"]
ROOM = ROOT / "tests" / "data" / "ros_grid" / "room.yaml"
COMMONROAD = sorted((DATA / "commonroad").glob("*.xml"))


def read_map(name: str) -> list[str]:
    lines = (DATA / "movingai" / f"{name}.map").read_text().splitlines()
    height = int(lines[1].split()[1])
    return lines[4 : 4 + height]


def scen_rows(name: str) -> list[list[str]]:
    lines = (DATA / "movingai" / f"{name}.map.scen").read_text().splitlines()
    return [line.split("\t") for line in lines[1:] if line.strip()]


def blocked_union(scenario: bs.Scenario) -> Any:
    return unary_union([Polygon(o["polygon"]) for o in scenario.static_obstacles])


@pytest.mark.parametrize("name", MAPS)
def test_a_movingai_map_blocks_exactly_its_cells_in_few_polygons(name: str) -> None:
    rows = read_map(name)
    blocked = sum(c in "@OTW" for row in rows for c in row)
    cell = 2.0
    s = bs.io.from_movingai(
        DATA / "movingai" / f"{name}.map", DATA / "movingai" / f"{name}.map.scen", 0, cell_size=cell
    )
    assert blocked_union(s).area == pytest.approx(blocked * cell * cell, rel=1e-12)
    assert s.world == {"xmin": 0, "ymin": 0, "xmax": len(rows[0]) * cell, "ymax": len(rows) * cell}
    # merged: several cells a polygon on average, never one polygon a cell
    assert len(s.static_obstacles) < blocked / 4
    # and where the file says blocked, a polygon is: sample cells
    union = blocked_union(s)
    rng = random.Random(1)
    for _ in range(300):
        r, c = rng.randrange(len(rows)), rng.randrange(len(rows[0]))
        centre = Point((c + 0.5) * cell, (len(rows) - 1 - r + 0.5) * cell)
        assert union.contains(centre) == (rows[r][c] in "@OTW"), (r, c)


@pytest.mark.parametrize("name", MAPS)
def test_scen_problems_land_on_their_cells_heading_into_free_cells(name: str) -> None:
    rows = read_map(name)
    lines = scen_rows(name)
    rng = random.Random(7)
    for n in sorted(rng.sample(range(len(lines)), 12)) + [len(lines) - 1]:
        f = lines[n]
        s = bs.io.from_movingai(
            DATA / "movingai" / f"{name}.map", DATA / "movingai" / f"{name}.map.scen", n
        )
        for pose, (col, row) in (
            (s.start, (int(f[4]), int(f[5]))),
            (s.goal, (int(f[6]), int(f[7]))),
        ):
            assert rows[row][col] in ".GS"
            assert (pose["x"], pose["y"]) == (col + 0.5, len(rows) - row - 0.5)
        # the first move along the start heading (one of the 8 grid directions) is free
        th = s.start["theta"]
        dc, dr = round(math.cos(th) * 1.5), -round(math.sin(th) * 1.5)
        assert (dc, dr) != (0, 0) or f[4:6] == f[6:8]
        col, row = int(f[4]), int(f[5])
        assert rows[row + dr][col + dc] in ".GS"
        said = re.search(r"optimal grid length (\S+) cells", s.description or "")
        assert said is not None and float(said.group(1)) == float(f[8])


def test_the_whole_scen_is_a_batch_in_file_order() -> None:
    lines = scen_rows("den312d")
    batch = bs.io.from_movingai_batch(
        DATA / "movingai" / "den312d.map", DATA / "movingai" / "den312d.map.scen"
    )
    assert len(batch) == len(lines) == 290
    for (bucket, optimal, s, why), f in zip(batch, lines, strict=True):
        assert bucket == int(f[0]) and optimal == float(f[8])
        if s is None:
            assert why is not None and "touches an obstacle" in why
            continue
        assert (s.start["x"], s.goal["x"]) == (int(f[4]) + 0.5, int(f[6]) + 0.5)
    assert sum(s is not None for _, _, s, _ in batch) > 250


def test_the_ros_grid_blocks_occupied_and_unknown_pixels() -> None:
    # counted from the PGM here: occupancy (255 - p) / 255 at or above free_thresh
    data = (ROOM.parent / "room.pgm").read_bytes()
    header = [
        t for line in data.split(b"\n")[:4] if not line.startswith(b"#") for t in line.split()
    ]
    w, h = int(header[1]), int(header[2])
    pixels = np.frombuffer(data[-w * h :], dtype=np.uint8).reshape(h, w)
    blocked = int(((255 - pixels.astype(float)) / 255 >= 0.196).sum())
    s = bs.io.from_grid(ROOM, (0.0, 1.0, 0.0), (8.0, 3.0, 0.0))
    assert blocked_union(s).area == pytest.approx(blocked * 0.25, rel=1e-12)
    assert s.world == {"xmin": -2.0, "ymin": -1.0, "xmax": 10.0, "ymax": 7.0}
    # the unknown patch (rows 11-12, columns 17-19) is blocked: its centre lies in a polygon
    assert blocked_union(s).contains(Point(-2 + 18.5 * 0.5, -1 + (16 - 12) * 0.5))
    # and the door in the interior wall is open
    assert not blocked_union(s).intersects(Point(4.25, 3.0))
    r = bs.plan(s)
    assert r.feasible


def write(tmp: Path, name: str, text: str | bytes) -> Path:
    p = tmp / name
    if isinstance(text, bytes):
        p.write_bytes(text)
    else:
        p.write_text(text)
    return p


def test_bad_files_name_the_line(tmp_path: Path) -> None:
    good = "type octile\nheight 2\nwidth 3\nmap\n...\n.@.\n"
    scen = write(tmp_path, "m.scen", "version 1\n0\tm.map\t3\t2\t0\t0\t2\t0\t2\n")
    m = write(tmp_path, "m.map", good.replace(".@.", ".@"))
    with pytest.raises(bs.FormatError, match=r"m\.map: line 6: row 1 must have 3 cells, got 2"):
        bs.io.from_movingai(m, scen, 0)
    m = write(tmp_path, "m.map", good)
    with pytest.raises(bs.ArgumentError, match="problem: must be < 1"):
        bs.io.from_movingai(m, scen, 1)
    bad = write(tmp_path, "b.scen", "version 1\n0\tm.map\t3\t2\t1\t1\t2\t0\t2\n")
    with pytest.raises(
        bs.FormatError, match=r"b\.scen: line 2: the start cell \(1, 1\) is blocked"
    ):
        bs.io.from_movingai(m, bad, 0)
    tracks = write(tmp_path, "t.txt", "10\t1\t0.0\t0.0\n20\t1\t0.4\n")
    with pytest.raises(bs.FormatError, match=r"t\.txt: line 2: expected 4 fields"):
        bs.io.from_ethucy(tracks, (0, 0, 0), (1, 0, 0))
    yaml = write(tmp_path, "g.yaml", "image: g.pgm\nresolution: 0.1\norigin: [0, 0]\n")
    with pytest.raises(bs.FormatError, match=r"g\.yaml: line 3: origin must be \[x, y, yaw\]"):
        bs.io.from_grid(yaml, (0, 0, 0), (1, 0, 0))
    with pytest.raises(bs.FileError):
        bs.io.from_movingai(tmp_path / "none.map", scen, 0)


def run_cli(*args: str, face: str = "python -m") -> subprocess.CompletedProcess[str]:
    """The command line with ``args``: ``python -m bumpsurf_rs``, or the ``bumpsurf``
    console script (``face="bumpsurf"``) run by the interpreter at hand."""
    command = (
        [sys.executable, "-m", "bumpsurf_rs"]
        if face == "python -m"
        else [
            sys.executable,
            "-c",
            "import sys; from bumpsurf_rs.cli import main; "
            "sys.argv[0] = 'bumpsurf'; sys.exit(main())",
        ]
    )
    return subprocess.run([*command, *args], capture_output=True, text=True, check=False)


def test_the_command_line_writes_what_python_builds(tmp_path: Path) -> None:
    out = tmp_path / "p.json"
    m, scen = DATA / "movingai" / "den312d.map", DATA / "movingai" / "den312d.map.scen"
    r = run_cli(
        "import", "movingai", str(m), "--scen", str(scen), "--problem", "17", "-o", str(out)
    )
    assert r.returncode == 0, r.stderr
    assert bs.Scenario.load(out) == bs.io.from_movingai(m, scen, 17)
    out = tmp_path / "g.json"
    r = run_cli("import", "grid", str(ROOM), "--start", "0,1,0", "--goal", "8,3,0", "-o", str(out))
    assert r.returncode == 0, r.stderr
    assert bs.Scenario.load(out) == bs.io.from_grid(ROOM, (0, 1, 0), (8, 3, 0))
    bad = run_cli("import", "grid", str(ROOM), "--start", "0,1", "--goal", "8,3,0", "-o", str(out))
    assert bad.returncode == 2
    assert bad.stderr.strip().splitlines() == [
        'python -m bumpsurf_rs: --start: must be x,y,theta (three finite numbers), got "0,1"'
    ]
    folder = tmp_path / "all"
    r = run_cli("import", "movingai", str(m), "--scen", str(scen), "-o", str(folder))
    assert r.returncode == 0, r.stderr
    assert len(list(folder.glob("*.json"))) == 290


# --- ETH/UCY -------------------------------------------------------------------------------


def track_rows(name: str) -> np.ndarray:
    return np.loadtxt(DATA / "ethucy" / name)


@pytest.mark.parametrize("name", ["biwi_eth.txt", "crowds_zara01.txt"])
def test_pedestrians_pass_through_the_file_positions(name: str) -> None:
    rows = track_rows(name)
    s = bs.io.from_ethucy(DATA / "ethucy" / name, (0.0, 0.0, 0.0), (5.0, 5.0, 0.0))
    ids, counts = np.unique(rows[:, 1], return_counts=True)
    kept = ids[counts >= 2]
    movers = s.moving_obstacles
    assert len(movers) == len(kept)
    frame0 = rows[:, 0].min()
    rng = random.Random(3)
    for k in rng.sample(range(len(kept)), 25):
        m = movers[k]
        assert m["length"] == m["width"] == 0.5
        mine = rows[rows[:, 1] == kept[k]]
        for frame, _, x, y in mine:
            pose = mover_pose(m, (frame - frame0) * 0.04)
            assert pose is not None
            # the square's centre (its reference point: rear_overhang is half its side)
            assert m["rear_overhang"] == 0.25
            assert pose[:2] == pytest.approx((x, y), abs=1e-9)
        # absent before the first frame and after the last
        assert mover_pose(m, (mine[0, 0] - frame0) * 0.04 - 0.01) is None
        assert mover_pose(m, (mine[-1, 0] - frame0) * 0.04 + 0.01) is None


# --- CommonRoad ----------------------------------------------------------------------------


def xml_obstacles(path: Path) -> tuple[float, list[dict[str, Any]], list[dict[str, Any]]]:
    """dt, static and dynamic obstacles of a CommonRoad file, read with xml.etree."""
    root = ET.parse(path).getroot()
    dt = float(root.attrib["timeStepSize"])

    def state(e: ET.Element) -> dict[str, float]:
        return {
            "step": float(e.findtext("time/exact") or 0),
            "x": float(e.findtext("position/point/x") or "nan"),
            "y": float(e.findtext("position/point/y") or "nan"),
            "theta": float(e.findtext("orientation/exact") or "nan"),
        }

    def shape(e: ET.Element) -> tuple[float, float]:
        return float(e.findtext("shape/rectangle/length") or 0), float(
            e.findtext("shape/rectangle/width") or 0
        )

    static = [
        {"shape": shape(o), **state(o.find("initialState"))} for o in root.iter("staticObstacle")
    ]  # type: ignore[arg-type]
    dynamic = []
    for o in root.iter("dynamicObstacle"):
        states = [state(o.find("initialState"))]  # type: ignore[arg-type]
        states += [state(e) for e in o.iter("state")]
        dynamic.append({"id": o.attrib["id"], "shape": shape(o), "states": states})
    return dt, static, dynamic


def lanelet_polygons(path: Path) -> list[Polygon]:
    """Each lanelet's area: its left bound, then its right bound backwards."""
    root = ET.parse(path).getroot()

    def bound(lane: ET.Element, side: str) -> list[tuple[float, float]]:
        points = lane.find(side)
        assert points is not None
        return [
            (float(p.findtext("x") or 0), float(p.findtext("y") or 0)) for p in points.iter("point")
        ]

    return [
        Polygon(bound(lane, "leftBound") + bound(lane, "rightBound")[::-1]).buffer(0)
        for lane in root.findall("lanelet")
    ]


@pytest.mark.parametrize("face", ["python -m", "bumpsurf"])
def test_commonroad_on_the_command_line(tmp_path: Path, face: str) -> None:
    pytest.importorskip("commonroad")
    out = tmp_path / "us101.json"
    xml = DATA / "commonroad" / "USA_US101-4_1_T-1.xml"
    r = run_cli("import", "commonroad", str(xml), "-o", str(out), face=face)
    assert r.returncode == 0, r.stderr
    assert bs.Scenario.load(out) == bs.io.from_commonroad(xml)
    bad = tmp_path / "bad.xml"
    bad.write_text("<commonRoad><lanelet id='1'>")
    r = run_cli("import", "commonroad", str(bad), "-o", str(out), face=face)
    assert r.returncode == 2
    assert len(r.stderr.strip().splitlines()) == 1 and "bad.xml" in r.stderr


@pytest.mark.parametrize("path", COMMONROAD, ids=[p.stem for p in COMMONROAD])
def test_commonroad_obstacles_match_the_xml(path: Path) -> None:
    pytest.importorskip("commonroad")
    s = bs.io.from_commonroad(path)
    dt, static, dynamic = xml_obstacles(path)
    movers = s.moving_obstacles
    assert len(movers) == len(dynamic)
    for m, d in zip(movers, dynamic, strict=True):
        assert (m["length"], m["width"]) == d["shape"]
        assert m["rear_overhang"] == d["shape"][0] / 2  # the reference point is the centre
        states = d["states"]
        for st in [states[0], states[len(states) // 2], states[-1]]:
            pose = mover_pose(m, st["step"] * dt)
            assert pose is not None
            assert pose[:2] == pytest.approx((st["x"], st["y"]), abs=1e-9)
            turn = (pose[2] - st["theta"] + math.pi) % (2 * math.pi) - math.pi
            assert turn == pytest.approx(0.0, abs=1e-9)
        assert mover_pose(m, states[-1]["step"] * dt + 0.01) is None
    # the static obstacles the XML lists are the last polygons: their area and centre
    polygons = [Polygon(o["polygon"]) for o in s.static_obstacles]
    for poly, st in zip(polygons[len(polygons) - len(static) :], static, strict=True):
        assert poly.area == pytest.approx(st["shape"][0] * st["shape"][1], rel=1e-9)
        assert (poly.centroid.x, poly.centroid.y) == pytest.approx((st["x"], st["y"]), abs=1e-9)
    # the road's obstacles cover the bounding box outside the lanelets, and no lane
    lanes = unary_union(lanelet_polygons(path))
    road = unary_union(polygons[: len(polygons) - len(static)])
    minx, miny, maxx, maxy = lanes.bounds
    assert road.intersection(lanes).area < 1e-3 * lanes.area
    # what neither covers is the seam the lanelets are grown by
    uncovered = box(minx, miny, maxx, maxy).difference(road.union(lanes))
    assert uncovered.is_empty or uncovered.within(lanes.buffer(1.5 * bs.io.LANELET_SEAM))
    # the ego starts where the planning problem says (its centre, at its orientation)
    root = ET.parse(path).getroot()
    init = root.find("planningProblem/initialState")
    assert init is not None
    x0, y0 = (
        float(init.findtext("position/point/x") or 0),
        float(init.findtext("position/point/y") or 0),
    )
    th0 = float(init.findtext("orientation/exact") or 0)
    r = s.robot
    back = r["length"] / 2 - r["rear_overhang"]
    assert s.start["theta"] == pytest.approx(th0)
    assert (
        s.start["x"] + back * math.cos(th0),
        s.start["y"] + back * math.sin(th0),
    ) == pytest.approx((x0, y0))


def test_a_recorded_mover_round_trips_and_bad_trajectories_name_the_point() -> None:
    base = json.loads((ROOT / "scenarios" / "crossing.json").read_text())
    base["moving_obstacles"] = [
        {
            "trajectory": [
                {"t": 0, "x": 6, "y": -4, "theta": 1.5},
                {"t": 4, "x": 6, "y": 4, "theta": 1.6, "speed": 2.0},
            ]
        }
    ]
    s = bs.Scenario.from_dict(base)
    assert bs.Scenario.from_json(s.to_json()) == s
    assert "x" not in s.moving_obstacles[0]
    bad = json.loads(json.dumps(base))
    bad["moving_obstacles"][0]["trajectory"][1]["t"] = 0
    with pytest.raises(
        bs.ScenarioError,
        match=r"moving_obstacles\[0\]\.trajectory\[1\]\.t: must be > the time before it = 0, got 0",
    ):
        bs.Scenario.from_dict(bad)
    both = json.loads(json.dumps(base))
    both["moving_obstacles"][0]["x"] = 1
    with pytest.raises(
        bs.ScenarioError, match=r"moving_obstacles\[0\].*`x` is for a constant-velocity mover"
    ):
        bs.Scenario.from_dict(both)
    missing = json.loads(json.dumps(base))
    missing["moving_obstacles"] = [{"x": 1, "y": 2, "theta": 0}]
    with pytest.raises(
        bs.ScenarioError, match=r"moving_obstacles\[0\]\.speed: missing required field"
    ):
        bs.Scenario.from_dict(missing)


@pytest.mark.long
def test_a_long_street_route_is_one_certified_curve_beyond_24_control_points() -> None:
    # Paris, bucket 73: 293.5 cells of grid route through dozens of bends; 24 control
    # points cannot follow it, the route-scaled cap can (docs/method.md §6)
    m, scen = DATA / "movingai" / "Paris_1_256.map", DATA / "movingai" / "Paris_1_256.map.scen"
    s = bs.io.from_movingai(m, scen, 733)
    r = bs.plan(s)
    assert r.status == "exact" and len(r.control_points) > 24
    assert [a["control_points"] for a in r.attempts][:4] == [8, 12, 18, 27]
    # checked by the tests' shapely oracle along the scipy curve (every 2 cm: 300 m of path)
    found = min_continuous_clearance(s, np.asarray(r.control_points), spacing=0.02)
    assert found >= s.planner["d_safe"] * (1 - 1e-9)
    assert r.max_curvature <= math.tan(s.robot["max_steer"]) / s.robot["wheelbase"]
