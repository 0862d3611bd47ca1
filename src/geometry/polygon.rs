//! Checks and small utilities for the static obstacles' polygons.
//!
//! A scenario's polygon is a plain list of vertices `[x, y]`; before the rest of the library
//! can rely on it (signed distances, inside tests, narrow-passage filling), it must be a
//! *simple* polygon. These functions are pure and need nothing but the vertices.
//!
//! Vertex `k` and vertex `k + 1` (cyclically) bound edge `k`; the ring closes by itself, so
//! the first vertex is not repeated at the end.
//!
//! # Tolerance
//! Points closer than `TOLERANCE × scale` count as equal, and three points whose
//! orientation determinant is within `TOLERANCE × scale²` count as collinear, where `scale`
//! is the largest absolute coordinate of the polygon (so it covers both the polygon's size
//! and the rounding of coordinates far from the origin). With `TOLERANCE = 1e-12`, a few
//! thousand ulps, rounding noise cannot make a touching pair of edges look apart, while no
//! gap a user could mean is ever closed.

use std::fmt;

/// Relative tolerance of the equality and orientation tests (see the module doc).
const TOLERANCE: f64 = 1e-12;

/// Why a vertex list is not a simple polygon.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PolygonProblem {
    /// Fewer than 3 vertices (the count is given).
    TooFewVertices(usize),
    /// A coordinate of vertex `index` is NaN or infinite.
    NonFinite {
        /// The offending vertex.
        index: usize,
    },
    /// Vertex `index` is the same point as the next one (cyclically).
    RepeatedVertex {
        /// The first of the two equal vertices.
        index: usize,
    },
    /// The vertices enclose no area.
    ZeroArea,
    /// Two edges that are not neighbours cross or touch (edge `k` runs from vertex `k` to
    /// vertex `k + 1`).
    SelfIntersecting {
        /// The lower-numbered edge.
        edge_a: usize,
        /// The higher-numbered edge.
        edge_b: usize,
    },
}

impl fmt::Display for PolygonProblem {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            PolygonProblem::TooFewVertices(n) => {
                write!(f, "needs at least 3 vertices, got {n}")
            }
            PolygonProblem::NonFinite { index } => {
                write!(
                    f,
                    "vertex {index} has a coordinate that is not a finite number"
                )
            }
            PolygonProblem::RepeatedVertex { index } => write!(
                f,
                "vertex {index} coincides with the next vertex (the polygon closes by \
                 itself: do not repeat the first vertex at the end)"
            ),
            PolygonProblem::ZeroArea => write!(f, "has zero area"),
            PolygonProblem::SelfIntersecting { edge_a, edge_b } => {
                write!(f, "self-intersecting (edges {edge_a} and {edge_b} cross)")
            }
        }
    }
}

impl std::error::Error for PolygonProblem {}

/// The polygon's area by the shoelace formula, positive when the vertices run
/// counter-clockwise, so that one number gives both size and orientation.
///
/// Coordinates are taken relative to the first vertex, which keeps the products small for
/// polygons far from the origin.
pub fn signed_area(pts: &[[f64; 2]]) -> f64 {
    let Some(&origin) = pts.first() else {
        return 0.0;
    };
    let twice_area: f64 = edges(pts)
        .map(|(a, b)| cross(sub(a, origin), sub(b, origin)))
        .sum();
    0.5 * twice_area
}

/// Checks that `pts` is a simple polygon, and says what is wrong first otherwise.
///
/// The checks run in this order: vertex count, finiteness, repeated consecutive vertices,
/// self-intersection (any two non-neighbouring edges that cross or touch, collinear overlap
/// included), zero area. Self-intersection comes before area so that a bow-tie, whose
/// signed area can cancel to zero, is reported for what it is. Neighbouring edges are not
/// tested against each other: for 4 or more vertices, one that folds back onto its
/// neighbour always touches a non-neighbouring edge, and a triangle that folds back has
/// zero area. The cost is about linear in the number of vertices for evenly spread edges,
/// and `O(n log n)` for any (crowded edges go to a triangulation).
pub fn check_simple_polygon(pts: &[[f64; 2]]) -> Result<(), PolygonProblem> {
    if pts.len() < 3 {
        return Err(PolygonProblem::TooFewVertices(pts.len()));
    }
    if let Some(index) = pts
        .iter()
        .position(|p| !(p[0].is_finite() && p[1].is_finite()))
    {
        return Err(PolygonProblem::NonFinite { index });
    }
    let tol = Tolerance::for_polygon(pts);
    if let Some(index) = (0..pts.len()).find(|&i| tol.same_point(pts[i], pts[next(pts, i)])) {
        return Err(PolygonProblem::RepeatedVertex { index });
    }
    if let Some((edge_a, edge_b)) = first_crossing(pts, &tol) {
        return Err(PolygonProblem::SelfIntersecting { edge_a, edge_b });
    }
    if signed_area(pts).abs() <= tol.area {
        return Err(PolygonProblem::ZeroArea);
    }
    Ok(())
}

/// The same polygon with its vertices counter-clockwise (reversed when they run
/// clockwise), the orientation the rest of the library assumes for outward normals.
pub fn to_ccw(pts: &[[f64; 2]]) -> Vec<[f64; 2]> {
    let mut ccw = pts.to_vec();
    if signed_area(pts) < 0.0 {
        ccw.reverse();
    }
    ccw
}

/// Whether a simple polygon (as accepted by [`check_simple_polygon`]) is convex, so that
/// callers can take cheaper convex-only paths. Collinear vertices do not break convexity.
/// For a polygon that is not simple the answer means nothing.
pub fn is_convex(pts: &[[f64; 2]]) -> bool {
    let tol = Tolerance::for_polygon(pts);
    let turns = (0..pts.len()).map(|i| {
        let (a, b, c) = (pts[i], pts[next(pts, i)], pts[next(pts, next(pts, i))]);
        tol.orientation_sign(a, b, c)
    });
    let mut seen_left = false;
    let mut seen_right = false;
    for turn in turns {
        seen_left |= turn > 0;
        seen_right |= turn < 0;
    }
    !(seen_left && seen_right)
}

/// The two tolerances of one polygon, derived from its scale (see the module doc).
struct Tolerance {
    /// Distance below which two points are the same.
    length: f64,
    /// Orientation determinant (twice a triangle's area) below which three points are
    /// collinear; also the area below which the polygon is degenerate.
    area: f64,
}

impl Tolerance {
    fn for_polygon(pts: &[[f64; 2]]) -> Self {
        let scale = pts
            .iter()
            .flat_map(|p| [p[0].abs(), p[1].abs()])
            .fold(0.0, f64::max);
        Tolerance {
            length: TOLERANCE * scale,
            area: TOLERANCE * scale * scale,
        }
    }

    fn same_point(&self, a: [f64; 2], b: [f64; 2]) -> bool {
        (a[0] - b[0]).abs() <= self.length && (a[1] - b[1]).abs() <= self.length
    }

    /// +1 when `a → b → c` turns left, -1 when right, 0 when collinear within tolerance.
    fn orientation_sign(&self, a: [f64; 2], b: [f64; 2], c: [f64; 2]) -> i8 {
        let det = cross(sub(b, a), sub(c, a));
        if det > self.area {
            1
        } else if det < -self.area {
            -1
        } else {
            0
        }
    }

    /// Whether `p`, known to be collinear with `a` and `b`, lies on the segment `a b`.
    fn within_segment_box(&self, a: [f64; 2], b: [f64; 2], p: [f64; 2]) -> bool {
        let inside =
            |k: usize| p[k] >= a[k].min(b[k]) - self.length && p[k] <= a[k].max(b[k]) + self.length;
        inside(0) && inside(1)
    }

    /// Whether the closed segments `p1 p2` and `q1 q2` share at least one point.
    fn segments_meet(&self, p1: [f64; 2], p2: [f64; 2], q1: [f64; 2], q2: [f64; 2]) -> bool {
        let o1 = self.orientation_sign(p1, p2, q1);
        let o2 = self.orientation_sign(p1, p2, q2);
        let o3 = self.orientation_sign(q1, q2, p1);
        let o4 = self.orientation_sign(q1, q2, p2);
        let proper_crossing = o1 * o2 < 0 && o3 * o4 < 0;
        proper_crossing
            || (o1 == 0 && self.within_segment_box(p1, p2, q1))
            || (o2 == 0 && self.within_segment_box(p1, p2, q2))
            || (o3 == 0 && self.within_segment_box(q1, q2, p1))
            || (o4 == 0 && self.within_segment_box(q1, q2, p2))
    }
}

/// The first pair of non-neighbouring edges that meet, lowest indices first.
/// Below this many vertices every pair of edges is tested; above, only the pairs that
/// share a cell of a uniform grid over the polygon's box.
const BRUTE_FORCE_VERTICES: usize = 64;

/// The first pair of non-neighbouring edges (in the order `(a, b)`, `a < b`) that meet.
fn first_crossing(pts: &[[f64; 2]], tol: &Tolerance) -> Option<(usize, usize)> {
    if pts.len() <= BRUTE_FORCE_VERTICES {
        first_crossing_brute_force(pts, tol)
    } else {
        first_crossing_in_grid(pts, tol).unwrap_or_else(|| crossing_by_triangulation(pts, tol))
    }
}

/// The grid's work (cell entries plus pairs tested) allowed per edge before it gives way
/// to [`crossing_by_triangulation`]: evenly spread edges need a few, while many long thin
/// spikes crowd hundreds of edges into every cell they cross.
const GRID_WORK_PER_EDGE: usize = 64;
/// Work the grid may always spend (a millisecond or so), whatever the vertex count.
const GRID_WORK_FLOOR: usize = 1 << 20;

/// A crossing pair for polygons the grid cannot separate, in `O(n log n)`: a constrained
/// Delaunay triangulation (exact predicates) finds an edge that meets another, and one
/// pass over the edges finds that other. Not necessarily the lowest pair, and edges that
/// only come within the tolerance of each other pass (the triangulation handles them).
fn crossing_by_triangulation(pts: &[[f64; 2]], tol: &Tolerance) -> Option<(usize, usize)> {
    use super::convex_partition::{crossing_edge, NotSimple};
    use parry2d_f64::na::Point2;
    let points: Vec<Point2<f64>> = pts.iter().map(|p| Point2::new(p[0], p[1])).collect();
    let n = pts.len();
    let a = match crossing_edge(&points) {
        Ok(()) => return None,
        Err(NotSimple::Edge(a)) => a,
        // overlapping collinear stretches: the triangulation names no edge
        Err(NotSimple::Degenerate) => 0,
    };
    let meets = |b: usize| {
        let (lo, hi) = (a.min(b), a.max(b));
        lo != hi
            && !neighbours(n, lo, hi)
            && tol.segments_meet(pts[a], pts[next(pts, a)], pts[b], pts[next(pts, b)])
    };
    let b = (0..n).find(|&b| meets(b)).unwrap_or(a);
    Some((a.min(b), a.max(b)))
}

/// Whether edges `a < b` are neighbours (share a vertex), the last edge neighbouring the
/// first.
fn neighbours(n: usize, a: usize, b: usize) -> bool {
    b == a + 1 || (a == 0 && b == n - 1)
}

/// [`first_crossing`] through a grid of about one cell per vertex: each edge (its box grown
/// by the tolerance) is listed in every cell it overlaps, and only edges sharing a cell are
/// tested, so a polygon of evenly spread edges costs about linear time instead of
/// quadratic. The smallest crossing pair is returned, as the brute force would; `None` when
/// the work passed [`GRID_WORK_PER_EDGE`] per edge before an answer.
fn first_crossing_in_grid(pts: &[[f64; 2]], tol: &Tolerance) -> Option<Option<(usize, usize)>> {
    let n = pts.len();
    let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
    for p in pts {
        for k in 0..2 {
            lo[k] = lo[k].min(p[k]);
            hi[k] = hi[k].max(p[k]);
        }
    }
    let side = (n as f64).sqrt().ceil() as usize;
    let size = [
        ((hi[0] - lo[0]) / side as f64).max(f64::MIN_POSITIVE),
        ((hi[1] - lo[1]) / side as f64).max(f64::MIN_POSITIVE),
    ];
    let cell_of =
        |v: f64, k: usize| (((v - lo[k]) / size[k]).floor().max(0.0) as usize).min(side - 1);
    let mut cells: Vec<Vec<usize>> = vec![Vec::new(); side * side];
    let mut work_left = GRID_WORK_PER_EDGE * n + GRID_WORK_FLOOR;
    for e in 0..n {
        let (a, b) = (pts[e], pts[next(pts, e)]);
        let (x0, x1) = (
            cell_of(a[0].min(b[0]) - tol.length, 0),
            cell_of(a[0].max(b[0]) + tol.length, 0),
        );
        let (y0, y1) = (
            cell_of(a[1].min(b[1]) - tol.length, 1),
            cell_of(a[1].max(b[1]) + tol.length, 1),
        );
        work_left = work_left.checked_sub((x1 - x0 + 1) * (y1 - y0 + 1))?;
        for i in x0..=x1 {
            for j in y0..=y1 {
                cells[i * side + j].push(e);
            }
        }
    }
    let mut first: Option<(usize, usize)> = None;
    for cell in &cells {
        work_left = work_left.checked_sub(cell.len() * cell.len().saturating_sub(1) / 2)?;
        for (k, &a) in cell.iter().enumerate() {
            for &b in &cell[k + 1..] {
                let (a, b) = (a.min(b), a.max(b));
                if neighbours(n, a, b) || first.is_some_and(|f| (a, b) >= f) {
                    continue;
                }
                if tol.segments_meet(pts[a], pts[next(pts, a)], pts[b], pts[next(pts, b)]) {
                    first = Some((a, b));
                }
            }
        }
    }
    Some(first)
}

fn first_crossing_brute_force(pts: &[[f64; 2]], tol: &Tolerance) -> Option<(usize, usize)> {
    let n = pts.len();
    (0..n).find_map(|a| {
        // Edge a's neighbours are a - 1 and a + 1; the last edge neighbours edge 0.
        let last_b = if a == 0 { n - 1 } else { n };
        (a + 2..last_b)
            .find(|&b| tol.segments_meet(pts[a], pts[next(pts, a)], pts[b], pts[next(pts, b)]))
            .map(|b| (a, b))
    })
}

/// The index after `i`, cyclically.
fn next(pts: &[[f64; 2]], i: usize) -> usize {
    (i + 1) % pts.len()
}

/// The edges `(start, end)`, the closing one included.
fn edges(pts: &[[f64; 2]]) -> impl Iterator<Item = ([f64; 2], [f64; 2])> + '_ {
    (0..pts.len()).map(|i| (pts[i], pts[next(pts, i)]))
}

fn sub(a: [f64; 2], b: [f64; 2]) -> [f64; 2] {
    [a[0] - b[0], a[1] - b[1]]
}

fn cross(a: [f64; 2], b: [f64; 2]) -> f64 {
    a[0] * b[1] - a[1] * b[0]
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::test_shapes::crowded_star;

    const SQUARE: [[f64; 2]; 4] = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]];
    /// An L shape: simple, not convex.
    const ELL: [[f64; 2]; 6] = [
        [0.0, 0.0],
        [2.0, 0.0],
        [2.0, 1.0],
        [1.0, 1.0],
        [1.0, 2.0],
        [0.0, 2.0],
    ];

    fn reversed(pts: &[[f64; 2]]) -> Vec<[f64; 2]> {
        pts.iter().rev().copied().collect()
    }

    #[test]
    fn crowded_edges_go_to_the_triangulation_which_finds_a_real_crossing() {
        let star: Vec<[f64; 2]> = crowded_star(20_000).iter().map(|p| [p.x, p.y]).collect();
        let tol = Tolerance::for_polygon(&star);
        assert_eq!(
            first_crossing_in_grid(&star, &tol),
            None,
            "the grid gives way"
        );
        assert_eq!(check_simple_polygon(&star), Ok(()));
        let mut bad = star.clone();
        // a spike's tip pulled across its neighbour's
        bad[1001] = [bad[1005][0], bad[1005][1] + 1e-3];
        let Err(PolygonProblem::SelfIntersecting { edge_a, edge_b }) = check_simple_polygon(&bad)
        else {
            panic!("the moved tip crosses the next spikes")
        };
        let tol = Tolerance::for_polygon(&bad);
        let edge = |k: usize| (bad[k], bad[next(&bad, k)]);
        let ((p1, p2), (q1, q2)) = (edge(edge_a), edge(edge_b));
        assert!(edge_a < edge_b && !neighbours(bad.len(), edge_a, edge_b));
        assert!(tol.segments_meet(p1, p2, q1, q2));
    }

    #[test]
    fn the_grid_finds_the_same_first_crossing_as_every_pair() {
        // A star of many spikes, simple; then with one vertex pulled across another spike.
        let n = 400;
        let star: Vec<[f64; 2]> = (0..n)
            .map(|k| {
                let a = std::f64::consts::TAU * k as f64 / n as f64;
                let r = if k % 2 == 0 { 10.0 } else { 7.0 };
                [r * a.cos(), r * a.sin()]
            })
            .collect();
        let tol = Tolerance::for_polygon(&star);
        assert_eq!(first_crossing_in_grid(&star, &tol), Some(None));
        for moved in [3, 101, 251] {
            let mut bad = star.clone();
            // inside the inner rim, twenty spikes on: its edges cut the spikes in between
            let a = std::f64::consts::TAU * (moved + 20) as f64 / n as f64;
            bad[moved] = [5.0 * a.cos(), 5.0 * a.sin()];
            let tol = Tolerance::for_polygon(&bad);
            assert_eq!(
                first_crossing_in_grid(&bad, &tol),
                Some(first_crossing_brute_force(&bad, &tol)),
                "{moved}"
            );
            assert!(
                first_crossing_in_grid(&bad, &tol).flatten().is_some(),
                "{moved} {:?} {:?}",
                bad[moved],
                check_simple_polygon(&bad)
            );
        }
    }

    #[test]
    fn signed_area_is_positive_counter_clockwise() {
        assert_eq!(signed_area(&SQUARE), 1.0);
        assert_eq!(signed_area(&reversed(&SQUARE)), -1.0);
        assert_eq!(signed_area(&ELL), 3.0);
        assert_eq!(signed_area(&[]), 0.0);
    }

    #[test]
    fn signed_area_is_exact_far_from_the_origin() {
        let far: Vec<[f64; 2]> = SQUARE.iter().map(|p| [p[0] + 1e8, p[1] + 1e8]).collect();
        assert_eq!(signed_area(&far), 1.0);
    }

    #[test]
    fn accepts_simple_polygons_of_either_orientation() {
        for pts in [
            SQUARE.to_vec(),
            reversed(&SQUARE),
            ELL.to_vec(),
            reversed(&ELL),
        ] {
            assert_eq!(check_simple_polygon(&pts), Ok(()), "{pts:?}");
        }
        let triangle = [[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]];
        assert_eq!(check_simple_polygon(&triangle), Ok(()));
    }

    #[test]
    fn rejects_too_few_vertices() {
        let two = [[0.0, 0.0], [1.0, 0.0]];
        assert_eq!(
            check_simple_polygon(&two),
            Err(PolygonProblem::TooFewVertices(2))
        );
    }

    #[test]
    fn rejects_non_finite_vertices() {
        let pts = [[0.0, 0.0], [1.0, 0.0], [1.0, f64::INFINITY], [0.0, 1.0]];
        let problem = PolygonProblem::NonFinite { index: 2 };
        assert_eq!(check_simple_polygon(&pts), Err(problem));
    }

    #[test]
    fn rejects_repeated_consecutive_vertices() {
        let doubled = [[0.0, 0.0], [1.0, 0.0], [1.0, 0.0], [0.0, 1.0]];
        let problem = PolygonProblem::RepeatedVertex { index: 1 };
        assert_eq!(check_simple_polygon(&doubled), Err(problem));
        let closed_ring = [[0.0, 0.0], [1.0, 0.0], [0.0, 1.0], [0.0, 0.0]];
        let problem = PolygonProblem::RepeatedVertex { index: 3 };
        assert_eq!(check_simple_polygon(&closed_ring), Err(problem));
    }

    #[test]
    fn rejects_collinear_triangle_as_zero_area() {
        let flat = [[0.0, 0.0], [1.0, 0.0], [2.0, 0.0]];
        assert_eq!(check_simple_polygon(&flat), Err(PolygonProblem::ZeroArea));
    }

    #[test]
    fn rejects_a_bow_tie_as_self_intersecting() {
        let bow_tie = [[0.0, 0.0], [1.0, 1.0], [1.0, 0.0], [0.0, 1.0]];
        let problem = PolygonProblem::SelfIntersecting {
            edge_a: 0,
            edge_b: 2,
        };
        assert_eq!(check_simple_polygon(&bow_tie), Err(problem));
        assert_eq!(
            problem.to_string(),
            "self-intersecting (edges 0 and 2 cross)"
        );
    }

    #[test]
    fn rejects_a_vertex_touching_a_non_neighbouring_edge() {
        // Vertex 4 lies on edge 0: the polygon pinches into two at that point.
        let pinched = [
            [0.0, 0.0],
            [2.0, 0.0],
            [2.0, 1.0],
            [1.5, 1.0],
            [1.0, 0.0],
            [0.0, 1.0],
        ];
        let problem = PolygonProblem::SelfIntersecting {
            edge_a: 0,
            edge_b: 3,
        };
        assert_eq!(check_simple_polygon(&pinched), Err(problem));
    }

    #[test]
    fn rejects_a_vertex_visited_twice() {
        let figure_eight = [
            [0.0, 0.0],
            [1.0, 1.0],
            [2.0, 0.0],
            [2.0, 2.0],
            [1.0, 1.0],
            [0.0, 2.0],
        ];
        assert!(matches!(
            check_simple_polygon(&figure_eight),
            Err(PolygonProblem::SelfIntersecting { .. })
        ));
    }

    #[test]
    fn rejects_an_edge_folding_back_onto_its_neighbour() {
        let spike = [[0.0, 0.0], [2.0, 0.0], [1.0, 0.0], [1.0, 1.0]];
        assert!(matches!(
            check_simple_polygon(&spike),
            Err(PolygonProblem::SelfIntersecting { .. })
        ));
    }

    #[test]
    fn touching_within_tolerance_counts_and_a_real_gap_does_not() {
        let near = |gap: f64| {
            [
                [0.0, 0.0],
                [2.0, 0.0],
                [2.0, 1.0],
                [1.5, 1.0],
                [1.0, gap],
                [0.0, 1.0],
            ]
        };
        assert!(check_simple_polygon(&near(1e-15)).is_err());
        assert_eq!(check_simple_polygon(&near(1e-9)), Ok(()));
    }

    #[test]
    fn to_ccw_reverses_only_clockwise_polygons() {
        assert_eq!(to_ccw(&SQUARE), SQUARE.to_vec());
        let ccw = to_ccw(&reversed(&ELL));
        assert_eq!(ccw, ELL.to_vec());
    }

    #[test]
    fn is_convex_tells_squares_from_ells() {
        assert!(is_convex(&SQUARE));
        assert!(is_convex(&reversed(&SQUARE)));
        assert!(!is_convex(&ELL));
        assert!(!is_convex(&reversed(&ELL)));
        let with_collinear_vertex = [[0.0, 0.0], [1.0, 0.0], [2.0, 0.0], [2.0, 1.0]];
        assert!(is_convex(&with_collinear_vertex));
    }

    #[test]
    fn problems_read_well_after_the_field_path() {
        let closing = PolygonProblem::RepeatedVertex { index: 3 }.to_string();
        assert!(
            closing.starts_with("vertex 3 coincides with the next vertex"),
            "{closing}"
        );
        assert_eq!(
            PolygonProblem::TooFewVertices(2).to_string(),
            "needs at least 3 vertices, got 2"
        );
    }
}
