"""Hypothesis strategies for the importers' files: random valid files of each format
(MovingAI ``.map`` + ``.scen``, ROS YAML + PGM, ETH/UCY tracks, a CommonRoad XML) with what
they must import to, and corruptions of any file (a token replaced by a hostile one, a
line dropped, doubled or cut). Shared by ``test_import_properties.py`` and the fuzzer
(``tests/fuzz/fuzz_faces.py``)."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from hypothesis import strategies as st

ROOT = Path(__file__).resolve().parents[2]
TUTORIAL = ROOT / "data" / "commonroad" / "ZAM_Tutorial-1_2_T-1.xml"

#: tokens a hostile but fair user puts where a number or a name belongs
HOSTILE = [
    "-1",
    "0",
    "1.5",
    "nan",
    "inf",
    "-inf",
    "1e308",
    "-1e308",
    "1e-320",
    "4294967296",
    "16384",
    "16385",
    "9223372036854775808",
    "99999999999999999999999",
    "0x10",
    "",
    " ",
    "#",
    '"',
    "'",
    "\t",
    "[",
    "]",
    ",",
    "@",
    "x",
    "é",
    "\u2028",
]


@dataclass(frozen=True)
class MovingAiFiles:
    """A valid map (top row free, so that its problem has a route) and its ``.scen``."""

    rows: tuple[str, ...]
    map_text: str
    scen_text: str
    problems: tuple[tuple[int, int, int, int], ...]

    @property
    def blocked(self) -> int:
        return sum(c in "@OTW" for row in self.rows for c in row)


@st.composite
def movingai_files(draw: st.DrawFn, name: str = "m.map") -> MovingAiFiles:
    width = draw(st.integers(2, 10))
    height = draw(st.integers(1, 8))
    cell = st.sampled_from(".GS@OTW")
    rows = ["".join(draw(st.sampled_from(".GS")) for _ in range(width))]
    rows += ["".join(draw(cell) for _ in range(width)) for _ in range(height - 1)]
    map_text = f"type octile\nheight {height}\nwidth {width}\nmap\n" + "\n".join(rows) + "\n"
    count = draw(st.integers(1, 3))
    problems = []
    lines = ["version 1"]
    for _ in range(count):
        sx, gx = draw(st.integers(0, width - 1)), draw(st.integers(0, width - 1))
        if sx == gx:
            gx = (sx + 1) % width
        problems.append((sx, 0, gx, 0))
        lines.append(f"0\t{name}\t{width}\t{height}\t{sx}\t0\t{gx}\t0\t{abs(gx - sx)}")
    return MovingAiFiles(tuple(rows), map_text, "\n".join(lines) + "\n", tuple(problems))


@dataclass(frozen=True)
class RosFiles:
    """A valid ROS map: its YAML, its PGM, and which pixels are blocked."""

    yaml: str
    pgm: bytes
    width: int
    height: int
    resolution: float
    origin: tuple[float, float]
    blocked: tuple[bool, ...]


@st.composite
def ros_files(draw: st.DrawFn, image: str = "m.pgm") -> RosFiles:
    width, height = draw(st.integers(1, 8)), draw(st.integers(1, 8))
    values = draw(st.lists(st.sampled_from([0, 100, 205, 254, 255]), min_size=width * height,
                           max_size=width * height))  # fmt: skip
    resolution = draw(st.sampled_from([0.05, 0.5, 1.0, 2.0]))
    origin = (draw(st.sampled_from([-3.0, 0.0, 1.5])), draw(st.sampled_from([-2.0, 0.0, 4.0])))
    binary = draw(st.booleans())
    header = f"P{'5' if binary else '2'}\n# made by a test\n{width} {height}\n255\n".encode()
    if binary:
        pgm = header + bytes(values)
    else:
        pgm = header + " ".join(map(str, values)).encode() + b"\n"
    yaml = (
        f"image: {image}\nresolution: {resolution}\n"
        f"origin: [{origin[0]}, {origin[1]}, 0.0]\nnegate: 0\n"
        "occupied_thresh: 0.65\nfree_thresh: 0.196\nmode: trinary\n"
    )
    # map_server's rule: occupancy (255 - p) / 255 below 0.196 is free
    blocked = tuple((255 - v) / 255 >= 0.196 for v in values)
    return RosFiles(yaml, pgm, width, height, resolution, origin, blocked)


@dataclass(frozen=True)
class Tracks:
    """A valid track file and its rows ``(frame, id, x, y)``."""

    text: str
    rows: tuple[tuple[int, int, float, float], ...]


@st.composite
def track_files(draw: st.DrawFn) -> Tracks:
    ids = draw(st.lists(st.integers(0, 50), min_size=1, max_size=4, unique=True))
    rows = []
    coordinate = st.floats(-20, 20, allow_nan=False).map(lambda v: round(v, 3))
    for pid in ids:
        frames = draw(st.lists(st.integers(0, 40), min_size=1, max_size=6, unique=True))
        for f in sorted(frames):
            rows.append((10 * f, pid, draw(coordinate), draw(coordinate)))
    rows = draw(st.permutations(rows))
    text = "".join(f"{f}\t{p}\t{x}\t{y}\n" for f, p, x, y in rows)
    return Tracks(text, tuple(rows))


@st.composite
def corrupted(draw: st.DrawFn, text: str) -> str:
    """``text`` with one hostile change: a token replaced, a line dropped, doubled, cut or
    blank, a character replaced."""
    lines = text.split("\n")
    i = draw(st.integers(0, max(len(lines) - 1, 0)))
    how = draw(st.sampled_from(["token", "drop", "double", "cut", "blank", "char", "append"]))
    if how == "token":
        words = lines[i].split(" ") if " " in lines[i] else lines[i].split("\t")
        sep = " " if " " in lines[i] else "\t"
        j = draw(st.integers(0, max(len(words) - 1, 0)))
        words[j] = draw(st.sampled_from(HOSTILE))
        lines[i] = sep.join(words)
    elif how == "drop":
        del lines[i]
    elif how == "double":
        lines.insert(i, lines[i])
    elif how == "cut":
        lines[i] = lines[i][: draw(st.integers(0, len(lines[i])))]
        lines = lines[: i + 1]
    elif how == "blank":
        lines.insert(i, "")
    elif how == "char" and lines[i]:
        j = draw(st.integers(0, len(lines[i]) - 1))
        lines[i] = lines[i][:j] + draw(st.sampled_from(HOSTILE)) + lines[i][j + 1 :]
    else:
        lines.insert(i, draw(st.sampled_from(HOSTILE)) + draw(st.sampled_from(["", ": 1", " 1"])))
    return "\n".join(lines)


@st.composite
def corrupted_bytes(draw: st.DrawFn, data: bytes) -> bytes:
    """``data`` with bytes replaced, cut or appended."""
    how = draw(st.sampled_from(["byte", "cut", "append", "header"]))
    if how == "byte" and data:
        i = draw(st.integers(0, len(data) - 1))
        return data[:i] + bytes([draw(st.integers(0, 255))]) + data[i + 1 :]
    if how == "cut":
        return data[: draw(st.integers(0, len(data)))]
    if how == "append":
        return data + draw(st.binary(max_size=20))
    return draw(corrupted(data.decode("latin-1"))).encode("latin-1", "replace")


@st.composite
def corrupted_xml(draw: st.DrawFn) -> str:
    """The CommonRoad tutorial with one number, tag or line changed."""
    import re

    text = TUTORIAL.read_text()
    numbers = [m.span() for m in re.finditer(r"-?\d+(\.\d+)?", text)]
    how = draw(st.sampled_from(["number", "number", "line"]))
    if how == "number":
        a, b = numbers[draw(st.integers(0, len(numbers) - 1))]
        token = draw(st.sampled_from(["nan", "inf", "-1", "1e308", "0", "1e-320", "x", ""]))
        return text[:a] + token + text[b:]
    return draw(corrupted(text))
