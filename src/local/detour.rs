//! The head-on detour (ALGORITHM.md 4.2 B, paper Fig. 9 and 13): speed alone cannot avoid
//! an obstacle that comes along the robot's own path, so the robot re-plans a short path
//! with the same Static/GA, the obstacle's lane turned into a virtual obstacle, from its
//! current pose to a point of the global path beyond the obstacle, and rejoins there.
//!
//! The virtual obstacle is the stretch of the obstacle's line where the two would meet
//! ([`passing`]): from `clear_ahead` in front of the robot to where, by the time the robot
//! gets there, the obstacle has passed. The paper ends the detour at the obstacle's current
//! position; ending it just behind the passing point instead lets the robot rejoin a path
//! whose goal lies in the obstacle's line. Every detour is then checked in space and time
//! against the obstacle moving on ([`keeps_clear`]) before the robot takes it.

use parry2d_f64::na::{Point2, Vector2};
use parry2d_f64::query;

use crate::decision::Mover;
use crate::ga::GaConfig;
use crate::geometry::{Footprint, Pose2};
use crate::path::{PathLimits, Route};
use crate::planner::{plan_in, PlanRequest, PlanResult};
use crate::scenario::InitKind;
use crate::world::World;
use crate::Result;

/// How the robot passes an oncoming obstacle: the stretch of the obstacle's line it must
/// keep off (a virtual obstacle for the detour planner) and where it may come back.
#[derive(Debug, Clone, PartialEq)]
pub struct Passing {
    /// The rectangle (counter-clockwise) along the obstacle's line the robot must avoid.
    pub lane: Vec<Point2<f64>>,
    /// The point of the obstacle's line where the robot may rejoin it.
    pub rejoin: Point2<f64>,
}

/// The passing manoeuvre against an obstacle coming along the robot's line.
///
/// Along the obstacle's line, measured from the robot's front towards the obstacle, the
/// two meet near `x_m = G · v_r / (v_r + v_o)` (`G` the gap between their fronts). The
/// robot may be back on the line at `x_r = x_m + L_o + L_r + 2 margin + buffer`: by then
/// the obstacle's rear has passed it. So the robot keeps off the line from `clear_ahead`
/// to just short of `x_r`; beyond, the obstacle has already gone. Returns `None` when the
/// obstacle is already within `clear_ahead` (too late to leave its line).
pub fn passing(
    robot: &Mover,
    obstacle: &Mover,
    margin: f64,
    clear_ahead: f64,
    buffer: f64,
) -> Option<Passing> {
    let u = obstacle.pose.heading();
    let n = Vector2::new(-u.y, u.x);
    let o = obstacle.pose.position();
    let (rf, of) = (&robot.footprint, &obstacle.footprint);
    let robot_front = robot.pose.position() + robot.pose.heading() * (rf.length - rf.rear_overhang);
    // the robot's front projected on the obstacle's line; `on_line(a)` lies `a` towards
    // the obstacle from there
    let origin = o + u * (robot_front - o).dot(&u);
    let on_line = |a: f64| origin - u * a;
    let obstacle_front = o + u * (of.length - of.rear_overhang);
    let gap = (origin - obstacle_front).dot(&u);
    if gap <= clear_ahead + margin {
        return None;
    }
    let (v_r, v_o) = (robot.speed.max(0.1), obstacle.speed);
    let meet = gap * v_r / (v_r + v_o);
    let back = meet + of.length + rf.length + 2.0 * margin + buffer;
    let lane_end = (back - rf.length - margin - 0.5).max(clear_ahead + 0.5);
    let half = 0.5 * of.width + margin;
    let (a, b) = (on_line(clear_ahead), on_line(lane_end));
    Some(Passing {
        lane: vec![a - n * half, b - n * half, b + n * half, a + n * half],
        rejoin: on_line(back),
    })
}

/// Time step of [`keeps_clear`] (s).
const CLEARANCE_STEP: f64 = 0.05;

/// Whether a robot driving `route` from arc `s` at `speed` keeps `margin` from an
/// obstacle that keeps its heading and speed, over `horizon` seconds.
pub fn keeps_clear(
    route: &Route,
    s: f64,
    speed: f64,
    footprint: &Footprint,
    obstacle: &Mover,
    margin: f64,
    horizon: f64,
) -> bool {
    let dt = CLEARANCE_STEP;
    let (cuboid, other) = (footprint.cuboid(), obstacle.footprint.cuboid());
    let steps = (horizon / dt).ceil() as usize;
    (0..=steps).all(|k| {
        let t = k as f64 * dt;
        let pose = route.pose_at(s + speed * t);
        let d = obstacle.speed * t;
        let o = &obstacle.pose;
        let o_pose = Pose2::new(o.x + d * o.theta.cos(), o.y + d * o.theta.sin(), o.theta);
        let distance = query::distance(
            &footprint.isometry(&pose),
            &cuboid,
            &obstacle.footprint.isometry(&o_pose),
            &other,
        )
        .unwrap_or(0.0);
        distance >= margin
    })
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
