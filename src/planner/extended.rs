//! The extended planner (`planner.mode = "extended"`, the default; docs/method.md §6), an
//! extension beyond the paper. The paper's GA runs first, as configured. A quadratic
//! B-spline of `K` control points bends at most about `K - 2` times within the curvature
//! bound, so when that run ends with no feasible path, the GA runs again with more control
//! points (half as many again each time, up to `planner.max_control_points`), each run
//! seeded with the best path so far and with several A* routes that go different ways
//! round the obstacles: one short homotopy class that the path cannot follow no longer
//! takes the whole population. The first feasible path is then polished
//! ([`super::polish`]). Every run has its own seed derived from the query's, so the result
//! is the same for the same seed whatever the thread count; what is returned is always
//! what the full evaluation says it is.

use std::ops::ControlFlow;
use std::time::Instant;

use parry2d_f64::na::Point2;

use super::polish::polish;
use super::search::plan_in;
use super::{seeding, PlanRequest, PlanResult, PlanStatus};
use crate::cancel::Cancel;
use crate::ga::GenerationStats;
use crate::path::EvaluatedPath;
use crate::scenario::{InitKind, PlannerMode};
use crate::world::World;
use crate::Result;

/// Distinct A* routes seeded into each run after the first.
const ROUTES: usize = 3;

/// The control points of the run after one with `k`: half as many again, at least 4 more.
fn more_control_points(k: usize) -> usize {
    (k + k / 2).max(k + 4)
}

/// The seed of run `run` (0 is the query's own): a SplitMix64 step away, so runs differ.
fn run_seed(seed: u64, run: usize) -> u64 {
    if run == 0 {
        return seed;
    }
    let mut z = seed.wrapping_add((run as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15));
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// Plans with the extended planner; `max_control_points` caps the runs' `K`.
pub(super) fn plan_extended(
    world: &World,
    request: &PlanRequest,
    max_control_points: usize,
    observer: &mut dyn FnMut(&GenerationStats) -> ControlFlow<()>,
    cancel: &Cancel,
) -> Result<PlanResult> {
    let started = Instant::now();
    let mut result = plan_in(world, request, observer, cancel)?;
    result.mode = PlannerMode::Extended;
    let mut k = request.control_points;
    while result.path.is_some()
        && !result.feasible()
        && result.status != PlanStatus::Timeout
        && k < max_control_points
    {
        cancel.check()?;
        k = more_control_points(k).min(max_control_points);
        let mut next = request.clone();
        next.control_points = k;
        next.init = InitKind::Seeded;
        next.ga.seed = run_seed(request.ga.seed, result.attempts.len());
        next.ga.time_limit = request
            .ga
            .time_limit
            .map(|limit| limit.saturating_sub(started.elapsed()));
        next.guesses = guesses(world, request, k, result.path.as_ref());
        let run = plan_in(world, &next, observer, cancel)?;
        result = PlanResult {
            attempts: [result.attempts, run.attempts].concat(),
            history: [result.history, run.history].concat(),
            evaluations: result.evaluations + run.evaluations,
            warnings: [result.warnings, run.warnings].concat(),
            mode: PlannerMode::Extended,
            ..run
        };
    }
    if !result.feasible() && result.attempts.len() > 1 {
        let reason = result.reason.take().unwrap_or_default();
        result.reason = Some(format!(
            "{reason} (after {} GA runs with {} to {k} control points)",
            result.attempts.len(),
            request.control_points
        ));
    }
    if result.feasible() && result.status == PlanStatus::Exact {
        let path = result.path.take().expect("a feasible result has a path");
        let (polished, evaluations) = polish(world, request, path, cancel)?;
        result.path = Some(polished);
        result.evaluations += evaluations;
    }
    result.elapsed_s = started.elapsed().as_secs_f64();
    Ok(result)
}

/// The polygons of `k` control points that the next run starts from: the best path so far
/// (its curve, resampled), then each distinct A* route.
fn guesses(
    world: &World,
    request: &PlanRequest,
    k: usize,
    best: Option<&EvaluatedPath>,
) -> Vec<Vec<Point2<f64>>> {
    let (start, goal) = (request.start.position(), request.goal.position());
    let polygon_along = |line: &[Point2<f64>]| {
        let mut polygon = vec![start];
        polygon.extend(seeding::spread_along(line, k - 2));
        polygon.push(goal);
        polygon
    };
    let mut out = Vec::new();
    if let Some(best) = best {
        let curve: Vec<Point2<f64>> = best.samples.poses.iter().map(|p| p.position()).collect();
        if curve.len() >= 2 {
            out.push(polygon_along(&curve));
        }
    }
    let routes = seeding::distinct_routes(world, start, goal, request.limits.d_safe, ROUTES);
    out.extend(routes.iter().map(|route| polygon_along(route)));
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn runs_get_more_control_points_and_their_own_seeds() {
        assert_eq!(more_control_points(8), 12);
        assert_eq!(more_control_points(12), 18);
        assert_eq!(more_control_points(3), 7);
        assert_eq!(run_seed(5, 0), 5);
        assert_ne!(run_seed(5, 1), run_seed(5, 2));
        assert_ne!(run_seed(5, 1), 5);
    }
}
