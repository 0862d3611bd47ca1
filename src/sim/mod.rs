//! The dynamic phase (docs/method.md §1 and §4): the robot drives its global path
//! among moving obstacles in fixed time steps, senses them, assesses each one with the
//! decision algorithm and lets the local planner pick its speed or a detour.
//!
//! Kinematics (paper eq. 1): the robot follows its route exactly, heading along the
//! tangent, steering `φ = atan(l κ)` from the route's curvature; only its speed is a
//! control, `0 ≤ u ≤ u_max`, changed at most by `max_accel` / `max_decel`. Moving
//! obstacles appear at `(x, y)` at `t0` and keep their heading and speed (Assumption 5),
//! or replay a recorded trajectory; the robot senses their present poses and estimates
//! their velocities ([`sensing`]), it never reads their future.
//! The robot senses an obstacle once their reference points are within `sensor_range`,
//! and re-senses it every step. Every step the robot's rectangle is checked against every
//! obstacle, moving (oriented boxes through parry) and static, and a collision is reported
//! as it happened: the simulation stops there.

mod detour;
mod escape;
mod manoeuvre;
mod replan;
mod result;
pub mod safety;
pub mod sensing;
mod stepper;

pub use crate::path::Route;
pub use result::{AssessmentTrack, Event, EventKind, LocalPath, Outcome, SimResult, Track};

use crate::cancel::Cancel;
use crate::geometry::Pose2;
use crate::planner::PlanResult;
use crate::scenario::{MovingObstacle, Scenario, TrajectoryPoint};
use crate::world::World;
use crate::{Error, Result};
use stepper::Stepper;

/// Plans the global path of a scenario, then simulates it.
///
/// # Example
///
/// The crossing of `scenarios/crossing.json`: the robot reaches the crossing first and
/// accelerates through it.
///
/// ```
/// let file = concat!(env!("CARGO_MANIFEST_DIR"), "/scenarios/crossing.json");
/// let mut scenario = bumpsurf::scenario::Scenario::load(file)?;
/// scenario.planner.generations = 30; // a straight path needs few
/// let run = bumpsurf::sim::simulate(&scenario)?;
/// assert!(run.reached_goal && !run.collided);
/// assert!(run.events.iter().any(|e| e.kind == bumpsurf::sim::EventKind::Accelerate));
/// println!("{}", run.report()); // what `bumpsurf simulate` prints
/// # Ok::<(), bumpsurf::Error>(())
/// ```
pub fn simulate(scenario: &Scenario) -> Result<SimResult> {
    simulate_cancellable(scenario, None, &Cancel::new())
}

/// [`simulate`] (or, with `global`, [`simulate_with_plan`]) that `cancel` may stop: it is
/// looked at for every scored piece of the global plan and of a detour, and every step of
/// the run; once raised the call ends with [`Error::Interrupted`] (how the Python face
/// heeds Ctrl-C).
pub fn simulate_cancellable(
    scenario: &Scenario,
    global: Option<PlanResult>,
    cancel: &Cancel,
) -> Result<SimResult> {
    let started = std::time::Instant::now();
    let global = match global {
        Some(global) => global,
        None => crate::planner::plan_with_observer(
            scenario,
            &mut |_| std::ops::ControlFlow::Continue(()),
            cancel,
        )?,
    };
    let mut result = drive(scenario, global, cancel)?;
    result.elapsed_s = started.elapsed().as_secs_f64();
    Ok(result)
}

/// The obstacle's pose at time `t`, `None` before it appears (and, for a recorded one,
/// after its last point).
pub fn mover_pose(m: &MovingObstacle, t: f64) -> Option<Pose2> {
    if let Some(points) = &m.trajectory {
        return trajectory_pose(points, t);
    }
    (t >= m.t0).then(|| {
        let d = m.speed * (t - m.t0);
        Pose2::new(m.x + d * m.theta.cos(), m.y + d * m.theta.sin(), m.theta)
    })
}

/// A recorded trajectory's pose at `t`: linear in position between its points, the
/// heading along the shorter arc; `None` outside its first and last times.
fn trajectory_pose(points: &[TrajectoryPoint], t: f64) -> Option<Pose2> {
    let (first, last) = (points.first()?, points.last()?);
    if !(t >= first.t && t <= last.t) {
        return None;
    }
    // the last point with p.t <= t
    let i = points.partition_point(|p| p.t <= t).saturating_sub(1);
    let a = &points[i];
    let Some(b) = points.get(i + 1) else {
        return Some(Pose2::new(a.x, a.y, a.theta));
    };
    let f = (t - a.t) / (b.t - a.t);
    let turn = (b.theta - a.theta + std::f64::consts::PI).rem_euclid(std::f64::consts::TAU)
        - std::f64::consts::PI;
    Some(Pose2::new(
        a.x + f * (b.x - a.x),
        a.y + f * (b.y - a.y),
        a.theta + f * turn,
    ))
}

/// Simulates a scenario along an already planned global path.
pub fn simulate_with_plan(scenario: &Scenario, global: PlanResult) -> Result<SimResult> {
    drive(scenario, global, &Cancel::new())
}

/// Drives `global` in `scenario`, looking at `cancel` every step.
fn drive(scenario: &Scenario, global: PlanResult, cancel: &Cancel) -> Result<SimResult> {
    let started = std::time::Instant::now();
    // A plan of another scenario would be driven from the wrong start.
    if let Some(path) = &global.path {
        crate::planner::check_solves(scenario, &path.control_points)
            .map_err(|e| Error::argument("plan", format!("is not a plan of this scenario: {e}")))?;
    }
    let world = World::new(scenario)?;
    let mut sim = Stepper::new(scenario, &world, cancel, global.clone());
    let Some(path) = global.path.as_ref().filter(|p| p.evaluation.feasible) else {
        sim.result.outcome = Outcome::NoPath;
        sim.result.elapsed_s = started.elapsed().as_secs_f64();
        return Ok(sim.result);
    };
    let global_route = Route::from_control_points(&path.control_points, sim.route_spacing())?;
    sim.run(global_route)?;
    sim.result.elapsed_s = started.elapsed().as_secs_f64();
    Ok(sim.result)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_recorded_mover_is_interpolated_and_absent_outside_its_times() {
        let point = |t: f64, x: f64, theta: f64| TrajectoryPoint {
            t,
            x,
            y: 0.0,
            theta,
            speed: None,
        };
        // the heading crosses ±π: the shorter way round, not through 0
        let m = MovingObstacle::recorded(
            vec![point(1.0, 0.0, 3.0), point(3.0, 4.0, -3.0)],
            (None, None, None),
        );
        assert_eq!(m.speed, 2.0);
        assert!(mover_pose(&m, 0.99).is_none() && mover_pose(&m, 3.01).is_none());
        let mid = mover_pose(&m, 2.0).unwrap();
        assert!((mid.x - 2.0).abs() < 1e-12);
        let turned = mid.theta.rem_euclid(std::f64::consts::TAU);
        assert!(
            (turned - std::f64::consts::PI).abs() < 1e-12,
            "{}",
            mid.theta
        );
        assert_eq!(mover_pose(&m, 3.0).unwrap().x, 4.0);
    }
}
