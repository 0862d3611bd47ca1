//! The guards of one step, each tested from a constructed state (a robot on a straight
//! route, movers placed by hand), without a whole run: the passive-safety brake, the
//! escape from a mover behind, an escape that a new mover closes, the trap rule, the
//! unblocking of a robot that stands behind a parked car, and the route an escape puts
//! in place starting where the robot stands.

use parry2d_f64::na::Point2;

use super::event::What;

use super::escape::starts_where_it_stands;
use super::event_data::{EscapeWhy, EventKind, UnavoidableCause};
use super::state::Stepper;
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

/// What the robot at arc `s` of `route` knows of the movers at time `t`.
fn known(sim: &mut Stepper<'_>, route: &Route, s: f64, t: f64) -> Vec<(usize, Mover)> {
    let truth = sim.movers_at(t);
    sim.perceive(t, &route.pose_at(s), &truth).known
}

fn kinds(sim: &Stepper<'_>) -> Vec<EventKind> {
    sim.result.events.iter().map(|e| e.kind()).collect()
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
    let a = sim.passively_safe(1.0, 0.0, (&route, 0.0), &route.pose_at(0.0), 1.0, &seen);
    assert_eq!(a, -2.0);
    assert_eq!(kinds(&sim), [EventKind::SafetyBrake]);
    // far enough ahead, the command stands
    let far = world_json(1.0, None, &[mover(5.0, 6.0, 0.0, 0.0, 0.0)]);
    let world = World::new(&far).unwrap();
    let mut sim = stepper(&far, &world, &cancel);
    let seen = known(&mut sim, &route, 0.0, 0.0);
    let a = sim.passively_safe(1.0, 0.0, (&route, 0.0), &route.pose_at(0.0), 1.0, &seen);
    assert_eq!(a, 1.0);
    assert!(sim.result.events.is_empty());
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
    sim.actively_safe(0.0, 0.0, &mut route, at, 1.0, &seen)
        .unwrap();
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
    assert!(sim.escape.is_some() && sim.result.unavoidable.is_none());
    assert!(starts_where_it_stands(&route, at, &here, 0.25));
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
    sim.actively_safe(0.0, 0.0, &mut route, 6.0, 1.0, &seen)
        .unwrap();
    let first = sim.escape.clone().expect("an escape");
    // a car parked on the escape's route, a few lengths ahead, sensed the next step
    let ahead = route.pose_at(8.5);
    let car = mover(ahead.x, ahead.y, 0.0, 0.0, 0.0);
    let s2 = world_json(1.0, None, &[pursuer, car]);
    let world2 = World::new(&s2).unwrap();
    let mut later = stepper(&s2, &world2, &cancel);
    later.escape = Some(first.clone());
    later.lane = sim.lane.clone();
    let seen = known(&mut later, &route, 6.05, 0.05);
    later
        .actively_safe(0.0, 0.05, &mut route, 6.05, 1.0, &seen)
        .unwrap();
    assert_ne!(later.escape.as_ref(), Some(&first));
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
        let a = sim
            .actively_safe(0.5, 0.0, &mut route, 8.0, 1.0, &seen)
            .unwrap();
        assert_eq!(a, -2.0, "scale {scale}");
        let why = sim
            .result
            .unavoidable
            .as_ref()
            .expect("flagged unavoidable");
        assert!(matches!(why.cause, UnavoidableCause::NoEscape { .. }));
        assert!(sim.escape.is_none());
        // the next step, before the next search: still standing, whatever was decided
        let seen = known(&mut sim, &route, 8.05, 0.05);
        let a = sim
            .actively_safe(1.0, 0.05, &mut route, 8.05, 0.9, &seen)
            .unwrap();
        assert_eq!(a, -2.0, "scale {scale}");
    }
}

#[test]
fn a_robot_that_stood_behind_a_parked_car_drives_around_it() {
    let s = world_json(1.0, None, &[mover(5.0, 6.0, 0.0, 0.0, 0.0)]);
    let (world, cancel) = (World::new(&s).unwrap(), Cancel::new());
    let mut sim = stepper(&s, &world, &cancel);
    let mut route = straight();
    sim.standing_since = Some(0.0);
    let seen = known(&mut sim, &route, 0.5, 2.0);
    sim.actively_safe(0.0, 2.0, &mut route, 0.5, 0.0, &seen)
        .unwrap();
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
    assert!(starts_where_it_stands(&route, 5.0, &here, 0.25));
    let beside: Vec<Point2<f64>> = (0..8)
        .map(|k| Point2::new(2.0 + k as f64 * 8.0, 6.43))
        .collect();
    let beside = Route::from_control_points(&beside, 0.02).unwrap();
    assert!(!starts_where_it_stands(&beside, 5.0, &here, 0.25));
}
