"""Safety among several movers at once (docs/method.md §4.3): passive and active.

Random trials of the open world kinds with 2 to 4 movers of mixed kinds each
(``bumpsurf_rs.study.encounters``), every contact found by shapely on the trajectory with
the movers' positions recomputed from the scenario. The robot is never moving when it
touches a mover; every contact is flagged ``unavoidable`` before it happens; a contact
from which a replay of simple motions (``bumpsurf_rs.study.escapes``) finds an escape,
knowing every mover the robot had sensed by then, does not happen; the goal is reached
in at least 95% of the runs.

The strict replay, from the first sensing of the mover that hit, also knows movers the
robot had not sensed yet: on these seeds it finds no escapable contact either (the
10,000-trial study, docs/testing.md, still finds 1).
"""

from __future__ import annotations

from collections import Counter

import bumpsurf_rs as bs
import pytest
from bumpsurf_rs.study.escapes import escape_existed, flagged_before
from encounters import WORLD_KINDS, add_movers, base_world, judge

#: worlds per kind and trials per world: 4 × 11 × 9 = 396 trials, less those of the worlds
#: with no feasible global path (a few of the cluttered and non-convex ones)
WORLDS_PER_KIND, TRIALS_PER_WORLD = 11, 9
#: the share of runs a collision may end, by kind: 2% in every open kind, the narrow
#: 15 × 5 worlds included (none of the 387 runs here ends in one)
COLLISION_SHARE = {kind: 0.02 for kind in WORLD_KINDS}


@pytest.mark.parametrize(
    ("worlds_per_kind", "trials_per_world", "least_runs"),
    [
        # the first world of each kind, its first 5 trials: every assertion, on 20 trials
        pytest.param(1, 5, 18, id="quick"),
        pytest.param(WORLDS_PER_KIND, TRIALS_PER_WORLD, 300, id="full", marks=pytest.mark.long),
    ],
)
def test_the_robot_never_moves_into_a_mover_and_escapes_where_it_can(
    worlds_per_kind: int, trials_per_world: int, least_runs: int
) -> None:
    tally: Counter[str] = Counter()
    moving, unflagged, escapable = [], [], []
    for k, kind in enumerate(WORLD_KINDS):
        for w in range(worlds_per_kind):
            world_seed = 100 * k + w
            base, plan = base_world(kind, world_seed)
            if not plan.feasible:
                tally["no global path"] += 1
                continue
            for trial in range(trials_per_world):
                seed = 1000 * world_seed + trial
                scenario, kinds = add_movers(base, plan, seed)
                assert len(kinds) >= 2, (kind, world_seed, seed, kinds)
                run = bs.simulate(scenario, plan=plan)
                judged = judge(scenario, run, kinds)
                tally["runs"] += 1
                tally[f"runs {kind}"] += 1
                tally["movers"] += len(kinds)
                tally["goal"] += run.reached_goal
                contacts = sorted(judged.contacts_moving + judged.contacts_standing)
                if judged.contacts_moving:
                    moving.append((kind, seed, kinds, judged.contacts_moving[:2]))
                if not contacts:
                    continue
                # the simulation saw what shapely saw, and stopped there
                assert run.collided and run.outcome == "collision", (kind, seed)
                tally[f"collisions {kind}"] += 1
                t, j = contacts[0]
                if not flagged_before(run, t):
                    unflagged.append((kind, seed, kinds, t))
                if escape_existed(scenario, plan, run, j, since="last_news"):
                    escapable.append((kind, seed, kinds, t))
                tally["escapable in hindsight"] += escape_existed(scenario, plan, run, j)
    assert tally["runs"] >= least_runs, tally
    assert tally["movers"] >= 2.5 * tally["runs"], tally
    assert moving == [], moving
    assert unflagged == [], unflagged
    assert escapable == [], escapable
    assert tally["escapable in hindsight"] == 0, tally
    for kind, share in COLLISION_SHARE.items():
        assert tally[f"collisions {kind}"] <= share * tally[f"runs {kind}"], (kind, tally)
    assert tally["goal"] >= 0.95 * tally["runs"], tally
