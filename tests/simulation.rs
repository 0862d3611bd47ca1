//! The dynamic phase on the example encounters: the actions the paper prescribes, and
//! the robot at its goal without a collision.

use bumpsurf::sim::{simulate, EventKind};

mod common;
use common::example;

#[test]
fn crossing_robot_first_accelerates() {
    let r = simulate(&example("crossing")).unwrap();
    assert!(r.events.iter().any(|e| e.kind() == EventKind::Accelerate));
    assert!(r.reached_goal() && !r.collided());
    assert!(r.speed.iter().cloned().fold(0.0, f64::max) > 1.1);
}

#[test]
fn head_on_replans_a_five_point_detour() {
    let r = simulate(&example("head_on")).unwrap();
    assert!(r.events.iter().any(|e| e.kind() == EventKind::Replan));
    assert_eq!(r.local_paths.len(), 1);
    let detour = r.local_paths[0].plan.path.as_ref().unwrap();
    assert_eq!(detour.control_points.len(), 5);
    assert!(detour.evaluation.feasible);
    assert!(r.reached_goal() && !r.collided());
    assert!(r.min_separation > 0.0);
}

#[test]
fn same_scenario_same_simulation() {
    let a = simulate(&example("head_on")).unwrap();
    let b = simulate(&example("head_on")).unwrap();
    assert_eq!(a.trajectory, b.trajectory);
    assert_eq!(a.speed, b.speed);
}
