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
* **cli**: ``python -m bumpsurf_rs validate|plan|simulate FILE`` on mutated scenario files,
  each under a 6 GB limit and a 60 s timeout. A failure is an exit code not in 0, 1, 2, more
  than one line on stderr with exit 2, a traceback or a panic on stderr, or a timeout.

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

    faces = [from_dict, curve, evaluate_path, clearance]
    while time.monotonic() < deadline:
        for face in faces:
            face()
            report.write_text(json.dumps({"counts": counts, "failures": _dump(failures)}))
            if time.monotonic() >= deadline:
                break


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

    run_rounds(cli, deadline)
    tmp.cleanup()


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
