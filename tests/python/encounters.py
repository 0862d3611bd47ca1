"""Random encounters with several movers at once, and their independent judging.

A trial is a random world of one of the open kinds (every kind but the corridors), its
planned path, and 2 to 4 movers of mixed kinds placed on that path by
``bumpsurf_rs.place_mover``: crossing at any angle and arrival offset, head-on from any
stretch (bends included), overtaking, from behind at any point of the drive (up to twice
the robot's speed), slow ahead in the lane, stationary on the path from a moment ``t0 >
0``. The generator's rule keeps each encounter fair: every mover is sensed at least 2 s
before it could touch the robot at cruise speed. Placements are never filtered by
simulating them; one that the generator refuses (a head-on with no stretch long enough)
is drawn again as another kind.

Contacts are found by shapely on the run's trajectory, with the movers' positions
recomputed from the scenario, and split into contacts while the robot moves and while it
stands.
"""

from __future__ import annotations

import random
from dataclasses import dataclass, field

import bumpsurf_rs as bs
from test_sim import shapely_collisions

WORLD_KINDS = ("sparse", "cluttered", "nonconvex", "nonsquare")
MOVER_KINDS = ("crossing", "head_on", "overtaking", "from_behind", "slow_ahead", "stationary")
#: speeds below this count as standing (the simulation's braking ends at exactly 0)
STANDING = 1e-9


def base_world(kind: str, seed: int) -> tuple[bs.Scenario, bs.PlanResult]:
    """A random world of `kind` with the study's robot and planner settings, and its plan."""
    base = bs.random_scenario(kind, seed).replace(
        {"planner": {"population": 80, "generations": 60}, "robot": {"sensor_range": 7.0}}
    )
    return base, bs.plan(base)


def add_movers(base: bs.Scenario, plan: bs.PlanResult, seed: int) -> tuple[bs.Scenario, list[str]]:
    """`base` with 2 to 4 movers of kinds drawn from `seed`, and the kinds placed."""
    rng = random.Random(seed)
    scenario, placed = base, []
    for k in range(rng.randint(2, 4)):
        for attempt in range(len(MOVER_KINDS)):
            kind = rng.choice(MOVER_KINDS)
            try:
                scenario = bs.place_mover(
                    scenario,
                    plan,
                    kind,  # type: ignore[arg-type]
                    seed=1000 * seed + 10 * k + attempt,
                    min_room=0.0,
                    max_turn=1.0,
                )
            except bs.ArgumentError:
                continue
            placed.append(kind)
            break
    return scenario, placed


@dataclass
class Judged:
    """One run, judged independently."""

    kinds: list[str]
    outcome: str
    contacts_moving: list[tuple[float, int]] = field(default_factory=list)
    contacts_standing: list[tuple[float, int]] = field(default_factory=list)
    unavoidable: str | None = None
    reached_goal: bool = False


def judge(scenario: bs.Scenario, run: bs.SimResult, kinds: list[str]) -> Judged:
    """The run's contacts by shapely, each told apart by the robot's speed then."""
    speed = dict(zip(run.trajectory["t"].tolist(), run.trajectory["v"].tolist(), strict=True))
    judged = Judged(kinds, run.outcome, unavoidable=run.to_dict()["unavoidable"])
    judged.reached_goal = run.reached_goal
    for t, obstacle in shapely_collisions(scenario, run):
        moving = speed[t] > STANDING
        (judged.contacts_moving if moving else judged.contacts_standing).append((t, obstacle))
    return judged
