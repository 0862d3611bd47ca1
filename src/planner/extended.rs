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
//!
//! A long route (a street map crossed from side to side) bends dozens of times, more than
//! 24 control points can follow: the cap then grows with the route, to one control point
//! per [`RADII_PER_CONTROL_POINT`] turning radii of the shortest A* route, two more for
//! the ends ([`route_control_points`]). The result is still one B-spline, certified as
//! any other.

use std::time::Instant;

use parry2d_f64::na::Point2;

use super::polish::polish;
use super::search::plan_in;
use super::{lattice, seeding, PlanRequest, PlanResult, PlanStatus};
use crate::cancel::Cancel;
use crate::ga::Observer;
use crate::geometry::Pose2;
use crate::path::{EvaluatedPath, PathEvaluator};
use crate::scenario::{InitKind, PlannerMode, MAX_CONTROL_POINTS};
use crate::world::World;
use crate::Result;

/// Distinct A* routes seeded into each run after the first.
const ROUTES: usize = 3;

/// Turning radii of route length a control point covers when the cap grows with the
/// route: a quadratic B-spline turns through a corner of the street grid with about two
/// control points, and city blocks are some tens of turning radii long.
const RADII_PER_CONTROL_POINT: f64 = 8.0;

/// The control points a long route calls for: the shortest A* route's length over
/// [`RADII_PER_CONTROL_POINT`] turning radii, plus the two ends, at most
/// [`MAX_CONTROL_POINTS`]; 0 when the grid has no route.
fn route_control_points(world: &World, request: &PlanRequest) -> usize {
    let (start, goal) = (request.start.position(), request.goal.position());
    let Some(route) = seeding::coarse_route(world, start, goal, request.limits.d_safe) else {
        return 0;
    };
    let length: f64 = route.windows(2).map(|w| (w[1] - w[0]).norm()).sum();
    let radius = 1.0 / request.limits.max_curvature.max(f64::MIN_POSITIVE);
    let wanted = (length / (RADII_PER_CONTROL_POINT * radius)).ceil();
    if wanted.is_finite() {
        (wanted as usize).saturating_add(2).min(MAX_CONTROL_POINTS)
    } else {
        MAX_CONTROL_POINTS
    }
}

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

/// Plans with the extended planner; `max_control_points` caps the runs' `K`, or the
/// route's own count when that is more ([`route_control_points`]).
pub(super) fn plan_extended(
    world: &World,
    request: &PlanRequest,
    max_control_points: usize,
    observer: &mut Observer<'_>,
    cancel: &Cancel,
) -> Result<PlanResult> {
    let started = Instant::now();
    let mut result = plan_in(world, request, observer, cancel)?;
    result.mode = PlannerMode::Extended;
    let mut k = request.control_points;
    let max_control_points = if result.feasible() {
        max_control_points
    } else {
        max_control_points.max(route_control_points(world, request))
    };
    // computed once, for the runs after the first and the fallback
    let mut kinematic: Option<Option<Vec<Pose2>>> = None;
    let kinematic_route =
        || lattice::kinematic_route(world, &request.start, &request.goal, &request.limits);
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
        let kinematic = kinematic.get_or_insert_with(kinematic_route);
        next.guesses = guesses(
            world,
            request,
            k,
            result.path.as_ref(),
            kinematic.as_deref(),
        );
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
    if !result.feasible() && result.status != PlanStatus::Timeout {
        cancel.check()?;
        let kinematic = kinematic.get_or_insert_with(kinematic_route);
        if let Some(route) = kinematic.as_deref() {
            cancel.check()?;
            if let Some(path) = route_as_path(world, request, route)? {
                result.status = PlanStatus::Exact;
                result.reason = None;
                result.evaluations += 1;
                result.path = Some(path);
                result.elapsed_s = started.elapsed().as_secs_f64();
                return Ok(result);
            }
        }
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

/// The spacing of the kinematic route's control points, in lattice moves.
const ROUTE_SPACING: f64 = 0.5;

/// Where every GA run failed: the kinematic route itself ([`lattice::kinematic_route`]) as
/// a dense control polygon, evaluated in full and kept only where feasible. The route
/// turns at 0.9 of the curvature bound and keeps 1.5 `d_safe`, and a quadratic B-spline
/// drawn tangent to it that closely hugs it, so where the GA cannot bend a few control
/// points round a tight manoeuvre (a car-like robot turning at full lock between parked
/// cars), the route often passes. Not polished: the pattern search over hundreds of genes
/// would cost more than the plan.
///
/// Each span of a quadratic B-spline (uniform inner knots, clamped ends) is the quadratic
/// Bézier curve from the midpoint of one control edge to the next's, through their common
/// control point, tangent to both edges. So the polygon is drawn round the route: poses
/// `M_0 … M_m` at equal arc length `h` along it (the start and the goal at the ends), and
/// between `M_{j-1}` and `M_j` the control point half a spacing out along both their
/// headings (the mean of the two estimates; the first and the last exactly on the start's
/// and the goal's heading rays). Each span then runs from one pose to the next, tangent
/// to the route at both, and turns by what the route turns between them. Control points
/// set on the route itself would not do: the clamped end span must then turn at least
/// 11% more sharply than the route does.
fn route_as_path(
    world: &World,
    request: &PlanRequest,
    route: &[Pose2],
) -> Result<Option<EvaluatedPath>> {
    if route.len() < 3 {
        return Ok(None);
    }
    let length: f64 = (route.windows(2))
        .map(|w| (w[1].position() - w[0].position()).norm())
        .sum();
    let wanted = (length / (ROUTE_SPACING * lattice::move_length(&request.limits))).round();
    // m + 2 control points for m spans
    let m = (wanted as usize).clamp(2, MAX_CONTROL_POINTS - 2);
    let h = length / m as f64;
    let along: Vec<f64> = (0..=m).map(|j| j as f64 * h).collect();
    let mut poses = poses_along(route, &along);
    (poses[0], poses[m]) = (request.start, request.goal);
    let out = |p: &Pose2| p.position() + p.heading() * (h / 2.0);
    let back = |p: &Pose2| p.position() - p.heading() * (h / 2.0);
    let mut polygon = vec![poses[0].position(), out(&poses[0])];
    for j in 2..m {
        polygon.push(Point2::from(
            (out(&poses[j - 1]).coords + back(&poses[j]).coords) / 2.0,
        ));
    }
    polygon.push(back(&poses[m]));
    polygon.push(poses[m].position());
    let path =
        PathEvaluator::new(world, request.limits, request.samples).evaluate_path(&polygon)?;
    Ok(path.evaluation.feasible.then_some(path))
}

/// The poses of a route at the arc lengths `along` (ascending): positions interpolated
/// along its chords, headings by the shorter turn between the chord's ends; past its end,
/// its last pose.
fn poses_along(route: &[Pose2], along: &[f64]) -> Vec<Pose2> {
    let mut out = Vec::with_capacity(along.len());
    let (mut segment, mut before) = (0, 0.0);
    for &s in along {
        loop {
            let Some(&[a, b]) = route.get(segment..segment + 2) else {
                out.push(*route.last().expect("a route has a pose"));
                break;
            };
            let len = (b.position() - a.position()).norm();
            if s <= before + len && len > 0.0 {
                let t = (s - before) / len;
                let turn = a.turn_to(&b);
                let p = a.position() + (b.position() - a.position()) * t;
                out.push(Pose2::new(p.x, p.y, a.theta + turn * t));
                break;
            }
            before += len;
            segment += 1;
        }
    }
    out
}

/// The polygons of `k` control points that the next run starts from: the best path so far
/// (its curve, resampled), the route that leaves along the start's heading
/// ([`lattice::kinematic_route`]) where there is one, then each distinct A* route.
fn guesses(
    world: &World,
    request: &PlanRequest,
    k: usize,
    best: Option<&EvaluatedPath>,
    kinematic: Option<&[Pose2]>,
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
    out.extend(kinematic.map(|route| {
        let points: Vec<Point2<f64>> = route.iter().map(Pose2::position).collect();
        polygon_along(&points)
    }));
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

    /// A car that turns no tighter than radius 3 in an open 50 × 50 world, facing the top
    /// border 4 m off: the route, a right turn and a Dubins tail, drawn as a B-spline.
    #[test]
    fn the_route_as_a_path_turns_within_the_bound_where_the_route_does() {
        let scenario = crate::scenario::Scenario::from_json(
            r#"{
                "world": {"xmin": -0.1, "ymin": -0.1, "xmax": 50.1, "ymax": 50.1},
                "robot": {"length": 3, "width": 2, "wheelbase": 2, "rear_overhang": 1,
                          "max_steer": 0.5880026035475675},
                "start": {"x": 35, "y": 44, "theta": 1.5707963267948966},
                "goal": {"x": 40, "y": 29, "theta": 3.141592653589793},
                "planner": {"fill_narrow_passages": false}
            }"#,
        )
        .unwrap();
        let world = World::new(&scenario).unwrap();
        let request = PlanRequest::from_scenario(&scenario);
        let route =
            lattice::kinematic_route(&world, &request.start, &request.goal, &request.limits)
                .expect("a route");
        let path = route_as_path(&world, &request, &route)
            .unwrap()
            .expect("the route drawn as a feasible path");
        let e = &path.evaluation;
        assert!(e.max_curvature <= request.limits.max_curvature, "{e:?}");
        // the route turns at 0.9 of the bound; the spline within a few per cent of it
        assert!(
            e.max_curvature <= 0.97 * request.limits.max_curvature,
            "{e:?}"
        );
        let ends = (path.control_points[0], *path.control_points.last().unwrap());
        assert_eq!(ends, (request.start.position(), request.goal.position()));
        let route_length: f64 = (route.windows(2))
            .map(|w| (w[1].position() - w[0].position()).norm())
            .sum();
        assert!(
            (e.length - route_length).abs() < 0.01 * route_length,
            "{e:?}"
        );
    }
}
