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

mod arrival;
mod carry_out;
mod contact;
mod decide;
mod detour;
mod driven;
mod driver;
mod escape;
mod event;
mod event_data;
mod event_json;
mod event_text;
mod execute;
#[cfg(test)]
mod guard_tests;
mod handoff;
mod intent;
mod legs;
mod manoeuvre;
mod memory;
mod motion;
mod passive;
mod profile;
mod reciprocal;
mod replan;
mod result;
pub mod safety;
mod schedule;
mod search;
pub mod sensing;
mod settings;
mod state;
mod step;
mod timetable;
mod traffic;
mod trap;
mod unblock;
mod way_out;

pub use crate::path::Route;
pub use event::{Event, What};
pub use event_data::{
    DetourFailure, EscapeWhy, EventKind, GlobalPathFailure, Manoeuvre, Replanned, ResumeWhy,
    SpeedCause, SpeedCommand, Unavoidable, UnavoidableCause,
};
pub use manoeuvre::Policy;
pub use motion::mover_pose;
pub use result::{AssessmentTrack, LocalPath, Outcome, SimResult, Track};

use crate::cancel::Cancel;
use crate::planner::PlanResult;
use crate::scenario::Scenario;
use crate::world::{World, WorldInputs};
use crate::{Error, Result};
pub(crate) use arrival::hold_short_at;
pub use legs::REVERSE_SPEED;
pub(crate) use state::{HoldFor, Stepper, StopLine};
pub(crate) use step::Course;
pub(crate) use timetable::Timetable;
pub(crate) use traffic::Traffic;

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
/// assert!(run.reached_goal() && !run.collided());
/// assert!(run.events.iter().any(|e| e.kind() == bumpsurf::sim::EventKind::Accelerate));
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

/// Simulates a scenario along an already planned global path.
pub fn simulate_with_plan(scenario: &Scenario, global: PlanResult) -> Result<SimResult> {
    drive(scenario, global, &Cancel::new())
}

/// Simulates every scenario of `runs` one after the other, each along its plan where one
/// is given (planned first where not), `cancel` looked at as [`simulate_cancellable`]
/// does: each result is what that gives. Consecutive runs in the same static world (the
/// same [`WorldInputs`]: a study's trials of one world, their movers apart) share one
/// build of it.
pub fn simulate_many_cancellable(
    runs: Vec<(Scenario, Option<PlanResult>)>,
    cancel: &Cancel,
) -> Result<Vec<SimResult>> {
    let mut built: Option<(WorldInputs, World)> = None;
    let mut results = Vec::with_capacity(runs.len());
    for (scenario, global) in runs {
        let started = std::time::Instant::now();
        let global = match global {
            Some(global) => global,
            None => crate::planner::plan_with_observer(
                &scenario,
                &mut |_| std::ops::ControlFlow::Continue(()),
                cancel,
            )?,
        };
        let inputs = WorldInputs::of(&scenario);
        let world = match built {
            Some((ref known, ref world)) if *known == inputs => world,
            _ => &built.insert((inputs, World::new(&scenario)?)).1,
        };
        let mut result = drive_in(&scenario, world, global, cancel)?;
        result.elapsed_s = started.elapsed().as_secs_f64();
        results.push(result);
    }
    Ok(results)
}

/// Drives `global` in `scenario`, looking at `cancel` every step.
fn drive(scenario: &Scenario, global: PlanResult, cancel: &Cancel) -> Result<SimResult> {
    let started = std::time::Instant::now();
    let world = World::new(scenario)?;
    let mut result = drive_in(scenario, &world, global, cancel)?;
    result.elapsed_s = started.elapsed().as_secs_f64();
    Ok(result)
}

/// Drives `global` in `scenario`, whose world is `world`, looking at `cancel` every step.
fn drive_in(
    scenario: &Scenario,
    world: &World,
    global: PlanResult,
    cancel: &Cancel,
) -> Result<SimResult> {
    let started = std::time::Instant::now();
    // A plan of another scenario would be driven from the wrong start.
    if let Some(path) = &global.path {
        crate::planner::check_solves(scenario, &path.control_points)
            .map_err(|e| Error::argument("plan", format!("is not a plan of this scenario: {e}")))?;
    }
    let mut sim = Stepper::new(scenario, world, cancel, global.clone());
    let Some(global_route) = sim.route_of(&global)? else {
        sim.result.outcome = Outcome::NoPath;
        sim.result.elapsed_s = started.elapsed().as_secs_f64();
        return Ok(sim.result);
    };
    sim.run(global_route)?;
    sim.result.elapsed_s = started.elapsed().as_secs_f64();
    Ok(sim.result)
}
