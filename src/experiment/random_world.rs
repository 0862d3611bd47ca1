//! Seeded random static worlds: the paper's "randomly generated simulated scenarios",
//! before any mover is placed on them ([`super::placement`] does that on the planned path).
//!
//! Static worlds come in kinds that stress different parts of the planner: a few convex
//! blocks (`sparse`), many small ones (`cluttered`), star-shaped non-convex obstacles
//! (`nonconvex`), a wall with one gap (`wall_gap`), staggered walls to slalom through
//! (`slalom`), and a wide corridor-like world (`nonsquare`). Every world leaves the start
//! and goal clear; none is guaranteed solvable, which is the planner's to find out.
//!
//! The same seed always gives the same scenario (ChaCha8).

use std::f64::consts::PI;

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::geometry::polygon::check_simple_polygon;
use crate::scenario::{
    DecisionConfig, PlannerConfig, Pose, Robot, Scenario, SimConfig, StaticObstacle, WorldBounds,
};
use crate::{Error, Result};

/// The kinds of static world.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StaticKind {
    /// A few convex blocks.
    Sparse,
    /// Many small convex blocks.
    Cluttered,
    /// Star-shaped, mostly non-convex obstacles.
    Nonconvex,
    /// A wall across the world with one gap.
    WallGap,
    /// Walls from alternate sides, to slalom through.
    Slalom,
    /// A world three times as wide as it is high, with blocks.
    Nonsquare,
}

impl StaticKind {
    /// Every kind, in a fixed order.
    pub const ALL: [StaticKind; 6] = [
        StaticKind::Sparse,
        StaticKind::Cluttered,
        StaticKind::Nonconvex,
        StaticKind::WallGap,
        StaticKind::Slalom,
        StaticKind::Nonsquare,
    ];

    /// The kind's name in files and on the command line.
    pub fn name(&self) -> &'static str {
        match self {
            StaticKind::Sparse => "sparse",
            StaticKind::Cluttered => "cluttered",
            StaticKind::Nonconvex => "nonconvex",
            StaticKind::WallGap => "wall_gap",
            StaticKind::Slalom => "slalom",
            StaticKind::Nonsquare => "nonsquare",
        }
    }

    /// The kind of a name.
    pub fn from_name(name: &str) -> Result<Self> {
        StaticKind::ALL
            .into_iter()
            .find(|k| k.name() == name)
            .ok_or_else(|| {
                let names: Vec<&str> = StaticKind::ALL.iter().map(|k| k.name()).collect();
                Error::argument(
                    "kind",
                    format!("must be one of {}, got {name:?}", names.join(", ")),
                )
            })
    }
}

/// The robot of every generated scenario: the example files' (0.5 × 0.25, wheelbase 0.35).
pub fn standard_robot() -> Robot {
    Robot {
        length: 0.5,
        width: 0.25,
        wheelbase: 0.35,
        rear_overhang: 0.075,
        max_steer: 0.5,
        speed: 1.0,
        max_speed: 2.0,
        max_accel: 1.0,
        max_decel: 2.0,
        sensor_range: 6.0,
    }
}

/// A random static scenario of `kind`; `count` overrides the kind's number of obstacles
/// (blocks, or walls for `slalom`; `wall_gap` is always one wall in two pieces).
pub fn random_static(kind: StaticKind, seed: u64, count: Option<usize>) -> Result<Scenario> {
    if kind == StaticKind::WallGap {
        if let Some(n) = count.filter(|&n| n != 2) {
            return Err(Error::argument(
                "count",
                format!("wall_gap is one wall with one gap, two pieces; got {n}"),
            ));
        }
    }
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let (world, start, goal) = layout(kind);
    let keep_clear = [(start.x, start.y), (goal.x, goal.y)];
    let polygons = match kind {
        StaticKind::Sparse => blocks(
            &mut rng,
            &world,
            &keep_clear,
            count.unwrap_or(4),
            (0.6, 1.4),
            false,
        ),
        StaticKind::Cluttered => blocks(
            &mut rng,
            &world,
            &keep_clear,
            count.unwrap_or(12),
            (0.3, 0.7),
            false,
        ),
        StaticKind::Nonconvex => blocks(
            &mut rng,
            &world,
            &keep_clear,
            count.unwrap_or(5),
            (0.6, 1.3),
            true,
        ),
        StaticKind::Nonsquare => blocks(
            &mut rng,
            &world,
            &keep_clear,
            count.unwrap_or(6),
            (0.4, 1.0),
            false,
        ),
        StaticKind::WallGap => wall_with_gap(&mut rng, &world),
        StaticKind::Slalom => slalom(&mut rng, &world, count.unwrap_or(2)),
    };
    let scenario = Scenario {
        name: Some(format!("random_{}_{seed}", kind.name())),
        description: Some(format!("Random {} world, seed {seed}.", kind.name())),
        world,
        robot: standard_robot(),
        start,
        goal,
        static_obstacles: polygons
            .into_iter()
            .map(|polygon| StaticObstacle { polygon })
            .collect(),
        moving_obstacles: Vec::new(),
        planner: PlannerConfig {
            seed,
            ..PlannerConfig::default()
        },
        decision: DecisionConfig::default(),
        sim: SimConfig::default(),
    };
    scenario.validate()?;
    Ok(scenario)
}

fn layout(kind: StaticKind) -> (WorldBounds, Pose, Pose) {
    let bounds = |xmax, ymax| WorldBounds {
        xmin: 0.0,
        ymin: 0.0,
        xmax,
        ymax,
    };
    match kind {
        StaticKind::Nonsquare => (
            bounds(15.0, 5.0),
            Pose {
                x: 1.0,
                y: 2.5,
                theta: 0.0,
            },
            Pose {
                x: 14.0,
                y: 2.5,
                theta: 0.0,
            },
        ),
        StaticKind::WallGap | StaticKind::Slalom => (
            bounds(10.0, 10.0),
            Pose {
                x: 1.0,
                y: 5.0,
                theta: 0.0,
            },
            Pose {
                x: 9.0,
                y: 5.0,
                theta: 0.0,
            },
        ),
        _ => (
            bounds(10.0, 10.0),
            Pose {
                x: 0.8,
                y: 0.8,
                theta: PI / 4.0,
            },
            Pose {
                x: 9.2,
                y: 9.2,
                theta: PI / 4.0,
            },
        ),
    }
}

/// Convex (or star-shaped) blocks at random places, each at least 1.2 from the start and
/// goal and 0.15 from the border. Blocks may overlap each other.
fn blocks(
    rng: &mut ChaCha8Rng,
    world: &WorldBounds,
    keep_clear: &[(f64, f64)],
    count: usize,
    radius: (f64, f64),
    star: bool,
) -> Vec<Vec<[f64; 2]>> {
    let mut out = Vec::new();
    let mut attempts = 0;
    while out.len() < count && attempts < 1000 * count.max(1) {
        attempts += 1;
        let r = rng.random_range(radius.0..radius.1);
        let c = (
            rng.random_range(world.xmin + r + 0.15..world.xmax - r - 0.15),
            rng.random_range(world.ymin + r + 0.15..world.ymax - r - 0.15),
        );
        if keep_clear
            .iter()
            .any(|&(x, y)| (x - c.0).hypot(y - c.1) < r + 1.2)
        {
            continue;
        }
        let polygon = if star {
            star_polygon(rng, c, r)
        } else {
            convex_polygon(rng, c, r)
        };
        if check_simple_polygon(&polygon).is_ok() {
            out.push(polygon);
        }
    }
    out
}

/// A convex polygon: 4 to 8 vertices on a circle at sorted random angles.
fn convex_polygon(rng: &mut ChaCha8Rng, c: (f64, f64), r: f64) -> Vec<[f64; 2]> {
    let n = rng.random_range(4..=8);
    let offset = rng.random_range(0.0..2.0 * PI);
    (0..n)
        .map(|i| {
            let a = offset + 2.0 * PI * (i as f64 + rng.random_range(0.0..0.6)) / n as f64;
            [c.0 + r * a.cos(), c.1 + r * a.sin()]
        })
        .collect()
}

/// A star-shaped polygon: 6 to 10 vertices at even angles, radii alternating in and out.
fn star_polygon(rng: &mut ChaCha8Rng, c: (f64, f64), r: f64) -> Vec<[f64; 2]> {
    let n = rng.random_range(6..=10);
    let offset = rng.random_range(0.0..2.0 * PI);
    (0..n)
        .map(|i| {
            let a = offset + 2.0 * PI * i as f64 / n as f64;
            let radius = if i % 2 == 0 {
                r
            } else {
                r * rng.random_range(0.35..0.7)
            };
            [c.0 + radius * a.cos(), c.1 + radius * a.sin()]
        })
        .collect()
}

fn rectangle(x0: f64, y0: f64, x1: f64, y1: f64) -> Vec<[f64; 2]> {
    vec![[x0, y0], [x1, y0], [x1, y1], [x0, y1]]
}

/// A vertical wall at mid-width, touching the bottom and top borders, with one gap of 4
/// to 6 robot widths (1.0 to 1.5) at a random height.
fn wall_with_gap(rng: &mut ChaCha8Rng, world: &WorldBounds) -> Vec<Vec<[f64; 2]>> {
    let x = rng.random_range(4.0..6.0);
    let gap = rng.random_range(1.0..1.5);
    let y = rng.random_range(2.0..8.0 - gap);
    let t = 0.3;
    vec![
        rectangle(x, world.ymin, x + t, y),
        rectangle(x, y + gap, x + t, world.ymax),
    ]
}

/// `walls` walls from alternate borders, each leaving an opening of 3.0 to 3.5 at the
/// other side, evenly spaced along x.
fn slalom(rng: &mut ChaCha8Rng, world: &WorldBounds, walls: usize) -> Vec<Vec<[f64; 2]>> {
    let walls = walls.max(1);
    let t = 0.3;
    (0..walls)
        .map(|i| {
            let x = 2.0 + 6.0 * (i as f64 + 0.5) / walls as f64 + rng.random_range(-0.2..0.2);
            let opening = rng.random_range(3.0..3.5);
            if i % 2 == 0 {
                rectangle(x, world.ymin, x + t, world.ymax - opening)
            } else {
                rectangle(x, world.ymin + opening, x + t, world.ymax)
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_kind_builds_a_valid_scenario_and_the_seed_fixes_it() {
        for kind in StaticKind::ALL {
            for seed in 0..5 {
                let a = random_static(kind, seed, None).unwrap();
                assert_eq!(a, random_static(kind, seed, None).unwrap());
                assert!(!a.static_obstacles.is_empty(), "{kind:?}");
            }
        }
        assert_ne!(
            random_static(StaticKind::Sparse, 1, None).unwrap(),
            random_static(StaticKind::Sparse, 2, None).unwrap()
        );
    }

    #[test]
    fn kind_names_round_trip() {
        for kind in StaticKind::ALL {
            assert_eq!(StaticKind::from_name(kind.name()).unwrap(), kind);
        }
        assert!(StaticKind::from_name("maze").is_err());
    }
}
