//! One run of the paper's GA between two poses: the ends checked, the path encoded, the
//! population started, the search run and its best path evaluated in full.

use std::time::Instant;

use super::population::{guessed_population, seeded_population};
use super::problem::PathProblem;
use super::{Attempt, PlanRequest, PlanResult, PlanStatus};
use crate::cancel::Cancel;
use crate::ga::{self, Observer, StopReason, MAX_THREADS};
use crate::geometry::Pose2;
use crate::path::{Evaluation, PathEncoding, PathEvaluator, PathLimits};
use crate::scenario::{InitKind, PlannerMode};
use crate::world::World;
use crate::Result;

/// Plans between two poses in an already built world (the global path, or a local
/// detour in a world with extra obstacles).
pub fn plan_in(
    world: &World,
    request: &PlanRequest,
    observer: &mut Observer<'_>,
    cancel: &Cancel,
) -> Result<PlanResult> {
    let started = Instant::now();
    let mut warnings = Vec::new();
    if request.ga.threads > MAX_THREADS {
        warnings.push(format!(
            "planner.threads = {} capped at {MAX_THREADS}",
            request.ga.threads
        ));
    }
    let threads = request.ga.threads.clamp(1, MAX_THREADS);
    let empty = |status: PlanStatus, reason: String| PlanResult {
        status,
        reason: Some(reason),
        path: None,
        mode: PlannerMode::Paper,
        attempts: Vec::new(),
        history: Vec::new(),
        evaluations: 0,
        elapsed_s: started.elapsed().as_secs_f64(),
        seed: request.ga.seed,
        threads,
        limits: request.limits,
        warnings: warnings.clone(),
    };
    let d_safe = request.limits.d_safe;
    for (status, name, pose) in [
        (PlanStatus::InvalidStart, "start", &request.start),
        (PlanStatus::InvalidGoal, "goal", &request.goal),
    ] {
        let clearance = world.clearance(pose, true);
        if clearance < d_safe {
            let inside_virtual = world.clearance(pose, false) >= d_safe;
            let why = if inside_virtual {
                "lies in a virtual obstacle closing a passage narrower than twice the robot's width (planner.fill_narrow_passages = false keeps such passages open)"
            } else {
                "is closer to an obstacle or the border than d_safe"
            };
            return Ok(empty(
                status,
                format!(
                    "{name}: the robot's rectangle {why}; clearance {clearance}, d_safe {d_safe}"
                ),
            ));
        }
    }

    let problem = path_problem(world, request);
    let mut initial = match request.init {
        InitKind::Random => Vec::new(),
        InitKind::Seeded => seeded_population(world, request, &problem.encoding),
    };
    initial.extend(guessed_population(world, request, &problem.encoding));
    initial.truncate(request.ga.population);
    let mut ga_config = request.ga.clone();
    ga_config.threads = threads;
    // The time limit counts from the start of the query: what the checks and the seeding
    // took is the search's loss.
    ga_config.time_limit = ga_config
        .time_limit
        .map(|limit| limit.saturating_sub(started.elapsed()));
    // The whole search on the pool's threads, its serial steps too: a generation's
    // scoring then starts where the last one's breeding ran, rather than waking a pool
    // from a caller that sleeps until it is done, once a generation.
    let pool = ga::pool(threads, "planner.threads")?;
    let (outcome, path) = pool.install(|| {
        let outcome = ga::run_on(&pool, &problem, &ga_config, initial, (observer, cancel))?;
        let mut control_points = Vec::new();
        problem.control_points(&outcome.best, &mut control_points);
        let path = problem.evaluator.evaluate_path_in(&control_points, &pool)?;
        Ok::<_, crate::Error>((outcome, path))
    })?;
    let evaluation = &path.evaluation;
    let generations_run = outcome.history.len() - 1;
    let (status, reason) = match (outcome.stop, evaluation.feasible) {
        (StopReason::TimeLimit, false) => (
            PlanStatus::Timeout,
            Some(format!(
                "the time limit ended the search after {generations_run} generations with no feasible path; the best so far is returned ({})",
                violation_text(evaluation, &request.limits)
            )),
        ),
        (StopReason::TimeLimit, true) => {
            warnings.push(format!(
                "planner.time_limit ended the search after {generations_run} of {} generations; the best path so far is feasible",
                request.ga.generations
            ));
            (PlanStatus::Exact, None)
        }
        (_, true) => (PlanStatus::Exact, None),
        (_, false) => (
            PlanStatus::Approximate,
            Some(violation_text(evaluation, &request.limits)),
        ),
    };
    let attempt = Attempt {
        control_points: request.control_points,
        seed: request.ga.seed,
        generations: generations_run,
        evaluations: outcome.evaluations,
        status,
    };
    Ok(PlanResult {
        status,
        reason,
        path: Some(path),
        mode: PlannerMode::Paper,
        attempts: vec![attempt],
        history: outcome.history,
        evaluations: outcome.evaluations,
        elapsed_s: started.elapsed().as_secs_f64(),
        seed: request.ga.seed,
        threads,
        limits: request.limits,
        warnings,
    })
}

/// The GA's problem for a query: the path encoded in the world's unit square, `p_1` and
/// `p_{K-2}` between 1% and half the start-goal span from their ends.
pub(super) fn path_problem<'w>(world: &'w World, request: &PlanRequest) -> PathProblem<'w> {
    let d_safe = request.limits.d_safe;
    let n = world.normalization();
    let (start_unit, goal_unit) = (
        n.to_unit(&request.start.position()),
        n.to_unit(&request.goal.position()),
    );
    let unit_start = Pose2::new(start_unit.x, start_unit.y, request.start.theta);
    let unit_goal = Pose2::new(goal_unit.x, goal_unit.y, request.goal.theta);
    let span = (goal_unit - start_unit)
        .norm()
        .max(world.footprint().length / n.scale);
    let encoding = PathEncoding::new(
        &unit_start,
        &unit_goal,
        request.control_points,
        &n.unit_bounds(world.bounds()),
        (0.01 * span, 0.5 * span),
    );
    let fp = world.footprint();
    PathProblem::new(
        encoding,
        PathEvaluator::new(world, request.limits, request.samples),
        d_safe.max(0.1 * fp.width),
    )
}

/// What keeps a path from being feasible, in words.
pub(super) fn violation_text(e: &Evaluation, limits: &PathLimits) -> String {
    let mut parts = Vec::new();
    if e.curvature_excess > 0.0 {
        parts.push(format!(
            "curvature {:.4} exceeds the limit {:.4}",
            e.max_curvature, limits.max_curvature
        ));
    }
    if e.clearance_violations > 0 {
        parts.push(format!(
            "{} of {} samples are closer than d_safe = {} (clearance down to {:.4})",
            e.clearance_violations, e.samples, limits.d_safe, e.min_clearance
        ));
    }
    format!("no feasible path found: {}", parts.join("; "))
}
