//! Planar geometry: the robot's footprint, polygons, the obstacle set and the world's
//! border, and the clearance queries the planner and the simulation ask of them.

pub mod bounds;
pub mod distance_field;
pub mod footprint;
pub mod obstacles;
pub mod polygon;

pub use bounds::Bounds;
pub use distance_field::DistanceField;
pub use footprint::{Footprint, Pose2};
pub use obstacles::{DecompositionError, ObstacleSet};

use parry2d_f64::na::{Point2, Vector2};

/// The clearance of a footprint among obstacles inside a rectangle: what the planner and
/// the simulation ask at every pose.
#[derive(Debug, Clone, Copy)]
pub struct Clearance<'a> {
    /// The obstacles.
    pub obstacles: &'a ObstacleSet,
    /// A distance field of `obstacles`, to skip exact queries far from them.
    pub field: Option<&'a DistanceField>,
    /// The world's rectangle, whose outside is an obstacle.
    pub bounds: &'a Bounds,
    /// The robot's rectangle.
    pub footprint: &'a Footprint,
}

impl Clearance<'_> {
    /// The distance from the footprint at `pose` to the nearest obstacle or the border,
    /// 0 when touching or overlapping; any value of `cutoff` or more is reported as
    /// `cutoff` (obstacles farther away are not measured).
    pub fn at(&self, pose: &Pose2, cutoff: f64) -> f64 {
        self.at_heading(&pose.position(), &pose.heading(), cutoff)
    }

    /// [`Clearance::at`] for a reference point and a unit heading vector (no angle needed).
    pub fn at_heading(&self, position: &Point2<f64>, heading: &Vector2<f64>, cutoff: f64) -> f64 {
        let fp = self.footprint;
        let border = self
            .bounds
            .border_distance(&fp.corners_at(position, heading));
        let cutoff = cutoff.min(border);
        if let Some(field) = self.field {
            let centre = position + heading * fp.center_offset();
            if field.lower_bound(&centre) - fp.circumradius() >= cutoff {
                return cutoff;
            }
        }
        self.obstacles
            .distance_below(&fp.isometry_at(position, heading), &fp.cuboid(), cutoff)
            .unwrap_or(cutoff)
    }
}
