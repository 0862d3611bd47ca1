//! The head-on detour (docs/method.md §4.2 B, paper Fig. 9 and 13): speed alone cannot avoid
//! an obstacle that comes along the robot's own path, so the robot re-plans a short path
//! with the same Static/GA, the obstacle's lane turned into a virtual obstacle, from its
//! current pose to a point of the global path beyond the obstacle, and rejoins there.
//!
//! The virtual obstacle is the stretch of the obstacle's line where the two would meet
//! ([`passing`]): from `clear_ahead` in front of the robot to where, by the time the robot
//! gets there, the obstacle has passed. The paper ends the detour at the obstacle's current
//! position; ending it just behind the passing point instead lets the robot rejoin a path
//! whose goal lies in the obstacle's line. Every detour is then checked in space and time
//! against the obstacle moving on (`keeps_clear`, in the dynamic phase's contact queries)
//! before the robot takes it.

use parry2d_f64::na::{Point2, Vector2};

use crate::cancel::Cancel;
use crate::decision::Mover;
use crate::ga::GaConfig;
use crate::geometry::Pose2;
use crate::path::PathLimits;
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
/// to just short of `x_r` for a buffer of 2 robot lengths (`buffer` is in robot lengths);
/// beyond, the obstacle has already gone. A wider buffer moves only the rejoin point,
/// giving the detour more room to come back.
/// Returns `None` when the obstacle is already within `clear_ahead` (too late to leave its
/// line).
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
    // Lengths are in robot lengths (`unit`), so the manoeuvre is the same in any units.
    let unit = rf.length;
    let (v_r, v_o) = (robot.speed.max(MIN_SPEED * unit), obstacle.speed);
    let meet = gap * v_r / (v_r + v_o);
    // the obstacle's rear has passed the robot's front here
    let passed = meet + of.length + rf.length + 2.0 * margin;
    // the lane ends where it always would (with the least buffer, 1); a wider buffer
    // moves only the rejoin point, which leaves the detour more room to come back
    let lane_end = (passed + (LANE_BUFFER - 2.0) * unit - margin).max(clear_ahead + unit);
    let back = passed + buffer.max(LANE_BUFFER) * unit;
    let half = 0.5 * of.width + margin;
    let (a, b) = (on_line(clear_ahead), on_line(lane_end));
    Some(Passing {
        lane: vec![a - n * half, b - n * half, b + n * half, a + n * half],
        rejoin: on_line(back),
    })
}

/// The passing manoeuvre around an obstacle standing or creeping in the robot's way (a
/// stopped car, a slow one ahead): its rectangle, grown by `margin`, swept along its
/// heading over the time the robot at `cruise` needs to pass it, is the lane to keep off;
/// the robot may come back `buffer` robot lengths beyond the lane's far end along its own
/// heading. `None` when the robot is not faster than the obstacle's progress along the
/// robot's heading (it could never pass it).
pub fn passing_still(
    robot: &Mover,
    obstacle: &Mover,
    margin: f64,
    cruise: f64,
    buffer: f64,
) -> Option<Passing> {
    let (rf, of) = (&robot.footprint, &obstacle.footprint);
    let heading = robot.pose.heading();
    let u = obstacle.pose.heading();
    let progress = obstacle.speed * u.dot(&heading);
    if cruise <= progress.max(0.0) {
        return None;
    }
    let o = obstacle.pose.position();
    let gap = ((o - robot.pose.position()).dot(&heading)).max(0.0);
    // the robot's rear passes the obstacle's front after this long
    let pass_time = (gap + of.length + rf.length + 2.0 * margin) / (cruise - progress.max(0.0));
    let n = Vector2::new(-u.y, u.x);
    let half = 0.5 * of.width + margin;
    let rear = o - u * (of.rear_overhang + margin);
    let front = o + u * (of.length - of.rear_overhang + margin + obstacle.speed * pass_time);
    let lane = vec![
        rear - n * half,
        front - n * half,
        front + n * half,
        rear + n * half,
    ];
    let reach = lane
        .iter()
        .map(|p| (p - robot.pose.position()).dot(&heading))
        .fold(f64::NEG_INFINITY, f64::max);
    let rejoin = robot.pose.position() + heading * (reach + buffer.max(LANE_BUFFER) * rf.length);
    Some(Passing { lane, rejoin })
}

/// The pull-over for an obstacle that pursues the robot in its lane faster than the robot
/// may go: the stretch of the robot's own way that the pursuer sweeps while it catches up
/// and passes (from a robot length ahead of the robot's front, where the robot can have
/// left it, to the robot's front when the pursuer's rear has gone by, the robot at
/// `cruise`), as wide as the pursuer and on its line, is the lane to keep off;
/// the robot may come back `buffer` robot lengths beyond. `None` when the pursuer is not
/// faster than `cruise` along the robot's heading (it never passes).
pub fn passing_pursuer(
    robot: &Mover,
    pursuer: &Mover,
    margin: f64,
    cruise: f64,
    buffer: f64,
) -> Option<Passing> {
    let (rf, of) = (&robot.footprint, &pursuer.footprint);
    let heading = robot.pose.heading();
    let progress = pursuer.speed * pursuer.pose.heading().dot(&heading);
    if progress <= cruise {
        return None;
    }
    let r = robot.pose.position();
    let o = pursuer.pose.position();
    let behind = ((r - o).dot(&heading)).max(0.0);
    let pass_time = (behind + of.length + rf.length + 2.0 * margin) / (progress - cruise);
    let n = Vector2::new(-heading.y, heading.x);
    // the pursuer's line, beside the robot's reference point
    let offset = (o - r).dot(&n);
    let half = 0.5 * of.width + margin;
    // from a robot length ahead of its front: the robot must be able to start inside
    let start = r + heading * (2.0 * rf.length - rf.rear_overhang) + n * offset;
    let end =
        r + heading * (rf.length - rf.rear_overhang + margin + cruise * pass_time) + n * offset;
    let lane = vec![
        start - n * half,
        end - n * half,
        end + n * half,
        start + n * half,
    ];
    let rejoin = end - n * offset + heading * (buffer.max(LANE_BUFFER) * rf.length);
    Some(Passing { lane, rejoin })
}

/// The slowest an obstacle may go along the robot's way, as a share of the robot's cruise
/// speed, to be passed by a detour rather than followed.
pub const PASSABLE_SPEED: f64 = 0.5;

/// The buffer beyond the passing point that fixes where the lane ends, in robot lengths.
const LANE_BUFFER: f64 = 2.0;
/// The speed the meeting point is worked out for at least, in robot lengths per second (a
/// robot at a stand would meet the obstacle at its own front).
const MIN_SPEED: f64 = 0.2;

/// The distance travelled after `t` seconds by a robot that starts at `v0` and goes to
/// `cruise` at `accel` (or down at `decel`), then keeps it: how a detour is driven.
pub fn towards_cruise(v0: f64, cruise: f64, accel: f64, decel: f64) -> impl Fn(f64) -> f64 {
    let rate = if cruise >= v0 { accel } else { -decel };
    let ramp = if rate == 0.0 {
        0.0
    } else {
        (cruise - v0) / rate
    };
    move |t: f64| {
        let u = t.min(ramp);
        v0 * u + 0.5 * rate * u * u + cruise * (t - u)
    }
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

/// How far beside the lane the swerves' apex control points lie, beyond its half-width,
/// in robot lengths. A quadratic B-spline passes about halfway to an interior control
/// point, so these put the robot half a length to one and a half off the lane.
const SWERVE_OFFSETS: [f64; 4] = [1.6, 2.2, 1.0, 3.0];

/// Starting guesses for the detour's search: control polygons that leave along the start
/// heading, pass the lane on one side or the other with their interior points bowed out
/// beside it, and come back along the rejoin heading. `K` points each.
pub fn swerves(
    start: &Pose2,
    rejoin: &Pose2,
    lane: &[Point2<f64>],
    k: usize,
    robot_length: f64,
) -> Vec<Vec<Point2<f64>>> {
    if lane.len() != 4 || k < 5 {
        return Vec::new();
    }
    let across = lane[3] - lane[0];
    let half = 0.5 * across.norm();
    let Some(normal) = across.try_normalize(1e-12) else {
        return Vec::new();
    };
    let centre =
        Point2::from((lane[0].coords + lane[1].coords + lane[2].coords + lane[3].coords) / 4.0);
    let (a, b) = (start.position(), rejoin.position());
    let reach = 0.35 * (b - a).norm();
    let p1 = a + start.heading() * reach;
    let p3 = b - rejoin.heading() * reach;
    let mut out = Vec::new();
    for offset in SWERVE_OFFSETS {
        for side in [1.0, -1.0] {
            let apex = normal * (side * (half + offset * robot_length));
            let mut polygon = vec![a, p1];
            let inner = k - 4;
            for i in 1..=inner {
                // along p1 -> centre -> p3, bowed out most at the lane's centre
                let t = i as f64 / (inner + 1) as f64;
                let base = if t <= 0.5 {
                    p1 + (centre - p1) * (2.0 * t)
                } else {
                    centre + (p3 - centre) * (2.0 * t - 1.0)
                };
                polygon.push(base + apex * (std::f64::consts::PI * t).sin());
            }
            polygon.extend([p3, b]);
            out.push(polygon);
        }
    }
    out
}

/// Plans a detour from `start` to `rejoin` in `world` with `lane` as an extra obstacle,
/// the search started from the A* seeding and from [`swerves`] around the lane.
pub fn plan_detour(
    world: &World,
    start: Pose2,
    rejoin: Pose2,
    lane: Vec<Point2<f64>>,
    config: &DetourConfig,
    cancel: &Cancel,
) -> Result<PlanResult> {
    let guesses = swerves(
        &start,
        &rejoin,
        &lane,
        config.control_points,
        world.footprint().length,
    );
    let detour_world = world.with_extra_obstacles(&[lane], config.grid)?;
    let request = PlanRequest {
        start,
        goal: rejoin,
        control_points: config.control_points,
        limits: config.limits,
        samples: None,
        init: InitKind::Seeded,
        guesses,
        ga: config.ga.clone(),
    };
    plan_in(
        &detour_world,
        &request,
        &mut |_| std::ops::ControlFlow::Continue(()),
        cancel,
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::Footprint;
    use std::f64::consts::PI;

    fn head_on_pair() -> (Mover, Mover) {
        let fp = Footprint::new(0.5, 0.25, 0.075);
        let robot = Mover::new(Pose2::new(0.0, 0.0, 0.0), 1.0, fp);
        let obstacle = Mover::new(Pose2::new(10.0, 0.0, PI), 1.4, fp);
        (robot, obstacle)
    }

    #[test]
    fn a_wider_buffer_moves_the_rejoin_point_and_not_the_lane() {
        let (robot, obstacle) = head_on_pair();
        let one = passing(&robot, &obstacle, 0.1, 2.5, 2.0).unwrap();
        let three = passing(&robot, &obstacle, 0.1, 2.5, 6.0).unwrap();
        assert_eq!(one.lane, three.lane);
        assert!((three.rejoin.x - one.rejoin.x - 2.0).abs() < 1e-12);
        // the lane lies on the obstacle's line, from 2.5 ahead of the robot's front
        let front = 0.5 - 0.075;
        let xs: Vec<f64> = one.lane.iter().map(|p| p.x).collect();
        assert!((xs.iter().cloned().fold(f64::INFINITY, f64::min) - (front + 2.5)).abs() < 1e-12);
        assert!(one
            .lane
            .iter()
            .all(|p| (p.y.abs() - (0.125 + 0.1)).abs() < 1e-12));
        assert!(one.rejoin.x > xs.iter().cloned().fold(0.0, f64::max));
    }

    #[test]
    fn swerves_hold_the_end_poses_and_bow_out_on_both_sides_of_the_lane() {
        let (robot, obstacle) = head_on_pair();
        let pass = passing(&robot, &obstacle, 0.1, 2.5, 2.0).unwrap();
        let rejoin = Pose2::new(pass.rejoin.x, pass.rejoin.y, 0.0);
        for k in [5, 7] {
            let guesses = swerves(&robot.pose, &rejoin, &pass.lane, k, robot.footprint.length);
            assert_eq!(guesses.len(), 2 * SWERVE_OFFSETS.len());
            let mut sides = (0, 0);
            for g in &guesses {
                assert_eq!(g.len(), k);
                assert_eq!(g[0], robot.pose.position());
                assert_eq!(g[k - 1], rejoin.position());
                // the second and the last-but-one points on the heading rays (y = 0)
                assert!(g[1].y.abs() < 1e-12 && g[1].x > 0.0);
                assert!(g[k - 2].y.abs() < 1e-12 && g[k - 2].x < rejoin.x);
                let apex = g[1..k - 1]
                    .iter()
                    .max_by(|a, b| a.y.abs().total_cmp(&b.y.abs()))
                    .unwrap();
                assert!(apex.y.abs() >= 0.225 + 0.5 - 1e-12, "{g:?}");
                if apex.y > 0.0 {
                    sides.0 += 1
                } else {
                    sides.1 += 1
                }
            }
            assert_eq!(sides, (SWERVE_OFFSETS.len(), SWERVE_OFFSETS.len()));
        }
    }
}
