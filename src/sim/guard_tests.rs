//! The guards of one step, each tested from a constructed state (a robot on a straight
//! route, movers placed by hand), without a whole run, by the override it returns and
//! what the executor makes of it: the passive-safety brake and its release, the escape
//! from a mover behind and its keeping, an escape that a new mover closes, the trap rule
//! and its wait (with the scenario's retry) and its motion where braking cannot end at rest, the unblocking of a robot that stands behind
//! a parked car, the delay where a closed corridor leaves no way round, nothing in view,
//! and the route an escape puts in place starting where the robot stands.

use parry2d_f64::na::Point2;

use super::event::What;

use super::escape::starts_where_it_stands;
use super::event_data::{EscapeWhy, EventKind, UnavoidableCause};
use super::handoff::{Guarded, Override};
use super::manoeuvre::Policy;
use super::state::{Purpose, Stepper};
use crate::cancel::Cancel;
use crate::decision::Mover;
use crate::path::Route;
use crate::scenario::Scenario;
use crate::world::World;

/// A mover for the scenario's JSON: at `x` on the line `y`, heading `theta`, at `speed`,
/// appearing at `t0`.
fn mover(x: f64, y: f64, theta: f64, speed: f64, t0: f64) -> String {
    format!(r#"{{"x": {x}, "y": {y}, "theta": {theta}, "speed": {speed}, "t0": {t0}}}"#)
}

/// A 60 x 12 world, the robot (its size `scale` times the default) starting at (2, 6)
/// heading +x towards (58, 6), walls above and below the line `y = 6` leaving a corridor
/// `width` wide where `width` is given, and `movers`.
fn world_json(scale: f64, corridor: Option<f64>, movers: &[String]) -> Scenario {
    let walls = corridor.map_or(String::new(), |w| {
        let (low, high) = (6.0 - w / 2.0, 6.0 + w / 2.0);
        format!(
            r#"{{"polygon": [[0, 0], [60, 0], [60, {low}], [0, {low}]]}},
               {{"polygon": [[0, {high}], [60, {high}], [60, 12], [0, 12]]}}"#
        )
    });
    let json = format!(
        r#"{{
        "world": {{"xmin": 0, "ymin": 0, "xmax": 60, "ymax": 12}},
        "robot": {{"length": {}, "width": {}, "wheelbase": {}, "rear_overhang": {},
                  "max_steer": 0.5, "speed": 1.0, "max_speed": 2.0, "max_accel": 1.0,
                  "max_decel": 2.0, "sensor_range": 7.0}},
        "start": {{"x": 2, "y": 6, "theta": 0}},
        "goal": {{"x": 58, "y": 6, "theta": 0}},
        "planner": {{"d_safe": 0.02}},
        "static_obstacles": [{walls}],
        "moving_obstacles": [{}]
    }}"#,
        0.5 * scale,
        0.25 * scale,
        0.35 * scale,
        0.075 * scale,
        movers.join(", ")
    );
    Scenario::from_json(&json).expect("a valid test scenario")
}

/// The straight route the robot drives, from its start to its goal.
fn straight() -> Route {
    let points: Vec<Point2<f64>> = (0..8)
        .map(|k| Point2::new(2.0 + k as f64 * 8.0, 6.0))
        .collect();
    Route::from_control_points(&points, 0.02).expect("a straight route")
}

/// A run of `scenario` along the straight route, before its first step.
fn stepper<'a>(scenario: &'a Scenario, world: &'a World, cancel: &'a Cancel) -> Stepper<'a> {
    let points: Vec<Point2<f64>> = (0..8)
        .map(|k| Point2::new(2.0 + k as f64 * 8.0, 6.0))
        .collect();
    let global = crate::planner::adopt_path(scenario, &points).expect("the straight path");
    Stepper::new(scenario, world, cancel, global)
}

/// What the robot at arc `s` of `route` knows of the movers at time `t` (the perception
/// taken in, as the step takes it in).
fn known(sim: &mut Stepper<'_>, route: &Route, s: f64, t: f64) -> Vec<(usize, Mover)> {
    let traffic = super::traffic::Traffic::new(sim.env.scenario);
    let truth = sim.movers_at(&traffic, t);
    let sensed = sim.view().perceive(t, &route.pose_at(s), &truth);
    sim.sensed(sim.robot.last_speed, sensed).known
}

fn kinds(sim: &Stepper<'_>) -> Vec<EventKind> {
    sim.result.events.iter().map(|e| e.kind()).collect()
}

/// The active guard at `t` from arc `s` of `route` at speed `v` for the command `a`,
/// then applied as the step applies it: its override and the acceleration after it.
fn active(
    sim: &mut Stepper<'_>,
    a: f64,
    t: f64,
    (route, s): (&mut Route, f64),
    v: f64,
    seen: &[(usize, Mover)],
) -> (Override, f64) {
    sim.settle(t, s, v);
    let guarded = sim.view().active_guard(a, t, route, s, v, seen).unwrap();
    let over = guarded.over.clone();
    let mut planned = route.clone();
    (over, sim.apply(t, guarded, route, &mut planned))
}

#[test]
fn a_parked_car_within_braking_reach_makes_the_safety_brake_override_the_command() {
    // the car's rear 0.3 ahead of the robot's front: one more step at +1 leaves more than
    // that to stop in, braking now does not
    let near = world_json(1.0, None, &[mover(2.8, 6.0, 0.0, 0.0, 0.0)]);
    let (world, cancel) = (World::new(&near).unwrap(), Cancel::new());
    let mut sim = stepper(&near, &world, &cancel);
    let route = straight();
    let seen = known(&mut sim, &route, 0.0, 0.0);
    let guarded = sim.view().passive_guard(
        1.0,
        0.0,
        (&route, 0.0),
        &route.pose_at(0.0),
        1.0,
        (&seen, &[]),
    );
    assert!(
        matches!(guarded.over, Override::SafetyBrake { obstacle: 0, overridden, .. } if overridden == 1.0),
        "{guarded:?}"
    );
    assert_eq!(guarded.a, -2.0);
    // the guard changes nothing: the executor records the brake
    assert!(sim.result.events.is_empty() && sim.robot.safety_braking.is_none());
    let mut planned = route.clone();
    assert_eq!(
        sim.apply(0.0, guarded, &mut route.clone(), &mut planned),
        -2.0
    );
    assert_eq!(kinds(&sim), [EventKind::SafetyBrake]);
    assert_eq!(sim.robot.safety_braking, Some(0));
    // far enough ahead, the command stands
    let far = world_json(1.0, None, &[mover(5.0, 6.0, 0.0, 0.0, 0.0)]);
    let world = World::new(&far).unwrap();
    let mut sim = stepper(&far, &world, &cancel);
    let seen = known(&mut sim, &route, 0.0, 0.0);
    let guarded = sim.view().passive_guard(
        1.0,
        0.0,
        (&route, 0.0),
        &route.pose_at(0.0),
        1.0,
        (&seen, &[]),
    );
    assert_eq!((guarded.a, &guarded.over), (1.0, &Override::Safe));
    assert!(guarded.unavoidable.is_none());
}

#[test]
fn a_mover_closing_from_behind_on_an_open_road_is_escaped_on_a_route_from_where_the_robot_stands() {
    // faster than the robot may go: neither braking nor driving on keeps it off
    let s = world_json(1.0, None, &[mover(6.8, 6.0, 0.0, 2.0, 0.0)]);
    let (world, cancel) = (World::new(&s).unwrap(), Cancel::new());
    let mut sim = stepper(&s, &world, &cancel);
    let mut route = straight();
    let at = 6.0;
    let here = route.pose_at(at);
    let seen = known(&mut sim, &route, at, 0.0);
    let (over, _) = active(&mut sim, 0.0, 0.0, (&mut route, at), 1.0, &seen);
    assert!(matches!(over, Override::Escape { .. }), "{over:?}");
    let escape = sim.result.events.last().expect("an escape event");
    assert!(
        matches!(
            escape.what,
            What::Escape {
                why: EscapeWhy::Threat,
                ..
            }
        ),
        "{:?}",
        escape.what
    );
    assert!(sim.robot.escape.is_some() && sim.result.unavoidable.is_none());
    assert!(starts_where_it_stands(&route, at, &here, 0.02 * 0.25));
}

#[test]
fn an_escape_that_a_new_mover_closes_is_let_go() {
    // the pursuer makes the robot leave its lane; a car then stands where the escape goes
    let pursuer = mover(6.8, 6.0, 0.0, 2.0, 0.0);
    let s = world_json(1.0, None, std::slice::from_ref(&pursuer));
    let (world, cancel) = (World::new(&s).unwrap(), Cancel::new());
    let mut sim = stepper(&s, &world, &cancel);
    let mut route = straight();
    let seen = known(&mut sim, &route, 6.0, 0.0);
    active(&mut sim, 0.0, 0.0, (&mut route, 6.0), 1.0, &seen);
    let first = sim.robot.escape.clone().expect("an escape");
    // a car parked on the escape's route, a few lengths ahead, sensed the next step
    let ahead = route.pose_at(8.5);
    let car = mover(ahead.x, ahead.y, 0.0, 0.0, 0.0);
    let s2 = world_json(1.0, None, &[pursuer, car]);
    let world2 = World::new(&s2).unwrap();
    let mut later = stepper(&s2, &world2, &cancel);
    later.robot.escape = Some(first.clone());
    later.robot.lane = sim.robot.lane.clone();
    let seen = known(&mut later, &route, 6.05, 0.05);
    let (over, _) = active(&mut later, 0.0, 0.05, (&mut route, 6.05), 1.0, &seen);
    assert_ne!(over, Override::KeepEscape);
    assert_ne!(later.robot.escape.as_ref(), Some(&first));
    assert!(
        kinds(&later)
            .iter()
            .any(|k| matches!(k, EventKind::Escape | EventKind::Unavoidable)),
        "{:?}",
        kinds(&later)
    );
}

#[test]
fn trapped_between_a_parked_car_and_a_faster_mover_behind_the_robot_stands() {
    // a corridor too narrow to shift or turn out in: no escape exists, so the robot
    // brakes at its hardest, and keeps braking until one exists (both robot sizes)
    for scale in [1.0, 1.3] {
        let movers = [
            mover(14.0, 6.0, 0.0, 0.0, 0.0),
            mover(6.5, 6.0, 0.0, 2.0, 0.0),
        ];
        let s = world_json(scale, Some(0.6), &movers);
        let (world, cancel) = (World::new(&s).unwrap(), Cancel::new());
        let mut sim = stepper(&s, &world, &cancel);
        let mut route = straight();
        let seen = known(&mut sim, &route, 8.0, 0.0);
        let (over, a) = active(&mut sim, 0.5, 0.0, (&mut route, 8.0), 1.0, &seen);
        assert!(
            matches!(over, Override::Trapped { retry, .. } if retry > 0.0),
            "{over:?}"
        );
        assert_eq!(a, -2.0, "scale {scale}");
        assert!(sim.robot.trapped);
        let why = sim
            .result
            .unavoidable
            .as_ref()
            .expect("flagged unavoidable");
        assert!(matches!(why.cause, UnavoidableCause::NoEscape { .. }));
        assert!(sim.robot.escape.is_none());
        // the next step, before the next search: still standing, whatever was decided
        let seen = known(&mut sim, &route, 8.05, 0.05);
        let (over, a) = active(&mut sim, 1.0, 0.05, (&mut route, 8.05), 0.9, &seen);
        assert_eq!(over, Override::Wait);
        assert_eq!(a, -2.0, "scale {scale}");
    }
}

#[test]
fn a_robot_that_stood_behind_a_parked_car_drives_around_it() {
    let s = world_json(1.0, None, &[mover(5.0, 6.0, 0.0, 0.0, 0.0)]);
    let (world, cancel) = (World::new(&s).unwrap(), Cancel::new());
    let mut sim = stepper(&s, &world, &cancel);
    let mut route = straight();
    sim.robot.standing_since = Some(0.0);
    let seen = known(&mut sim, &route, 0.5, 2.0);
    let (over, _) = active(&mut sim, 0.0, 2.0, (&mut route, 0.5), 0.0, &seen);
    assert!(
        matches!(over, Override::Unblock { blocker: 0, stood: Some(stood), .. } if stood == 2.0),
        "{over:?}"
    );
    assert!(sim
        .robot
        .escape
        .as_ref()
        .is_some_and(|e| e.purpose == Purpose::Unblock));
    let escape = sim.result.events.last().expect("an escape event");
    assert!(
        matches!(
            escape.what,
            What::Escape {
                why: EscapeWhy::Unblock { stood: Some(_) },
                ..
            }
        ),
        "{:?}",
        escape.what
    );
}

#[test]
fn a_route_that_does_not_pass_where_the_robot_stands_is_not_taken() {
    let route = straight();
    let here = route.pose_at(5.0);
    assert!(starts_where_it_stands(&route, 5.0, &here, 0.02 * 0.25));
    let beside: Vec<Point2<f64>> = (0..8)
        .map(|k| Point2::new(2.0 + k as f64 * 8.0, 6.43))
        .collect();
    let beside = Route::from_control_points(&beside, 0.02).unwrap();
    assert!(!starts_where_it_stands(&beside, 5.0, &here, 0.02 * 0.25));
}

#[test]
fn an_escape_is_kept_while_the_threat_lasts() {
    let s = world_json(1.0, None, &[mover(6.8, 6.0, 0.0, 2.0, 0.0)]);
    let (world, cancel) = (World::new(&s).unwrap(), Cancel::new());
    let mut sim = stepper(&s, &world, &cancel);
    let mut route = straight();
    let seen = known(&mut sim, &route, 6.0, 0.0);
    active(&mut sim, 0.0, 0.0, (&mut route, 6.0), 1.0, &seen);
    let first = sim.robot.escape.clone().expect("an escape");
    let events = sim.result.events.len();
    let seen = known(&mut sim, &route, 6.05, 0.05);
    let (over, _) = active(&mut sim, 0.0, 0.05, (&mut route, 6.05), 1.0, &seen);
    assert_eq!(over, Override::KeepEscape);
    assert_eq!(sim.robot.escape, Some(first));
    assert_eq!(sim.result.events.len(), events, "nothing new to log");
}

#[test]
fn with_nothing_in_view_every_guard_keeps_the_command() {
    let s = world_json(1.0, None, &[mover(50.0, 2.0, 0.0, 0.0, 0.0)]);
    let (world, cancel) = (World::new(&s).unwrap(), Cancel::new());
    let mut sim = stepper(&s, &world, &cancel);
    let mut route = straight();
    let seen = known(&mut sim, &route, 1.0, 0.0);
    assert!(seen.is_empty());
    let guarded = sim.view().passive_guard(
        0.5,
        0.0,
        (&route, 1.0),
        &route.pose_at(1.0),
        1.0,
        (&seen, &[]),
    );
    assert_eq!((guarded.a, &guarded.over), (0.5, &Override::Safe));
    let (over, a) = active(&mut sim, 0.5, 0.0, (&mut route, 1.0), 1.0, &seen);
    assert_eq!((over, a), (Override::Keep, 0.5));
    assert!(sim.result.events.is_empty());
}

/// The active guard of a robot that has stood since `t = 0` at arc 0.5 of `route`,
/// asked at `t = 2` with the command to stay.
fn standing_guard(sim: &mut Stepper<'_>, route: &Route) -> Guarded {
    sim.robot.standing_since = Some(0.0);
    let seen = known(sim, route, 0.5, 2.0);
    sim.settle(2.0, 0.5, 0.0);
    sim.view()
        .active_guard(0.0, 2.0, route, 0.5, 0.0, &seen)
        .unwrap()
}

#[test]
fn a_robot_behind_a_parked_car_in_a_closed_corridor_waits_after_a_replan_finds_no_way_round() {
    // too narrow to shift past the car and no other way to the goal: the replan is
    // tried once, and the next look is a stand later (a delay)
    let mut s = world_json(1.0, Some(0.6), &[mover(5.0, 6.0, 0.0, 0.0, 0.0)]);
    s.planner.population = 16;
    s.planner.generations = 4;
    let (world, cancel) = (World::new(&s).unwrap(), Cancel::new());
    let mut sim = stepper(&s, &world, &cancel);
    let mut route = straight();
    let guarded = standing_guard(&mut sim, &route);
    assert_eq!(guarded.over, Override::Delay { until: 3.0 }, "{guarded:?}");
    let replan = guarded.replan.as_ref().expect("a replan tried");
    assert!(replan.tried.is_some() && replan.local_path.is_none());
    let mut planned = route.clone();
    assert_eq!(sim.apply(2.0, guarded, &mut route, &mut planned), 0.0);
    assert_eq!(sim.robot.escape_retry, 3.0);
    assert_eq!(sim.robot.replans.len(), 1);
    assert_eq!(kinds(&sim), [EventKind::Replan]);
}

#[test]
fn the_trap_rule_waits_the_scenarios_escape_retry_before_the_next_search() {
    let movers = [
        mover(14.0, 6.0, 0.0, 0.0, 0.0),
        mover(6.5, 6.0, 0.0, 2.0, 0.0),
    ];
    for (retry, expected) in [(None, 0.25), (Some(1.5), 1.5)] {
        let mut s = world_json(1.0, Some(0.6), &movers);
        if let Some(retry) = retry {
            s.sim.escape.retry = retry;
        }
        let (world, cancel) = (World::new(&s).unwrap(), Cancel::new());
        let mut sim = stepper(&s, &world, &cancel);
        let route = straight();
        let seen = known(&mut sim, &route, 8.0, 0.0);
        sim.settle(0.0, 8.0, 1.0);
        let guarded = sim
            .view()
            .active_guard(0.5, 0.0, &route, 8.0, 1.0, &seen)
            .unwrap();
        assert!(
            matches!(guarded.over, Override::Trapped { retry, .. } if retry == expected),
            "{guarded:?}"
        );
    }
}

#[test]
fn a_robot_behind_a_parked_car_between_two_walls_takes_a_new_global_path_around_them() {
    // walls either side of the car leave no shift past it: the way round is a new path
    let mut s = world_json(1.0, None, &[mover(8.5, 6.0, 0.0, 0.0, 0.0)]);
    for (low, high) in [(4.5, 5.7), (6.3, 7.5)] {
        let polygon = vec![[7.0, low], [10.0, low], [10.0, high], [7.0, high]];
        s.static_obstacles
            .push(crate::scenario::StaticObstacle { polygon });
    }
    s.planner.population = 60;
    s.planner.generations = 30;
    let (world, cancel) = (World::new(&s).unwrap(), Cancel::new());
    let mut sim = stepper(&s, &world, &cancel);
    let mut route = straight();
    let guarded = standing_guard(&mut sim, &route);
    let Override::NewRoute { route: new, .. } = &guarded.over else {
        panic!("{guarded:?}");
    };
    let new = new.clone();
    assert!(guarded
        .replan
        .as_ref()
        .is_some_and(|r| r.local_path.is_some()));
    let mut planned = route.clone();
    sim.apply(2.0, guarded, &mut route, &mut planned);
    assert_eq!(
        (route.length(), planned.length()),
        (new.length(), new.length())
    );
    assert!(sim.robot.memory[0].planned_around);
    assert_eq!(sim.result.local_paths.len(), 1);
    assert_eq!(kinds(&sim), [EventKind::Replan]);
}

/// The guards of the steps from `t` at arc `s` at speed `v`, for `steps` steps, as the
/// step runs them (the passive guard then the active one, each applied) with the
/// command `a` decided every step: the last step's active override and acceleration,
/// and the time, arc and speed after the steps.
fn drive_guarded(
    sim: &mut Stepper<'_>,
    route: &mut Route,
    (t, s, v): (f64, f64, f64),
    a: f64,
    steps: usize,
) -> ((Override, f64), (f64, f64, f64)) {
    let (mut t, mut s, mut v) = (t, s, v);
    let mut planned = route.clone();
    let mut last = (Override::Keep, a);
    for _ in 0..steps {
        let seen = known(sim, route, s, t);
        let pose = route.pose_at(s);
        let passive = sim
            .view()
            .passive_guard(a, t, (route, s), &pose, v, (&seen, &[]));
        let a = sim.apply(t, passive, route, &mut planned);
        sim.settle(t, s, v);
        let guarded = sim.view().active_guard(a, t, route, s, v, &seen).unwrap();
        let over = guarded.over.clone();
        let a = sim.apply(t, guarded, route, &mut planned);
        last = (over, a);
        let dt = sim.env.scenario.sim.dt;
        (s, v) = sim.view().profile(s, v, a).at(dt);
        t += dt;
    }
    (last, (t, s, v))
}

#[test]
fn a_robot_past_the_point_where_braking_ends_at_rest_races_on_and_stands_further_on() {
    // a corridor too narrow to leave: the robot races a pursuer slower than its top
    // speed; a faster mover appears behind at 0.3 s, so no escape keeps clear. Where
    // braking would then be touched by the pursuer while the robot moves, the trap rule
    // races on and stands where any contact finds it at rest; where braking still ends
    // at rest (a slower pursuer further back), the rule stands.
    for (pursuer, committed) in [((8.8, 1.6), true), ((8.6, 1.5), false)] {
        let pursuer = mover(pursuer.0, 6.0, 0.0, pursuer.1, 0.0);
        let faster = mover(3.5, 6.0, 0.0, 2.6, 0.3);
        let s = world_json(1.0, Some(0.6), &[pursuer, faster]);
        let (world, cancel) = (World::new(&s).unwrap(), Cancel::new());
        let mut sim = stepper(&s, &world, &cancel);
        let mut route = straight();
        let ((over, _), at) = drive_guarded(&mut sim, &mut route, (0.0, 8.0, 1.0), 0.0, 6);
        assert_eq!(over, Override::KeepEscape, "racing the pursuer");
        assert_eq!(kinds(&sim)[0], EventKind::Escape);
        let ((over, a), at) = drive_guarded(&mut sim, &mut route, at, 0.0, 1);
        assert!(sim.result.unavoidable.is_some());
        if !committed {
            assert!(
                matches!(over, Override::Trapped { motion: None, .. }),
                "{over:?}"
            );
            assert_eq!((a, &sim.robot.escape), (-2.0, &None));
            continue;
        }
        let Override::Trapped {
            motion: Some(m), ..
        } = &over
        else {
            panic!("{over:?}");
        };
        assert!(
            matches!(m.policy, Policy::PullOver { stop_at, .. } if stop_at > at.1),
            "{m:?}"
        );
        assert!(a > 0.0, "races on at {a}");
        let last = sim
            .result
            .events
            .last()
            .expect("the trap rule's motion, logged");
        assert!(
            matches!(
                last.what,
                What::Escape {
                    why: EscapeWhy::Trap,
                    ..
                }
            ),
            "{:?}",
            last.what
        );
        // driven on, not taken anew
        let events = sim.result.events.len();
        let ((over, _), _) = drive_guarded(&mut sim, &mut route, at, 0.0, 1);
        assert_eq!(over, Override::KeepEscape);
        let escapes = sim.result.events[events..]
            .iter()
            .filter(|e| matches!(e.what, What::Escape { .. }))
            .count();
        assert_eq!(escapes, 0);
    }
}
