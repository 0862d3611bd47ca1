//! Planar geometry: the robot's footprint, polygons, the obstacle set and the world's
//! border, and the clearance queries the planner and the simulation ask of them.

pub mod bounds;
pub mod footprint;
pub mod obstacles;
pub mod polygon;

pub use bounds::Bounds;
pub use footprint::{Footprint, Pose2};
pub use obstacles::{DecompositionError, ObstacleSet};

use parry2d_f64::shape::Cuboid;

/// Clearance of a footprint at a pose: the distance from its rectangle to the nearest
/// obstacle or the border of `bounds`, 0 when touching or overlapping; any value of
/// `cutoff` or more is reported as `cutoff` (obstacles farther away are not measured).
pub fn footprint_clearance(
    obstacles: &ObstacleSet,
    bounds: &Bounds,
    footprint: &Footprint,
    pose: &Pose2,
    cutoff: f64,
) -> f64 {
    let border = bounds.border_distance(&footprint.corners(pose));
    let cutoff = cutoff.min(border);
    let cuboid: Cuboid = footprint.cuboid();
    obstacles
        .distance_below(&footprint.isometry(pose), &cuboid, cutoff)
        .unwrap_or(cutoff)
}
