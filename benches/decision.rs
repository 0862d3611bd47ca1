//! The decision algorithm and the dynamic phase: one `assess` call (target ≤ 1 µs),
//! one local detour (≤ 50 ms), and a whole `simulate` of `head_on.json` and
//! `paper_like.json` (planning included; ≤ 1 s).

use std::f64::consts::{FRAC_PI_2, PI};
use std::time::Duration;

use criterion::{black_box, criterion_group, criterion_main, Criterion};

use bumpsurf::cancel::Cancel;
use bumpsurf::decision::{assess, DecisionParams, Mover};
use bumpsurf::ga::GaConfig;
use bumpsurf::geometry::{Footprint, Pose2};
use bumpsurf::local::detour::{passing, plan_detour, DetourConfig};
use bumpsurf::path::Route;
use bumpsurf::planner::{plan, PlanRequest};
use bumpsurf::scenario::Scenario;
use bumpsurf::sim::simulate;
use bumpsurf::world::World;

const FP: Footprint = Footprint::new(0.5, 0.25, 0.075);

fn example(name: &str) -> Scenario {
    Scenario::load(format!(
        "{}/../scenarios/{name}.json",
        env!("CARGO_MANIFEST_DIR")
    ))
    .unwrap()
}

fn one_assessment(c: &mut Criterion) {
    let params = DecisionParams::default();
    let robot = Mover::new(Pose2::new(0.0, 0.0, 0.0), 1.0, FP);
    let cases = [
        (
            "crossing",
            Mover::new(Pose2::new(6.0, -10.0, FRAC_PI_2), 1.4, FP),
        ),
        ("head_on", Mover::new(Pose2::new(10.0, 0.0, PI), 1.4, FP)),
        ("separating", Mover::new(Pose2::new(-3.0, 5.0, PI), 1.4, FP)),
    ];
    let mut group = c.benchmark_group("assess");
    for (name, obstacle) in cases {
        group.bench_function(name, |b| {
            b.iter(|| assess(black_box(&robot), black_box(&obstacle), &params))
        });
    }
    group.finish();
}

fn one_detour(c: &mut Criterion) {
    let s = example("head_on");
    let world = World::new(&s).unwrap();
    let global = plan(&s).unwrap();
    let route = Route::from_control_points(&global.path.unwrap().control_points, 0.02).unwrap();
    // the moment of detection in the simulation: robot at x = 4.35, obstacle at x = 12.3
    let robot = Mover::new(route.pose_at(3.35), 1.0, FP);
    let obstacle = Mover::new(Pose2::new(17.0 - 1.4 * 3.35, 3.0, PI), 1.4, FP);
    let pass = passing(&robot, &obstacle, 0.1, 2.5, 1.0).unwrap();
    let (rejoin_s, _) = route.project(&pass.rejoin);
    let request = PlanRequest::from_scenario(&s);
    let config = DetourConfig {
        control_points: s.decision.detour_control_points,
        limits: request.limits,
        grid: s.planner.grid,
        ga: GaConfig {
            population: s.decision.detour_population,
            generations: s.decision.detour_generations,
            ..request.ga
        },
    };
    c.bench_function("detour_head_on", |b| {
        b.iter(|| {
            plan_detour(
                &world,
                robot.pose,
                route.pose_at(rejoin_s),
                pass.lane.clone(),
                &config,
                &Cancel::new(),
            )
            .unwrap()
        })
    });
}

fn whole_simulation(c: &mut Criterion) {
    let mut group = c.benchmark_group("simulate");
    group
        .sample_size(10)
        .measurement_time(Duration::from_secs(20));
    for name in ["head_on", "paper_like"] {
        let s = example(name);
        group.bench_function(name, |b| b.iter(|| simulate(black_box(&s)).unwrap()));
    }
    group.finish();
}

criterion_group!(benches, one_assessment, one_detour, whole_simulation);
criterion_main!(benches);
