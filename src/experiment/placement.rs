//! Moving obstacles placed to conflict with a planned path: crossing it, coming head-on
//! along it, or overtaking the robot on it, within the paper's assumptions (the movers
//! have the robot's shape and the paper's speed, and the robot senses them in time).
//!
//! A placement works on the path as the robot will drive it, a [`Track`] (the planned
//! path's samples by arc length), and on the [`World`] for the free room a detour needs.

use std::f64::consts::{FRAC_PI_2, PI};

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::geometry::Pose2;
use crate::path::EvaluatedPath;
use crate::scenario::{Behaviour, MovingObstacle, Robot};
use crate::world::World;
use crate::{Error, Result};

/// The movers' speed, the paper's (its experiment: robot 1, obstacles 1.4).
pub const MOVER_SPEED: f64 = 1.4;

/// Free space a head-on encounter wants on one side of the path (world units).
pub const HEAD_ON_ROOM: f64 = 0.9;

/// Largest sine of the path's turn from first sight to the meeting point of a head-on
/// encounter in the random trials (4.6°).
pub const HEAD_ON_TURN: f64 = 0.08;

/// One sample of a [`Track`]: the arc length driven to it and the robot's pose there.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrackSample {
    /// Arc length from the start, along the chords.
    pub s: f64,
    /// The robot's pose, heading along the path's tangent.
    pub pose: Pose2,
}

/// A planned path as a placement sees it: the planner's own samples, by increasing arc
/// length, so that a mover is placed exactly on the poses the plan reports.
#[derive(Debug, Clone, PartialEq)]
pub struct Track {
    samples: Vec<TrackSample>,
}

impl Track {
    /// The samples of an evaluated path (a plan's), arc measured along the chords.
    pub fn from_path(path: &EvaluatedPath) -> Track {
        let poses = &path.samples.poses;
        let mut arc = 0.0;
        let samples = poses
            .iter()
            .enumerate()
            .map(|(i, p)| {
                if i > 0 {
                    arc += (p.x - poses[i - 1].x).hypot(p.y - poses[i - 1].y);
                }
                TrackSample { s: arc, pose: *p }
            })
            .collect();
        Track { samples }
    }

    /// The samples, by increasing arc length.
    pub fn samples(&self) -> &[TrackSample] {
        &self.samples
    }

    /// The arc length of the last sample (0 for an empty track).
    pub fn length(&self) -> f64 {
        self.samples.last().map_or(0.0, |p| p.s)
    }

    /// The first sample at arc `s` or beyond (the last one past the end).
    pub fn at(&self, s: f64) -> TrackSample {
        let i = self
            .samples
            .partition_point(|p| p.s < s)
            .min(self.samples.len() - 1);
        self.samples[i]
    }

    /// The samples from arc `from` to arc `to`, both included.
    fn between(&self, from: f64, to: f64) -> impl Iterator<Item = &TrackSample> {
        self.samples
            .iter()
            .filter(move |p| p.s >= from && p.s <= to)
    }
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
    /// Comes from behind along the path's tangent at any point of the drive, 1.2 to 2
    /// times as fast as the robot.
    FromBehind,
    /// Ahead in the robot's lane from the start, going its way at 0.3 times its speed.
    SlowAhead,
    /// Stands on the path (speed 0) from a moment `t0 > 0` at which the robot, however
    /// fast it drove, is within sensor range of it and still some way before it.
    Stationary,
}

impl MoverKind {
    /// The encounters of the paper: what `random_scenario` draws from.
    pub const PAPER: [MoverKind; 3] = [
        MoverKind::Crossing,
        MoverKind::HeadOn,
        MoverKind::Overtaking,
    ];

    /// Every kind.
    pub const ALL: [MoverKind; 6] = [
        MoverKind::Crossing,
        MoverKind::HeadOn,
        MoverKind::Overtaking,
        MoverKind::FromBehind,
        MoverKind::SlowAhead,
        MoverKind::Stationary,
    ];

    /// The kind's name.
    pub fn name(&self) -> &'static str {
        match self {
            MoverKind::Crossing => "crossing",
            MoverKind::HeadOn => "head_on",
            MoverKind::Overtaking => "overtaking",
            MoverKind::FromBehind => "from_behind",
            MoverKind::SlowAhead => "slow_ahead",
            MoverKind::Stationary => "stationary",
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
                    format!(
                        "must be one of {}, got {name:?}",
                        MoverKind::ALL.map(|k| k.name()).join(", ")
                    ),
                )
            })
    }
}

/// Where a generated mover meets the path. A crossing mover crosses at `at` (a share of
/// the path's length), at `angle` from the path's heading, `offset` seconds after the
/// robot would arrive; each is drawn from the seed when `None`. A head-on mover is met
/// after the robot has driven `after` along the path, on a stretch that turns by less
/// than `asin(max_turn)` before the point where they meet and has `min_room` free beside
/// it (on one side, or on both): the paper's assumption that the encounter is avoidable
/// (docs/method.md §4.2); `min_room = 0` and `max_turn = 1` ask for any stretch.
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

/// A mover of the robot's shape (Assumption 4), present from the start.
fn mover(x: f64, y: f64, theta: f64, speed: f64) -> MovingObstacle {
    MovingObstacle {
        x,
        y,
        theta,
        speed,
        t0: 0.0,
        length: None,
        width: None,
        rear_overhang: None,
        max_accel: None,
        trajectory: None,
        behaviour: Behaviour::Replay,
        idm: None,
        social_force: None,
    }
}

/// A mover at [`MOVER_SPEED`] that crosses the track at arc `s`, at `angle` from the
/// track's heading there (positive: from the right, moving left), and reaches the
/// crossing point `offset` seconds after `robot` would at its cruise speed (positive: the
/// robot is first). It starts at least the robot's sensor range from the crossing point.
pub fn crossing_at(
    track: &Track,
    robot: &Robot,
    s: f64,
    angle: f64,
    offset: f64,
) -> MovingObstacle {
    let c = track.at(s).pose;
    let theta = c.theta + angle;
    let v = MOVER_SPEED;
    let arrival = s / robot.speed.max(1e-3) + offset;
    let back = (v * arrival).max(robot.sensor_range);
    mover(c.x - back * theta.cos(), c.y - back * theta.sin(), theta, v)
}

/// A moving obstacle of `kind` placed to conflict with `track`, which `robot` drives at
/// its cruise speed from the start, in `world`.
///
/// Within the paper's assumptions: the obstacle has the robot's shape, a speed of 1.4
/// (the paper's) or, overtaking, 1.4 to 1.8, and it is placed so that the robot senses it
/// with time to act (it starts at least the sensor range from the conflict). It meets the
/// track where `placement` says. Beyond the paper's encounters: from behind at any point
/// of the drive (up to twice the robot's speed), slow ahead in the lane, and stationary
/// on the path from a moment `t0 > 0`; each is sensed at least [`LEAD_TIME`] before it
/// could touch the robot at cruise speed. A head-on obstacle is placed only where the track is
/// straight and the world has room beside it, so that a detour exists (the scenario is
/// avoidable); where the track has no such stretch, a head-on placement is an error rather
/// than an unavoidable scenario.
pub fn place_mover(
    kind: MoverKind,
    track: &Track,
    robot: &Robot,
    world: &World,
    placement: &Placement,
    seed: u64,
) -> Result<MovingObstacle> {
    let length = track.length();
    if track.samples().len() < 2 || length <= 0.0 {
        return Err(Error::argument("path", "needs two samples at least"));
    }
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    Ok(match kind {
        MoverKind::Crossing => {
            // always drawn, so that a chosen value leaves the others as they were
            let share = rng.random_range(0.35..0.75);
            let side = if rng.random::<bool>() { 1.0 } else { -1.0 };
            let angle = side * rng.random_range(PI / 6.0..5.0 * PI / 6.0);
            let offset = rng.random_range(-3.0..3.0);
            crossing_at(
                track,
                robot,
                placement.at.unwrap_or(share) * length,
                placement.angle.unwrap_or(angle),
                placement.offset.unwrap_or(offset),
            )
        }
        MoverKind::HeadOn => head_on(track, robot, world, placement, &mut rng)?,
        MoverKind::Overtaking => {
            let start = track.at(0.0).pose;
            let v = rng.random_range(1.4_f64..1.8).max(robot.speed + 0.3);
            let behind = rng.random_range(1.5..3.0);
            mover(
                start.x - behind * start.theta.cos(),
                start.y - behind * start.theta.sin(),
                start.theta,
                v,
            )
        }
        MoverKind::FromBehind => {
            // on the tangent at arc `s`, present from the start, `behind` the robot when
            // the robot (at cruise) gets to `s`: at least the gap it closes in LEAD_TIME
            // plus a robot length, and sensed from the sensor range on whatever the robot
            // does (the closing speed is at most its own)
            let v = robot.speed.max(1e-3);
            let speed = rng.random_range(1.2..2.0) * v;
            let s = rng.random_range(0.1..0.6) * length;
            let least = LEAD_TIME * (speed - v) + robot.length;
            let behind = rng.random_range(least..least.max(robot.sensor_range).max(least + 1e-9));
            let back = behind + speed * s / v;
            let at = track.at(s).pose;
            mover(
                at.x - back * at.theta.cos(),
                at.y - back * at.theta.sin(),
                at.theta,
                speed,
            )
        }
        MoverKind::SlowAhead => {
            let at = track.at(rng.random_range(0.3..0.6) * length).pose;
            mover(at.x, at.y, at.theta, 0.3 * robot.speed)
        }
        MoverKind::Stationary => {
            let v = robot.speed.max(1e-3);
            let s = rng.random_range(0.35..0.75) * length;
            // it appears when the robot, even at its top speed all along, is still `d`
            // before it on the path: LEAD_TIME at cruise speed before it could touch it
            let least = LEAD_TIME * v + robot.length;
            let d = rng.random_range(least..(0.9 * robot.sensor_range).max(least + 1e-9));
            let at = track.at(s).pose;
            let turned = at.theta + rng.random_range(-FRAC_PI_2..FRAC_PI_2);
            MovingObstacle {
                t0: ((s - d) / robot.max_speed.max(v)).max(0.0),
                ..mover(at.x, at.y, turned, 0.0)
            }
        }
    })
}

/// The least time between the moment the robot can first sense a generated mover and the
/// moment it could first touch it, driving at cruise speed: the study's rule that keeps
/// encounters fair (a mover that is sensed too late no robot avoids).
pub const LEAD_TIME: f64 = 2.0;

/// The head-on mover: on the tangent at the arc `r` where the robot should first sense
/// it, `sensor_range` ahead of the robot when the robot gets there. The track from `r` to
/// where they meet and the robot detours must be nearly straight, so that they share a
/// lane, and have room on one side (or both).
fn head_on(
    track: &Track,
    robot: &Robot,
    world: &World,
    placement: &Placement,
    rng: &mut ChaCha8Rng,
) -> Result<MovingObstacle> {
    let (speed, sensor_range) = (robot.speed, robot.sensor_range);
    let stretch = |r: f64| track.between(r - 0.5, r + 0.75 * sensor_range);
    // They meet about `meet` after `r` (the gap closes at speed + 1.4); the lane must hold
    // that far and a robot length beyond.
    let meet = sensor_range * speed / (speed + MOVER_SPEED) + 0.5;
    let turn = |r: f64| {
        (track.at(r + meet).pose.theta - track.at(r).pose.theta)
            .sin()
            .abs()
    };
    // Room on one side: a disc of radius `min_room / 2` beside every sample, touching the
    // track, is free; so the strip from the track out to `min_room` is.
    let half = 0.5 * placement.min_room;
    let side_room = |r: f64, side: f64| {
        stretch(r)
            .map(|p| {
                let (nx, ny) = (-p.pose.theta.sin() * side, p.pose.theta.cos() * side);
                world.room_at(p.pose.x + half * nx, p.pose.y + half * ny)
            })
            .fold(f64::INFINITY, f64::min)
    };
    let space = |r: f64| {
        if placement.both_sides {
            // scaled so that `half` is the threshold either way
            0.5 * stretch(r)
                .map(|p| world.room_at(p.pose.x, p.pose.y))
                .fold(f64::INFINITY, f64::min)
        } else {
            side_room(r, 1.0).max(side_room(r, -1.0))
        }
    };
    let last = track.length() - sensor_range;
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
    let at = track.at(r).pose;
    let v = MOVER_SPEED;
    let ahead = sensor_range + 0.1 + v * r / speed.max(1e-3);
    Ok(mover(
        at.x + ahead * at.theta.cos(),
        at.y + ahead * at.theta.sin(),
        at.theta + PI,
        v,
    ))
}

#[cfg(test)]
mod tests {
    use std::f64::consts::FRAC_PI_2;

    use super::*;

    fn straight_track() -> Track {
        let samples = (0..=10)
            .map(|i| TrackSample {
                s: i as f64,
                pose: Pose2::new(i as f64, 0.0, 0.0),
            })
            .collect();
        Track { samples }
    }

    #[test]
    fn a_track_gives_the_first_sample_at_or_after_an_arc() {
        let t = straight_track();
        assert_eq!(t.length(), 10.0);
        assert_eq!(t.at(2.5).s, 3.0);
        assert_eq!(t.at(3.0).s, 3.0);
        assert_eq!(t.at(99.0).s, 10.0);
        assert_eq!(t.between(2.0, 4.0).count(), 3);
    }

    #[test]
    fn a_crossing_mover_reaches_the_crossing_offset_seconds_after_the_robot() {
        let robot = super::super::standard_robot();
        let m = crossing_at(&straight_track(), &robot, 5.0, FRAC_PI_2, 2.0);
        // the robot is at x = 5 after 5 s; the mover covers its distance in 7 s at 1.4
        let distance = (m.x - 5.0).hypot(m.y);
        assert!((distance / MOVER_SPEED - 7.0).abs() < 1e-12);
        assert!((m.theta - FRAC_PI_2).abs() < 1e-12 && m.y < 0.0);
    }
}
