//! Clearance of one robot pose in `paper_like.json` (target: ≤ 1 µs median), for a
//! pose in open space, one near an obstacle, and one overlapping it.

use criterion::{black_box, criterion_group, criterion_main, Criterion};

use bumpsurf::geometry::Pose2;
use bumpsurf::scenario::Scenario;
use bumpsurf::world::World;

fn paper_like() -> World {
    let s = Scenario::load(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../scenarios/paper_like.json"
    ))
    .unwrap();
    World::new(&s).unwrap()
}

fn clearance(c: &mut Criterion) {
    let world = paper_like();
    let poses = [
        ("open", Pose2::new(5.0, 8.5, 0.3)),
        ("near", Pose2::new(3.0, 3.0, 0.8)),
        ("overlap", Pose2::new(5.0, 4.5, 0.0)),
    ];
    let mut group = c.benchmark_group("clearance");
    for (name, pose) in poses {
        group.bench_function(name, |b| b.iter(|| world.clearance(black_box(&pose), true)));
    }
    group.finish();
}

criterion_group!(benches, clearance);
criterion_main!(benches);
