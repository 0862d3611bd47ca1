"""Runs among recorded traffic and pedestrians: every run simulates to its end, the
simulation reports a contact exactly when the shapely oracle (movers placed from their
recorded trajectories, interpolated by the test) finds one, and no contact happens while
the robot moves (but with a pedestrian who enters the recording within the robot's
stopping time). The CommonRoad tutorial is the hard case: the car behind the ego (8.25 m
back) drives 23 m/s against the ego's 22 m/s, so braking cannot keep it off and the
passive-safety brake would only bring the rear-end contact sooner; the ego drives on
where that keeps a way out (docs/method.md §4.3).
``benches/real_data.py`` runs the full study."""

from __future__ import annotations

from pathlib import Path

import bumpsurf_rs as bs
import pytest
from real_runs import COMMONROAD, ETHUCY, ethucy_scenario, simulate_checked

ENDS = {"reached_goal", "collision", "timeout"}


@pytest.mark.parametrize("mode", ["paper", "path_aware"])
@pytest.mark.parametrize("path", COMMONROAD, ids=[p.stem for p in COMMONROAD])
def test_commonroad_runs_end_and_report_every_contact(path: Path, mode: str) -> None:
    pytest.importorskip("commonroad")
    run = simulate_checked(bs.io.from_commonroad(path), path.stem, mode)
    assert run.outcome in ENDS
    assert run.reported_collision == bool(run.contacts_moving or run.contacts_stopped)
    assert run.contacts_at_start == []
    assert run.contacts_moving == []


@pytest.mark.parametrize("mode", ["paper", "path_aware"])
@pytest.mark.parametrize("path", COMMONROAD, ids=[p.stem for p in COMMONROAD])
def test_among_reactive_cars_the_robot_reaches_its_goal_untouched(path: Path, mode: str) -> None:
    """The recorded cars as IDM drivers along their recorded paths (docs/method.md §4.6):
    no car drives into the robot any more (with replay, one does on US101 once the robot
    stops), each stays within its limits (``simulate_checked``), and the robot gets there."""
    pytest.importorskip("commonroad")
    run = simulate_checked(bs.io.from_commonroad(path), path.stem, mode, "idm")
    assert run.outcome == "reached_goal", run
    assert run.contacts_moving == run.contacts_stopped == run.contacts_at_start == []


@pytest.mark.parametrize(
    "every", [pytest.param(200, id="quick"), pytest.param(25, id="full", marks=pytest.mark.long)]
)
@pytest.mark.parametrize("route", ["along", "across"])
@pytest.mark.parametrize("name", ETHUCY)
def test_pedestrian_runs_touch_no_walker_while_moving_but_one_that_appears_too_late(
    name: str, route: str, every: int
) -> None:
    """From every 25 s of the recording (every 200 s in the quick run): the only contacts
    while the robot moves are with pedestrians who enter the data within the robot's
    stopping time of the contact (a rule on the recording: no sensor sees them earlier)."""
    for offset in range(0, 326, every):
        run = simulate_checked(ethucy_scenario(name, route, float(offset)), name, "paper")
        assert run.outcome in ENDS, (offset, run)
        contacts = run.contacts_moving + run.contacts_stopped + run.contacts_at_start
        assert run.reported_collision == bool(contacts)
        assert set(run.contacts_moving) <= set(run.appeared_too_late), (offset, run)


@pytest.mark.parametrize(
    ("route", "every"),
    [
        pytest.param("across", 400, id="across-quick"),
        pytest.param("across", 25, id="across-full", marks=pytest.mark.long),
        pytest.param("along", 25, id="along-full", marks=pytest.mark.long),
    ],
)
@pytest.mark.parametrize("name", ETHUCY)
def test_no_social_force_walker_steps_into_a_robot_that_stands(
    name: str, route: str, every: int
) -> None:
    """The recorded pedestrians as social-force walkers (docs/method.md §4.6), from every
    25 s of the recording (from its start, across, in the quick run): a walker touches a
    robot that stands only where it entered the data too fast and too near to stop itself
    by its bound, and the robot touches one while moving only where it entered the data
    within the robot's stopping time; each walker stays within its limits
    (``simulate_checked``). With replay, walkers step into a standing robot in 37 of the
    112 runs."""
    for offset in range(0, 326, every):
        scenario = ethucy_scenario(name, route, float(offset))
        run = simulate_checked(scenario, name, "paper", "social_force")
        assert run.outcome in ENDS, (offset, run)
        assert set(run.contacts_stopped) <= set(run.stopped_appeared_too_late), (offset, run)
        assert set(run.contacts_moving) <= set(run.appeared_too_late), (offset, run)
