//! The global planner's promises: the example scenarios plan feasibly, an impossible
//! world is reported as such, and a seed fixes the result whatever the thread count.

use bumpsurf::path::PathEvaluator;
use bumpsurf::planner::{plan, PlanRequest, PlanStatus};
use bumpsurf::scenario::{InitKind, StaticObstacle};
use bumpsurf::world::World;

mod common;
use common::example;

#[test]
fn example_scenarios_plan_feasibly() {
    for name in ["paper_like", "crossing", "head_on", "narrow_gap"] {
        let result = plan(&example(name)).unwrap();
        assert_eq!(
            result.status,
            PlanStatus::Exact,
            "{name}: {:?}",
            result.reason
        );
        let path = result.path.as_ref().unwrap();
        let e = &path.evaluation;
        assert!(e.max_curvature <= result.limits.max_curvature, "{name}");
        assert!(e.min_clearance >= result.limits.d_safe, "{name}");
    }
}

#[test]
fn a_walled_in_goal_gives_an_honest_approximate_result() {
    let mut s = example("narrow_gap");
    // four overlapping walls around the goal (9.2, 3.0)
    let walls = [
        [[8.4, 2.2], [9.9, 2.2], [9.9, 2.4], [8.4, 2.4]],
        [[8.4, 3.6], [9.9, 3.6], [9.9, 3.8], [8.4, 3.8]],
        [[8.4, 2.2], [8.6, 2.2], [8.6, 3.8], [8.4, 3.8]],
        [[9.7, 2.2], [9.9, 2.2], [9.9, 3.8], [9.7, 3.8]],
    ];
    s.static_obstacles
        .extend(walls.iter().map(|w| StaticObstacle {
            polygon: w.to_vec(),
        }));
    s.planner.generations = 60;
    s.validate().unwrap();
    let result = plan(&s).unwrap();
    assert_eq!(result.status, PlanStatus::Approximate);
    assert!(!result.feasible());
    let reason = result.reason.unwrap();
    assert!(reason.contains("closer than d_safe"), "{reason}");
}

#[test]
fn same_seed_same_result_with_one_or_two_threads() {
    for init in [InitKind::Random, InitKind::Seeded] {
        let mut s = example("paper_like");
        s.planner.generations = 40;
        s.planner.init = init;
        s.planner.threads = 1;
        let one = plan(&s).unwrap();
        s.planner.threads = 2;
        let two = plan(&s).unwrap();
        let (p1, p2) = (one.path.unwrap(), two.path.unwrap());
        assert_eq!(p1.control_points, p2.control_points);
        assert_eq!(p1.evaluation, p2.evaluation);
        let h1: Vec<_> = one
            .history
            .iter()
            .map(|h| h.best_fitness.to_bits())
            .collect();
        let h2: Vec<_> = two
            .history
            .iter()
            .map(|h| h.best_fitness.to_bits())
            .collect();
        assert_eq!(h1, h2);
        s.planner.seed += 1;
        assert_ne!(
            plan(&s).unwrap().path.unwrap().control_points,
            p1.control_points
        );
    }
}

#[test]
fn a_full_evaluation_side_by_side_is_the_one_made_piece_by_piece() {
    // the planned path, and the same path pushed against an obstacle (a violation)
    for name in ["paper_like", "narrow_gap", "head_on"] {
        let s = example(name);
        let world = World::new(&s).unwrap();
        let request = PlanRequest::from_scenario(&s);
        let evaluator = PathEvaluator::new(&world, request.limits, request.samples);
        let planned = plan(&s).unwrap().path.unwrap().control_points;
        let mut pushed = planned.clone();
        let middle = pushed.len() / 2;
        pushed[middle].x += 1.5;
        let pool = bumpsurf::ga::pool(2, "threads").unwrap();
        for polygon in [planned, pushed] {
            let alone = evaluator.evaluate_path(&polygon).unwrap();
            let side_by_side = evaluator.evaluate_path_in(&polygon, &pool).unwrap();
            assert_eq!(alone, side_by_side, "{name}");
        }
    }
}

#[test]
fn a_start_inside_a_virtual_obstacle_is_an_invalid_start() {
    let mut s = example("narrow_gap");
    // the gap between the blocks is 0.4 < 2w: put the start in it, facing along it
    s.start.x = 4.6;
    s.start.y = 3.0;
    s.validate().unwrap();
    let result = plan(&s).unwrap();
    assert_eq!(result.status, PlanStatus::InvalidStart);
    assert!(result.path.is_none());
    assert!(result.reason.unwrap().contains("virtual obstacle"));
}

#[test]
fn threads_above_two_are_capped_with_a_warning() {
    let mut s = example("crossing");
    s.planner.generations = 5;
    s.planner.threads = 8;
    let result = plan(&s).unwrap();
    assert_eq!(result.threads, 2);
    assert!(result.warnings.iter().any(|w| w.contains("capped")));
}
