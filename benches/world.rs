//! Building the world of `paper_like.json`: the Bump-Surface at Ng = 128 (target:
//! ≤ 5 ms) and the whole world (obstacles, narrow passages, surface, distance field).

use criterion::{black_box, criterion_group, criterion_main, Criterion};

use bumpsurf::scenario::Scenario;
use bumpsurf::world::{BumpSurface, World};

fn build(c: &mut Criterion) {
    let mut s = Scenario::load(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../scenarios/paper_like.json"
    ))
    .unwrap();
    s.planner.grid = 128;
    let world = World::new(&s).unwrap();
    c.bench_function("bump_surface_ng128", |b| {
        b.iter(|| {
            BumpSurface::build(
                128,
                world.normalization(),
                world.bounds(),
                black_box(world.planning_obstacles()),
            )
            .unwrap()
        })
    });
    c.bench_function("world_ng128", |b| {
        b.iter(|| World::new(black_box(&s)).unwrap())
    });
}

criterion_group!(benches, build);
criterion_main!(benches);
