"""Fuzz the Python API and the command line for a time budget (run by ``scripts/fuzz.sh``).

    python tests/fuzz/fuzz_faces.py MINUTES

Two fuzzers run side by side, each for the whole budget, with the strategies of
``tests/python/strategies.py`` and no example limit but the clock:

* **python**: a child process (under a 6 GB address-space limit) calls ``Scenario.from_dict``,
  ``BSplineCurve`` + ``resample`` + ``evaluate``, ``evaluate_path`` and ``World.clearance``
  with random inputs. Before each call it writes the input to a file, so when the child dies
  (a signal, an abort) or one call runs 60 s, the parent reports that input and starts a new
  child for the rest of the budget. A foreign exception (anything but a ``BumpsurfError``) is
  a failure, reported with the shortest input that raised it.
  The same child fuzzes the front doors through which users bring their own data
  (``bumpsurf_rs.io`` and the study spec): each importer on random valid files of its
  format (MovingAI, ROS, ETH/UCY; ``tests/python/import_strategies.py``), which must
  import to the cells and rows they describe (a silently changed input is a failure), and
  on corrupted and extreme ones (a hostile token, a line dropped, doubled, cut or blank, a
  declared size at its cap); CommonRoad on a corrupted tutorial file; ``StudySpec.from_dict``
  on mutated specs, whose accepted ones must derive only seeds within int64.
* **cli**: ``python -m bumpsurf_rs validate|plan|simulate FILE`` on mutated scenario files,
  ``import movingai|grid|ethucy|commonroad`` on corrupted files with hostile options, and
  ``study`` on mutated specs (``--limit 1``), each under a 6 GB limit and a 60 s timeout.
  A failure is an exit code not in 0, 1, 2, more than one line on stderr with exit 2, a
  traceback or a panic on stderr, or a timeout.

Prints the inputs run per face and every distinct failure; exits 1 if there was one.
"""

from __future__ import annotations

import json
import os
import resource
import subprocess
import sys
import tempfile
import threading
import time
import traceback
from collections.abc import Callable
from pathlib import Path
from typing import Any

HERE = Path(__file__).resolve().parent
ROOT = HERE.parents[1]
sys.path.insert(0, str(ROOT / "tests" / "python"))

from hypothesis import HealthCheck, given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402

MEMORY = 6 * 1024**3
SECONDS = 60
ROUND = settings(
    deadline=None,
    database=None,
    derandomize=False,
    suppress_health_check=list(HealthCheck),
    report_multiple_bugs=False,
)


def limit_memory() -> None:
    resource.setrlimit(resource.RLIMIT_AS, (MEMORY, MEMORY))


class Failures:
    """Distinct failures by (face, kind), each with its shortest input."""

    def __init__(self) -> None:
        self.found: dict[tuple[str, str], tuple[int, str]] = {}
        self.lock = threading.Lock()

    def add(self, face: str, kind: str, reproducer: str) -> None:
        with self.lock:
            count, best = self.found.get((face, kind), (0, reproducer))
            if len(reproducer) < len(best):
                best = reproducer
            self.found[(face, kind)] = (count + 1, best)


def run_rounds(test: Callable[[], None], deadline: float) -> None:
    """Runs a hypothesis test (a round of its examples) again until ``deadline``."""
    while time.monotonic() < deadline:
        test()


# ---------------------------------------------------------------------------------------
# The Python API, in a child process
# ---------------------------------------------------------------------------------------


def python_child(deadline: float, current: Path, report: Path) -> None:
    """The child: fuzz the Python faces until ``deadline``; counts and failures go to
    ``report`` (JSON) after every round, the input of each call to ``current``."""
    limit_memory()
    import bumpsurf_rs as bs
    import numpy as np
    from strategies import (
        PAPER_LIKE,
        any_int,
        arrays,
        columns,
        mutated_scenario,
        paths_between,
    )

    np.set_printoptions(threshold=sys.maxsize, floatmode="unique")
    scenario = bs.Scenario.from_dict(PAPER_LIKE)
    world = bs.World(scenario)
    start = (PAPER_LIKE["start"]["x"], PAPER_LIKE["start"]["y"])
    goal = (PAPER_LIKE["goal"]["x"], PAPER_LIKE["goal"]["y"])
    counts: dict[str, int] = {}
    failures = Failures()

    def call(face: str, text: str, fn: Callable[[], Any]) -> Any:
        current.write_text(json.dumps({"face": face, "input": text}))
        counts[face] = counts.get(face, 0) + 1
        try:
            return fn()
        except bs.BumpsurfError:
            return None
        except BaseException as e:  # a foreign exception, a panic
            if isinstance(e, KeyboardInterrupt):
                raise
            kind = f"{type(e).__module__}.{type(e).__name__}: {str(e).splitlines()[0][:120]}"
            failures.add(face, kind, text)
            return None

    @ROUND
    @given(mutated_scenario())
    def from_dict(data: dict[str, Any]) -> None:
        s = call("from_dict", repr(data), lambda: bs.Scenario.from_dict(data))
        if s is not None and bs.Scenario.from_dict(s.to_dict()) != s:
            failures.add("from_dict", "to_dict does not read back", repr(data))

    @ROUND
    @given(
        points=columns(2, low=-100.0, high=100.0) | arrays(0, 3),
        degree=any_int,
        n=any_int,
        s=arrays(1, 1, max_side=20, low=-0.5, high=1.5) | arrays(0, 2),
    )
    def curve(points: Any, degree: int, n: int, s: Any) -> None:
        text = f"points={points!r}, degree={degree!r}, n={n!r}, s={s!r}"
        c = call("curve", text, lambda: bs.BSplineCurve(points, degree))
        if c is not None:
            call("curve", text, lambda: c.resample(n))
            call("curve", text, lambda: c.evaluate(s))

    @ROUND
    @given(
        points=columns(2, max_rows=20, low=-15.0, high=25.0)
        | paths_between(start, goal)
        | arrays(0, 3)
    )
    def evaluate_path(points: Any) -> None:
        call("evaluate_path", f"points={points!r}", lambda: bs.evaluate_path(scenario, points))

    @ROUND
    @given(poses=columns(3, max_rows=20, low=-2.0, high=12.0) | arrays(0, 3), virtual=st.booleans())
    def clearance(poses: Any, virtual: bool) -> None:
        text = f"poses={poses!r}, include_virtual={virtual!r}"
        call("clearance", text, lambda: world.clearance(poses, virtual))

    doors = front_doors(call, failures)
    faces = [from_dict, curve, evaluate_path, clearance, *doors]
    while time.monotonic() < deadline:
        for face in faces:
            face()
            report.write_text(json.dumps({"counts": counts, "failures": _dump(failures)}))
            if time.monotonic() >= deadline:
                break


def front_doors(
    call: Callable[[str, str, Callable[[], Any]], Any], failures: Failures
) -> list[Any]:
    """The importers and the study spec as fuzzed faces of the child (see the module's
    docstring); ``call`` runs one input, ``failures`` collects what is wrong."""
    import math

    import bumpsurf_rs as bs
    from bumpsurf_rs import study
    from import_strategies import (
        corrupted,
        corrupted_bytes,
        corrupted_xml,
        movingai_files,
        ros_files,
        track_files,
    )
    from strategies import any_int, mutated_scenario

    folder = Path(tempfile.mkdtemp(prefix="fuzz-doors-"))
    small = study.load_spec(ROOT / "tests" / "python" / "studies" / "small.toml").to_dict()
    extreme_sizes = st.sampled_from(["16384", "16385", "4096", "2049", "0", "-1", "1e9"])

    def put(name: str, content: str | bytes) -> Path:
        path = folder / name
        if isinstance(content, bytes):
            path.write_bytes(content)
        else:
            path.write_text(content, errors="surrogateescape")
        return path

    def blocked_area(s: Any) -> float:
        from shapely.geometry import Polygon
        from shapely.ops import unary_union

        return float(unary_union([Polygon(o["polygon"]) for o in s.static_obstacles]).area)

    @ROUND
    @given(st.data(), movingai_files(), st.sampled_from(["none", "map", "scen", "size"]))
    def movingai(data: Any, m: Any, which: str) -> None:
        map_text, scen_text = m.map_text, m.scen_text
        if which == "map":
            map_text = data.draw(corrupted(map_text))
        elif which == "scen":
            scen_text = data.draw(corrupted(scen_text))
        elif which == "size":
            lines = map_text.split("\n")
            lines[data.draw(st.sampled_from([1, 2]))] = (
                f"{data.draw(st.sampled_from(['height', 'width']))} {data.draw(extreme_sizes)}"
            )
            map_text = "\n".join(lines)
        cell = data.draw(st.sampled_from([2.0, 2.0, 1e-300, 1e300, 1e-12, 5e153]))
        text = f"cell={cell!r}\nmap={map_text!r}\nscen={scen_text!r}"
        batch = call(
            "movingai",
            text,
            lambda: bs.io.from_movingai_batch(
                put("m.map", map_text), put("m.scen", scen_text), cell_size=cell
            ),
        )
        if batch is not None and which == "none" and cell == 2.0:
            accepted = [s for _, _, s, _ in batch if s is not None]
            if accepted and not math.isclose(
                blocked_area(accepted[0]), m.blocked * 4.0, rel_tol=1e-9
            ):
                failures.add("movingai", "the blocked area is not the file's cells", text)

    @ROUND
    @given(st.data(), ros_files(), st.sampled_from(["none", "yaml", "pgm"]))
    def ros(data: Any, g: Any, which: str) -> None:
        yaml, pgm = g.yaml, g.pgm
        if which == "yaml":
            yaml = data.draw(corrupted(yaml))
        elif which == "pgm":
            pgm = data.draw(corrupted_bytes(pgm))
        text = f"yaml={yaml!r}\npgm={pgm!r}"
        ox, oy = g.origin
        put("m.pgm", pgm)
        s = call(
            "ros_grid",
            text,
            lambda: bs.io.from_grid(put("m.yaml", yaml), (ox, oy, 0.0), (ox, oy, 0.0)),
        )
        if s is not None and which == "none":
            want = sum(g.blocked) * g.resolution**2
            if not math.isclose(blocked_area(s), want, rel_tol=1e-9, abs_tol=1e-12):
                failures.add("ros_grid", "the blocked area is not the image's pixels", text)

    @ROUND
    @given(st.data(), track_files(), st.booleans(), st.sampled_from([0.0, 0.4, 1e308, 5.0]))
    def ethucy(data: Any, t: Any, corrupt: bool, offset: float) -> None:
        content = data.draw(corrupted(t.text)) if corrupt else t.text
        text = f"time_offset={offset!r}\ntracks={content!r}"
        s = call(
            "ethucy",
            text,
            lambda: bs.io.from_ethucy(
                put("t.txt", content), (0, 0, 0), (1, 0, 0), time_offset=offset
            ),
        )
        if s is not None and not corrupt and offset == 0.0:
            seen: dict[int, int] = {}
            for _, pid, _, _ in t.rows:
                seen[pid] = seen.get(pid, 0) + 1
            points = sorted(len(m["trajectory"]) for m in s.moving_obstacles)
            if points != sorted(n for n in seen.values() if n >= 2):
                failures.add("ethucy", "the movers are not the file's pedestrians", text)

    @ROUND
    @given(corrupted_xml())
    def commonroad(content: str) -> None:
        try:
            import commonroad  # type: ignore[import-untyped]  # noqa: F401
        except ImportError:
            return
        call("commonroad", content, lambda: bs.io.from_commonroad(put("c.xml", content)))

    @ROUND
    @given(
        mutated_scenario(small)
        | st.fixed_dictionaries({"seed": any_int, "kind_stride": any_int, "count": any_int}).map(
            lambda w: {**small, "worlds": {**small["worlds"], **w}}
        )
    )
    def study_spec(data: dict[str, Any]) -> None:
        spec = call("study_spec", repr(data), lambda: study.StudySpec.from_dict(data))
        if spec is not None:
            last = spec.trial(spec.total - 1)
            most = study.encounters.placement_seed(
                last.trial_seed, max(spec.movers.count[1] - 1, 0), len(spec.movers.kinds) - 1
            )
            if most > 2**63 - 1:
                failures.add("study_spec", "accepted with a seed beyond int64", repr(data))

    return [movingai, ros, ethucy, commonroad, study_spec]


def _dump(failures: Failures) -> list[list[Any]]:
    return [[face, kind, count, best] for (face, kind), (count, best) in failures.found.items()]


def fuzz_python(seconds: float, failures: Failures, counts: dict[str, int]) -> None:
    """Runs children until the budget is spent; a child that dies or hangs is a failure."""
    end = time.monotonic() + seconds
    with tempfile.TemporaryDirectory() as tmp:
        current, report = Path(tmp) / "current.json", Path(tmp) / "report.json"
        while time.monotonic() < end - 1:
            report.unlink(missing_ok=True)
            current.unlink(missing_ok=True)
            remaining = end - time.monotonic()
            child = subprocess.Popen(
                [
                    sys.executable,
                    __file__,
                    "--python-child",
                    str(remaining),
                    str(current),
                    str(report),
                ],
                cwd=ROOT,
                stderr=subprocess.PIPE,
                text=True,
            )
            hung = False
            while child.poll() is None:
                time.sleep(1)
                if current.exists() and time.time() - current.stat().st_mtime > SECONDS:
                    hung = True
                    child.kill()
                if time.monotonic() > end + 2 * SECONDS:
                    child.kill()
            stderr = child.stderr.read() if child.stderr else ""
            if report.exists():
                done = json.loads(report.read_text())
                for face, count in done["counts"].items():
                    counts[face] = counts.get(face, 0) + count
                for face, kind, count, best in done["failures"]:
                    for _ in range(count):
                        failures.add(face, kind, best)
            if child.returncode != 0 or hung:
                last = json.loads(current.read_text()) if current.exists() else {}
                kind = "timeout (60 s)" if hung else f"child died, exit {child.returncode}"
                tail = " | ".join(stderr.strip().splitlines()[-3:])
                failures.add(last.get("face", "?"), f"{kind}: {tail}", last.get("input", "?"))


# ---------------------------------------------------------------------------------------
# The command line
# ---------------------------------------------------------------------------------------


def fuzz_cli(seconds: float, failures: Failures, counts: dict[str, int]) -> None:
    from strategies import PAPER_LIKE, mutated_scenario

    base = json.loads(json.dumps(PAPER_LIKE))
    base["planner"].update(population=20, generations=10)
    deadline = time.monotonic() + seconds
    tmp = tempfile.TemporaryDirectory()
    file = Path(tmp.name) / "scenario.json"

    @ROUND
    @given(data=mutated_scenario(base), command=st.sampled_from(["validate", "plan", "simulate"]))
    def cli(data: dict[str, Any], command: str) -> None:
        if time.monotonic() > deadline:
            return
        if isinstance(data.get("planner"), dict):
            # a valid scenario may ask for hours of search: the clock is not what is fuzzed
            data["planner"]["time_limit"] = 5
        text = json.dumps(data)  # NaN and infinities as JavaScript writes them
        file.write_text(text)
        args = [sys.executable, "-m", "bumpsurf_rs", command, str(file)]
        if command == "plan":
            args += ["-q", "--generations", "10", "--population", "20"]
        counts[command] = counts.get(command, 0) + 1
        repro = f"{' '.join(args[2:-1])} FILE with FILE = {text}"
        try:
            done = subprocess.run(
                args,
                capture_output=True,
                text=True,
                timeout=SECONDS,
                cwd=tmp.name,
                preexec_fn=limit_memory,
                check=False,
            )
        except subprocess.TimeoutExpired:
            failures.add(command, "timeout (60 s)", repro)
            return
        lines = done.stderr.strip().splitlines()
        if done.returncode not in (0, 1, 2):
            failures.add(command, f"exit {done.returncode}: {' | '.join(lines[-3:])}", repro)
        elif done.returncode == 2 and len(lines) != 1:
            # str.splitlines: \n, \r and the other line boundaries (\x0b, \x1c-\x1e, \x85, ...)
            breaks = sorted({c for c in done.stderr.strip() if len(f"a{c}b".splitlines()) > 1})
            kind = f"exit 2 with {len(lines)} stderr lines, broken at {breaks!r}"
            failures.add(command, kind, f"{repro}\n    stderr: {done.stderr[:300]!r}")
        elif any(w in done.stderr for w in ("Traceback", "panicked", "PanicException")):
            failures.add(command, f"foreign error: {' | '.join(lines[-2:])}", repro)

    def doors() -> None:
        fuzz_cli_doors(deadline, failures, counts, Path(tmp.name))

    threads = [threading.Thread(target=doors)]
    for t in threads:
        t.start()
    run_rounds(cli, deadline)
    for t in threads:
        t.join()
    tmp.cleanup()


def check_run(
    command: str, args: list[str], repro: str, failures: Failures, cwd: Path
) -> subprocess.CompletedProcess[str] | None:
    """Runs ``args`` under the limits; a crash, a hang, an exit code but 0, 1, 2, a
    multi-line refusal or a traceback is a failure."""
    try:
        done = subprocess.run(
            args,
            capture_output=True,
            text=True,
            timeout=SECONDS,
            cwd=cwd,
            preexec_fn=limit_memory,
            check=False,
        )
    except subprocess.TimeoutExpired:
        failures.add(command, "timeout (60 s)", repro)
        return None
    lines = done.stderr.strip().splitlines()
    if done.returncode not in (0, 1, 2):
        failures.add(command, f"exit {done.returncode}: {' | '.join(lines[-3:])}", repro)
    elif done.returncode == 2 and len(lines) != 1:
        failures.add(command, f"exit 2 with {len(lines)} stderr lines", f"{repro}\n    {lines}")
    elif any(w in done.stderr for w in ("Traceback", "panicked", "PanicException")):
        failures.add(command, f"foreign error: {' | '.join(lines[-2:])}", repro)
    return done


def fuzz_cli_doors(deadline: float, failures: Failures, counts: dict[str, int], tmp: Path) -> None:
    """``import ...`` and ``study`` on corrupted files and hostile options."""
    from bumpsurf_rs import study
    from import_strategies import (
        HOSTILE,
        corrupted,
        corrupted_bytes,
        corrupted_xml,
        movingai_files,
        ros_files,
        track_files,
    )
    from strategies import mutated_scenario

    folder = tmp / "doors"
    folder.mkdir(exist_ok=True)
    small = study.load_spec(ROOT / "tests" / "python" / "studies" / "small.toml").to_dict()
    small["trials_per_world"] = 1
    option = st.sampled_from(["1", "2.0", *HOSTILE])
    python = [sys.executable, "-m", "bumpsurf_rs"]

    def put(name: str, content: str | bytes) -> str:
        path = folder / name
        if isinstance(content, bytes):
            path.write_bytes(content)
        else:
            path.write_text(content, errors="surrogateescape")
        return str(path)

    # a short round: the draws happen in the body, so a round is not cut off at the deadline
    @settings(ROUND, max_examples=10)
    @given(
        st.data(),
        st.sampled_from(["movingai", "grid", "ethucy", "commonroad", "study"]),
        option,
    )
    def door(data: Any, which: str, value: str) -> None:
        out = str(folder / "out.json")
        if which == "movingai":
            m = data.draw(movingai_files())
            map_text = data.draw(corrupted(m.map_text) | st.just(m.map_text))
            scen_text = data.draw(corrupted(m.scen_text) | st.just(m.scen_text))
            extra = data.draw(
                st.sampled_from(
                    [[], ["--problem", value], ["--cell-size", value], ["--problem", "0"]]
                )
            )
            args = [*python, "import", "movingai", put("m.map", map_text), "--scen",
                    put("m.scen", scen_text), *extra, "-o", out if "--problem" in extra
                    else str(folder / "all")]  # fmt: skip
            repro = f"{' '.join(args[2:])}\n    map={map_text!r}\n    scen={scen_text!r}"
        elif which == "grid":
            g = data.draw(ros_files())
            yaml = data.draw(corrupted(g.yaml) | st.just(g.yaml))
            pgm = data.draw(corrupted_bytes(g.pgm) | st.just(g.pgm))
            put("m.pgm", pgm)
            start = data.draw(st.sampled_from(["0,0,0", f"{value},0,0", "0,0"]))
            args = [*python, "import", "grid", put("m.yaml", yaml), "--start", start, "--goal",
                    "0,0,0", "-o", out]  # fmt: skip
            repro = f"{' '.join(args[2:])}\n    yaml={yaml!r}\n    pgm={pgm!r}"
        elif which == "ethucy":
            t = data.draw(track_files())
            text = data.draw(corrupted(t.text) | st.just(t.text))
            args = [*python, "import", "ethucy", put("t.txt", text), "--start", "0,0,0",
                    "--goal", "1,0,0", "--time-offset", value, "-o", out]  # fmt: skip
            repro = f"{' '.join(args[2:])}\n    tracks={text!r}"
        elif which == "commonroad":
            text = data.draw(corrupted_xml())
            args = [*python, "import", "commonroad", put("c.xml", text), "-o", out]
            repro = f"{' '.join(args[2:])}\n    xml={text[:3000]!r}"
        else:
            spec = data.draw(mutated_scenario(small))
            target = data.draw(st.sampled_from([str(folder / "run"), put("afile", ""), "/proc/x"]))
            args = [*python, "study", put("s.json", json.dumps(spec)), "--out", target,
                    "--limit", data.draw(st.sampled_from(["1", value])), "--quiet",
                    "--workers", "1"]  # fmt: skip
            repro = f"{' '.join(args[2:])}\n    spec={json.dumps(spec)}"
        counts[f"import {which}" if which != "study" else "study"] = (
            counts.get(f"import {which}" if which != "study" else "study", 0) + 1
        )
        check_run(which, args, repro, failures, folder)

    run_rounds(door, deadline)


def main() -> int:
    if len(sys.argv) > 1 and sys.argv[1] == "--python-child":
        seconds, current, report = float(sys.argv[2]), Path(sys.argv[3]), Path(sys.argv[4])
        python_child(time.monotonic() + seconds, current, report)
        return 0
    minutes = float(sys.argv[1]) if len(sys.argv) > 1 else 10.0
    seconds = minutes * 60
    failures = Failures()
    python_counts: dict[str, int] = {}
    cli_counts: dict[str, int] = {}
    started = time.monotonic()
    errors: list[str] = []

    def guarded(fn: Callable[[], None]) -> Callable[[], None]:
        def run() -> None:
            try:
                fn()
            except BaseException:
                errors.append(traceback.format_exc())

        return run

    threads = [
        threading.Thread(target=guarded(lambda: fuzz_python(seconds, failures, python_counts))),
        threading.Thread(target=guarded(lambda: fuzz_cli(seconds, failures, cli_counts))),
    ]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    elapsed = time.monotonic() - started
    print(
        f"fuzzed for {elapsed / 60:.1f} min (budget {minutes:g} min), bumpsurf_rs in {sys.prefix}"
    )
    for title, counts in (("python", python_counts), ("cli", cli_counts)):
        for face, count in sorted(counts.items()):
            print(f"  {title:6} {face:14} {count:8d} inputs")
    print(f"  total {sum(python_counts.values()) + sum(cli_counts.values())} inputs")
    for e in errors:
        print("the fuzzer itself failed:\n" + e)
    if not failures.found:
        print("no failures")
    for (face, kind), (count, best) in sorted(failures.found.items()):
        print(f"FAILURE {face}: {kind} ({count} inputs); shortest input:\n    {best[:4000]}")
    return 1 if failures.found or errors else 0


if __name__ == "__main__":
    os.environ.setdefault("PYTHONHASHSEED", "0")
    sys.exit(main())
