//! The paper's experiment (docs/method.md §5), the demo: the static world of
//! `scenarios/paper_like.json`, a path planned with the paper's GA, and two movers placed on
//! it, one crossing (the robot accelerates) and one head-on (the robot detours).

use std::f64::consts::{FRAC_PI_2, FRAC_PI_3};
use std::ops::ControlFlow;

use super::{place_on_plan, planned_track, MoverKind, Placement};
use crate::cancel::Cancel;
use crate::na::Point2;
use crate::planner::{plan_with_observer, PlanResult};
use crate::scenario::{MovingObstacle, PlannerMode, Scenario};
use crate::sim::simulate_cancellable;
use crate::world::World;
use crate::Result;

use super::placement::crossing_at;

/// The static world of the paper's experiment, as shipped in `scenarios/paper_like.json`.
const PAPER_WORLD: &str = include_str!("../../scenarios/paper_like.json");

/// The demo's default seed: one whose head-on detour the 5-point GA finds (docs/demo.md
/// says how often that happens over seeds 1-10).
pub const DEMO_SEED: u64 = 1;

/// Where the first mover of the paper's experiment may cross, as shares of the path, in
/// order of preference.
const CROSSING_SHARES: [f64; 7] = [0.25, 0.2, 0.3, 0.15, 0.35, 0.4, 0.45];
/// The angles the first mover may cross at, in order of preference: right angles, as
/// in the paper's Figure 10, then 60° either way.
const CROSSING_ANGLES: [f64; 6] = [
    FRAC_PI_2,
    -FRAC_PI_2,
    FRAC_PI_3,
    -FRAC_PI_3,
    2.0 * FRAC_PI_3,
    -2.0 * FRAC_PI_3,
];
/// How far a mover's track keeps off the static obstacles (world units).
const TRACK_ROOM: f64 = 0.3;
/// How much earlier than the first mover the robot reaches the crossing (s): the robot
/// is first, TTC 2.5 s, so it accelerates (paper, Figures 10-11).
const CROSSING_LEAD: f64 = 2.5;
/// How many crossings (in order of preference) the experiment tries a head-on mover after.
const MAX_CROSSINGS_TRIED: usize = 4;
/// How far past the crossing the robot drives before it senses the head-on mover.
const HEAD_ON_AFTER_CROSSING: f64 = 1.0;

/// Whether a mover's line inside the world, from its start to `beyond` past the point
/// `to` (or until it leaves the world), keeps [`TRACK_ROOM`] off every static (or
/// virtual) obstacle.
fn track_is_clear(world: &World, m: &MovingObstacle, to: (f64, f64), beyond: f64) -> bool {
    let b = world.bounds();
    let inside = |p: &Point2<f64>| p.x >= b.xmin && p.x <= b.xmax && p.y >= b.ymin && p.y <= b.ymax;
    let reach = (to.0 - m.x).hypot(to.1 - m.y);
    let (step, mut d, mut entered) = (0.05, 0.0, false);
    while d <= reach + beyond {
        let p = Point2::new(m.x + d * m.theta.cos(), m.y + d * m.theta.sin());
        if inside(&p) {
            entered = true;
            if world.planning_obstacles().distance_to_point(&p) < TRACK_ROOM {
                return false;
            }
        } else if entered && d > reach {
            break; // left the world after crossing the path
        }
        d += step;
    }
    true
}

/// The paper's experiment (docs/method.md §5): the static world of
/// `scenarios/paper_like.json`, robot speed 1, the path planned with the paper's GA
/// parameters (population 250, 500 generations, crossover 0.75, mutation 0.004, 8 control
/// points) from `seed`, and two movers at 1.4 placed on that path: the first crosses it
/// at right angles where the robot arrives 2.5 s earlier, so the robot accelerates; the
/// second comes head-on along it after the crossing, on a straight stretch with room
/// beside it, so the robot detours with a 5-control-point B-spline. The first mover's
/// line must keep off the static obstacles (a fair player does not turn); of the
/// stretches that qualify for the second, the roomiest one where the detour is found is
/// taken (each is tried by simulating it), over the first few crossings that qualify;
/// when there is none, the first crossing's roomiest, and the run shows the failure.
///
/// Returns the scenario with its movers and the plan they were placed on (drive that plan
/// with [`crate::sim::simulate_with_plan`] to reproduce the run without planning twice).
/// `cancel` may stop it ([`crate::Error::Interrupted`]).
pub fn paper_experiment(seed: u64, cancel: &Cancel) -> Result<(Scenario, PlanResult)> {
    let mut scenario = Scenario::from_json(PAPER_WORLD)?;
    scenario.moving_obstacles.clear();
    scenario.planner.seed = seed;
    // The paper's planner: one GA run, `K` fixed (the extended planner is the default).
    scenario.planner.mode = PlannerMode::Paper;
    scenario.name = Some("paper_experiment".into());
    let (k, init) = (
        scenario.planner.control_points,
        scenario.planner.init.as_str(),
    );
    scenario.description = Some(format!(
        "The paper's experiment (Xidias 2021, Figures 10-14), seed {seed}: the path planned \
         by the paper's planner (planner.mode = \"paper\", {k} control points fixed, init = \
         \"{init}\"); robot speed 1; \
         a mover at 1.4 crosses the path at right angles {CROSSING_LEAD} s after the robot \
         would reach the crossing (the robot accelerates), a second comes head-on along the \
         path after it (the robot detours)."
    ));
    let global = plan_with_observer(&scenario, &mut |_| ControlFlow::Continue(()), cancel)?;
    let track = planned_track(&global)?;
    let length = track.length();
    let r = &scenario.robot;
    // A fair player keeps its line (Assumption 5), so it must have a line clear of the
    // static obstacles: the first crossing, nearest the nominal place, whose track from
    // its start to past the path keeps off them.
    let world = World::new(&scenario)?;
    let candidates = CROSSING_ANGLES.iter().flat_map(|&angle| {
        CROSSING_SHARES
            .iter()
            .map(move |&share| (share * length, angle))
    });
    let candidates: Vec<(MovingObstacle, f64, (f64, f64))> = candidates
        .map(|(s, angle)| {
            let m = crossing_at(&track, r, s, angle, CROSSING_LEAD);
            let at = track.at(s).pose;
            (m, s, (at.x, at.y))
        })
        .collect();
    // Crossings whose track is clear all the way through the world first, then those
    // clear until they have crossed the path, then the nominal one.
    let mut crossings: Vec<(MovingObstacle, f64)> = Vec::new();
    for beyond in [f64::INFINITY, 6.0, 4.0, 2.0] {
        for (m, s, at) in &candidates {
            let known = crossings.iter().any(|(c, _)| c == m);
            if !known && track_is_clear(&world, m, *at, beyond) {
                crossings.push((m.clone(), *s));
            }
        }
    }
    if crossings.is_empty() {
        crossings.push((candidates[0].0.clone(), candidates[0].1));
    }
    // The head-on mover, after the crossing: on the roomiest stretch where the 5-point
    // detour is found (each tried by simulating it); else, on the first crossing's
    // roomiest stretch, and the run shows the failure.
    let mut fallback = None;
    let mut refusal = None;
    for (crossing, s_cross) in crossings.into_iter().take(MAX_CROSSINGS_TRIED) {
        let mut with_crossing = scenario.clone();
        with_crossing.moving_obstacles.push(crossing);
        for rank in 0.. {
            let head_on = Placement {
                after: s_cross + HEAD_ON_AFTER_CROSSING,
                rank: Some(rank),
                ..Placement::default()
            };
            let candidate =
                match place_on_plan(&with_crossing, &global, MoverKind::HeadOn, head_on, seed) {
                    Ok(c) => c,
                    Err(e) => {
                        refusal.get_or_insert(e);
                        break;
                    }
                };
            let run = simulate_cancellable(&candidate, Some(global.clone()), cancel)?;
            if run.reached_goal() && !run.collided() && !run.local_paths.is_empty() {
                return Ok((candidate, global));
            }
            fallback.get_or_insert(candidate);
        }
    }
    match (fallback, refusal) {
        (Some(scenario), _) => Ok((scenario, global)),
        (None, Some(e)) => Err(e),
        (None, None) => unreachable!("at least one crossing is tried"),
    }
}
