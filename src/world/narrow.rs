//! Narrow passages (docs/method.md §2A): every gap narrower than twice the robot's
//! width, between two obstacles or between an obstacle and the world's border, is closed
//! by a virtual obstacle so the planner never threads a passage the robot cannot use
//! safely.
//!
//! The paper leaves the virtual obstacle's shape open. Here it is, for every pair of convex
//! pieces `a`, `b` (of two different obstacles, or of an obstacle and one side of the
//! border) whose distance `md` satisfies `0 < md < 2w`, the convex hull of the parts of
//! their boundaries that lie within `2w` of the other. Because `a` and `b` are convex,
//! every point of that hull is within `2w` of both: a virtual obstacle stays inside the
//! narrow gap it closes and never reaches into a passage whose sides are `2w` or more
//! apart. Gaps inside one non-convex obstacle (a slot in a U) are not filled: no passage
//! leads through an obstacle. Obstacles that touch or overlap (`md = 0`) leave no gap.

use parry2d_f64::bounding_volume::{Aabb, BoundingVolume};
use parry2d_f64::na::{Isometry2, Point2};
use parry2d_f64::query::{self, PointQuery};
use parry2d_f64::shape::ConvexPolygon;
use parry2d_f64::transformation::convex_hull;

use crate::geometry::polygon::signed_area;
use crate::geometry::{Bounds, ObstacleSet};

/// What a virtual obstacle stands between.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Side {
    /// A static obstacle, by its index in the scenario.
    Obstacle(usize),
    /// One side of the world's border.
    Border(BorderSide),
    /// An obstacle added for one query (a collision area made a virtual obstacle).
    Extra,
}

/// The four sides of the world's rectangle.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BorderSide {
    /// `y = ymin`.
    Bottom,
    /// `x = xmax`.
    Right,
    /// `y = ymax`.
    Top,
    /// `x = xmin`.
    Left,
}

/// A polygon that closes one narrow gap.
#[derive(Debug, Clone, PartialEq)]
pub struct VirtualObstacle {
    /// Counter-clockwise convex polygon, world units.
    pub polygon: Vec<Point2<f64>>,
    /// The two things the gap lies between.
    pub between: (Side, Side),
    /// The gap's width `md` (world units), below the threshold.
    pub gap: f64,
}

/// The virtual obstacles that close every gap narrower than `min_gap`.
pub fn fill_narrow_passages(
    obstacles: &ObstacleSet,
    bounds: &Bounds,
    min_gap: f64,
) -> Vec<VirtualObstacle> {
    let pieces: Vec<(usize, &ConvexPolygon)> = obstacles.pieces().collect();
    let near = pieces_near_each_other(obstacles, &pieces, min_gap);
    let mut virtuals = Vec::new();
    for (i, &(owner_a, a)) in pieces.iter().enumerate() {
        for &j in &near[i] {
            let (owner_b, b) = pieces[j];
            let gap = query::distance(&Isometry2::identity(), a, &Isometry2::identity(), b)
                .unwrap_or(f64::INFINITY);
            if gap > 0.0 && gap < min_gap {
                let mut points = boundary_within(a.points(), |p| point_distance(b, p), min_gap);
                points.extend(boundary_within(
                    b.points(),
                    |p| point_distance(a, p),
                    min_gap,
                ));
                let between = (Side::Obstacle(owner_a), Side::Obstacle(owner_b));
                virtuals.extend(hull_obstacle(&points, between, gap));
            }
        }
        for side in [
            BorderSide::Bottom,
            BorderSide::Right,
            BorderSide::Top,
            BorderSide::Left,
        ] {
            let beyond = |p: &Point2<f64>| distance_beyond(bounds, side, p);
            let gap = a.points().iter().map(beyond).fold(f64::INFINITY, f64::min);
            if gap > 0.0 && gap < min_gap {
                let mut points = boundary_within(a.points(), beyond, min_gap);
                let border = border_segment(bounds, side);
                points.extend(segment_within(border, |p| point_distance(a, p), min_gap));
                let between = (Side::Obstacle(owner_a), Side::Border(side));
                virtuals.extend(hull_obstacle(&points, between, gap));
            }
        }
    }
    virtuals
}

/// For every piece `i`, the pieces `j > i` of other obstacles whose boxes come within
/// `min_gap` of its own, in increasing order: only they can leave a narrow gap with it.
///
/// First the pairs of obstacles whose boxes, grown by half of `min_gap`, meet (a sweep
/// along x); then, for each pair, the pieces of either whose grown boxes meet the overlap
/// of those grown boxes (through the BVH: a narrow pair's grown boxes meet there), paired
/// by a sweep
/// that never pairs two pieces of one obstacle. Pieces far from any other obstacle cost
/// nothing, however many there are.
fn pieces_near_each_other(
    obstacles: &ObstacleSet,
    pieces: &[(usize, &ConvexPolygon)],
    min_gap: f64,
) -> Vec<Vec<usize>> {
    let grown = |aabb: &Aabb| aabb.loosened(0.5 * min_gap);
    let obstacle_boxes: Vec<Aabb> = (0..obstacles.len())
        .map(|k| grown(obstacles.aabb(k)))
        .collect();
    let piece_boxes: Vec<Aabb> = pieces.iter().map(|(_, p)| grown(&p.local_aabb())).collect();
    let mut near: Vec<Vec<usize>> = vec![Vec::new(); pieces.len()];
    for (first, second) in overlapping_pairs(&obstacle_boxes) {
        let Some(overlap) = obstacle_boxes[first].intersection(&obstacle_boxes[second]) else {
            continue;
        };
        let (mut of_first, mut of_second) = (Vec::new(), Vec::new());
        // A narrow pair's grown boxes meet inside `overlap`: the pieces' own boxes come
        // within half of min_gap of it.
        for k in obstacles.pieces_meeting(&grown(&overlap)) {
            match pieces[k].0 {
                o if o == first => of_first.push(k),
                o if o == second => of_second.push(k),
                _ => {}
            }
        }
        let boxes = |list: &[usize]| list.iter().map(|&k| piece_boxes[k]).collect::<Vec<_>>();
        for (x, y) in overlapping_across(&boxes(&of_first), &boxes(&of_second)) {
            let (i, j) = (of_first[x], of_second[y]);
            near[i.min(j)].push(i.max(j));
        }
    }
    for list in &mut near {
        list.sort_unstable();
        list.dedup();
    }
    near
}

/// The pairs `(x, y)`, `x < y`, of boxes that meet, by a sweep along x: the cost is the
/// sorting plus the pairs whose x-ranges overlap.
fn overlapping_pairs(boxes: &[Aabb]) -> Vec<(usize, usize)> {
    let mut order: Vec<usize> = (0..boxes.len()).collect();
    order.sort_unstable_by(|&x, &y| boxes[x].mins.x.total_cmp(&boxes[y].mins.x));
    let mut pairs = Vec::new();
    let mut active: Vec<usize> = Vec::new();
    for &x in &order {
        active.retain(|&y| boxes[y].maxs.x >= boxes[x].mins.x);
        pairs.extend(
            active
                .iter()
                .filter(|&&y| boxes[x].intersects(&boxes[y]))
                .map(|&y| (x.min(y), x.max(y))),
        );
        active.push(x);
    }
    pairs
}

/// The pairs `(x, y)` of a box of `a` and a box of `b` that meet, by one sweep along x
/// that keeps the two sides apart, so boxes of one side that overlap each other (the
/// pieces of one obstacle) cost nothing.
fn overlapping_across(a: &[Aabb], b: &[Aabb]) -> Vec<(usize, usize)> {
    let mut events: Vec<(bool, usize)> = (0..a.len())
        .map(|x| (false, x))
        .chain((0..b.len()).map(|y| (true, y)))
        .collect();
    let aabb = |&(in_b, k): &(bool, usize)| if in_b { &b[k] } else { &a[k] };
    events.sort_unstable_by(|p, q| aabb(p).mins.x.total_cmp(&aabb(q).mins.x));
    let mut pairs = Vec::new();
    let (mut active_a, mut active_b): (Vec<usize>, Vec<usize>) = (Vec::new(), Vec::new());
    for event in &events {
        let (in_b, k) = *event;
        let this = aabb(event);
        let (others, other_boxes) = if in_b {
            (&mut active_a, a)
        } else {
            (&mut active_b, b)
        };
        others.retain(|&o| other_boxes[o].maxs.x >= this.mins.x);
        for &o in others.iter() {
            if this.intersects(&other_boxes[o]) {
                pairs.push(if in_b { (o, k) } else { (k, o) });
            }
        }
        if in_b {
            active_b.push(k);
        } else {
            active_a.push(k);
        }
    }
    pairs
}

fn point_distance(piece: &ConvexPolygon, p: &Point2<f64>) -> f64 {
    piece.distance_to_point(&Isometry2::identity(), p, true)
}

/// Signed distance from `p` to the half-plane beyond one side of the border (positive
/// inside the world).
fn distance_beyond(bounds: &Bounds, side: BorderSide, p: &Point2<f64>) -> f64 {
    match side {
        BorderSide::Bottom => p.y - bounds.ymin,
        BorderSide::Right => bounds.xmax - p.x,
        BorderSide::Top => bounds.ymax - p.y,
        BorderSide::Left => p.x - bounds.xmin,
    }
}

fn border_segment(bounds: &Bounds, side: BorderSide) -> (Point2<f64>, Point2<f64>) {
    let (x0, y0, x1, y1) = (bounds.xmin, bounds.ymin, bounds.xmax, bounds.ymax);
    match side {
        BorderSide::Bottom => (Point2::new(x0, y0), Point2::new(x1, y0)),
        BorderSide::Right => (Point2::new(x1, y0), Point2::new(x1, y1)),
        BorderSide::Top => (Point2::new(x1, y1), Point2::new(x0, y1)),
        BorderSide::Left => (Point2::new(x0, y1), Point2::new(x0, y0)),
    }
}

/// The end points of the parts of a closed polygon's edges within `r` of a convex set
/// whose distance function is `dist`.
fn boundary_within(
    polygon: &[Point2<f64>],
    dist: impl Fn(&Point2<f64>) -> f64,
    r: f64,
) -> Vec<Point2<f64>> {
    let n = polygon.len();
    (0..n)
        .flat_map(|i| segment_within((polygon[i], polygon[(i + 1) % n]), &dist, r))
        .collect()
}

/// The end points of the part of segment `(p, q)` within `r` of a convex set.
///
/// The distance to a convex set is convex along a segment, so the part is one interval:
/// a golden-section search finds the nearest point, and two bisections the ends.
fn segment_within(
    (p, q): (Point2<f64>, Point2<f64>),
    dist: impl Fn(&Point2<f64>) -> f64,
    r: f64,
) -> Vec<Point2<f64>> {
    let at = |t: f64| p + (q - p) * t;
    let g = |t: f64| dist(&at(t));
    let t_near = golden_section_min(&g);
    if g(t_near) >= r {
        return Vec::new();
    }
    let t_lo = if g(0.0) < r {
        0.0
    } else {
        bisect(&g, r, 0.0, t_near)
    };
    let t_hi = if g(1.0) < r {
        1.0
    } else {
        bisect(&g, r, 1.0, t_near)
    };
    vec![at(t_lo), at(t_hi)]
}

/// The minimiser of a convex function on `[0, 1]`.
fn golden_section_min(g: &impl Fn(f64) -> f64) -> f64 {
    const INV_PHI: f64 = 0.618_033_988_749_894_8;
    let (mut lo, mut hi) = (0.0_f64, 1.0_f64);
    for _ in 0..80 {
        let m1 = hi - INV_PHI * (hi - lo);
        let m2 = lo + INV_PHI * (hi - lo);
        if g(m1) <= g(m2) {
            hi = m2;
        } else {
            lo = m1;
        }
    }
    0.5 * (lo + hi)
}

/// The point between `outside` (where `g ≥ r`) and `inside` (where `g < r`) where `g`
/// crosses `r`, rounded towards `inside`.
fn bisect(g: &impl Fn(f64) -> f64, r: f64, mut outside: f64, mut inside: f64) -> f64 {
    for _ in 0..60 {
        let mid = 0.5 * (outside + inside);
        if g(mid) < r {
            inside = mid;
        } else {
            outside = mid;
        }
    }
    inside
}

fn hull_obstacle(
    points: &[Point2<f64>],
    between: (Side, Side),
    gap: f64,
) -> Option<VirtualObstacle> {
    let hull = convex_hull(points);
    let xy: Vec<[f64; 2]> = hull.iter().map(|p| [p.x, p.y]).collect();
    let scale = xy.iter().flatten().fold(1.0_f64, |m, v| m.max(v.abs()));
    (hull.len() >= 3 && signed_area(&xy).abs() > 1e-12 * scale * scale).then_some(VirtualObstacle {
        polygon: hull,
        between,
        gap,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rect(x0: f64, y0: f64, x1: f64, y1: f64) -> Vec<Point2<f64>> {
        vec![
            Point2::new(x0, y0),
            Point2::new(x1, y0),
            Point2::new(x1, y1),
            Point2::new(x0, y1),
        ]
    }

    #[test]
    fn a_gap_between_two_blocks_is_filled_with_the_gap_rectangle() {
        let set =
            ObstacleSet::new(vec![rect(4.5, 0.8, 5.5, 2.8), rect(4.5, 3.2, 5.5, 4.6)]).unwrap();
        let bounds = Bounds::new(0.0, 0.0, 10.0, 6.0);
        let v = fill_narrow_passages(&set, &bounds, 0.5);
        assert_eq!(v.len(), 1, "{v:?}");
        assert!((v[0].gap - 0.4).abs() < 1e-12);
        let xy: Vec<[f64; 2]> = v[0].polygon.iter().map(|p| [p.x, p.y]).collect();
        // [4.5, 5.5] × [2.7, 3.3]: the facing edges and the side edges' last 0.1.
        assert!(
            (signed_area(&xy) - 0.6).abs() < 1e-9,
            "{}",
            signed_area(&xy)
        );
    }

    #[test]
    fn wide_gaps_and_touching_obstacles_get_nothing() {
        let set = ObstacleSet::new(vec![
            rect(1.0, 1.0, 2.0, 2.0),
            rect(2.0, 1.0, 3.0, 2.0),
            rect(1.0, 3.0, 2.0, 4.0),
        ])
        .unwrap();
        let bounds = Bounds::new(0.0, 0.0, 10.0, 10.0);
        assert!(fill_narrow_passages(&set, &bounds, 0.99).is_empty());
    }

    #[test]
    fn a_block_near_the_border_is_joined_to_it() {
        let set = ObstacleSet::new(vec![rect(1.0, 0.3, 2.0, 1.0)]).unwrap();
        let bounds = Bounds::new(0.0, 0.0, 10.0, 10.0);
        let v = fill_narrow_passages(&set, &bounds, 0.5);
        assert_eq!(v.len(), 1);
        assert_eq!(v[0].between.1, Side::Border(BorderSide::Bottom));
        let xy: Vec<[f64; 2]> = v[0].polygon.iter().map(|p| [p.x, p.y]).collect();
        // The trapezoid (0.6, 0), (2.4, 0), (2, 0.5), (1, 0.5).
        assert!(
            (signed_area(&xy) - 0.7).abs() < 1e-9,
            "{}",
            signed_area(&xy)
        );
    }

    #[test]
    fn the_sweeps_find_every_pair_that_all_pairs_would() {
        use crate::geometry::test_shapes::scattered;
        // small stars (non-convex, several pieces each) scattered so that many come close
        let polygons: Vec<Vec<Point2<f64>>> = scattered(60)
            .map(|c| {
                (0..10)
                    .map(|k| {
                        let a = std::f64::consts::TAU * k as f64 / 10.0;
                        let r = if k % 2 == 0 { 0.45 } else { 0.2 };
                        Point2::new(c.x + r * a.cos(), c.y + r * a.sin())
                    })
                    .collect()
            })
            .collect();
        let set = ObstacleSet::new(polygons).unwrap();
        let pieces: Vec<(usize, &ConvexPolygon)> = set.pieces().collect();
        let min_gap = 0.5;
        let near = pieces_near_each_other(&set, &pieces, min_gap);
        let grown = |p: &ConvexPolygon| p.local_aabb().loosened(0.5 * min_gap);
        let mut pairs = 0;
        for (i, (owner_a, a)) in pieces.iter().enumerate() {
            let expected: Vec<usize> = (i + 1..pieces.len())
                .filter(|&j| pieces[j].0 != *owner_a && grown(a).intersects(&grown(pieces[j].1)))
                .collect();
            assert_eq!(near[i], expected, "piece {i}");
            pairs += expected.len();
        }
        assert!(
            pairs > 100,
            "the test should see many close pairs, saw {pairs}"
        );
    }
}
