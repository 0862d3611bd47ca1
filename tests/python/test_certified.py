""" "Feasible" means the continuous path: every pose of the curve keeps d_safe, checked by
rebuilding the curve with scipy and measuring footprints with shapely every 5 mm
(tests/python/continuous_oracle.py), and ``min_clearance`` is a lower bound of what that
check finds."""

from __future__ import annotations

import bumpsurf_rs as bs
import numpy as np
import pytest
from conftest import SCENARIOS, make_scenario
from continuous_oracle import assert_feasible_everywhere, min_continuous_clearance


@pytest.mark.parametrize("seed", range(24))
def test_reported_minimum_bounds_the_continuous_clearance(seed: int) -> None:
    kinds = bs.random_kinds()
    kind = kinds[seed % len(kinds)]
    s = bs.random_scenario(kind, 100 + seed).replace(
        {"planner": {"population": 60, "generations": 60}}
    )
    result = bs.plan(s)
    found = min_continuous_clearance(s, result.control_points)
    # a lower bound of the true minimum, which the 5 mm samples can only overestimate
    assert result.min_clearance <= found * (1 + 1e-9) + 1e-12, (kind, result.min_clearance, found)
    if result.feasible:
        assert_feasible_everywhere(s, result.control_points)
        # and a tight one: within a few thousandths of the robot's width
        assert result.min_clearance >= found - 0.01 * s.robot["width"] - 0.005, (kind, found)


@pytest.mark.parametrize("samples", [3, 5, 9])
def test_a_coarse_sample_count_cannot_make_a_path_feasible(samples: int) -> None:
    """With a handful of samples the footprints are far apart; the certification halves
    the stretches between them, so what is called feasible still is."""
    s = bs.Scenario.load(SCENARIOS / "paper_like.json").replace(
        {"planner": {"samples": samples, "population": 80, "generations": 80}}
    )
    result = bs.plan(s)
    if result.feasible:
        assert_feasible_everywhere(s, result.control_points)
    found = min_continuous_clearance(s, result.control_points)
    assert result.min_clearance <= found * (1 + 1e-9) + 1e-12


def test_a_corner_between_two_samples_is_not_missed() -> None:
    """A straight path whose samples (three of them) all keep well clear of a thin wedge
    whose tip reaches into the path between them: not feasible, as shapely confirms."""
    wedge = [[4.55, 5.3], [4.75, 5.3], [4.65, 4.95]]
    s = make_scenario([wedge]).replace(
        {
            "start": {"x": 1.0, "y": 5.0, "theta": 0.0},
            "goal": {"x": 9.0, "y": 5.0, "theta": 0.0},
            "planner": {"samples": 3, "fill_narrow_passages": False},
        }
    )
    straight = np.array([[1.0, 5.0], [3.0, 5.0], [7.0, 5.0], [9.0, 5.0]])
    evaluation = bs.evaluate_path(s, straight)
    found = min_continuous_clearance(s, straight)
    assert found < s.planner["d_safe"]
    assert not evaluation.feasible
    assert evaluation.min_clearance <= found + 1e-12
    # the samples alone would have passed it
    assert min(evaluation.clearance) >= s.planner["d_safe"]
