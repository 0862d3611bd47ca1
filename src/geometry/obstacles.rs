//! Static obstacles as parry shapes, with a bounding-volume hierarchy as the broad phase.
//!
//! A polygon, convex or not, is split into convex pieces (a constrained Delaunay
//! triangulation merged by Hertel–Mehlhorn, [`super::convex_partition`]); every piece of every polygon goes into one parry
//! [`Compound`], whose BVH prunes the pieces that cannot be nearest, so a distance query
//! costs about the logarithm of the number of pieces rather than their count.
//!
//! Distances are exact separation distances between convex shapes (GJK on polygons):
//! overlapping shapes are at distance 0, and penetration depth is never reported.

use parry2d_f64::bounding_volume::{Aabb, BoundingVolume};
use parry2d_f64::na::{Isometry2, Point2};
use parry2d_f64::partitioning::BvhNode;
use parry2d_f64::query::{self, PointQuery};
use parry2d_f64::shape::{Compound, ConvexPolygon, Polyline, Shape, SharedShape};

use super::convex_partition::convex_partition;
use super::polygon::{is_convex, signed_area};

/// Why a polygon could not become a set of convex pieces.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("polygon {index} could not be split into convex pieces")]
pub struct DecompositionError {
    /// Index of the polygon in the list given to [`ObstacleSet::new`].
    pub index: usize,
}

/// A set of polygonal obstacles ready for distance queries.
#[derive(Clone)]
pub struct ObstacleSet {
    polygons: Vec<Vec<Point2<f64>>>,
    boundaries: Vec<Polyline>,
    aabbs: Vec<Aabb>,
    /// All convex pieces, `None` when there are no obstacles (parry's BVH needs one leaf).
    compound: Option<Compound>,
    /// For every piece of `compound`, the index of the polygon it belongs to.
    owner: Vec<usize>,
}

impl std::fmt::Debug for ObstacleSet {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ObstacleSet")
            .field("polygons", &self.polygons.len())
            .field("pieces", &self.owner.len())
            .finish()
    }
}

impl ObstacleSet {
    /// Builds the set from simple polygons (either orientation; validated by the caller).
    pub fn new(polygons: Vec<Vec<Point2<f64>>>) -> Result<Self, DecompositionError> {
        let polygons: Vec<Vec<Point2<f64>>> = polygons.into_iter().map(counter_clockwise).collect();
        let mut pieces = Vec::new();
        let mut owner = Vec::new();
        for (index, polygon) in polygons.iter().enumerate() {
            for piece in convex_pieces(polygon).ok_or(DecompositionError { index })? {
                pieces.push((Isometry2::identity(), SharedShape::new(piece)));
                owner.push(index);
            }
        }
        let boundaries = polygons.iter().map(|p| closed_polyline(p)).collect();
        let aabbs = polygons
            .iter()
            .map(|p| Aabb::from_points(p.iter().copied()))
            .collect();
        let compound = (!pieces.is_empty()).then(|| Compound::new(pieces));
        Ok(ObstacleSet {
            polygons,
            boundaries,
            aabbs,
            compound,
            owner,
        })
    }

    /// An empty set.
    pub fn empty() -> Self {
        ObstacleSet {
            polygons: Vec::new(),
            boundaries: Vec::new(),
            aabbs: Vec::new(),
            compound: None,
            owner: Vec::new(),
        }
    }

    /// The polygons, counter-clockwise.
    pub fn polygons(&self) -> &[Vec<Point2<f64>>] {
        &self.polygons
    }

    /// How many polygons.
    pub fn len(&self) -> usize {
        self.polygons.len()
    }

    /// Whether there are none.
    pub fn is_empty(&self) -> bool {
        self.polygons.is_empty()
    }

    /// The convex pieces, each with the index of its polygon.
    pub fn pieces(&self) -> impl Iterator<Item = (usize, &ConvexPolygon)> + '_ {
        self.compound.iter().flat_map(move |c| {
            c.shapes().iter().zip(&self.owner).map(|((_, s), &o)| {
                let piece = s.as_convex_polygon().expect("pieces are convex polygons");
                (o, piece)
            })
        })
    }

    /// The indices (in the order of [`ObstacleSet::pieces`]) of the pieces whose bounding
    /// boxes meet `aabb`, found through the BVH in about logarithmic time each.
    pub fn pieces_meeting<'a>(&'a self, aabb: &'a Aabb) -> impl Iterator<Item = usize> + 'a {
        self.compound
            .iter()
            .flat_map(move |c| c.bvh().intersect_aabb(aabb).map(|leaf| leaf as usize))
    }

    /// The smallest distance from `shape` at `pose` to any obstacle: 0 when they touch or
    /// overlap, `f64::INFINITY` when the set is empty.
    pub fn distance(&self, pose: &Isometry2<f64>, shape: &dyn Shape) -> f64 {
        self.distance_below(pose, shape, f64::INFINITY)
            .unwrap_or(f64::INFINITY)
    }

    /// The smallest distance from `shape` at `pose` to any obstacle if it is below
    /// `cutoff`, `None` otherwise.
    ///
    /// # Performance
    /// Pieces whose bounding box is `cutoff` or farther are never measured, so a small
    /// cutoff (the safety distance, say) makes most queries in open space nearly free.
    pub fn distance_below(
        &self,
        pose: &Isometry2<f64>,
        shape: &dyn Shape,
        cutoff: f64,
    ) -> Option<f64> {
        let compound = self.compound.as_ref()?;
        let shape_aabb = shape.compute_aabb(pose);
        let shift = -shape_aabb.center().coords;
        let margin = shape_aabb.half_extents();
        let parts = compound.shapes();
        compound
            .bvh()
            .find_best(
                cutoff,
                |node: &BvhNode, _| {
                    Aabb::new(node.mins() + shift - margin, node.maxs() + shift + margin)
                        .distance_to_origin()
                },
                |part, _| {
                    let (_, piece) = &parts[part as usize];
                    query::distance(&Isometry2::identity(), piece.as_ref(), pose, shape).ok()
                },
            )
            .map(|(_, d)| d)
    }

    /// The nearest point of every piece within `cutoff` of `shape` at `pose`, with the
    /// shape's own nearest point (the same point twice where they touch or overlap).
    pub fn nearest_points_within(
        &self,
        pose: &Isometry2<f64>,
        shape: &dyn Shape,
        cutoff: f64,
    ) -> Vec<(Point2<f64>, Point2<f64>)> {
        let Some(compound) = self.compound.as_ref() else {
            return Vec::new();
        };
        let aabb = shape.compute_aabb(pose).loosened(cutoff);
        let parts = compound.shapes();
        let identity = Isometry2::identity();
        compound
            .bvh()
            .intersect_aabb(&aabb)
            .filter_map(|leaf| {
                let (_, piece) = &parts[leaf as usize];
                match query::closest_points(&identity, piece.as_ref(), pose, shape, cutoff) {
                    Ok(query::ClosestPoints::WithinMargin(a, b)) => Some((a, b)),
                    Ok(query::ClosestPoints::Intersecting) => {
                        let c = pose.translation.vector.into();
                        Some((c, c))
                    }
                    _ => None,
                }
            })
            .collect()
    }

    /// Whether `point` lies inside (or on) some obstacle.
    pub fn contains_point(&self, point: &Point2<f64>) -> bool {
        self.compound
            .as_ref()
            .is_some_and(|c| c.contains_point(&Isometry2::identity(), point))
    }

    /// Distance from `point` to the nearest obstacle (0 inside one).
    pub fn distance_to_point(&self, point: &Point2<f64>) -> f64 {
        self.compound.as_ref().map_or(f64::INFINITY, |c| {
            c.distance_to_point(&Isometry2::identity(), point, true)
        })
    }

    /// How deep `point` lies inside the obstacles: the largest, over the polygons that
    /// contain it, of its distance to that polygon's boundary; 0 outside every obstacle.
    pub fn depth(&self, point: &Point2<f64>) -> f64 {
        let identity = Isometry2::identity();
        let mut deepest = 0.0_f64;
        for (i, polygon) in self.polygons.iter().enumerate() {
            if self.aabbs[i].contains_local_point(point) && point_in_polygon(polygon, point) {
                let d = self.boundaries[i].distance_to_point(&identity, point, false);
                deepest = deepest.max(d);
            }
        }
        deepest
    }

    /// Distance from `point` to the boundary of polygon `index` (inside or out).
    pub fn boundary_distance(&self, index: usize, point: &Point2<f64>) -> f64 {
        self.boundaries[index].distance_to_point(&Isometry2::identity(), point, false)
    }

    /// The bounding box of polygon `index`.
    pub fn aabb(&self, index: usize) -> &Aabb {
        &self.aabbs[index]
    }
}

/// The polygon's vertices in counter-clockwise order.
fn counter_clockwise(polygon: Vec<Point2<f64>>) -> Vec<Point2<f64>> {
    let xy: Vec<[f64; 2]> = polygon.iter().map(|p| [p.x, p.y]).collect();
    if signed_area(&xy) < 0.0 {
        polygon.into_iter().rev().collect()
    } else {
        polygon
    }
}

/// The most vertices of one convex piece: a larger one is cut ([`split_convex`]), so that a
/// distance query (GJK, linear in the vertices) stays cheap and the BVH prunes the rest.
pub const MAX_PIECE_VERTICES: usize = 16;

/// Convex pieces covering a counter-clockwise simple polygon exactly, none with more than
/// [`MAX_PIECE_VERTICES`] vertices.
fn convex_pieces(polygon: &[Point2<f64>]) -> Option<Vec<ConvexPolygon>> {
    let xy: Vec<[f64; 2]> = polygon.iter().map(|p| [p.x, p.y]).collect();
    let convex: Vec<Vec<Point2<f64>>> = if is_convex(&xy) {
        vec![polygon.to_vec()]
    } else {
        convex_partition(polygon, MAX_PIECE_VERTICES)?
            .into_iter()
            .map(|piece| piece.into_iter().map(|v| polygon[v as usize]).collect())
            .collect()
    };
    // Every vertex kept: parry's `from_convex_polyline` drops vertices whose edges turn by
    // less than about 1e-4 rad, which would shave a fine polygon (and can leave none).
    convex
        .iter()
        .flat_map(|piece| split_convex(piece, MAX_PIECE_VERTICES))
        .map(ConvexPolygon::from_convex_polyline_unmodified)
        .collect()
}

/// A convex polygon cut into pieces of at most `max` (≥ 3) vertices that stay local: runs
/// of `max` consecutive vertices, each closed by its chord, around an inner polygon of the
/// runs' ends, itself cut the same way. (A fan from one vertex would make long slivers
/// whose boxes all overlap, which the BVH cannot prune.)
fn split_convex(polygon: &[Point2<f64>], max: usize) -> Vec<Vec<Point2<f64>>> {
    let n = polygon.len();
    if n <= max {
        return vec![polygon.to_vec()];
    }
    let mut pieces = Vec::new();
    let mut inner = Vec::new();
    let mut start = 0;
    while start < n {
        let end = (start + max - 1).min(n);
        if end - start >= 2 {
            pieces.push((start..=end).map(|k| polygon[k % n]).collect());
        }
        inner.push(polygon[start]);
        start = end;
    }
    if inner.len() >= 3 {
        pieces.extend(split_convex(&inner, max));
    }
    pieces
}

fn closed_polyline(polygon: &[Point2<f64>]) -> Polyline {
    let n = polygon.len() as u32;
    let indices = (0..n).map(|i| [i, (i + 1) % n]).collect();
    Polyline::new(polygon.to_vec(), Some(indices))
}

/// Even-odd rule; points on the boundary may go either way (their depth is 0 anyway).
pub fn point_in_polygon(polygon: &[Point2<f64>], p: &Point2<f64>) -> bool {
    let mut inside = false;
    let n = polygon.len();
    let mut j = n - 1;
    for i in 0..n {
        let (a, b) = (polygon[i], polygon[j]);
        if (a.y > p.y) != (b.y > p.y) {
            let x = a.x + (p.y - a.y) * (b.x - a.x) / (b.y - a.y);
            if p.x < x {
                inside = !inside;
            }
        }
        j = i;
    }
    inside
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::test_shapes::ring;
    use parry2d_f64::na::Vector2;
    use parry2d_f64::shape::Cuboid;

    fn square(x0: f64, y0: f64, s: f64) -> Vec<Point2<f64>> {
        vec![
            Point2::new(x0, y0),
            Point2::new(x0 + s, y0),
            Point2::new(x0 + s, y0 + s),
            Point2::new(x0, y0 + s),
        ]
    }

    #[test]
    fn distance_to_an_axis_aligned_box() {
        let set = ObstacleSet::new(vec![square(2.0, 0.0, 1.0)]).unwrap();
        let cuboid = Cuboid::new(Vector2::new(0.5, 0.25));
        let d = set.distance(&Isometry2::translation(0.0, 0.5), &cuboid);
        assert!((d - 1.5).abs() < 1e-12, "{d}");
        assert_eq!(
            set.distance_below(&Isometry2::translation(0.0, 0.5), &cuboid, 1.0),
            None
        );
    }

    #[test]
    fn a_large_convex_polygon_is_cut_into_small_pieces_that_cover_it() {
        let n = 1000;
        let circle = ring(n);
        let set = ObstacleSet::new(vec![circle]).unwrap();
        let pieces: Vec<_> = set.pieces().collect();
        assert!(pieces.len() > n / MAX_PIECE_VERTICES);
        assert!(pieces
            .iter()
            .all(|(_, p)| p.points().len() <= MAX_PIECE_VERTICES));
        let area: f64 = pieces
            .iter()
            .map(|(_, p)| {
                let xy: Vec<[f64; 2]> = p.points().iter().map(|q| [q.x, q.y]).collect();
                signed_area(&xy).abs()
            })
            .sum();
        let expected = 0.5 * n as f64 * 4.0 * (std::f64::consts::TAU / n as f64).sin();
        assert!(
            (area - expected).abs() < 1e-9 * expected,
            "{area} {expected}"
        );
        for k in 0..200 {
            let p = Point2::new(2.0 + 0.03 * k as f64, 5.1);
            let inside = (p - Point2::new(5.0, 5.0)).norm() < 2.0 - 1e-3;
            let outside = (p - Point2::new(5.0, 5.0)).norm() > 2.0;
            if inside {
                assert!(set.contains_point(&p));
            }
            if outside {
                assert!(!set.contains_point(&p));
            }
        }
    }

    #[test]
    fn non_convex_polygon_is_covered_by_its_pieces() {
        // An L shape, clockwise on purpose.
        let l = vec![
            Point2::new(0.0, 0.0),
            Point2::new(0.0, 2.0),
            Point2::new(1.0, 2.0),
            Point2::new(1.0, 1.0),
            Point2::new(2.0, 1.0),
            Point2::new(2.0, 0.0),
        ];
        let set = ObstacleSet::new(vec![l]).unwrap();
        assert!(set.contains_point(&Point2::new(0.5, 1.5)));
        assert!(!set.contains_point(&Point2::new(1.5, 1.5)));
        let d = set.distance_to_point(&Point2::new(1.5, 1.5));
        assert!((d - 0.5).abs() < 1e-12);
        assert!((set.depth(&Point2::new(0.5, 0.5)) - 0.5).abs() < 1e-12);
        assert_eq!(set.depth(&Point2::new(1.5, 1.5)), 0.0);
    }
}
