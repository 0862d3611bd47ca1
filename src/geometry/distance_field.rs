//! A sampled signed distance field of an obstacle set: cheap, sound bounds on the distance
//! from a point (and so from the robot's rectangle) to the obstacles, so that exact
//! queries are made only where the bounds cannot decide.
//!
//! Each node of a regular grid holds a value `v` with two guarantees:
//!
//! * outside every obstacle, `v` is the exact distance to the nearest obstacle edge,
//!   or the band radius `R` when no edge is within `R` (so `v ≤ d`);
//! * inside an obstacle, `v = -r` where the disc of radius `r` around the node lies inside
//!   that obstacle (`r` is the distance to the nearest edge of any obstacle, capped at `R`).
//!
//! The distance to a set is 1-Lipschitz, so for a point `q` and its nearest node `g`,
//! which is at most half a cell diagonal `h` away, `d(q) ≥ v(g) - h`, and `q` lies inside
//! an obstacle when `v(g) + h < 0`. (The exact offset `|q - g|` would be a little
//! tighter; the constant saves a square root per lookup on the planner's hot path.)
//! Values are stored as `f32`, rounded towards zero, which keeps both guarantees.
//!
//! The field is built edge by edge: every edge updates only the nodes within `R` of it
//! (point-to-segment distances, no general query), and a scanline pass per row tells
//! inside from outside, so building costs about the obstacles' perimeter times the band.

use parry2d_f64::na::Point2;

use super::{Bounds, ObstacleSet};

/// The most nodes a field may have; a finer step is coarsened to fit (the field only
/// saves exact queries, so any step is sound).
pub const MAX_FIELD_NODES: usize = 1 << 24;

/// Distances from the nodes of a regular grid to an obstacle set.
#[derive(Debug, Clone, PartialEq)]
pub struct DistanceField {
    origin: Point2<f64>,
    step: f64,
    inverse_step: f64,
    /// Half the cell diagonal, a little rounded up: no point is farther from its nearest
    /// node.
    half_diagonal: f64,
    nx: usize,
    ny: usize,
    /// The band radius `R`.
    band: f64,
    /// Row-major by `y`: node `(i, j)` at `j * nx + i`.
    values: Vec<f32>,
}

impl DistanceField {
    /// Samples the signed distance to `obstacles` over `bounds` with grid step `step`
    /// (coarsened to stay within [`MAX_FIELD_NODES`]), exact within `band` of the
    /// obstacles' edges.
    pub fn new(obstacles: &ObstacleSet, bounds: &Bounds, step: f64, band: f64) -> Self {
        let step = coarse_enough(bounds.width(), bounds.height(), step);
        let nx = (bounds.width() / step).ceil() as usize + 1;
        let ny = (bounds.height() / step).ceil() as usize + 1;
        let origin = Point2::new(bounds.xmin, bounds.ymin);
        let mut distance = vec![band; nx * ny];
        let grid = (origin, step, nx, ny);
        update_near_obstacles(&mut distance, grid, obstacles, band);
        let mut values: Vec<f32> = distance.iter().map(|&d| toward_zero(d)).collect();
        for polygon in obstacles.polygons() {
            mark_inside(&mut values, &distance, grid, polygon);
        }
        DistanceField {
            origin,
            step,
            inverse_step: 1.0 / step,
            half_diagonal: step * (0.5 * std::f64::consts::SQRT_2) * (1.0 + 1e-12),
            nx,
            ny,
            band,
            values,
        }
    }

    /// The field of this field's obstacles and `extra` too, over the same grid: equal,
    /// value for value, to the field built from all of them at once (every value is the
    /// least distance over the edges, rounded towards zero, which commutes with the
    /// least), at the cost of `extra`'s edges alone.
    pub fn with_extra(&self, extra: &ObstacleSet) -> Self {
        let (nx, ny) = (self.nx, self.ny);
        let grid = (self.origin, self.step, nx, ny);
        let mut values = self.values.clone();
        // only the nodes within the band of the extra obstacles' boxes can change: the
        // distances so far there, each as rounded (rounding again gives the same value);
        // the rest of the buffer is never read (zeroed pages, untouched)
        let mut distance = vec![0.0_f64; nx * ny];
        let boxes = (0..extra.len()).map(|k| extra.aabb(k));
        let (mut i_range, mut j_range) = ((nx, 0), (ny, 0));
        for aabb in boxes {
            let (o, h, b) = (self.origin, self.step, self.band);
            let (i0, i1) = node_range(aabb.mins.x, aabb.maxs.x, o.x, h, nx, b);
            let (j0, j1) = node_range(aabb.mins.y, aabb.maxs.y, o.y, h, ny, b);
            i_range = (i_range.0.min(i0), i_range.1.max(i1));
            j_range = (j_range.0.min(j0), j_range.1.max(j1));
        }
        let region = move || {
            (j_range.0..=j_range.1)
                .flat_map(move |j| (i_range.0..=i_range.1).map(move |i| j * nx + i))
                .filter(move |_| i_range.0 <= i_range.1)
        };
        for k in region() {
            distance[k] = f64::from(values[k]).abs();
        }
        update_near_obstacles(&mut distance, grid, extra, self.band);
        for k in region() {
            // a node marked inside an obstacle (its value negative, zero included) stays
            // inside
            let v = toward_zero(distance[k]);
            values[k] = if values[k].is_sign_negative() { -v } else { v };
        }
        for polygon in extra.polygons() {
            mark_inside(&mut values, &distance, grid, polygon);
        }
        DistanceField {
            origin: self.origin,
            step: self.step,
            inverse_step: self.inverse_step,
            half_diagonal: self.half_diagonal,
            nx: self.nx,
            ny: self.ny,
            band: self.band,
            values,
        }
    }

    /// The grid step.
    pub fn step(&self) -> f64 {
        self.step
    }

    /// The band radius: bounds never exceed it.
    pub fn band(&self) -> f64 {
        self.band
    }

    /// A lower bound on the distance from `point` to the obstacles (`-∞` outside the
    /// grid), and whether `point` certainly lies inside one.
    #[inline]
    pub fn bounds_at(&self, point: &Point2<f64>) -> (f64, bool) {
        // The nearest node, `floor(t + 1/2)` by truncation once `t + 1/2` is known to be
        // non-negative (cheaper than `round`, a library call on baseline x86-64).
        let local = (point - self.origin) * self.inverse_step;
        let (ti, tj) = (local.x + 0.5, local.y + 0.5);
        if !(ti >= 0.0 && tj >= 0.0 && ti < self.nx as f64 && tj < self.ny as f64) {
            return (f64::NEG_INFINITY, false);
        }
        let (i, j) = (ti as usize, tj as usize);
        let value = f64::from(self.values[j * self.nx + i]);
        (value - self.half_diagonal, value + self.half_diagonal < 0.0)
    }

    /// A lower bound on the distance from `point` to the obstacles (`-∞` outside the grid).
    #[inline]
    pub fn lower_bound(&self, point: &Point2<f64>) -> f64 {
        self.bounds_at(point).0
    }
}

/// The `f32` nearest to `v` on the side of zero: `|result| ≤ |v|`, same sign.
fn toward_zero(v: f64) -> f32 {
    let f = v as f32;
    if f64::from(f).abs() > v.abs() && f != 0.0 {
        // For either sign, the next smaller bit pattern is nearer zero.
        f32::from_bits(f.to_bits() - 1)
    } else {
        f
    }
}

type Grid = (Point2<f64>, f64, usize, usize);

/// The finest step from `step` on whose grid over a `width × height` box has at most
/// [`MAX_FIELD_NODES`] nodes, counted as they are allocated, `(⌈w/s⌉ + 1)(⌈h/s⌉ + 1)`:
/// a bound on the area alone would let a long thin box (one far-away point of a recording)
/// have billions of nodes in its one row.
fn coarse_enough(width: f64, height: f64, step: f64) -> f64 {
    let nodes = |s: f64| ((width / s).ceil() + 1.0) * ((height / s).ceil() + 1.0);
    let area = width.max(step) * height.max(step);
    let mut step = step.max((area / MAX_FIELD_NODES as f64).sqrt() * 1.01);
    while nodes(step) > MAX_FIELD_NODES as f64 {
        step *= 1.25;
    }
    step
}

/// What one node's distance query to a polygon's boundary (through its BVH) costs, in
/// point-to-segment distances.
const NODE_QUERY_COST: f64 = 40.0;

/// The index range of the nodes within `band` of the box `[lo, hi]` along one axis.
fn node_range(lo: f64, hi: f64, origin: f64, step: f64, n: usize, band: f64) -> (usize, usize) {
    let to_index = |v: f64| ((v - origin) / step).clamp(0.0, (n - 1) as f64);
    (
        to_index(lo - band).floor() as usize,
        to_index(hi + band).ceil() as usize,
    )
}

/// Lowers every node within `band` of an obstacle's edge to its distance from it: edge
/// by edge, or node by node where that is cheaper.
fn update_near_obstacles(distance: &mut [f64], grid: Grid, obstacles: &ObstacleSet, band: f64) {
    for (index, polygon) in obstacles.polygons().iter().enumerate() {
        // Edge by edge costs each edge's box; node by node (a BVH query each) costs the
        // polygon's box once: the second wins for polygons of many short edges.
        let edge_nodes: f64 = polygon
            .iter()
            .zip(polygon.iter().cycle().skip(1))
            .map(|(a, b)| ((a.x - b.x).abs() + 2.0 * band) * ((a.y - b.y).abs() + 2.0 * band))
            .sum();
        let aabb = obstacles.aabb(index);
        let extent = aabb.extents();
        let polygon_nodes = (extent.x + 2.0 * band) * (extent.y + 2.0 * band);
        if edge_nodes <= NODE_QUERY_COST * polygon_nodes {
            for (k, &a) in polygon.iter().enumerate() {
                let b = polygon[(k + 1) % polygon.len()];
                update_near_segment(distance, grid, a, b, band);
            }
        } else {
            update_near_polygon(distance, grid, obstacles, index, band);
        }
    }
}

/// Lowers every node within `band` of polygon `index` to its distance from the polygon's
/// boundary, one query per node.
fn update_near_polygon(
    distance: &mut [f64],
    (origin, step, nx, ny): Grid,
    obstacles: &ObstacleSet,
    index: usize,
    band: f64,
) {
    let aabb = obstacles.aabb(index);
    let (i0, i1) = node_range(aabb.mins.x, aabb.maxs.x, origin.x, step, nx, band);
    let (j0, j1) = node_range(aabb.mins.y, aabb.maxs.y, origin.y, step, ny, band);
    for j in j0..=j1 {
        let y = origin.y + j as f64 * step;
        for i in i0..=i1 {
            let p = Point2::new(origin.x + i as f64 * step, y);
            let d = obstacles.boundary_distance(index, &p);
            let slot = &mut distance[j * nx + i];
            if d < *slot {
                *slot = d;
            }
        }
    }
}

/// Lowers every node within `band` of the segment `ab` to its distance from it.
fn update_near_segment(
    distance: &mut [f64],
    (origin, step, nx, ny): Grid,
    a: Point2<f64>,
    b: Point2<f64>,
    band: f64,
) {
    let to_index = |v: f64, n: usize| (v / step).clamp(0.0, (n - 1) as f64);
    let (x0, x1) = (
        a.x.min(b.x) - band - origin.x,
        a.x.max(b.x) + band - origin.x,
    );
    let (y0, y1) = (
        a.y.min(b.y) - band - origin.y,
        a.y.max(b.y) + band - origin.y,
    );
    let (i0, i1) = (
        to_index(x0, nx).floor() as usize,
        to_index(x1, nx).ceil() as usize,
    );
    let (j0, j1) = (
        to_index(y0, ny).floor() as usize,
        to_index(y1, ny).ceil() as usize,
    );
    let ab = b - a;
    let inverse_length_squared = if ab.norm_squared() > 0.0 {
        1.0 / ab.norm_squared()
    } else {
        0.0
    };
    for j in j0..=j1 {
        let y = origin.y + j as f64 * step;
        let row = &mut distance[j * nx..(j + 1) * nx];
        for (i, slot) in row.iter_mut().enumerate().take(i1 + 1).skip(i0) {
            let p = Point2::new(origin.x + i as f64 * step, y);
            let t = ((p - a).dot(&ab) * inverse_length_squared).clamp(0.0, 1.0);
            let d = (p - (a + ab * t)).norm();
            if d < *slot {
                *slot = d;
            }
        }
    }
}

/// Negates the values of the nodes strictly inside `polygon` (even-odd rule per row).
fn mark_inside(
    values: &mut [f32],
    distance: &[f64],
    (origin, step, nx, ny): Grid,
    polygon: &[Point2<f64>],
) {
    let (ymin, ymax) = polygon
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), p| {
            (lo.min(p.y), hi.max(p.y))
        });
    let j0 = (((ymin - origin.y) / step).ceil().max(0.0) as usize).min(ny);
    let j1 = (((ymax - origin.y) / step).floor().max(-1.0) + 1.0) as usize;
    let mut crossings = Vec::new();
    for j in j0..j1.min(ny) {
        let y = origin.y + j as f64 * step;
        crossings.clear();
        for (k, a) in polygon.iter().enumerate() {
            let b = &polygon[(k + 1) % polygon.len()];
            if (a.y > y) != (b.y > y) {
                crossings.push(a.x + (y - a.y) * (b.x - a.x) / (b.y - a.y));
            }
        }
        crossings.sort_by(f64::total_cmp);
        for pair in crossings.chunks_exact(2) {
            let i0 = ((pair[0] - origin.x) / step).ceil().max(0.0) as usize;
            let i1 = ((pair[1] - origin.x) / step).floor();
            if i1 < 0.0 {
                continue;
            }
            for i in i0..=(i1 as usize).min(nx - 1) {
                let index = j * nx + i;
                // Nodes on an edge have distance 0 either way.
                values[index] = -toward_zero(distance[index]);
            }
        }
    }
}

#[cfg(test)]
mod coarse_tests {
    use super::*;

    #[test]
    fn a_long_thin_box_gets_no_more_nodes_than_the_cap() {
        for (w, h) in [
            (1e12, 4.0),
            (4.0, 1e12),
            (1e300, 1e-3),
            (3.0, 3.0),
            (1e6, 1e6),
        ] {
            let s = coarse_enough(w, h, 0.05);
            let nodes = ((w / s).ceil() + 1.0) * ((h / s).ceil() + 1.0);
            assert!(nodes <= MAX_FIELD_NODES as f64, "{w} x {h}: {nodes} nodes");
        }
        assert_eq!(
            coarse_enough(3.0, 3.0, 0.05),
            0.05,
            "a small box keeps its step"
        );
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::test_shapes::{ring, scattered};

    fn l_shape() -> ObstacleSet {
        let l = vec![
            Point2::new(4.0, 4.0),
            Point2::new(7.0, 4.0),
            Point2::new(7.0, 5.0),
            Point2::new(5.0, 5.0),
            Point2::new(5.0, 7.0),
            Point2::new(4.0, 7.0),
        ];
        let square = vec![
            Point2::new(1.0, 1.0),
            Point2::new(2.0, 1.2),
            Point2::new(1.8, 2.0),
            Point2::new(0.9, 1.9),
        ];
        ObstacleSet::new(vec![l, square]).unwrap()
    }

    #[test]
    fn the_bounds_are_sound_and_tight() {
        let set = l_shape();
        let step = 0.05;
        let field = DistanceField::new(&set, &Bounds::new(0.0, 0.0, 10.0, 10.0), step, 1.0);
        let mut inside_found = 0;
        for p in scattered(20_000) {
            let exact = set.distance_to_point(&p);
            let (bound, inside) = field.bounds_at(&p);
            assert!(bound <= exact + 1e-6, "{p} {bound} {exact}");
            if exact < 0.9 && exact > 0.0 {
                // the nearest node is within step / √2, and the bound loses twice that at most
                assert!(bound >= exact - step * std::f64::consts::SQRT_2 - 1e-6);
            }
            if inside {
                inside_found += 1;
                assert!(set.contains_point(&p), "{p}");
                assert!(set.depth(&p) > 0.0);
            } else if set.depth(&p) > 2.0 * step {
                panic!("{p} lies {} deep but is not marked inside", set.depth(&p));
            }
        }
        assert!(inside_found > 1000);
    }

    #[test]
    fn a_polygon_of_many_short_edges_is_measured_node_by_node_as_soundly() {
        let n = 2000;
        let circle = ring(n);
        let set = ObstacleSet::new(vec![circle]).unwrap();
        let step = 0.05;
        let field = DistanceField::new(&set, &Bounds::new(0.0, 0.0, 10.0, 10.0), step, 1.0);
        for p in scattered(5000) {
            let exact = set.distance_to_point(&p);
            let (bound, inside) = field.bounds_at(&p);
            assert!(bound <= exact + 1e-6, "{p} {bound} {exact}");
            if exact > 0.0 && exact < 0.9 {
                assert!(bound >= exact - step * std::f64::consts::SQRT_2 - 1e-6);
            }
            assert!(!inside || set.contains_point(&p));
        }
    }

    #[test]
    fn a_field_with_extra_obstacles_is_the_field_of_all_of_them_bit_for_bit() {
        let base = l_shape();
        // overlapping the L, touching the square, inside the L, and a ring of many edges
        let extra = vec![
            vec![
                Point2::new(6.0, 3.0),
                Point2::new(8.0, 3.5),
                Point2::new(6.5, 6.0),
            ],
            vec![
                Point2::new(2.0, 1.2),
                Point2::new(3.0, 1.0),
                Point2::new(2.5, 2.5),
            ],
            vec![
                Point2::new(4.2, 4.2),
                Point2::new(4.8, 4.2),
                Point2::new(4.8, 4.8),
                Point2::new(4.2, 4.8),
            ],
            ring(600),
        ];
        let bounds = Bounds::new(0.0, 0.0, 10.0, 10.0);
        let mut all = base.polygons().to_vec();
        all.extend(extra.iter().cloned());
        let all = ObstacleSet::new(all).unwrap();
        let extra = ObstacleSet::new(extra).unwrap();
        for (step, band) in [(0.05, 1.0), (0.13, 0.4)] {
            let at_once = DistanceField::new(&all, &bounds, step, band);
            let added = DistanceField::new(&base, &bounds, step, band).with_extra(&extra);
            assert!(at_once.values.iter().any(|v| *v < 0.0));
            let bits = |f: &DistanceField| f.values.iter().map(|v| v.to_bits()).collect::<Vec<_>>();
            assert_eq!(bits(&at_once), bits(&added));
            assert_eq!(at_once, added);
        }
    }

    #[test]
    fn rounding_to_f32_never_grows_a_magnitude() {
        for v in [0.1, 1.0 / 3.0, -1.0 / 3.0, 1e-30, -7.3e5, 0.0] {
            let f = toward_zero(v);
            assert!(f64::from(f).abs() <= v.abs());
            assert!(f64::from(f).signum() * v.signum() >= 0.0);
        }
    }
}
