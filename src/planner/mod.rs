//! `plan()`: the paper's global path (docs/method.md §3). A [`World`], a path
//! [`PathEncoding`] and [`PathEvaluator`], and the [`ga`](crate::ga) together give a
//! [`PlanResult`] whose [`PlanStatus`] always says what the path is worth.

mod problem;
pub mod seeding;

use std::ops::ControlFlow;
use std::time::{Duration, Instant};

use parry2d_f64::na::Point2;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde_json::{json, Value};

use crate::cancel::Cancel;
use crate::ga::{self, GaConfig, GenerationStats, StopReason, MAX_THREADS};
use crate::geometry::Pose2;
use crate::path::{EvaluatedPath, Evaluation, PathEncoding, PathEvaluator, PathLimits};
use crate::scenario::{InitKind, Scenario, MAX_CONTROL_POINTS};
use crate::world::World;
use crate::{Error, Result};
use problem::PathProblem;

/// What a plan is worth, after OMPL's `PlannerStatus`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PlanStatus {
    /// A feasible path: every constraint holds (also when the time limit ended the search
    /// early; a warning says so).
    Exact,
    /// No feasible path was found; the best infeasible one is returned with its violations.
    Approximate,
    /// The start pose violates the clearance bound (e.g. it lies in a virtual obstacle).
    InvalidStart,
    /// The goal pose violates the clearance bound.
    InvalidGoal,
    /// The time limit ended the search before any feasible path was found; the best
    /// infeasible one so far is returned with its violations.
    Timeout,
}

impl PlanStatus {
    /// The status's name in results and files.
    pub fn as_str(&self) -> &'static str {
        match self {
            PlanStatus::Exact => "exact",
            PlanStatus::Approximate => "approximate",
            PlanStatus::InvalidStart => "invalid_start",
            PlanStatus::InvalidGoal => "invalid_goal",
            PlanStatus::Timeout => "timeout",
        }
    }
}

/// One planning query in a world: between two poses, with the GA's settings.
#[derive(Debug, Clone)]
pub struct PlanRequest {
    /// Start pose (world units).
    pub start: Pose2,
    /// Goal pose (world units).
    pub goal: Pose2,
    /// Control points `K` of the path (≥ 3).
    pub control_points: usize,
    /// Curvature and clearance bounds.
    pub limits: PathLimits,
    /// Fixed sample count, or automatic.
    pub samples: Option<usize>,
    /// How the first population is made.
    pub init: InitKind,
    /// Control polygons (world units, `control_points` points from the start to the goal)
    /// to start the search from as well: each enters the first population with a few
    /// jittered copies. Only where the search begins, never what counts as feasible.
    pub guesses: Vec<Vec<Point2<f64>>>,
    /// The genetic algorithm's settings.
    pub ga: GaConfig,
}

impl PlanRequest {
    /// The global planning query of a scenario.
    pub fn from_scenario(scenario: &Scenario) -> Self {
        let p = &scenario.planner;
        let r = &scenario.robot;
        PlanRequest {
            start: Pose2::new(scenario.start.x, scenario.start.y, scenario.start.theta),
            goal: Pose2::new(scenario.goal.x, scenario.goal.y, scenario.goal.theta),
            control_points: p.control_points,
            limits: PathLimits {
                max_curvature: r.max_steer.tan() / r.wheelbase,
                d_safe: p.d_safe,
            },
            samples: p.samples,
            init: p.init,
            guesses: Vec::new(),
            ga: GaConfig {
                population: p.population,
                generations: p.generations,
                crossover_rate: p.crossover_rate,
                mutation_rate: p.mutation_rate,
                elitism: p.elitism,
                seed: p.seed,
                threads: p.threads,
                stall_generations: p.stall_generations,
                time_limit: p.time_limit.map(Duration::from_secs_f64),
            },
        }
    }
}

/// The outcome of a planning query.
#[derive(Debug, Clone)]
pub struct PlanResult {
    /// What the path is worth.
    pub status: PlanStatus,
    /// Why, in words, when the status is not `Exact`.
    pub reason: Option<String>,
    /// The best path found, evaluated in full; `None` for an invalid start or goal.
    pub path: Option<EvaluatedPath>,
    /// Per generation, the initial population first.
    pub history: Vec<GenerationStats>,
    /// Chromosomes scored.
    pub evaluations: usize,
    /// Wall-clock time of the query.
    pub elapsed_s: f64,
    /// The seed used.
    pub seed: u64,
    /// Worker threads used.
    pub threads: usize,
    /// The bounds the path was held to.
    pub limits: PathLimits,
    /// Things the caller should know (a capped thread count, say).
    pub warnings: Vec<String>,
}

impl PlanResult {
    /// Whether the path meets every constraint.
    pub fn feasible(&self) -> bool {
        self.path.as_ref().is_some_and(|p| p.evaluation.feasible)
    }

    /// The result in one line: status, path figures against their bounds, search effort.
    pub fn summary(&self) -> String {
        let Some(path) = &self.path else {
            return format!(
                "{}: {}",
                self.status.as_str(),
                self.reason.as_deref().unwrap_or("")
            );
        };
        let e = &path.evaluation;
        let mut text = format!(
            "{}: path of {} control points, length {:.3} ({:.3} on the Bump-Surface), max curvature {:.3} of {:.3} allowed, min clearance {:.3} (d_safe {}); {} generations, {} evaluations in {:.2} s with {} thread(s), seed {}.",
            self.status.as_str(),
            path.control_points.len(),
            e.length,
            e.surface_length,
            e.max_curvature,
            self.limits.max_curvature,
            e.min_clearance,
            self.limits.d_safe,
            self.generations(),
            self.evaluations,
            self.elapsed_s,
            self.threads,
            self.seed
        );
        if let Some(reason) = &self.reason {
            text.push(' ');
            text.push_str(reason);
        }
        text
    }

    /// Generations run after the initial population.
    pub fn generations(&self) -> usize {
        self.history.len().saturating_sub(1)
    }

    /// The result as JSON: the path's fields (`null` figures and empty arrays without a
    /// path) and the search's.
    pub fn to_value(&self) -> Value {
        let mut value = match &self.path {
            Some(path) => path.to_value(),
            None => json!({
                "feasible": false, "length": null, "surface_length": null,
                "max_curvature": null, "max_curvature_discrete": null, "min_clearance": null,
                "violations": null, "curvature_limit": self.limits.max_curvature,
                "d_safe": self.limits.d_safe, "samples": 0, "sample_spacing": null,
                "control_points": [], "poses": [], "curvature": [], "clearance": [],
            }),
        };
        let search = json!({
            "status": self.status.as_str(),
            "reason": self.reason,
            "history": self.history.iter().map(|h| h.best_fitness).collect::<Vec<_>>(),
            "mean_fitness": self.history.iter().map(|h| h.mean_fitness).collect::<Vec<_>>(),
            "feasible_count": self.history.iter().map(|h| h.feasible).collect::<Vec<_>>(),
            "best_feasible": self.history.iter().map(|h| h.best_feasible).collect::<Vec<_>>(),
            "generations": self.generations(),
            "evaluations": self.evaluations,
            "elapsed_s": self.elapsed_s,
            "seed": self.seed,
            "threads": self.threads,
            "warnings": self.warnings,
        });
        if let (Value::Object(v), Value::Object(s)) = (&mut value, search) {
            v.extend(s);
        }
        value
    }
}

/// Evaluates a control polygon (world units) in a scenario's world under its limits, as
/// the planner would: for scoring paths from other planners. The polygon must solve the
/// scenario's problem: it starts at the start and ends at the goal, with their headings
/// (the tangent of a clamped B-spline at an end is along its first or last leg); an
/// [`Error::Argument`] naming the control point says where it does not.
pub fn evaluate_path(scenario: &Scenario, control_points: &[Point2<f64>]) -> Result<EvaluatedPath> {
    check_solves(scenario, control_points)?;
    let world = World::new(scenario)?;
    let request = PlanRequest::from_scenario(scenario);
    PathEvaluator::new(&world, request.limits, request.samples).evaluate_path(control_points)
}

/// How far an end of a control polygon may be from the scenario's pose (world units,
/// radians): rounding only.
const END_TOLERANCE: f64 = 1e-6;

/// Whether a control polygon can be a path of `scenario`: between 3 and
/// [`MAX_CONTROL_POINTS`] points, none farther from the world than the world's own size (a
/// curve's evaluation costs grow with its extent), starting at the start and ending at the
/// goal with their headings. The [`Error::Argument`] names the control point at fault.
pub fn check_solves(scenario: &Scenario, points: &[Point2<f64>]) -> Result<()> {
    let n = points.len();
    if n < 3 {
        return Err(Error::argument(
            "control_points",
            format!("needs at least 3 points, got {n}"),
        ));
    }
    if n > MAX_CONTROL_POINTS {
        return Err(Error::argument(
            "control_points",
            format!("must have at most {MAX_CONTROL_POINTS} points, got {n}"),
        ));
    }
    let w = &scenario.world;
    let (dx, dy) = (w.xmax - w.xmin, w.ymax - w.ymin);
    for (i, p) in points.iter().enumerate() {
        let near =
            p.x >= w.xmin - dx && p.x <= w.xmax + dx && p.y >= w.ymin - dy && p.y <= w.ymax + dy;
        if !near {
            return Err(Error::argument(
                format!("control_points[{i}]"),
                format!(
                    "must lie within the world's size of the world [{}, {}] x [{}, {}], got ({}, {})",
                    w.xmin, w.xmax, w.ymin, w.ymax, p.x, p.y
                ),
            ));
        }
    }
    let ends = [
        (
            "control_points[0]",
            "start",
            &scenario.start,
            points[0],
            points[1] - points[0],
        ),
        (
            "control_points[-1]",
            "goal",
            &scenario.goal,
            points[n - 1],
            points[n - 1] - points[n - 2],
        ),
    ];
    for (field, name, pose, point, leg) in ends {
        let gap = (point.x - pose.x).hypot(point.y - pose.y);
        if gap.is_nan() || gap > END_TOLERANCE {
            return Err(Error::argument(
                field,
                format!(
                    "must be the {name} ({}, {}), got ({}, {})",
                    pose.x, pose.y, point.x, point.y
                ),
            ));
        }
        let heading = leg.y.atan2(leg.x);
        let turn = (heading - pose.theta)
            .sin()
            .atan2((heading - pose.theta).cos());
        if leg.norm() <= END_TOLERANCE || turn.is_nan() || turn.abs() > END_TOLERANCE {
            return Err(Error::argument(
                field,
                format!(
                    "its end leg must point along the {name} heading {:.6}, but points along {heading:.6}",
                    pose.theta
                ),
            ));
        }
    }
    Ok(())
}

/// A global path from elsewhere (a saved plan, another planner) as a [`PlanResult`]:
/// evaluated in the scenario's world, `exact` when feasible and `approximate` otherwise,
/// with no search history.
pub fn adopt_path(scenario: &Scenario, control_points: &[Point2<f64>]) -> Result<PlanResult> {
    let started = Instant::now();
    let path = evaluate_path(scenario, control_points)?;
    let request = PlanRequest::from_scenario(scenario);
    let (status, reason) = if path.evaluation.feasible {
        (PlanStatus::Exact, None)
    } else {
        (
            PlanStatus::Approximate,
            Some(violation_text(&path.evaluation, &request.limits)),
        )
    };
    Ok(PlanResult {
        status,
        reason,
        path: Some(path),
        history: Vec::new(),
        evaluations: 1,
        elapsed_s: started.elapsed().as_secs_f64(),
        seed: request.ga.seed,
        threads: 1,
        limits: request.limits,
        warnings: Vec::new(),
    })
}

/// Plans the global path of a scenario.
pub fn plan(scenario: &Scenario) -> Result<PlanResult> {
    plan_with_observer(scenario, &mut |_| ControlFlow::Continue(()), &Cancel::new())
}

/// [`plan`] with an observer that sees every generation and may interrupt, and a flag
/// that another thread may raise to stop it within a scored piece.
pub fn plan_with_observer(
    scenario: &Scenario,
    observer: &mut dyn FnMut(&GenerationStats) -> ControlFlow<()>,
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
    let mut result = plan_in(&world, &request, observer, cancel)?;
    result.elapsed_s = started.elapsed().as_secs_f64();
    Ok(result)
}

/// Plans between two poses in an already built world (the global path, or a local
/// detour in a world with extra obstacles).
pub fn plan_in(
    world: &World,
    request: &PlanRequest,
    observer: &mut dyn FnMut(&GenerationStats) -> ControlFlow<()>,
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
    let problem = PathProblem::new(
        encoding,
        PathEvaluator::new(world, request.limits, request.samples),
        d_safe.max(0.1 * fp.width),
    );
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
    let outcome = ga::run(&problem, &ga_config, initial, observer, cancel)?;

    let mut control_points = Vec::new();
    problem.control_points(&outcome.best, &mut control_points);
    let path = problem.evaluator.evaluate_path(&control_points)?;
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
    Ok(PlanResult {
        status,
        reason,
        path: Some(path),
        history: outcome.history,
        evaluations: outcome.evaluations,
        elapsed_s: started.elapsed().as_secs_f64(),
        seed: request.ga.seed,
        threads,
        limits: request.limits,
        warnings,
    })
}

fn violation_text(e: &Evaluation, limits: &PathLimits) -> String {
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

/// A quarter of the population around the A* route's control polygon, jittered; the
/// rest is left to the random draw. Without a route, nothing is seeded.
/// Each guessed control polygon as a chromosome, with jittered copies while there is
/// room (a quarter of the population at most, the first guesses first).
fn guessed_population(
    world: &World,
    request: &PlanRequest,
    encoding: &PathEncoding,
) -> Vec<Vec<f64>> {
    let n = world.normalization();
    let mut rng = ChaCha8Rng::seed_from_u64(request.ga.seed ^ 0x6E55);
    let guesses: Vec<&Vec<Point2<f64>>> = request
        .guesses
        .iter()
        .filter(|g| g.len() == request.control_points)
        .collect();
    let room = request.ga.population / 4;
    let copies = (room / guesses.len().max(1)).max(1);
    let jitter = 0.005;
    let mut out = Vec::new();
    for guess in guesses {
        let unit: Vec<Point2<f64>> = guess.iter().map(|p| n.to_unit(p)).collect();
        let centre = encoding.encode(&unit);
        for copy in 0..copies {
            out.push(if copy == 0 {
                centre.clone()
            } else {
                centre
                    .iter()
                    .map(|g| g + jitter * (2.0 * rng.random::<f64>() - 1.0))
                    .collect()
            });
        }
    }
    out.truncate(room);
    out
}

fn seeded_population(
    world: &World,
    request: &PlanRequest,
    encoding: &PathEncoding,
) -> Vec<Vec<f64>> {
    let Some(route) = seeding::coarse_route(
        world,
        request.start.position(),
        request.goal.position(),
        request.limits.d_safe,
    ) else {
        return Vec::new();
    };
    let k = request.control_points;
    let n = world.normalization();
    let mut polygon = vec![request.start.position()];
    polygon.extend(seeding::spread_along(&route, k - 2));
    polygon.push(request.goal.position());
    let unit: Vec<Point2<f64>> = polygon.iter().map(|p| n.to_unit(p)).collect();
    let centre = encoding.encode(&unit);
    let mut rng = ChaCha8Rng::seed_from_u64(request.ga.seed ^ 0x5EED);
    let jitter = 0.02;
    let mut seeds = vec![centre.clone()];
    while seeds.len() < request.ga.population / 4 {
        seeds.push(
            centre
                .iter()
                .map(|g| g + jitter * (2.0 * rng.random::<f64>() - 1.0))
                .collect(),
        );
    }
    seeds
}
