//! The head-on detour (ALGORITHM.md 4.2 B, paper Fig. 9 and 13): speed alone cannot avoid
//! an obstacle that comes along the robot's own path, so the robot re-plans a short path
//! with the same Static/GA, the obstacle's lane turned into a virtual obstacle, from its
//! current pose to a point of the global path beyond the obstacle, and rejoins there.
//!
//! The lane is the rectangle the obstacle sweeps while it approaches: from its rear (less
//! the safety margin) towards the robot, as wide as the obstacle plus the margin on each
//! side, stopping `clear_ahead` short of the robot's front so the robot's own pose is free.
//! A fair player (Assumption 5) stays in that lane, so a detour that keeps `d_safe` from
//! it cannot meet the obstacle there.

use parry2d_f64::na::Point2;

use crate::decision::Mover;
use crate::ga::GaConfig;
use crate::geometry::Pose2;
use crate::path::PathLimits;
use crate::planner::{plan_in, PlanRequest, PlanResult};
use crate::scenario::InitKind;
use crate::world::World;
use crate::Result;

/// The rectangle (counter-clockwise) the obstacle will sweep towards the robot, or `None`
/// when the obstacle is already within `clear_ahead` of the robot's front (too late to
/// leave the lane).
pub fn lane_ahead(
    robot: &Mover,
    obstacle: &Mover,
    margin: f64,
    clear_ahead: f64,
) -> Option<Vec<Point2<f64>>> {
    let u = obstacle.pose.heading();
    let n = parry2d_f64::na::Vector2::new(-u.y, u.x);
    let o = obstacle.pose.position();
    let of = &obstacle.footprint;
    let at = |p: Point2<f64>| (p - o).dot(&u);
    let rear = -of.rear_overhang - margin;
    let front = of.length - of.rear_overhang;
    let robot_front = robot.pose.position()
        + robot.pose.heading() * (robot.footprint.length - robot.footprint.rear_overhang);
    let end = at(robot_front) - clear_ahead;
    if end <= front + margin {
        return None;
    }
    let half = 0.5 * of.width + margin;
    Some(vec![
        o + u * rear - n * half,
        o + u * end - n * half,
        o + u * end + n * half,
        o + u * rear + n * half,
    ])
}

/// The GA settings of a detour.
#[derive(Debug, Clone)]
pub struct DetourConfig {
    /// Control points of the detour (the paper's 5).
    pub control_points: usize,
    /// Curvature and clearance bounds (the global path's).
    pub limits: PathLimits,
    /// The genetic algorithm's settings (small population and few generations).
    pub ga: GaConfig,
    /// Grid of the detour world's Bump-Surface.
    pub grid: usize,
}

/// Plans a detour from `start` to `rejoin` in `world` with `lane` as an extra obstacle.
pub fn plan_detour(
    world: &World,
    start: Pose2,
    rejoin: Pose2,
    lane: Vec<Point2<f64>>,
    config: &DetourConfig,
) -> Result<PlanResult> {
    let detour_world = world.with_extra_obstacles(&[lane], config.grid)?;
    let request = PlanRequest {
        start,
        goal: rejoin,
        control_points: config.control_points,
        limits: config.limits,
        samples: None,
        init: InitKind::Seeded,
        ga: config.ga.clone(),
    };
    plan_in(&detour_world, &request, &mut |_| {
        std::ops::ControlFlow::Continue(())
    })
}
