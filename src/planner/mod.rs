//! `plan()`: the global path (docs/method.md §3). A [`World`], a path [`PathEncoding`]
//! and [`PathEvaluator`](crate::path::PathEvaluator), and the [`ga`](crate::ga) together
//! give a [`PlanResult`] whose [`PlanStatus`] always says what the path is worth.
//!
//! Two planners share the GA: the paper's ([`PlannerMode::Paper`], one run with `K`
//! fixed, [`search`]) and the default extension ([`PlannerMode::Extended`], [`extended`]):
//! more control points and several distinct A* routes when the first run finds no feasible
//! path, and a final polish.
//!
//! [`PathEncoding`]: crate::path::PathEncoding

mod adopt;
mod extended;
mod lattice;
mod polish;
mod population;
mod problem;
mod request;
mod result;
mod search;
pub mod seeding;
mod status;

use std::ops::ControlFlow;
use std::time::Instant;

pub use adopt::{adopt_path, check_solves, evaluate_path};
pub use request::PlanRequest;
pub use result::{Attempt, PlanResult};
pub use search::plan_in;
pub use status::PlanStatus;

use crate::cancel::Cancel;
use crate::ga::Observer;
use crate::scenario::{PlannerMode, Scenario};
use crate::world::World;
use crate::Result;

/// Plans the global path of a scenario.
pub fn plan(scenario: &Scenario) -> Result<PlanResult> {
    plan_with_observer(scenario, &mut |_| ControlFlow::Continue(()), &Cancel::new())
}

/// [`plan`] with an observer that sees every generation and may interrupt, and a flag
/// that another thread may raise to stop it within a scored piece. The scenario's
/// `planner.mode` chooses the paper's planner or the extended one.
pub fn plan_with_observer(
    scenario: &Scenario,
    observer: &mut Observer<'_>,
    cancel: &Cancel,
) -> Result<PlanResult> {
    let started = Instant::now();
    let world = World::new(scenario)?;
    let mut request = PlanRequest::from_scenario(scenario);
    // The world's build counts against the time limit too.
    request.ga.time_limit = request
        .ga
        .time_limit
        .map(|limit| limit.saturating_sub(started.elapsed()));
    cancel.check()?;
    let mut result = match scenario.planner.mode {
        PlannerMode::Paper => plan_in(&world, &request, observer, cancel)?,
        PlannerMode::Extended => extended::plan_extended(
            &world,
            &request,
            scenario.planner.max_control_points,
            observer,
            cancel,
        )?,
    };
    result.elapsed_s = started.elapsed().as_secs_f64();
    Ok(result)
}
