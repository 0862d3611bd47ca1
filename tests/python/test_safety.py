"""Passive motion safety among several movers at once (docs/method.md §4.3).

Random trials of the open world kinds with 2 to 4 movers of mixed kinds each
(``encounters.py``), every contact found by shapely on the trajectory with the movers'
positions recomputed from the scenario: the robot may be hit while it stands, but it is
never moving when it touches a mover, whatever the mix.
"""

from __future__ import annotations

from collections import Counter

import bumpsurf_rs as bs
from encounters import WORLD_KINDS, add_movers, base_world, judge

#: worlds per kind and trials per world: 4 × 11 × 9 = 396 trials, less those of the worlds
#: with no feasible global path (a few of the cluttered and non-convex ones)
WORLDS_PER_KIND, TRIALS_PER_WORLD = 11, 9


def test_the_robot_is_never_moving_when_it_touches_a_mover() -> None:
    tally: Counter[str] = Counter()
    moving: list[tuple[str, int, int, list[str], list[tuple[float, int]]]] = []
    for k, kind in enumerate(WORLD_KINDS):
        for w in range(WORLDS_PER_KIND):
            world_seed = 100 * k + w
            base, plan = base_world(kind, world_seed)
            if not plan.feasible:
                tally["no global path"] += 1
                continue
            for trial in range(TRIALS_PER_WORLD):
                seed = 1000 * world_seed + trial
                scenario, kinds = add_movers(base, plan, seed)
                assert len(kinds) >= 2, (kind, world_seed, seed, kinds)
                run = bs.simulate(scenario, plan=plan)
                judged = judge(scenario, run, kinds)
                tally["runs"] += 1
                tally["movers"] += len(kinds)
                if judged.contacts_moving:
                    moving.append((kind, world_seed, seed, kinds, judged.contacts_moving[:2]))
                if judged.contacts_standing or judged.contacts_moving:
                    # the simulation saw what shapely saw, and stopped there
                    assert run.collided and run.outcome == "collision", (kind, seed)
    assert tally["runs"] >= 300, tally
    assert tally["movers"] >= 2.5 * tally["runs"], tally
    assert moving == [], moving
