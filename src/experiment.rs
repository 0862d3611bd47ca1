//! Experiments built on a planned path: moving obstacles placed to conflict with it, the
//! random trials' scenarios, and the paper's experiment (the demo).
//!
//! [`crate::scenario::random`] knows how to place a mover against a list of path samples;
//! this module supplies them from a [`PlanResult`] and the free room from a [`World`], so
//! that every caller (the CLI, Python, the tests, the Monte-Carlo benchmark) places movers
//! the same way.

use std::f64::consts::{FRAC_PI_2, FRAC_PI_3};

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::na::Point2;
use crate::path::EvaluatedPath;
use crate::planner::{plan, PlanResult};
use crate::scenario::random::{
    crossing_at, place_mover, random_static, MoverKind, Placement, StaticKind,
};
use crate::scenario::{MovingObstacle, Scenario};
use crate::sim::simulate_with_plan;
use crate::world::World;
use crate::{Error, Result};

/// The static world of the paper's experiment, as shipped in `scenarios/paper_like.json`.
const PAPER_WORLD: &str = include_str!("../scenarios/paper_like.json");

/// The path's samples as `(arc length, x, y, heading)`, arc measured along the chords.
pub fn path_samples(path: &EvaluatedPath) -> Vec<(f64, f64, f64, f64)> {
    let poses = &path.samples.poses;
    let mut arc = 0.0;
    poses
        .iter()
        .enumerate()
        .map(|(i, p)| {
            if i > 0 {
                arc += (p.x - poses[i - 1].x).hypot(p.y - poses[i - 1].y);
            }
            (arc, p.x, p.y, p.theta)
        })
        .collect()
}

/// The feasible path of a plan, or an argument error naming `plan`.
fn feasible_path(plan: &PlanResult) -> Result<&EvaluatedPath> {
    plan.path
        .as_ref()
        .filter(|p| p.evaluation.feasible)
        .ok_or_else(|| {
            Error::argument(
                "plan",
                format!(
                    "has no feasible path to place moving obstacles on ({})",
                    plan.status.as_str()
                ),
            )
        })
}

/// A copy of `scenario` with one more moving obstacle of `kind` placed, from `seed`, to
/// conflict with `plan`'s path (see [`place_mover`] for the kinds and their guarantees).
pub fn place_on_plan(
    scenario: &Scenario,
    plan: &PlanResult,
    kind: MoverKind,
    placement: Placement,
    seed: u64,
) -> Result<Scenario> {
    let samples = path_samples(feasible_path(plan)?);
    let world = World::new(scenario)?;
    let room = |x: f64, y: f64| world.room_at(x, y);
    let mover = place_mover(
        kind,
        &samples,
        scenario.robot.speed,
        scenario.robot.sensor_range,
        &room,
        &placement,
        seed,
    )?;
    let mut out = scenario.clone();
    out.moving_obstacles.push(mover);
    out.validate()?;
    Ok(out)
}

/// A random scenario: a static world of `kind` from `seed` (`statics` obstacles, or the
/// kind's number) and, when `moving > 0`, that many movers placed on its planned path,
/// their kinds drawn from `seed`. A head-on draw on a path with no stretch for one (no
/// room, no straight run) becomes a crossing, and the description says so.
///
/// Returns the scenario and, when movers were placed, the plan they were placed on.
pub fn random_scenario(
    kind: StaticKind,
    seed: u64,
    statics: Option<usize>,
    moving: usize,
) -> Result<(Scenario, Option<PlanResult>)> {
    let mut scenario = random_static(kind, seed, statics)?;
    if moving == 0 {
        return Ok((scenario, None));
    }
    let global = plan(&scenario)?;
    feasible_path(&global)?;
    let mut rng = ChaCha8Rng::seed_from_u64(seed ^ 0x6d6f_7665_7273);
    let mut kinds = Vec::new();
    for k in 0..moving {
        let drawn = MoverKind::ALL[rng.random_range(0..MoverKind::ALL.len())];
        let mover_seed = seed.wrapping_mul(1000).wrapping_add(k as u64);
        let placed = place_on_plan(&scenario, &global, drawn, Placement::default(), mover_seed);
        scenario = match placed {
            Ok(s) => {
                kinds.push(drawn.name().to_string());
                s
            }
            Err(Error::Argument { .. }) if drawn == MoverKind::HeadOn => {
                kinds.push("crossing (no stretch for a head-on)".into());
                place_on_plan(
                    &scenario,
                    &global,
                    MoverKind::Crossing,
                    Placement::default(),
                    mover_seed,
                )?
            }
            Err(e) => return Err(e),
        };
    }
    scenario.description = Some(format!(
        "Random {} world, seed {seed}; moving obstacles placed on its planned path: {}.",
        kind.name(),
        kinds.join(", ")
    ));
    Ok((scenario, Some(global)))
}

/// The demo's default seed: one whose head-on detour the 5-point GA finds (the README
/// says how often it does over seeds 1-10).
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

/// Whether a mover's track inside the world, from its start to `beyond` past the point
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

/// The paper's experiment (section 5 of ALGORITHM.md): the static world of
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
pub fn paper_experiment(seed: u64) -> Result<(Scenario, PlanResult)> {
    let mut scenario = Scenario::from_json(PAPER_WORLD)?;
    scenario.moving_obstacles.clear();
    scenario.planner.seed = seed;
    scenario.name = Some("paper_experiment".into());
    scenario.description = Some(format!(
        "The paper's experiment (Xidias 2021, Figures 10-14), seed {seed}: robot speed 1; \
         a mover at 1.4 crosses the path at right angles {CROSSING_LEAD} s after the robot \
         would reach the crossing (the robot accelerates), a second comes head-on along the \
         path after it (the robot detours)."
    ));
    let global = plan(&scenario)?;
    let path = feasible_path(&global)?;
    let samples = path_samples(path);
    let length = samples.last().map_or(0.0, |p| p.0);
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
            let m = crossing_at(&samples, r.speed, r.sensor_range, s, angle, CROSSING_LEAD);
            let i = samples.partition_point(|p| p.0 < s).min(samples.len() - 1);
            (m, s, (samples[i].1, samples[i].2))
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
            let run = simulate_with_plan(&candidate, global.clone())?;
            if run.reached_goal && !run.collided && !run.local_paths.is_empty() {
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
