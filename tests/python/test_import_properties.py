"""Properties of every importer (strategies in ``import_strategies.py``): a random valid
file imports to the obstacles and tracks it describes, measured here with shapely from the
file's own cells and rows; a random corruption is either still a valid file of its
format or the project's error naming the file (and, for a line-based format, a line),
never another exception, and a corruption placed on one line names that line."""

from __future__ import annotations

import math
from pathlib import Path
from tempfile import TemporaryDirectory

import bumpsurf_rs as bs
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from import_strategies import (
    MovingAiFiles,
    RosFiles,
    Tracks,
    corrupted,
    corrupted_bytes,
    corrupted_xml,
    movingai_files,
    ros_files,
    track_files,
)
from shapely.geometry import Point, Polygon
from shapely.ops import unary_union

#: derandomized: the suite sees the same examples on every run (scripts/fuzz.sh explores)
PROPERTY = settings(
    max_examples=40,
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow],
    database=None,
    derandomize=True,
)
#: where a file-format error may point: a line, or the part of a file without lines
PLACES = ("line ", "end of file", "header", "pixels", "pixel ", "map", "<")


def files(folder: Path, **contents: str | bytes) -> dict[str, Path]:
    out = {}
    for name, text in contents.items():
        path = folder / name.replace("_", ".")
        if isinstance(text, bytes):
            path.write_bytes(text)
        else:
            path.write_text(text)
        out[name] = path
    return out


def names_a_place(e: bs.BumpsurfError, folder: Path) -> bool:
    """A format error names a file of ``folder`` and a place in it; other errors name
    their field or argument first."""
    text = str(e)
    if isinstance(e, bs.FormatError):
        rest = text.split(": ", 1)[1] if text.startswith(str(folder)) else ""
        return rest.startswith(PLACES)
    return bool(text.split(": ", 1)[0]) and ": " in text


def blocked_union(s: bs.Scenario) -> object:
    return unary_union([Polygon(o["polygon"]) for o in s.static_obstacles])


# --- MovingAI ------------------------------------------------------------------------------


@PROPERTY
@given(movingai_files())
def test_a_random_movingai_map_imports_to_its_blocked_cells(m: MovingAiFiles) -> None:
    cell = 2.0
    with TemporaryDirectory() as tmp:
        f = files(Path(tmp), m_map=m.map_text, m_scen=m.scen_text)
        batch = bs.io.from_movingai_batch(f["m_map"], f["m_scen"], cell_size=cell)
    assert len(batch) == len(m.problems)
    scenarios = [s for _, _, s, _ in batch if s is not None]
    for (_, _, s, why), (sx, sy, gx, _) in zip(batch, m.problems, strict=True):
        if s is None:
            assert why and "line" in why
            continue
        height = len(m.rows)
        assert (s.start["x"], s.start["y"]) == ((sx + 0.5) * cell, (height - sy - 0.5) * cell)
        assert s.goal["x"] == (gx + 0.5) * cell
    if not scenarios:
        return
    union = blocked_union(scenarios[0])
    assert math.isclose(getattr(union, "area", 0.0), m.blocked * cell * cell, rel_tol=1e-12)
    for r, row in enumerate(m.rows):
        for c, terrain in enumerate(row):
            centre = Point((c + 0.5) * cell, (len(m.rows) - r - 0.5) * cell)
            assert union.contains(centre) == (terrain in "@OTW")  # type: ignore[attr-defined]


@PROPERTY
@given(st.data(), movingai_files())
def test_a_corrupted_movingai_file_is_valid_or_named(data: st.DataObject, m: MovingAiFiles) -> None:
    which = data.draw(st.sampled_from(["map", "scen"]))
    map_text = data.draw(corrupted(m.map_text)) if which == "map" else m.map_text
    scen_text = data.draw(corrupted(m.scen_text)) if which == "scen" else m.scen_text
    with TemporaryDirectory() as tmp:
        f = files(Path(tmp), m_map=map_text, m_scen=scen_text)
        try:
            bs.io.from_movingai_batch(f["m_map"], f["m_scen"], cell_size=2.0)
        except bs.BumpsurfError as e:
            assert names_a_place(e, Path(tmp)), str(e)


@PROPERTY
@given(st.data(), movingai_files())
def test_a_bad_map_row_or_scen_field_names_its_line(data: st.DataObject, m: MovingAiFiles) -> None:
    rows = m.map_text.split("\n")
    r = data.draw(st.integers(4, 3 + len(m.rows)))
    c = data.draw(st.integers(0, len(rows[r]) - 1))
    bad_map = "\n".join(rows[:r] + [rows[r][:c] + "x" + rows[r][c + 1 :]] + rows[r + 1 :])
    lines = m.scen_text.split("\n")
    k = data.draw(st.integers(1, len(m.problems)))
    fields = lines[k].split("\t")
    j = data.draw(st.sampled_from([0, 2, 3, 4, 5, 6, 7, 8]))
    fields[j] = data.draw(st.sampled_from(["-1", "x", "1.5", "nan", "99999999999999999999999"]))
    bad_scen = "\n".join(lines[:k] + ["\t".join(fields)] + lines[k + 1 :])
    with TemporaryDirectory() as tmp:
        f = files(Path(tmp), m_map=bad_map, m_scen=m.scen_text, b_scen=bad_scen)
        f["b_scen"] = f["b_scen"].rename(Path(tmp) / "b.scen")
        with pytest.raises(bs.FormatError, match=rf"m\.map: line {r + 1}: "):
            bs.io.from_movingai_batch(f["m_map"], f["m_scen"])
        (Path(tmp) / "m.map").write_text(m.map_text)
        if j == 8 and fields[j] in ("1.5", "99999999999999999999999"):
            return  # any finite length >= 0 is a valid optimal length
        with pytest.raises(bs.FormatError, match=rf"b\.scen: line {k + 1}: "):
            bs.io.from_movingai_batch(f["m_map"], f["b_scen"])


# --- ROS grids -----------------------------------------------------------------------------


def ros_import(folder: Path, yaml: str, pgm: bytes, g: RosFiles) -> bs.Scenario:
    f = files(folder, m_yaml=yaml, m_pgm=pgm)
    ox, oy = g.origin
    # start and goal: anywhere; a refusal of the poses is an error naming start or goal
    return bs.io.from_grid(f["m_yaml"], (ox, oy, 0.0), (ox, oy, 0.0))


@PROPERTY
@given(ros_files())
def test_a_random_ros_grid_imports_to_its_occupied_and_unknown_pixels(g: RosFiles) -> None:
    with TemporaryDirectory() as tmp:
        f = files(Path(tmp), m_yaml=g.yaml, m_pgm=g.pgm)
        # the poses are checked after the map: a refusal naming them means the map was read
        try:
            s = bs.io.from_grid(f["m_yaml"], (0, 0, 0), (0, 0, 0))
        except bs.ScenarioError as e:
            assert str(e).startswith(("start", "goal")), str(e)
            return
    union = blocked_union(s)
    res, (ox, oy) = g.resolution, g.origin
    assert math.isclose(
        getattr(union, "area", 0.0), sum(g.blocked) * res * res, rel_tol=1e-9, abs_tol=1e-12
    )
    for i, blocked in enumerate(g.blocked):
        r, c = divmod(i, g.width)
        centre = Point(ox + (c + 0.5) * res, oy + (g.height - r - 0.5) * res)
        assert union.contains(centre) == blocked  # type: ignore[attr-defined]


@PROPERTY
@given(st.data(), ros_files())
def test_a_corrupted_ros_grid_is_valid_or_named(data: st.DataObject, g: RosFiles) -> None:
    which = data.draw(st.sampled_from(["yaml", "pgm"]))
    yaml = data.draw(corrupted(g.yaml)) if which == "yaml" else g.yaml
    pgm = data.draw(corrupted_bytes(g.pgm)) if which == "pgm" else g.pgm
    with TemporaryDirectory() as tmp:
        try:
            ros_import(Path(tmp), yaml, pgm, g)
        except bs.BumpsurfError as e:
            assert names_a_place(e, Path(tmp)), str(e)


# --- ETH/UCY -------------------------------------------------------------------------------


@PROPERTY
@given(track_files())
def test_random_tracks_import_to_their_rows(t: Tracks) -> None:
    with TemporaryDirectory() as tmp:
        f = files(Path(tmp), t_txt=t.text)
        s = bs.io.from_ethucy(f["t_txt"], (0, 0, 0), (1, 0, 0))
    first = min(frame for frame, *_ in t.rows)
    by_id: dict[int, list[tuple[float, float, float]]] = {}
    for frame, pid, x, y in t.rows:
        by_id.setdefault(pid, []).append(((frame - first) * 0.04, x, y))
    tracks = [sorted(points) for _, points in sorted(by_id.items()) if len(points) >= 2]
    assert len(s.moving_obstacles) == len(tracks)
    for mover, track in zip(s.moving_obstacles, tracks, strict=True):
        got = [(p["t"], p["x"], p["y"]) for p in mover["trajectory"]]
        assert len(got) == len(track)
        for (t0, x0, y0), (t1, x1, y1) in zip(got, track, strict=True):
            assert math.isclose(t0, t1, abs_tol=1e-12) and (x0, y0) == (x1, y1)


@PROPERTY
@given(st.data(), track_files())
def test_corrupted_tracks_are_valid_or_named(data: st.DataObject, t: Tracks) -> None:
    text = data.draw(corrupted(t.text))
    with TemporaryDirectory() as tmp:
        f = files(Path(tmp), t_txt=text)
        try:
            bs.io.from_ethucy(f["t_txt"], (0, 0, 0), (1, 0, 0))
        except bs.BumpsurfError as e:
            assert names_a_place(e, Path(tmp)), str(e)


# --- CommonRoad ----------------------------------------------------------------------------


@settings(PROPERTY, max_examples=15)
@given(corrupted_xml())
def test_a_corrupted_commonroad_file_is_valid_or_the_projects_error(text: str) -> None:
    pytest.importorskip("commonroad")
    with TemporaryDirectory() as tmp:
        f = files(Path(tmp), c_xml=text)
        try:
            bs.io.from_commonroad(f["c_xml"])
        except bs.BumpsurfError as e:
            assert str(e).startswith(str(f["c_xml"])), str(e)
