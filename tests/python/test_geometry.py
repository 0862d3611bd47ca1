"""Clearance of robot poses, checked against shapely on random convex and non-convex worlds."""

from __future__ import annotations

from collections.abc import Mapping

import bumpsurf_rs as bs
import numpy as np
from conftest import footprint_polygon, make_scenario, random_convex, random_star
from shapely.geometry import Polygon, box


def shapely_clearance(
    pose: np.ndarray, robot: Mapping[str, float], polygons: list[Polygon], world: Polygon
) -> float:
    fp = footprint_polygon(pose, robot)
    border = world.exterior.distance(fp) if world.contains(fp) else 0.0
    return min([border] + [fp.distance(p) for p in polygons])


def random_world(rng: np.random.Generator, n: int) -> list[list[list[float]]]:
    obstacles = []
    while len(obstacles) < n:
        c = rng.uniform(2.0, 8.0, size=2)
        make = random_convex if len(obstacles) % 2 == 0 else random_star
        obstacles.append(make(rng, c, float(rng.uniform(0.4, 1.2))))
    return obstacles


def test_clearance_agrees_with_shapely_on_random_worlds(rng: np.random.Generator) -> None:
    checked = 0
    for _ in range(8):
        obstacles = random_world(rng, 6)
        # obstacles may overlap each other: a union of simple polygons is still a world
        scenario = make_scenario(
            obstacles,
            start=(0.4, 0.3, 0.0),
            goal=(9.4, 9.7, 0.0),
            planner={"fill_narrow_passages": False},
        )
        world = bs.World(scenario)
        poses = np.c_[rng.uniform(-0.5, 10.5, size=(200, 2)), rng.uniform(-np.pi, np.pi, 200)]
        ours = world.clearance(poses, include_virtual=False)
        shapes = [Polygon(p) for p in obstacles]
        oracle = np.array(
            [shapely_clearance(p, scenario.robot, shapes, box(0, 0, 10, 10)) for p in poses]
        )
        np.testing.assert_allclose(ours, oracle, rtol=1e-9, atol=1e-12)
        checked += len(poses)
        assert (oracle == 0).sum() > 10 and (oracle > 0).sum() > 50
    assert checked >= 1000


def test_virtual_obstacles_count_in_clearance(rng: np.random.Generator) -> None:
    blocks = [
        [[4.5, 0.8], [5.5, 0.8], [5.5, 2.8], [4.5, 2.8]],
        [[4.5, 3.2], [5.5, 3.2], [5.5, 4.6], [4.5, 4.6]],
    ]
    scenario = make_scenario(blocks, world=(0, 0, 10, 6), start=(0.8, 3, 0), goal=(9.2, 3, 0))
    world = bs.World(scenario)
    shapes = [Polygon(p) for p in world.obstacles + world.virtual_obstacles]
    poses = np.c_[rng.uniform(3.0, 7.0, size=(300, 2)), rng.uniform(-np.pi, np.pi, 300)]
    ours = world.clearance(poses)
    oracle = np.array(
        [shapely_clearance(p, scenario.robot, shapes, box(0, 0, 10, 6)) for p in poses]
    )
    np.testing.assert_allclose(ours, oracle, rtol=1e-9, atol=1e-12)
    # the pose in the middle of the gap is blocked only through the virtual obstacle
    mid = np.array([[4.8, 3.0, 0.0]])
    assert world.clearance(mid)[0] == 0.0
    assert world.clearance(mid, include_virtual=False)[0] > 0.0


def test_footprints_match_the_documented_rectangle(rng: np.random.Generator) -> None:
    scenario = make_scenario([])
    world = bs.World(scenario)
    poses = np.c_[rng.uniform(0, 10, size=(50, 2)), rng.uniform(-np.pi, np.pi, 50)]
    corners = world.footprints(poses)
    assert corners.shape == (50, 4, 2)
    for pose, c in zip(poses, corners, strict=True):
        expected = np.array(footprint_polygon(pose, scenario.robot).exterior.coords)[:-1]
        np.testing.assert_allclose(c, expected, atol=1e-12)


def test_clearance_rejects_bad_shapes() -> None:
    world = bs.World(make_scenario([]))
    try:
        world.clearance(np.zeros((4, 2)))
    except bs.ArgumentError as e:
        assert "poses" in str(e) and "(4, 2)" in str(e)
    else:
        raise AssertionError("expected ArgumentError")
