//! A move of a car-like robot's staging (docs/fleet.md, "reversing" and "turning in
//! several moves"): an arc of a circle, or a straight, driven forward or backing, from
//! rest to rest. The fleet plans them (`fleet::reversing`, `fleet::manoeuvre`); a run
//! drives them (`sim::legs`).

use std::f64::consts::PI;

use super::Route;
use crate::geometry::Pose2;
use crate::Result;

/// One move of a robot's staging out of its start or into its goal: its reference point
/// drives `length` from `from`, forward or backing, along an arc whose heading turns by
/// `curvature` per unit driven (0: a straight). The method's straight reversing leg is a
/// move backing at curvature 0; a turn in several moves (`fleet::manoeuvre`) alternates
/// forward and backing arcs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StagingMove {
    /// Where it starts.
    pub from: Pose2,
    /// Where it ends.
    pub to: Pose2,
    /// Whether the robot backs along it.
    pub reverse: bool,
    /// The signed turn of the heading per unit of arc driven.
    pub curvature: f64,
    /// The arc its reference point drives.
    pub length: f64,
}

impl StagingMove {
    /// The straight reversing leg from `from` back to `to` (the same heading).
    pub fn straight_back(from: Pose2, to: Pose2) -> Self {
        StagingMove {
            from,
            to,
            reverse: true,
            curvature: 0.0,
            length: (to.position() - from.position()).norm(),
        }
    }

    /// The move from `from` driving `length` (backing where `reverse`) at `curvature`.
    pub fn driven(from: Pose2, reverse: bool, curvature: f64, length: f64) -> Self {
        let to = pose_along(&from, reverse, curvature, length);
        StagingMove {
            from,
            to,
            reverse,
            curvature,
            length,
        }
    }

    /// The robot's pose after driving `s` of it.
    pub fn pose_at(&self, s: f64) -> Pose2 {
        if self.curvature == 0.0 && s >= self.length {
            return self.to;
        }
        pose_along(&self.from, self.reverse, self.curvature, s)
    }

    /// The route its reference point drives, in the direction it is driven: a straight
    /// as the quadratic B-spline of its two ends sampled every `spacing`, an arc exactly
    /// at its samples, a quarter of `spacing` apart (the chord between two strays from
    /// the arc by `κ (spacing / 4)² / 8`).
    pub fn route(&self, spacing: f64) -> Result<Route> {
        let (a, b) = (self.from.position(), self.to.position());
        if self.curvature == 0.0 {
            return Route::from_control_points(&[a, a + (b - a) * 0.5, b], spacing);
        }
        let travel = if self.reverse {
            Pose2::new(self.from.x, self.from.y, self.from.theta + PI)
        } else {
            self.from
        };
        Ok(Route::arc(
            &travel,
            self.curvature,
            self.length,
            0.25 * spacing,
        ))
    }

    /// Whether it is a straight backing leg (what a robot deciding alone can drive).
    pub fn is_straight_back(&self) -> bool {
        self.reverse && self.curvature == 0.0
    }
}

/// The pose after driving `s` from `from` at `curvature`, backing where `reverse`: a
/// robot backing moves as the robot turned end for end drives forward, its heading
/// turning at the same rate.
pub fn pose_along(from: &Pose2, reverse: bool, curvature: f64, s: f64) -> Pose2 {
    if !reverse {
        return from.driven(curvature, s);
    }
    let turned = Pose2::new(from.x, from.y, from.theta + PI);
    let p = turned.driven(curvature, s);
    Pose2::new(p.x, p.y, p.theta - PI)
}
