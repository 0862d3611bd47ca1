"""Property tests of the Python face: for random inputs every call returns or raises a
``bs.BumpsurfError`` (never ``TypeError``, ``ValueError``, ``OverflowError`` of its own,
nor a Rust panic), and what it returns is consistent. The one exception, as for Python's
built-ins: a scalar of the wrong type where an integer belongs is a ``TypeError`` naming
the argument.
"""

from __future__ import annotations

import json
import subprocess
import sys
from collections.abc import Callable
from typing import Any

import bumpsurf_rs as bs
import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from strategies import (
    PAPER_LIKE,
    any_int,
    arrays,
    columns,
    mutated_scenario,
    paths_between,
    ragged,
)

PROPERTY = settings(
    max_examples=200,
    deadline=None,
    database=None,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large],
)

SCENARIO = bs.Scenario.from_dict(PAPER_LIKE)
WORLD = bs.World(SCENARIO)
#: For the foreign exceptions: one error reported (not a group of each distinct one).
FOUND = settings(PROPERTY, max_examples=50, report_multiple_bugs=False)
START = (PAPER_LIKE["start"]["x"], PAPER_LIKE["start"]["y"])
GOAL = (PAPER_LIKE["goal"]["x"], PAPER_LIKE["goal"]["y"])


def outcome(call: Callable[[], Any]) -> Any:
    """The call's value, or ``None`` when it raised a project error. Anything else
    propagates and fails the test."""
    try:
        return call()
    except bs.BumpsurfError:
        return None


@PROPERTY
@given(mutated_scenario())
def test_scenario_from_dict_refuses_or_accepts(data: dict[str, Any]) -> None:
    scenario = outcome(lambda: bs.Scenario.from_dict(data))
    if scenario is not None:
        # accepted: it writes out as a dict and as JSON that read back as itself
        assert bs.Scenario.from_dict(scenario.to_dict()) == scenario
        assert bs.Scenario.from_json(scenario.to_json()) == scenario


#: The resampling counts tried: small ones, the cap (2**22) and just past it, and any
#: other integer outside the band up to the cap, where each answer costs seconds (a
#: random draw lands there often enough to make the test's time vary tenfold).
MAX_RESAMPLE = 2**22
resample_n = st.one_of(
    st.integers(-3, 10_000),
    st.sampled_from([MAX_RESAMPLE, MAX_RESAMPLE + 1, 2**31, 2**63, 10**30, -(2**63) - 1]),
    st.integers(min_value=MAX_RESAMPLE + 1, max_value=2**70),
    st.integers(min_value=-(2**70), max_value=-4),
)


@PROPERTY
@given(
    points=columns(2, low=-100.0, high=100.0),
    degree=any_int,
    n=resample_n,
    s=arrays(1, 1, max_side=20, low=-0.5, high=1.5),
)
def test_curve_refuses_or_answers(points: np.ndarray, degree: int, n: int, s: np.ndarray) -> None:
    curve = outcome(lambda: bs.BSplineCurve(points, degree))
    if curve is None:
        return
    assert curve.degree == degree
    resampled = outcome(lambda: curve.resample(n))
    if resampled is not None:
        assert resampled.shape == (n, 2)
        assert np.isfinite(resampled).all()
    values = outcome(lambda: curve.evaluate(s))
    if values is not None:
        assert values.shape == (len(s), 2)


@PROPERTY
@given(points=columns(2, max_rows=20, low=-15.0, high=25.0) | paths_between(START, GOAL))
def test_evaluate_path_refuses_or_answers(points: np.ndarray) -> None:
    evaluation = outcome(lambda: bs.evaluate_path(SCENARIO, points))
    if evaluation is not None:
        assert evaluation.min_clearance >= 0.0
        assert evaluation.length >= 0.0
        if evaluation.feasible:
            assert evaluation.min_clearance >= evaluation.d_safe
            assert evaluation.max_curvature <= evaluation.curvature_limit


@PROPERTY
@given(poses=columns(3, max_rows=20, low=-2.0, high=12.0), include_virtual=st.booleans())
def test_clearance_refuses_or_answers(poses: np.ndarray, include_virtual: bool) -> None:
    clearance = outcome(lambda: WORLD.clearance(poses, include_virtual))
    if clearance is not None:
        assert clearance.shape == (len(poses),)
        assert (clearance >= 0.0).all()


# Arrays of other dimensions, ragged or non-numeric array-likes, and integers of another
# type: the argument conversion must answer with the project's error (or, for a scalar of
# the wrong type, Python's own TypeError naming the argument).


@FOUND
@given(points=arrays(0, 3).filter(lambda a: a.ndim != 2))
def test_curve_points_of_another_dimension(points: np.ndarray) -> None:
    outcome(lambda: bs.BSplineCurve(points, 2))


@FOUND
@given(s=arrays(0, 3).filter(lambda a: a.ndim != 1))
def test_curve_parameters_of_another_dimension(s: np.ndarray) -> None:
    curve = bs.BSplineCurve([[0.0, 0.0], [1.0, 1.0], [2.0, 0.0]], 2)
    outcome(lambda: curve.evaluate(s))


@FOUND
@given(points=arrays(0, 3).filter(lambda a: a.ndim != 2))
def test_evaluate_path_of_another_dimension(points: np.ndarray) -> None:
    outcome(lambda: bs.evaluate_path(SCENARIO, points))


@FOUND
@given(poses=arrays(0, 3).filter(lambda a: a.ndim != 2))
def test_clearance_of_another_dimension(poses: np.ndarray) -> None:
    outcome(lambda: WORLD.clearance(poses))


@FOUND
@given(like=ragged, face=st.sampled_from(["curve", "path", "clearance"]))
def test_ragged_or_non_numeric_array_likes(like: Any, face: str) -> None:
    calls = {
        "curve": lambda: bs.BSplineCurve(like, 2),
        "path": lambda: bs.evaluate_path(SCENARIO, like),
        "clearance": lambda: WORLD.clearance(like),
    }
    outcome(calls[face])


@FOUND
@given(number=st.floats() | st.none() | st.text(max_size=3), which=st.sampled_from(["d", "n"]))
def test_integer_arguments_of_another_type_are_a_type_error_naming_them(
    number: Any, which: str
) -> None:
    """A float, None or a string where an int belongs is Python's TypeError, as for any
    built-in, and it names the argument; a wrong *value* is the project's error."""
    curve = bs.BSplineCurve([[0.0, 0.0], [1.0, 1.0], [2.0, 0.0]], 2)
    name = "degree" if which == "d" else "n"
    with pytest.raises(TypeError, match=f"'{name}'"):
        if which == "d":
            bs.BSplineCurve([[0.0, 0.0], [1.0, 1.0], [2.0, 0.0]], number)
        else:
            curve.resample(number)


@settings(FOUND, max_examples=5)
@given(
    section=st.sampled_from(["world", "robot", "start", "goal", "planner"]),
    brk=st.sampled_from(["\n", "\r", "\x1e", "\x85", "\u2028"]),
)
def test_cli_error_for_an_unknown_key_with_a_line_break_is_one_line(
    section: str, brk: str, tmp_path_factory: pytest.TempPathFactory
) -> None:
    data = json.loads(json.dumps(PAPER_LIKE))
    data[section][f"a{brk}b"] = 1
    file = tmp_path_factory.mktemp("cli") / "scenario.json"
    file.write_text(json.dumps(data))
    done = subprocess.run(
        [sys.executable, "-m", "bumpsurf_rs", "validate", str(file)],
        capture_output=True,
        text=True,
        timeout=600,
        check=False,
    )
    assert done.returncode == 2
    assert len(done.stderr.strip().splitlines()) == 1, done.stderr
