//! Seeded random scenarios: the paper's "randomly generated simulated scenarios".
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

use super::types::{
    DecisionConfig, PlannerConfig, Pose, Robot, Scenario, SimConfig, StaticObstacle, WorldBounds,
};
use crate::geometry::polygon::check_simple_polygon;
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

/// How a generated moving obstacle meets the robot's planned path.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MoverKind {
    /// Crosses the path at a random angle (30° to 150°), arriving at the crossing point a
    /// random offset (-3 s to 3 s) after the robot would.
    Crossing,
    /// Comes towards the robot along the path's tangent at a point ahead.
    HeadOn,
    /// Comes from behind along the path's tangent, faster than the robot.
    Overtaking,
}

impl MoverKind {
    /// Every kind.
    pub const ALL: [MoverKind; 3] = [
        MoverKind::Crossing,
        MoverKind::HeadOn,
        MoverKind::Overtaking,
    ];

    /// The kind's name.
    pub fn name(&self) -> &'static str {
        match self {
            MoverKind::Crossing => "crossing",
            MoverKind::HeadOn => "head_on",
            MoverKind::Overtaking => "overtaking",
        }
    }

    /// The kind of a name.
    pub fn from_name(name: &str) -> Result<Self> {
        MoverKind::ALL
            .into_iter()
            .find(|k| k.name() == name)
            .ok_or_else(|| {
                Error::argument(
                    "kind",
                    format!("must be one of crossing, head_on, overtaking, got {name:?}"),
                )
            })
    }
}

/// A mover at the paper's speed 1.4 that crosses the path at arc `s`, at `angle` from the
/// path's heading there (positive: from the right, moving left), and reaches the crossing
/// point `offset` seconds after the robot would (positive: the robot is first). It starts
/// at least `sensor_range` from the crossing point.
pub fn crossing_at(
    path: &[(f64, f64, f64, f64)],
    speed: f64,
    sensor_range: f64,
    s: f64,
    angle: f64,
    offset: f64,
) -> super::types::MovingObstacle {
    let i = path.partition_point(|p| p.0 < s).min(path.len() - 1);
    let (_, cx, cy, heading) = path[i];
    let theta = heading + angle;
    let v = 1.4;
    let arrival = s / speed.max(1e-3) + offset;
    let back = (v * arrival).max(sensor_range);
    mover(cx - back * theta.cos(), cy - back * theta.sin(), theta, v)
}

/// A mover of the robot's shape, present from the start.
fn mover(x: f64, y: f64, theta: f64, speed: f64) -> super::types::MovingObstacle {
    super::types::MovingObstacle {
        x,
        y,
        theta,
        speed,
        t0: 0.0,
        length: None,
        width: None,
        rear_overhang: None,
    }
}

/// Free space a head-on encounter wants on one side of the path (world units).
pub const HEAD_ON_ROOM: f64 = 0.9;

/// Largest sine of the path's turn from first sight to the meeting point of a head-on
/// encounter in the random trials (4.6°).
pub const HEAD_ON_TURN: f64 = 0.08;

/// Where a generated mover meets the path. A crossing mover crosses at `at` (a share of
/// the path's length), at `angle` from the path's heading, `offset` seconds after the
/// robot would arrive; each is drawn from the seed when `None`. A head-on mover is met
/// after the robot has driven `after` along the path, on a stretch that turns by less
/// than `asin(max_turn)` before the point where they meet and has `min_room` free beside
/// it (on one side, or on both): the paper's assumption that the encounter is avoidable;
/// `min_room = 0` and `max_turn = 1` ask for any stretch.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Placement {
    /// Crossing: where, as a share of the path's length (drawn in [0.35, 0.75)).
    pub at: Option<f64>,
    /// Crossing: the angle from the path's heading, positive from the right (drawn in
    /// ±[30°, 150°]).
    pub angle: Option<f64>,
    /// Crossing: seconds after the robot the mover reaches the crossing (drawn in
    /// [-3, 3)).
    pub offset: Option<f64>,
    /// Arc length the robot drives before it first senses the obstacle.
    pub after: f64,
    /// Free room on one side of the path for the detour (world units).
    pub min_room: f64,
    /// Largest sine of the path's turn up to the meeting point.
    pub max_turn: f64,
    /// Whether the room must be on both sides (then `min_room` around the path itself),
    /// as in the random trials, or on one side.
    pub both_sides: bool,
    /// Which qualifying stretch: `None` a random one, `Some(k)` the one with the k-th most
    /// room (0: the roomiest).
    pub rank: Option<usize>,
}

impl Default for Placement {
    /// The random trials' placement: crossings drawn from the seed; head-on anywhere,
    /// [`HEAD_ON_ROOM`] on one side, [`HEAD_ON_TURN`], a random stretch among those that
    /// qualify.
    fn default() -> Self {
        Placement {
            at: None,
            angle: None,
            offset: None,
            after: 0.0,
            min_room: HEAD_ON_ROOM,
            max_turn: HEAD_ON_TURN,
            both_sides: false,
            rank: None,
        }
    }
}

/// A moving obstacle of `kind` placed to conflict with a path the robot drives at
/// `speed` from its start: `path` holds `(arc length, x, y, theta)` samples, increasing.
///
/// Within the paper's assumptions: the obstacle has the robot's shape, a speed of 1.4
/// (the paper's) or, overtaking, 1.4 to 1.8, and it is placed so that the robot senses it
/// with time to act (it starts at least `sensor_range` from the conflict).
///
/// The mover meets the path where `placement` says.
/// `room(x, y)` is the distance from a point to the nearest static obstacle or the border:
/// a head-on obstacle is placed only where the path is straight and has room beside it,
/// so that a detour exists (the scenario is avoidable); where the path has no such
/// stretch, a head-on placement is an error rather than an unavoidable scenario.
pub fn place_mover(
    kind: MoverKind,
    path: &[(f64, f64, f64, f64)],
    speed: f64,
    sensor_range: f64,
    room: &dyn Fn(f64, f64) -> f64,
    placement: &Placement,
    seed: u64,
) -> Result<super::types::MovingObstacle> {
    let length = path.last().map_or(0.0, |p| p.0);
    if path.len() < 2 || length <= 0.0 {
        return Err(Error::argument("path", "needs two samples at least"));
    }
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let at = |s: f64| {
        let i = path.partition_point(|p| p.0 < s).min(path.len() - 1);
        path[i]
    };
    Ok(match kind {
        MoverKind::Crossing => {
            // always drawn, so that a chosen value leaves the others as they were
            let share = rng.random_range(0.35..0.75);
            let side = if rng.random::<bool>() { 1.0 } else { -1.0 };
            let angle = side * rng.random_range(PI / 6.0..5.0 * PI / 6.0);
            let offset = rng.random_range(-3.0..3.0);
            crossing_at(
                path,
                speed,
                sensor_range,
                placement.at.unwrap_or(share) * length,
                placement.angle.unwrap_or(angle),
                placement.offset.unwrap_or(offset),
            )
        }
        MoverKind::HeadOn => {
            // Choose the arc `r` where the robot should first sense the obstacle: the path
            // up to where they meet and the robot detours must be
            // nearly straight, so they share a lane, and have room on one side. The
            // obstacle is put on the tangent at `r` so that it is `sensor_range` ahead of
            // the robot when the robot gets there.
            let stretch = move |r: f64| {
                path.iter()
                    .filter(move |p| p.0 >= r - 0.5 && p.0 <= r + 0.75 * sensor_range)
            };
            // They meet about `meet` after `r` (the gap closes at speed + 1.4); the lane
            // must hold that far and a robot length beyond.
            let meet = sensor_range * speed / (speed + 1.4) + 0.5;
            let turn = |r: f64| (at(r + meet).3 - at(r).3).sin().abs();
            // Room on one side: a disc of radius `min_room / 2` beside every sample, touching
            // the path, is free; so the strip from the path out to `min_room` is.
            let half = 0.5 * placement.min_room;
            let side_room = |r: f64, side: f64| {
                stretch(r)
                    .map(|p| {
                        let (nx, ny) = (-p.3.sin() * side, p.3.cos() * side);
                        room(p.1 + half * nx, p.2 + half * ny)
                    })
                    .fold(f64::INFINITY, f64::min)
            };
            let space = |r: f64| {
                if placement.both_sides {
                    // scaled so that `half` is the threshold either way
                    0.5 * stretch(r)
                        .map(|p| room(p.1, p.2))
                        .fold(f64::INFINITY, f64::min)
                } else {
                    side_room(r, 1.0).max(side_room(r, -1.0))
                }
            };
            let last = length - sensor_range;
            let good: Vec<(f64, f64)> = (0..24)
                .map(|k| 1.0 + (last - 1.0) * k as f64 / 23.0)
                .filter(|&r| r > placement.after && turn(r) < placement.max_turn)
                .map(|r| (r, space(r)))
                .filter(|&(_, room)| room >= half)
                .collect();
            if good.is_empty() {
                return Err(Error::argument(
                    "path",
                    format!(
                        "no stretch of this path after arc {:.2} is straight with {} of room on {} for a head-on mover's detour",
                        placement.after,
                        placement.min_room,
                        if placement.both_sides { "both sides" } else { "one side" }
                    ),
                ));
            }
            let r = match placement.rank {
                None => good[rng.random_range(0..good.len())].0,
                Some(k) => {
                    let mut by_room = good.clone();
                    // stable: equal room keeps the earlier stretch first
                    by_room.sort_by(|a, b| b.1.total_cmp(&a.1));
                    by_room
                        .get(k)
                        .ok_or_else(|| {
                            Error::argument(
                                "rank",
                                format!(
                                    "only {} stretches qualify for a head-on, got {k}",
                                    good.len()
                                ),
                            )
                        })?
                        .0
                }
            };
            let (_, x, y, heading) = at(r);
            let v = 1.4;
            let ahead = sensor_range + 0.1 + v * r / speed.max(1e-3);
            mover(
                x + ahead * heading.cos(),
                y + ahead * heading.sin(),
                heading + PI,
                v,
            )
        }
        MoverKind::Overtaking => {
            let (_, x, y, heading) = at(0.0);
            let v = rng.random_range(1.4_f64..1.8).max(speed + 0.3);
            let behind = rng.random_range(1.5..3.0);
            mover(
                x - behind * heading.cos(),
                y - behind * heading.sin(),
                heading,
                v,
            )
        }
    })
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
