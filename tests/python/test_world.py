"""The world as the planner sees it: narrow passages and the Bump-Surface, checked by shapely."""

from __future__ import annotations

import bumpsurf_rs as bs
import numpy as np
import pytest
from conftest import SCENARIOS, make_scenario, random_convex
from shapely.geometry import LineString, Point, Polygon, box
from shapely.ops import nearest_points, unary_union

W = 0.25  # the test robot's width


def test_narrow_gap_scenario_is_closed() -> None:
    world = bs.World(bs.Scenario.load(SCENARIOS / "narrow_gap.json"))
    assert len(world.virtual_obstacles) == 1
    v = Polygon(world.virtual_obstacles[0])
    # the 0.4-wide gap between the blocks, x in [4.5, 5.5], y in [2.8, 3.2], is covered
    assert v.buffer(1e-9).contains(box(4.5, 2.8, 5.5, 3.2))
    first, second, gap = world.virtual_obstacle_sources[0]
    assert {first, second} == {"obstacle 0", "obstacle 1"}
    assert gap == pytest.approx(0.4, abs=1e-12)


def test_filling_can_be_switched_off() -> None:
    s = bs.Scenario.load(SCENARIOS / "narrow_gap.json").replace(
        {"planner": {"fill_narrow_passages": False}}
    )
    assert bs.World(s).virtual_obstacles == []


def test_a_gap_of_two_widths_is_left_open() -> None:
    gap = 2 * W + 0.01
    blocks = [[[4, 1], [5, 1], [5, 3], [4, 3]], [[4, 3 + gap], [5, 3 + gap], [5, 5], [4, 5]]]
    assert bs.World(make_scenario(blocks)).virtual_obstacles == []
    closer = [
        [[4, 1], [5, 1], [5, 3], [4, 3]],
        [[4, 3 + gap - 0.02], [5, 3 + gap - 0.02], [5, 5], [4, 5]],
    ]
    assert len(bs.World(make_scenario(closer)).virtual_obstacles) == 1


def border_strip(side: str, world: Polygon, width: float) -> Polygon:
    x0, y0, x1, y1 = world.bounds
    return {
        "bottom": box(x0, y0, x1, y0 + width),
        "top": box(x0, y1 - width, x1, y1),
        "left": box(x0, y0, x0 + width, y1),
        "right": box(x1 - width, y0, x1, y1),
    }[side]


def within_two_widths(v: Polygon, name: str, obstacles: list[Polygon], world: Polygon) -> bool:
    """Whether all of `v` lies within 2w of the named parent. The obstacles here are convex,
    so the distance to one is convex and its maximum over `v` sits at a vertex."""
    kind, which = name.split(" ")
    if kind == "obstacle":
        parent = obstacles[int(which)]
        return all(parent.distance(Point(c)) <= 2 * W + 1e-9 for c in v.exterior.coords)
    return bool(border_strip(which, world, 2 * W + 1e-9).contains(v))


def test_random_worlds_every_narrow_gap_closed_and_nothing_else(rng: np.random.Generator) -> None:
    closed = 0
    for _ in range(25):
        polys = []
        while len(polys) < 7:
            p = Polygon(
                random_convex(rng, rng.uniform(1.2, 8.8, size=2), float(rng.uniform(0.3, 0.9)))
            )
            if (
                all(p.distance(q) > 0.02 for q in polys)
                and p.distance(box(0, 0, 1.2, 1.2)) > 0.1
                and p.distance(box(8.8, 8.8, 10, 10)) > 0.1
            ):
                polys.append(p)
        obstacles = [[list(c) for c in p.exterior.coords[:-1]] for p in polys]
        world_box = box(0, 0, 10, 10)
        world = bs.World(make_scenario(obstacles, start=(0.5, 0.5, 0.0), goal=(9.3, 9.5, 0.0)))
        virtual = [Polygon(v) for v in world.virtual_obstacles]
        blocked = unary_union(polys + virtual).buffer(1e-7)
        # every gap narrower than 2w, between obstacles or to the border, is closed
        pairs: list[tuple[Polygon, Polygon]] = [
            (a, b) for i, a in enumerate(polys) for b in polys[i + 1 :]
        ]
        pairs += [(a, world_box.exterior) for a in polys]
        for a, b in pairs:
            d = a.distance(b)
            if 0 < d < 2 * W:
                pa, pb = nearest_points(a, b)
                assert blocked.contains(LineString([pa, pb])), (d, pa, pb)
                closed += 1
        # every virtual obstacle lies within 2w of both things it stands between
        for v, (first, second, gap) in zip(virtual, world.virtual_obstacle_sources, strict=True):
            assert 0 < gap < 2 * W
            for name in (first, second):
                assert within_two_widths(v, name, polys, world_box), (name, v)
    assert closed >= 20


def boxes_around(points: np.ndarray, half: float) -> list[Polygon]:
    return [box(x - half, y - half, x + half, y + half) for x, y in points]


def test_bump_surface_is_flat_in_free_space_and_raised_inside(rng: np.random.Generator) -> None:
    scenario = bs.Scenario.load(SCENARIOS / "paper_like.json")
    world = bs.World(scenario)
    bump = world.bump_surface()
    assert bump.ng == scenario.planner["grid"]
    grid = bump.grid()
    assert grid.shape == (bump.ng, bump.ng, 3)
    blocked = unary_union([Polygon(p) for p in world.obstacles + world.virtual_obstacles])
    world_box = box(*world.bounds)
    xy = rng.uniform(0, 10, size=(3000, 2))
    z = bump.height(xy)
    half = 1.5 * bump.cell
    free = inside = 0
    for (x, y), zi, cell in zip(xy, z, boxes_around(xy, half), strict=True):
        if world_box.contains(cell) and not cell.intersects(blocked):
            assert zi == 0.0, (x, y, zi)
            free += 1
        elif blocked.contains(cell):
            assert zi > 0.0, (x, y, zi)
            inside += 1
    assert free > 1000 and inside > 100
    # the net's z: 0 at free grid points, positive inside obstacles
    for gx, gy, gz in grid.reshape(-1, 3)[::7]:
        p = Point(gx, gy)
        if blocked.buffer(1e-9).contains(p):
            assert gz > 0
        elif world_box.contains(p) and blocked.distance(p) > 1e-9:
            assert gz == 0


def test_bump_surface_reproduces_xy_exactly(rng: np.random.Generator) -> None:
    for world_rect in [(0.0, 0.0, 10.0, 10.0), (-3.0, 2.0, 13.0, 8.0)]:
        x0, y0, x1, y1 = world_rect
        scenario = make_scenario(
            [], world=world_rect, start=(x0 + 1, y0 + 1, 0), goal=(x1 - 1, y1 - 1, 0)
        )
        bump = bs.World(scenario).bump_surface()
        xy = np.c_[rng.uniform(x0, x1, 500), rng.uniform(y0, y1, 500)]
        s = bump.evaluate(xy)
        np.testing.assert_allclose(s[:, :2], xy, rtol=0, atol=1e-12 * max(x1 - x0, y1 - y0))


def test_non_square_world_raises_the_surface_outside_it() -> None:
    scenario = make_scenario([], world=(0, 0, 10, 4), start=(1, 1, 0), goal=(9, 3, 0))
    bump = bs.World(scenario).bump_surface()
    assert bump.height(np.array([[5.0, 2.0]]))[0] == 0.0
    assert bump.height(np.array([[5.0, 8.0]]))[0] > 0.0
