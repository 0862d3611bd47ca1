//! Convex pieces of a simple polygon, in `O(n log n)` for `n` vertices.
//!
//! The polygon is triangulated by a constrained Delaunay triangulation (spade, exact
//! predicates) with its edges as constraints; the triangles inside it are found by a flood
//! from the triangles on the inner side of its edges, and merged across their shared
//! diagonals by Hertel–Mehlhorn: a diagonal goes when both its ends stay convex without it.
//! A merge that would make a piece of more than `max_vertices` vertices is skipped, so
//! every merge costs a bounded amount and the pieces stay cheap for distance queries.
//! Hertel and Mehlhorn (1983) show that removing every removable diagonal leaves at most
//! four times the fewest convex pieces possible; the cap trades a few more pieces for
//! bounded ones.
//!
//! (Ear clipping and parry's Hertel–Mehlhorn are quadratic and worse: a 10⁴-vertex
//! non-convex polygon took half a minute.)

use std::collections::VecDeque;

use parry2d_f64::na::Point2;
use rustc_hash::FxHashMap as HashMap;
use spade::handles::{FixedFaceHandle, InnerTag};
use spade::{ConstrainedDelaunayTriangulation, HasPosition, Triangulation};

/// A polygon vertex for the triangulation: its position in the polygon's bounding box
/// scaled to the unit square (spade refuses coordinates beyond about 1e60, and the
/// triangulation's topology does not depend on the scale).
#[derive(Debug, Clone, Copy)]
struct Vertex(spade::Point2<f64>);

impl HasPosition for Vertex {
    type Scalar = f64;

    fn position(&self) -> spade::Point2<f64> {
        self.0
    }
}

/// Convex pieces covering the counter-clockwise simple polygon `polygon` exactly, each a
/// counter-clockwise list of vertex indices with at most `max_vertices` (≥ 3) entries.
/// `None` when the polygon is not simple in exact arithmetic (see [`crossing_edge`]).
pub fn convex_partition(polygon: &[Point2<f64>], max_vertices: usize) -> Option<Vec<Vec<u32>>> {
    let triangles = inner_triangles(polygon)?;
    Some(merge_convex(polygon, triangles, max_vertices.max(3)))
}

/// Why a polygon could not be triangulated as a simple polygon.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum NotSimple {
    /// Edge `k` (from vertex `k` to `k + 1`) crosses, overlaps or touches another edge.
    Edge(usize),
    /// Not a polygon the triangulation can take (fewer than 3 vertices, no extent, a
    /// repeated point, edges that overlap along a stretch).
    Degenerate,
}

/// An edge of `polygon` that crosses or touches another, in exact arithmetic, or `Ok` when
/// the polygon is simple: the `O(n log n)` test for polygons whose edges crowd too closely
/// for a grid to separate them.
pub fn crossing_edge(polygon: &[Point2<f64>]) -> Result<(), NotSimple> {
    triangulation(polygon).map(|_| ())
}

/// The triangles of a constrained Delaunay triangulation of `polygon` that lie inside it,
/// counter-clockwise, as vertex indices.
fn inner_triangles(polygon: &[Point2<f64>]) -> Option<Vec<[u32; 3]>> {
    let cdt = triangulation(polygon).ok()?;
    let n = polygon.len();
    // Seeds: the face on the left of each polygon edge, walked in polygon order, is inside.
    let mut inside = vec![false; cdt.num_all_faces()];
    let mut queue: VecDeque<FixedFaceHandle<InnerTag>> = VecDeque::new();
    for edge in cdt.directed_edges() {
        let [from, to] = edge.vertices().map(|v| v.fix().index());
        if edge.is_constraint_edge() && to == (from + 1) % n {
            if let Some(face) = edge.face().as_inner() {
                if !inside[face.fix().index()] {
                    inside[face.fix().index()] = true;
                    queue.push_back(face.fix());
                }
            }
        }
    }
    // Flood across diagonals (never across the polygon's edges).
    while let Some(face) = queue.pop_front() {
        for edge in cdt.face(face).adjacent_edges() {
            if edge.is_constraint_edge() {
                continue;
            }
            if let Some(next) = edge.rev().face().as_inner() {
                if !inside[next.fix().index()] {
                    inside[next.fix().index()] = true;
                    queue.push_back(next.fix());
                }
            }
        }
    }
    let triangles = cdt
        .inner_faces()
        .filter(|f| inside[f.fix().index()])
        .map(|f| f.vertices().map(|v| v.fix().index() as u32))
        .collect::<Vec<_>>();
    // n - 2 triangles tile a simple polygon of n vertices.
    (triangles.len() == n - 2).then_some(triangles)
}

/// The constrained Delaunay triangulation of `polygon`'s vertices with its edges as
/// constraints, when they are the edges of a simple polygon.
fn triangulation(
    polygon: &[Point2<f64>],
) -> Result<ConstrainedDelaunayTriangulation<Vertex>, NotSimple> {
    let n = polygon.len();
    if n < 3 || u32::try_from(n).is_err() {
        return Err(NotSimple::Degenerate);
    }
    let (lo, hi) = polygon.iter().fold(
        (
            Point2::new(f64::MAX, f64::MAX),
            Point2::new(f64::MIN, f64::MIN),
        ),
        |(lo, hi), p| (lo.inf(p), hi.sup(p)),
    );
    let size = (hi - lo).max();
    if !(size > 0.0 && size.is_finite()) {
        return Err(NotSimple::Degenerate);
    }
    // Below spade's smallest magnitude (about 1e-43) a coordinate is refused: such a
    // coordinate is the box's edge up to rounding.
    let unit = |v: f64| {
        let u = v / size;
        if u.abs() < 1e-30 {
            0.0
        } else {
            u
        }
    };
    let vertices: Vec<Vertex> = polygon
        .iter()
        .map(|p| Vertex(spade::Point2::new(unit(p.x - lo.x), unit(p.y - lo.y))))
        .collect();
    let edges: Vec<[usize; 2]> = (0..n).map(|i| [i, (i + 1) % n]).collect();
    let mut conflict: Option<usize> = None;
    let cdt = ConstrainedDelaunayTriangulation::<Vertex>::try_bulk_load_cdt(
        vertices,
        edges,
        |[from, to]| {
            let edge = if to == (from + 1) % n { from } else { to };
            conflict.get_or_insert(edge);
        },
    )
    .map_err(|_| NotSimple::Degenerate)?;
    if let Some(edge) = conflict {
        return Err(NotSimple::Edge(edge));
    }
    // Vertex order is kept by the bulk load; a lost vertex was a duplicate.
    if cdt.num_vertices() != n {
        return Err(NotSimple::Degenerate);
    }
    // An edge through another vertex is split there: that vertex has more than two.
    if cdt.num_constraints() != n {
        let crowded = cdt
            .vertices()
            .find(|v| v.out_edges().filter(|e| e.is_constraint_edge()).count() > 2);
        return Err(crowded.map_or(NotSimple::Degenerate, |v| NotSimple::Edge(v.fix().index())));
    }
    Ok(cdt)
}

/// Hertel–Mehlhorn merging of `triangles` (counter-clockwise) with pieces capped at `max`
/// vertices. Every directed edge of a piece is indexed, so the piece across a diagonal is
/// found in constant time.
fn merge_convex(polygon: &[Point2<f64>], triangles: Vec<[u32; 3]>, max: usize) -> Vec<Vec<u32>> {
    let mut pieces: Vec<Option<Vec<u32>>> =
        triangles.into_iter().map(|t| Some(t.to_vec())).collect();
    let mut owner: HashMap<(u32, u32), usize> = HashMap::default();
    for (i, piece) in pieces.iter().enumerate() {
        for edge in edges(piece.as_deref().unwrap_or_default()) {
            owner.insert(edge, i);
        }
    }
    for i in 0..pieces.len() {
        let mut k = 0;
        while let Some(piece) = pieces[i].as_ref().filter(|p| k < p.len()) {
            let (a, b) = (piece[k], piece[(k + 1) % piece.len()]);
            let merged = owner
                .get(&(b, a))
                .copied()
                .filter(|&j| j != i)
                .and_then(|j| {
                    Some((
                        j,
                        merged_piece(polygon, piece, pieces[j].as_ref()?, k, max)?,
                    ))
                });
            let Some((j, merged)) = merged else {
                k += 1;
                continue;
            };
            for edge in edges(piece).chain(edges(pieces[j].as_deref().unwrap_or_default())) {
                owner.remove(&edge);
            }
            for edge in edges(&merged) {
                owner.insert(edge, i);
            }
            pieces[j] = None;
            pieces[i] = Some(merged);
            k = 0;
        }
    }
    pieces.into_iter().flatten().collect()
}

/// `first` and `second` joined across `first`'s edge `k` (which `second` holds reversed),
/// when the result stays convex at both ends of that edge and has at most `max` vertices.
fn merged_piece(
    polygon: &[Point2<f64>],
    first: &[u32],
    second: &[u32],
    k: usize,
    max: usize,
) -> Option<Vec<u32>> {
    if first.len() + second.len() - 2 > max {
        return None;
    }
    let (n1, n2) = (first.len(), second.len());
    let (a, b) = (first[k], first[(k + 1) % n1]);
    let j = second.iter().position(|&v| v == b)?;
    // In `second` the edge runs b -> a: `second[j] = b`, `second[j + 1] = a`.
    let point = |v: u32| polygon[v as usize];
    let convex = |p: u32, q: u32, r: u32| {
        let (p, q, r) = (point(p), point(q), point(r));
        (q - p).perp(&(r - q)) >= 0.0
    };
    // At `a`: from the vertex before it in `first` to the vertex after it in `second`.
    let before_a = first[(k + n1 - 1) % n1];
    let after_a = second[(j + 2) % n2];
    // At `b`: from the vertex before it in `second` to the vertex after it in `first`.
    let before_b = second[(j + n2 - 1) % n2];
    let after_b = first[(k + 2) % n1];
    if !(convex(before_a, a, after_a) && convex(before_b, b, after_b)) {
        return None;
    }
    // `first` from b round to a, then `second` from a round to b, each end once.
    let mut merged = Vec::with_capacity(n1 + n2 - 2);
    merged.extend((0..n1 - 1).map(|i| first[(k + 1 + i) % n1]));
    merged.extend((0..n2 - 1).map(|i| second[(j + 1 + i) % n2]));
    Some(merged)
}

/// The directed edges of a piece.
fn edges(piece: &[u32]) -> impl Iterator<Item = (u32, u32)> + '_ {
    (0..piece.len()).map(move |i| (piece[i], piece[(i + 1) % piece.len()]))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::polygon::signed_area;
    use crate::geometry::test_shapes::crowded_star;

    fn area(polygon: &[Point2<f64>], piece: &[u32]) -> f64 {
        let xy: Vec<[f64; 2]> = piece
            .iter()
            .map(|&v| [polygon[v as usize].x, polygon[v as usize].y])
            .collect();
        signed_area(&xy)
    }

    fn is_convex_ccw(polygon: &[Point2<f64>], piece: &[u32]) -> bool {
        let n = piece.len();
        (0..n).all(|i| {
            let [p, q, r] = [i, (i + 1) % n, (i + 2) % n].map(|k| polygon[piece[k] as usize]);
            (q - p).perp(&(r - q)) >= -1e-12
        })
    }

    fn check_tiling(polygon: &[Point2<f64>], pieces: &[Vec<u32>], max: usize) {
        let xy: Vec<[f64; 2]> = polygon.iter().map(|p| [p.x, p.y]).collect();
        let total: f64 = pieces.iter().map(|p| area(polygon, p)).sum();
        assert!((total - signed_area(&xy)).abs() < 1e-9 * signed_area(&xy));
        for piece in pieces {
            assert!(piece.len() >= 3 && piece.len() <= max, "{piece:?}");
            assert!(area(polygon, piece) > 0.0);
            assert!(is_convex_ccw(polygon, piece), "{piece:?}");
        }
    }

    #[test]
    fn an_l_shape_becomes_two_convex_pieces() {
        let l = [
            [0.0, 0.0],
            [2.0, 0.0],
            [2.0, 1.0],
            [1.0, 1.0],
            [1.0, 2.0],
            [0.0, 2.0],
        ]
        .map(|[x, y]| Point2::new(x, y));
        let pieces = convex_partition(&l, 16).unwrap();
        check_tiling(&l, &pieces, 16);
        assert_eq!(pieces.len(), 2);
    }

    #[test]
    fn a_star_is_tiled_by_capped_convex_pieces() {
        for n in [10, 101, 2000] {
            let s = crowded_star(n);
            for max in [3, 4, 16] {
                let pieces = convex_partition(&s, max).unwrap();
                check_tiling(&s, &pieces, max);
            }
        }
    }

    #[test]
    fn a_convex_polygon_far_from_the_origin_is_merged() {
        let hexagon: Vec<Point2<f64>> = (0..6)
            .map(|i| {
                let a = std::f64::consts::TAU * i as f64 / 6.0;
                Point2::new(1e70 + 1e69 * a.cos(), -1e70 + 1e69 * a.sin())
            })
            .collect();
        let pieces = convex_partition(&hexagon, 16).unwrap();
        assert_eq!(pieces.len(), 1);
        assert_eq!(pieces[0].len(), 6);
    }

    #[test]
    fn crossing_edges_are_refused() {
        let bow_tie =
            [[0.0, 0.0], [1.0, 1.0], [1.0, 0.0], [0.0, 1.0]].map(|[x, y]| Point2::new(x, y));
        assert!(convex_partition(&bow_tie, 16).is_none());
    }
}
