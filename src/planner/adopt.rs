//! Paths from elsewhere (a saved plan, another planner) scored as the planner would.

use std::time::Instant;

use parry2d_f64::na::Point2;

use super::search::violation_text;
use super::{PlanRequest, PlanResult, PlanStatus};
use crate::path::{EvaluatedPath, PathEvaluator};
use crate::scenario::{PlannerMode, Scenario, MAX_CONTROL_POINTS};
use crate::world::World;
use crate::{Error, Result};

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
        mode: PlannerMode::Paper,
        attempts: Vec::new(),
        history: Vec::new(),
        evaluations: 1,
        elapsed_s: started.elapsed().as_secs_f64(),
        seed: request.ga.seed,
        threads: 1,
        limits: request.limits,
        warnings: Vec::new(),
    })
}
