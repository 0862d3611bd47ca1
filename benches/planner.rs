//! The global planner with the paper's GA configuration on `paper_like.json` (population
//! 250, 500 generations, 8 control points; target: ≤ 0.25 s median with 2 threads,
//! certified clearance included), with the paper's random start and with the default
//! seeded start, on 1 and 2 threads, and with its population in 4 islands (1 and 2
//! threads); and one path evaluation on its own (what a candidate
//! costs when nothing is shared with the rest of its generation).

use std::time::Duration;

use criterion::{black_box, criterion_group, criterion_main, Criterion};

use bumpsurf::path::{PathEvaluator, Scratch};
use bumpsurf::planner::{plan, PlanRequest};
use bumpsurf::scenario::{InitKind, Scenario};
use bumpsurf::world::World;

fn paper_like() -> Scenario {
    Scenario::load(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../scenarios/paper_like.json"
    ))
    .unwrap()
}

fn planning(c: &mut Criterion) {
    let mut group = c.benchmark_group("plan_paper_like");
    group
        .sample_size(10)
        .measurement_time(Duration::from_secs(30));
    for (init, name) in [(InitKind::Random, "random"), (InitKind::Seeded, "seeded")] {
        for threads in [1, 2] {
            let mut s = paper_like();
            s.planner.init = init;
            s.planner.threads = threads;
            group.bench_function(format!("{name}_{threads}_threads"), |b| {
                b.iter(|| plan(black_box(&s)).unwrap())
            });
        }
    }
    // the same population in 4 islands (planner.islands, docs/method.md)
    for threads in [1, 2] {
        let mut s = paper_like();
        s.planner.islands = 4;
        s.planner.threads = threads;
        group.bench_function(format!("seeded_4_islands_{threads}_threads"), |b| {
            b.iter(|| plan(black_box(&s)).unwrap())
        });
    }
    group.finish();
}

fn one_evaluation(c: &mut Criterion) {
    let s = paper_like();
    let world = World::new(&s).unwrap();
    let request = PlanRequest::from_scenario(&s);
    let path = plan(&s).unwrap().path.unwrap();
    let evaluator = PathEvaluator::new(&world, request.limits, request.samples);
    let mut scratch = Scratch::default();
    c.bench_function("evaluate_planned_path", |b| {
        b.iter(|| {
            evaluator
                .evaluate_fast(black_box(&path.control_points), &mut scratch)
                .unwrap()
        })
    });
}

criterion_group!(benches, planning, one_evaluation);
criterion_main!(benches);
