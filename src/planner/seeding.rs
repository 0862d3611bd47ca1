//! A clever start for the genetic algorithm (`planner.init = "seeded"`): a coarse route
//! found by A* over the free nodes of the Bump-Surface's grid, turned into a control
//! polygon. The paper starts from random chromosomes (`init = "random"`); seeding only
//! changes where the search begins, never what counts as feasible.

use std::cmp::Reverse;
use std::collections::BinaryHeap;

use parry2d_f64::na::Point2;

use crate::world::World;

/// Free-space margin a grid node needs to be on the route: the robot's circumradius plus
/// twice the safety distance (world units), so the robot can turn anywhere on the route
/// and the smoother spline, which cuts the route's corners, still has room.
fn node_margin(world: &World, d_safe: f64) -> f64 {
    world.footprint().circumradius() + 2.0 * d_safe
}

/// A route of world points from `start` to `goal` through grid nodes that keep
/// [`node_margin`] from every obstacle and the border, or `None` when the grid has none.
pub fn coarse_route(
    world: &World,
    start: Point2<f64>,
    goal: Point2<f64>,
    d_safe: f64,
) -> Option<Vec<Point2<f64>>> {
    distinct_routes(world, start, goal, d_safe, 1)
        .into_iter()
        .next()
}

/// How much more a step costs near an earlier route, when looking for another one.
const DETOUR_PENALTY: f64 = 4.0;

/// Up to `count` coarse routes (see [`coarse_route`]) that go different ways round the
/// obstacles: the first is the shortest; each next one is the shortest when every grid
/// node near an earlier route (within two node margins, the ends excepted) costs
/// [`DETOUR_PENALTY`] times more, and is kept only when it strays from every earlier route
/// by more than that distance somewhere: it goes the other way round an obstacle, through
/// another gap, or wider round the same side. Different routes seed different homotopy
/// classes, so one short class that the curvature bound cannot follow does not take the
/// whole population.
pub fn distinct_routes(
    world: &World,
    start: Point2<f64>,
    goal: Point2<f64>,
    d_safe: f64,
    count: usize,
) -> Vec<Vec<Point2<f64>>> {
    let Some(grid) = FreeGrid::new(world, start, goal, d_safe) else {
        return Vec::new();
    };
    let near = 2.0 * grid.margin;
    let mut weight = vec![1.0; grid.nodes.len()];
    let mut routes: Vec<Vec<Point2<f64>>> = Vec::new();
    // A few more searches than routes wanted: a penalised search may find a known way.
    for _ in 0..2 * count {
        if routes.len() == count {
            break;
        }
        let Some(route) = grid.search(&weight) else {
            break;
        };
        let strays =
            |other: &Vec<Point2<f64>>| route.iter().any(|p| distance_to_polyline(p, other) > near);
        if routes.iter().all(strays) {
            {
                let close = near_polyline(&route, near);
                for (i, node) in grid.nodes.iter().enumerate() {
                    let by_ends = (node - start).norm() < near || (node - goal).norm() < near;
                    if !by_ends && close(node) {
                        weight[i] = DETOUR_PENALTY;
                    }
                }
            }
            routes.push(route);
        } else {
            // Known already: push the search further off it.
            for w in weight.iter_mut().filter(|w| **w > 1.0) {
                *w *= DETOUR_PENALTY;
            }
        }
    }
    routes
}

/// Distance from a point to a polyline.
fn distance_to_polyline(p: &Point2<f64>, line: &[Point2<f64>]) -> f64 {
    line.windows(2)
        .map(|w| distance_to_segment(p, w[0], w[1]))
        .fold(f64::INFINITY, f64::min)
}

/// Distance from a point to the segment `ab`.
fn distance_to_segment(p: &Point2<f64>, a: Point2<f64>, b: Point2<f64>) -> f64 {
    let d = b - a;
    let t = ((p - a).dot(&d) / d.norm_squared().max(f64::MIN_POSITIVE)).clamp(0.0, 1.0);
    (a + d * t - p).norm()
}

/// Whether a point lies closer than `near` to the polyline `line`: as
/// `distance_to_polyline(p, line) < near`, measuring only the segments whose boxes,
/// grown by `near` (and a rounding's worth), hold the point.
fn near_polyline(line: &[Point2<f64>], near: f64) -> impl Fn(&Point2<f64>) -> bool + '_ {
    let grown = near * (1.0 + 1e-9) + 1e-12;
    let boxes: Vec<[f64; 4]> = (line.windows(2))
        .map(|w| {
            let (a, b) = (w[0], w[1]);
            [
                a.x.min(b.x) - grown,
                a.x.max(b.x) + grown,
                a.y.min(b.y) - grown,
                a.y.max(b.y) + grown,
            ]
        })
        .collect();
    move |p: &Point2<f64>| {
        (line.windows(2).zip(&boxes)).any(|(w, [x0, x1, y0, y1])| {
            p.x >= *x0
                && p.x <= *x1
                && p.y >= *y0
                && p.y <= *y1
                && distance_to_segment(p, w[0], w[1]) < near
        })
    }
}

/// The Bump-Surface grid's nodes with room for the robot, and the ends of the query.
struct FreeGrid {
    ng: usize,
    nodes: Vec<Point2<f64>>,
    free: Vec<bool>,
    margin: f64,
    start: Point2<f64>,
    goal: Point2<f64>,
    from: usize,
    to: usize,
}

impl FreeGrid {
    fn new(world: &World, start: Point2<f64>, goal: Point2<f64>, d_safe: f64) -> Option<Self> {
        let bump = world.bump_surface();
        let ng = bump.ng();
        let n = world.normalization();
        let bounds = world.bounds();
        let margin = node_margin(world, d_safe);
        let nodes: Vec<Point2<f64>> = bump
            .net()
            .iter()
            .map(|p| n.to_world(&Point2::new(p.x, p.y)))
            .collect();
        let free: Vec<bool> = nodes
            .iter()
            .map(|p| bounds.inner_distance(p) >= margin && world.keeps_from_obstacles(p, margin))
            .collect();
        let nearest_free = |target: Point2<f64>| {
            (0..nodes.len()).filter(|&i| free[i]).min_by(|&a, &b| {
                (nodes[a] - target)
                    .norm()
                    .total_cmp(&(nodes[b] - target).norm())
            })
        };
        let (from, to) = (nearest_free(start)?, nearest_free(goal)?);
        Some(FreeGrid {
            ng,
            nodes,
            free,
            margin,
            start,
            goal,
            from,
            to,
        })
    }

    /// The cheapest route when a step into node `j` costs its length times `weight[j]`.
    fn search(&self, weight: &[f64]) -> Option<Vec<Point2<f64>>> {
        let FreeGrid {
            ng,
            ref nodes,
            ref free,
            start,
            goal,
            from,
            to,
            ..
        } = *self;
        // A* on the 8-connected grid, costs in world units; f64 costs ordered by their bits
        // (valid for non-negative floats) keep the heap deterministic.
        let h = |i: usize| (nodes[i] - nodes[to]).norm();
        let mut g = vec![f64::INFINITY; nodes.len()];
        let mut parent = vec![usize::MAX; nodes.len()];
        let mut open = BinaryHeap::new();
        g[from] = 0.0;
        open.push(Reverse((h(from).to_bits(), from)));
        while let Some(Reverse((_, i))) = open.pop() {
            if i == to {
                break;
            }
            let (r, c) = ((i / ng) as isize, (i % ng) as isize);
            for (dr, dc) in [
                (-1, -1),
                (-1, 0),
                (-1, 1),
                (0, -1),
                (0, 1),
                (1, -1),
                (1, 0),
                (1, 1),
            ] {
                let (nr, nc) = (r + dr, c + dc);
                if nr < 0 || nc < 0 || nr >= ng as isize || nc >= ng as isize {
                    continue;
                }
                let j = nr as usize * ng + nc as usize;
                if !free[j] {
                    continue;
                }
                let cost = g[i] + weight[j] * (nodes[j] - nodes[i]).norm();
                if cost < g[j] {
                    g[j] = cost;
                    parent[j] = i;
                    open.push(Reverse(((cost + h(j)).to_bits(), j)));
                }
            }
        }
        if !g[to].is_finite() {
            return None;
        }
        let mut route = vec![goal, nodes[to]];
        let mut i = to;
        while i != from {
            i = parent[i];
            route.push(nodes[i]);
        }
        route.push(start);
        route.reverse();
        Some(route)
    }
}

/// `count` points spread at equal arc length along the inside of a polyline (its ends
/// excluded).
pub fn spread_along(route: &[Point2<f64>], count: usize) -> Vec<Point2<f64>> {
    let lengths: Vec<f64> = route.windows(2).map(|w| (w[1] - w[0]).norm()).collect();
    let total: f64 = lengths.iter().sum();
    (1..=count)
        .map(|k| {
            let mut target = total * k as f64 / (count + 1) as f64;
            for (w, &len) in route.windows(2).zip(&lengths) {
                if target <= len && len > 0.0 {
                    return w[0] + (w[1] - w[0]) * (target / len);
                }
                target -= len;
            }
            *route.last().expect("a route has two points at least")
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scenario::Scenario;

    /// One block in the middle of a 10 × 10 world, start and goal on either side of it.
    fn block_world() -> World {
        let scenario = Scenario::from_json(
            r#"{
                "world": {"xmin": 0, "ymin": 0, "xmax": 10, "ymax": 10},
                "robot": {"length": 0.5, "width": 0.25, "wheelbase": 0.35,
                          "rear_overhang": 0.075, "max_steer": 0.5},
                "start": {"x": 1, "y": 5, "theta": 0},
                "goal": {"x": 9, "y": 5, "theta": 0},
                "static_obstacles": [{"polygon": [[4, 3], [6, 3], [6, 7], [4, 7]]}]
            }"#,
        )
        .unwrap();
        World::new(&scenario).unwrap()
    }

    #[test]
    fn distinct_routes_go_round_either_side_of_a_block() {
        let world = block_world();
        let (start, goal) = (Point2::new(1.0, 5.0), Point2::new(9.0, 5.0));
        let routes = distinct_routes(&world, start, goal, 0.05, 3);
        assert!((2..=3).contains(&routes.len()), "{} routes", routes.len());
        // Where each route crosses x = 5, the block's middle.
        let side = |route: &Vec<Point2<f64>>| {
            let at = route
                .iter()
                .min_by(|a, b| (a.x - 5.0).abs().total_cmp(&(b.x - 5.0).abs()))
                .unwrap();
            at.y > 5.0
        };
        // Both ways round are among them (a third may go wider round one side).
        let above = routes.iter().filter(|r| side(r)).count();
        assert!(
            above >= 1 && above < routes.len(),
            "{above} of {} above",
            routes.len()
        );
        for route in &routes {
            assert_eq!((route[0], *route.last().unwrap()), (start, goal));
            assert!(route
                .iter()
                .all(|p| !(4.0..=6.0).contains(&p.x) || !(3.0..=7.0).contains(&p.y)));
        }
        // The first is the shortest, the one coarse_route gives.
        assert_eq!(
            coarse_route(&world, start, goal, 0.05).as_ref(),
            Some(&routes[0])
        );
    }
}
