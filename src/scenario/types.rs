//! The scenario's data types, one struct per section of the file.
//!
//! The field doc comments are the reference of the file format: schemars copies them into
//! the JSON Schema, so each one gives the meaning, the unit and the default. Defaults live
//! in one place (the `default_*` functions and the `Default` impls) so that the Rust
//! values, the serde defaults and the schema's `default` keywords cannot drift apart.

use super::traffic::{Behaviour, IdmFields, SocialForceFields, TrafficTunables};
use super::tunables::{DetourTunables, EscapeTunables, ReplanTunables, Standing};
use crate::geometry::{Footprint, Pose2};
use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

/// One planning problem: the world, the robot, where it starts and must go, the obstacles,
/// and the settings of every stage. Lengths are in world units, angles in radians
/// (counter-clockwise from +x), times in seconds.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Scenario {
    /// A short name for reports and file names. Optional; omitted when absent.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub name: Option<String>,
    /// What the scenario shows or tests, for people reading it. Optional; omitted when absent.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub description: Option<String>,
    /// The rectangle the robot must stay in; everything outside it counts as obstacle.
    /// Required.
    pub world: WorldBounds,
    /// The car-like robot's shape, steering and speed limits. Required.
    pub robot: Robot,
    /// The robot's reference pose (middle of the rear axle) at time 0. Required; must lie
    /// inside the world.
    pub start: Pose,
    /// The pose the robot must reach. Required; must lie inside the world.
    pub goal: Pose,
    /// Fixed obstacles, known before planning. Default: none.
    #[serde(default)]
    pub static_obstacles: Vec<StaticObstacle>,
    /// Obstacles that drive at constant heading and speed (the paper's "fair players") or
    /// replay a recorded trajectory, seen only once inside the robot's sensor range.
    /// Default: none.
    #[serde(default)]
    pub moving_obstacles: Vec<MovingObstacle>,
    /// Settings of the global planner (Bump-Surface and genetic algorithm). Default: the
    /// paper's.
    #[serde(default)]
    pub planner: PlannerConfig,
    /// Settings of the decision algorithm and the local planner. Default: the paper's.
    #[serde(default)]
    pub decision: DecisionConfig,
    /// Settings of the fixed-step simulation. Default: `dt` 0.05 s, automatic end time.
    #[serde(default)]
    pub sim: SimConfig,
}

/// The axis-aligned rectangle of the world, in world units.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct WorldBounds {
    /// Left edge (world units). Required.
    pub xmin: f64,
    /// Bottom edge (world units). Required.
    pub ymin: f64,
    /// Right edge (world units); must be greater than `xmin`. Required.
    pub xmax: f64,
    /// Top edge (world units); must be greater than `ymin`. Required.
    pub ymax: f64,
}

/// The car-like robot: a `length` × `width` rectangle whose reference point is the middle
/// of the rear axle, with the kinematics of paper eq. 1 (forward only, bounded steering).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Robot {
    /// Body length along the heading (world units, > 0). Required.
    #[schemars(extend("exclusiveMinimum" = 0.0))]
    pub length: f64,
    /// Body width across the heading (world units, > 0); also sets which gaps count as
    /// narrow passages (narrower than twice this). Required.
    #[schemars(extend("exclusiveMinimum" = 0.0))]
    pub width: f64,
    /// Distance from the rear axle to the front axle (world units, > 0); with `max_steer`
    /// it bounds the path's curvature by `tan(max_steer) / wheelbase`. Required.
    #[schemars(extend("exclusiveMinimum" = 0.0))]
    pub wheelbase: f64,
    /// How far the body sticks out behind the rear axle (world units, >= 0 and < `length`).
    /// Required.
    #[schemars(range(min = 0.0))]
    pub rear_overhang: f64,
    /// Largest steering angle either way (radians, strictly between 0 and pi/2). Required.
    #[schemars(extend("exclusiveMinimum" = 0.0, "exclusiveMaximum" = std::f64::consts::FRAC_PI_2))]
    pub max_steer: f64,
    /// Cruise speed along the global path (world units per second, >= 0 and <=
    /// `max_speed`). Default 1.0, the paper's.
    #[serde(default = "default_speed")]
    #[schemars(range(min = 0.0))]
    pub speed: f64,
    /// Highest speed the local planner may command (world units per second, > 0).
    /// Default 2.0.
    #[serde(default = "default_max_speed")]
    #[schemars(extend("exclusiveMinimum" = 0.0))]
    pub max_speed: f64,
    /// Largest acceleration (world units per second², > 0). Default 1.0.
    #[serde(default = "default_max_accel")]
    #[schemars(extend("exclusiveMinimum" = 0.0))]
    pub max_accel: f64,
    /// Largest braking deceleration, as a positive number (world units per second², > 0);
    /// the emergency brake uses it. Default 2.0.
    #[serde(default = "default_max_decel")]
    #[schemars(extend("exclusiveMinimum" = 0.0))]
    pub max_decel: f64,
    /// Radius of the sensed disc around the reference point (world units, > 0); a moving
    /// obstacle is known only once inside it. Default 6.0.
    #[serde(default = "default_sensor_range")]
    #[schemars(extend("exclusiveMinimum" = 0.0))]
    pub sensor_range: f64,
}

impl Robot {
    /// The robot's rectangle, as the planner, the decision algorithm and the simulation
    /// all see it.
    pub fn footprint(&self) -> Footprint {
        Footprint::new(self.length, self.width, self.rear_overhang)
    }

    /// The radius of its tightest turn, `wheelbase / tan(max_steer)`.
    pub fn turning_radius(&self) -> f64 {
        self.wheelbase / self.max_steer.tan()
    }
}

fn default_speed() -> f64 {
    1.0
}

fn default_max_speed() -> f64 {
    2.0
}

fn default_max_accel() -> f64 {
    1.0
}

fn default_max_decel() -> f64 {
    2.0
}

fn default_sensor_range() -> f64 {
    6.0
}

/// A position and heading of the robot's reference point.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Pose {
    /// x coordinate (world units). Required.
    pub x: f64,
    /// y coordinate (world units). Required.
    pub y: f64,
    /// Heading (radians, counter-clockwise from +x). Required.
    pub theta: f64,
}

/// A fixed obstacle: one simple polygon, convex or not.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct StaticObstacle {
    /// The vertices `[x, y]` in order, either orientation, without repeating the first at
    /// the end (world units). At least 3, no two consecutive equal, non-zero area, and no
    /// edge may cross or touch another except its two neighbours at their shared vertices.
    /// Required.
    #[schemars(length(min = 3))]
    pub polygon: Vec<[f64; 2]>,
}

/// A moving obstacle: a rectangle driving straight at constant speed from time `t0` on
/// (Assumption 5), or one replaying a recorded `trajectory` (real traffic, pedestrians),
/// which then replaces `x`, `y`, `theta`, `speed` and `t0`. Its shape is the robot's unless
/// given, as in the paper's Assumption 4.
///
/// In the file, a constant-velocity mover gives `x`, `y`, `theta` and `speed` (and `t0`); a
/// recorded one gives `trajectory` and none of those. Read in Rust, a recorded mover's
/// `x`, `y`, `theta` and `t0` are its first point's and `speed` its fastest leg's, so a
/// bound on how fast it moves is always at hand.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "MovingObstacleFields", into = "MovingObstacleFields")]
pub struct MovingObstacle {
    /// x of its reference point (middle of its rear axle) at time `t0` (world units).
    pub x: f64,
    /// y of its reference point at time `t0` (world units).
    pub y: f64,
    /// Heading at `t0` (radians).
    pub theta: f64,
    /// Its constant speed; for a recorded one, its fastest leg's (world units per second).
    pub speed: f64,
    /// Time at which it appears (seconds).
    pub t0: f64,
    /// Body length (world units), or the robot's.
    pub length: Option<f64>,
    /// Body width (world units), or the robot's.
    pub width: Option<f64>,
    /// Body overhang behind its reference point (world units), or the robot's.
    pub rear_overhang: Option<f64>,
    /// How fast its velocity may depart from what the robot senses (world units per
    /// second²), for the robot's passive-safety check; `None`: 0.
    pub max_accel: Option<f64>,
    /// The recorded motion, or `None` for a constant-velocity mover.
    pub trajectory: Option<Vec<TrajectoryPoint>>,
    /// How it moves: replayed, or reacting to the road users around it.
    pub behaviour: Behaviour,
    /// Its own Intelligent Driver Model parameters (an `idm` mover's), over `sim.traffic`'s.
    pub idm: Option<IdmFields>,
    /// Its own social force parameters (a `social_force` mover's), over `sim.traffic`'s.
    pub social_force: Option<SocialForceFields>,
}

/// One recorded pose of a mover.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct TrajectoryPoint {
    /// Time (seconds, >= 0, increasing along the trajectory). Required.
    pub t: f64,
    /// x of the reference point (world units). Required.
    pub x: f64,
    /// y of the reference point (world units). Required.
    pub y: f64,
    /// Heading (radians). Required.
    pub theta: f64,
    /// The recorded speed (world units per second, >= 0), for reference: the motion
    /// between points is linear in position. Optional.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(range(min = 0.0))]
    pub speed: Option<f64>,
}

impl TrajectoryPoint {
    /// The recorded pose.
    pub fn pose(&self) -> Pose2 {
        Pose2::new(self.x, self.y, self.theta)
    }
}

/// A moving obstacle as the file writes it (see [`MovingObstacle`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
#[schemars(rename = "MovingObstacle")]
pub struct MovingObstacleFields {
    /// x of its reference point (middle of its rear axle) at time `t0` (world units); it may
    /// start outside the world. Required unless `trajectory` is given.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub x: Option<f64>,
    /// y of its reference point at time `t0` (world units). Required unless `trajectory`
    /// is given.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub y: Option<f64>,
    /// Heading, which it keeps (radians, counter-clockwise from +x). Required unless
    /// `trajectory` is given.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub theta: Option<f64>,
    /// Speed, which it keeps (world units per second, >= 0). Required unless `trajectory`
    /// is given.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(range(min = 0.0))]
    pub speed: Option<f64>,
    /// Time at which it appears at (`x`, `y`) and starts moving (seconds, >= 0); before it
    /// the obstacle does not exist. Default 0; not with `trajectory`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(range(min = 0.0))]
    pub t0: Option<f64>,
    /// Body length (world units, > 0). Default: the robot's `length`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(extend("exclusiveMinimum" = 0.0))]
    pub length: Option<f64>,
    /// Body width (world units, > 0). Default: the robot's `width`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(extend("exclusiveMinimum" = 0.0))]
    pub width: Option<f64>,
    /// Body overhang behind its reference point (world units, >= 0 and < its length).
    /// Default: the robot's `rear_overhang`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(range(min = 0.0))]
    pub rear_overhang: Option<f64>,
    /// How fast its true velocity may depart from the one the robot senses (world units
    /// per second², >= 0): the robot's passive-safety check widens its prediction of the
    /// mover by `½ max_accel τ²` at `τ` seconds ahead (docs/method.md §4.5). Default 0: the
    /// mover keeps its velocity (the paper's Assumption 5); the ETH/UCY importer gives
    /// its pedestrians 1.5.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(range(min = 0.0))]
    pub max_accel: Option<f64>,
    /// A recorded motion instead of a constant velocity: at least 2 points, times
    /// increasing. The mover exists from the first point's time to the last's, moving
    /// linearly in position (heading along the shorter arc) between points, and is absent
    /// before and after. Default: none (a constant-velocity mover).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(length(min = 2))]
    pub trajectory: Option<Vec<TrajectoryPoint>>,
    /// How it moves (docs/method.md §4.6): `replay` (its constant velocity or its
    /// recording, blind to the robot), `idm` (its path's geometry, its speed by the
    /// Intelligent Driver Model against whoever is ahead in its lane, the robot included)
    /// or `social_force` (a pedestrian drawn along its recording and pushed off the robot,
    /// the others and the obstacles). Default `replay`.
    #[serde(default, skip_serializing_if = "is_replay")]
    pub behaviour: Behaviour,
    /// Its own Intelligent Driver Model parameters, field by field over `sim.traffic.idm`;
    /// only for an `idm` mover. Default: none.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub idm: Option<IdmFields>,
    /// Its own social force parameters, field by field over `sim.traffic.social_force`;
    /// only for a `social_force` mover. Default: none.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub social_force: Option<SocialForceFields>,
}

fn is_replay(b: &Behaviour) -> bool {
    *b == Behaviour::Replay
}

impl TryFrom<MovingObstacleFields> for MovingObstacle {
    type Error = String;

    fn try_from(f: MovingObstacleFields) -> Result<Self, String> {
        let shape = (f.length, f.width, f.rear_overhang);
        let reaction = (f.behaviour, f.idm, f.social_force);
        let mover = match f.trajectory {
            None => {
                let need = |v: Option<f64>, name: &str| {
                    v.ok_or_else(|| format!("missing field `{name}` (or give a `trajectory`)"))
                };
                MovingObstacle {
                    x: need(f.x, "x")?,
                    y: need(f.y, "y")?,
                    theta: need(f.theta, "theta")?,
                    speed: need(f.speed, "speed")?,
                    t0: f.t0.unwrap_or(0.0),
                    length: shape.0,
                    width: shape.1,
                    rear_overhang: shape.2,
                    max_accel: f.max_accel,
                    trajectory: None,
                    behaviour: Behaviour::Replay,
                    idm: None,
                    social_force: None,
                }
            }
            Some(points) => {
                let given = [
                    ("x", f.x),
                    ("y", f.y),
                    ("theta", f.theta),
                    ("speed", f.speed),
                    ("t0", f.t0),
                ];
                if let Some((name, _)) = given.iter().find(|(_, v)| v.is_some()) {
                    return Err(format!(
                        "`{name}` is for a constant-velocity mover: give it or `trajectory`, not both"
                    ));
                }
                MovingObstacle {
                    max_accel: f.max_accel,
                    ..MovingObstacle::recorded(points, shape)
                }
            }
        };
        Ok(MovingObstacle {
            behaviour: reaction.0,
            idm: reaction.1,
            social_force: reaction.2,
            ..mover
        })
    }
}

impl From<MovingObstacle> for MovingObstacleFields {
    fn from(m: MovingObstacle) -> Self {
        let constant = m.trajectory.is_none();
        let keep = |v: f64| constant.then_some(v);
        MovingObstacleFields {
            x: keep(m.x),
            y: keep(m.y),
            theta: keep(m.theta),
            speed: keep(m.speed),
            t0: keep(m.t0),
            length: m.length,
            width: m.width,
            rear_overhang: m.rear_overhang,
            max_accel: m.max_accel,
            trajectory: m.trajectory,
            behaviour: m.behaviour,
            idm: m.idm,
            social_force: m.social_force,
        }
    }
}

impl JsonSchema for MovingObstacle {
    fn schema_name() -> std::borrow::Cow<'static, str> {
        MovingObstacleFields::schema_name()
    }

    fn json_schema(generator: &mut schemars::SchemaGenerator) -> schemars::Schema {
        MovingObstacleFields::json_schema(generator)
    }
}

impl MovingObstacle {
    /// A mover replaying `points` (`(length, width, rear_overhang)` its shape, `None` the
    /// robot's): its `x`, `y`, `theta` and `t0` are the first point's, its `speed` the
    /// fastest leg's (0 for a trajectory that does not move or has fewer than 2 points,
    /// which validation refuses).
    pub fn recorded(
        points: Vec<TrajectoryPoint>,
        (length, width, rear_overhang): (Option<f64>, Option<f64>, Option<f64>),
    ) -> Self {
        let first = points.first().cloned().unwrap_or(TrajectoryPoint {
            t: 0.0,
            x: 0.0,
            y: 0.0,
            theta: 0.0,
            speed: None,
        });
        let speed = points
            .windows(2)
            .map(|p| {
                let d = (p[1].x - p[0].x).hypot(p[1].y - p[0].y);
                d / (p[1].t - p[0].t)
            })
            .filter(|v| v.is_finite())
            .fold(0.0_f64, f64::max);
        MovingObstacle {
            x: first.x,
            y: first.y,
            theta: first.theta,
            speed,
            t0: first.t,
            length,
            width,
            rear_overhang,
            max_accel: None,
            trajectory: Some(points),
            behaviour: Behaviour::Replay,
            idm: None,
            social_force: None,
        }
    }

    /// Its body length: its own if given, else the robot's (Assumption 4).
    pub fn length_or(&self, robot: &Robot) -> f64 {
        self.length.unwrap_or(robot.length)
    }

    /// Its body width: its own if given, else the robot's (Assumption 4).
    pub fn width_or(&self, robot: &Robot) -> f64 {
        self.width.unwrap_or(robot.width)
    }

    /// Its rear overhang: its own if given, else the robot's (Assumption 4).
    pub fn rear_overhang_or(&self, robot: &Robot) -> f64 {
        self.rear_overhang.unwrap_or(robot.rear_overhang)
    }

    /// Whether it keeps its velocity by definition (the paper's Assumption 5): a
    /// constant-velocity mover replayed. A recorded one's velocity changes, and a
    /// reactive one's depends on the robot: the robot estimates theirs.
    pub fn keeps_velocity(&self) -> bool {
        self.trajectory.is_none() && self.behaviour == Behaviour::Replay
    }

    /// How fast its velocity may depart from the sensed one (0 unless given).
    pub fn accel_bound(&self) -> f64 {
        self.max_accel.unwrap_or(0.0)
    }

    /// Its rectangle: its own dimensions where given, the robot's elsewhere.
    pub fn footprint(&self, robot: &Robot) -> Footprint {
        Footprint::new(
            self.length_or(robot),
            self.width_or(robot),
            self.rear_overhang_or(robot),
        )
    }
}

/// Settings of the global planner: the Bump-Surface and the genetic algorithm that searches
/// the path (paper section 3). The defaults are the paper's parameters.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields, default)]
pub struct PlannerConfig {
    /// Chromosomes per generation (>= 2). Default 250, the paper's.
    #[schemars(range(min = 2))]
    pub population: usize,
    /// Generations to evolve (>= 1). Default 500, the paper's.
    #[schemars(range(min = 1))]
    pub generations: usize,
    /// Probability that a selected pair is crossed over (in [0, 1]). Default 0.75, the
    /// paper's.
    #[schemars(range(min = 0.0, max = 1.0))]
    pub crossover_rate: f64,
    /// Probability that one gene is mutated (in [0, 1]). Default 0.004, the paper's.
    #[schemars(range(min = 0.0, max = 1.0))]
    pub mutation_rate: f64,
    /// Control points of the quadratic B-spline path, start and goal included (>= 3); the
    /// genes are the interior ones. Default 8, the paper's.
    #[schemars(range(min = 3))]
    pub control_points: usize,
    /// Points the path is resampled into for evaluation (>= 3), or null to choose from the
    /// world's size and the robot's. Default null.
    #[schemars(range(min = 3))]
    pub samples: Option<usize>,
    /// Points per side of the Bump-Surface's control net (>= 4, and small enough that the
    /// net's `grid² × 24` bytes stay within 256 MiB). Default 64.
    #[schemars(range(min = 4))]
    pub grid: usize,
    /// Smallest allowed distance from the robot's body to any obstacle or the world border
    /// (world units, >= 0). Default 0.05.
    #[schemars(range(min = 0.0))]
    pub d_safe: f64,
    /// Seed of the random generator; the same seed gives the same path. Default 0.
    pub seed: u64,
    /// Worker threads for fitness evaluation (>= 1); the result does not depend on it.
    /// Default 2.
    #[schemars(range(min = 1))]
    pub threads: usize,
    /// Whether gaps narrower than twice the robot's width are filled with virtual obstacles
    /// (paper section 2 A). Default true.
    pub fill_narrow_passages: bool,
    /// How the first generation is made: "seeded" (default) starts a quarter of it around
    /// a coarse A* route on the Bump-Surface grid; "random" draws every chromosome
    /// uniformly, as the paper does.
    pub init: InitKind,
    /// Which planner runs: "extended" (default) runs the GA as configured and, when its
    /// best path is infeasible, runs it again with more control points, seeded from
    /// several distinct A* routes and the best path so far, up to
    /// `max_control_points`, then polishes the feasible best; "paper" runs the GA once
    /// with `control_points` fixed, as the paper does (docs/method.md §3, §6).
    pub mode: PlannerMode,
    /// The most control points the extended planner goes to (>= `control_points`, at
    /// most 256), or, for a route too long for them, one per 8 turning radii of the
    /// shortest A* route plus 2 (docs/method.md §6). Ignored by the paper's mode.
    /// Default 24.
    #[schemars(range(min = 3, max = 256))]
    pub max_control_points: usize,
    /// Best chromosomes copied unchanged into the next generation (< `population`).
    /// Default 2.
    pub elitism: usize,
    /// Stop early after this many generations without improvement (>= 1), or null to run
    /// all `generations`. Default null.
    #[schemars(range(min = 1))]
    pub stall_generations: Option<usize>,
    /// Stop early after this much wall-clock time (seconds, > 0), or null for no limit; a
    /// limit makes the result depend on the machine's speed. Default null.
    #[schemars(extend("exclusiveMinimum" = 0.0))]
    pub time_limit: Option<f64>,
    /// Islands the population is split into (>= 1, each of more than `elitism`
    /// chromosomes): each evolves its share apart and sends copies of its `migrants` best
    /// to the next every `migration_interval` generations, so that the islands evolve in
    /// parallel between two migrations (docs/method.md, "islands"). Default 1, the
    /// paper's single population. The result does not depend on `threads` either way.
    #[schemars(range(min = 1))]
    pub islands: usize,
    /// Generations between two migrations between islands (>= 1). Default 20.
    #[schemars(range(min = 1))]
    pub migration_interval: usize,
    /// Chromosomes each island sends to the next at a migration (fewer than an island
    /// has). Default 2.
    pub migrants: usize,
}

impl Default for PlannerConfig {
    fn default() -> Self {
        PlannerConfig {
            population: 250,
            generations: 500,
            crossover_rate: 0.75,
            mutation_rate: 0.004,
            control_points: 8,
            samples: None,
            grid: 64,
            d_safe: 0.05,
            seed: 0,
            threads: 2,
            fill_narrow_passages: true,
            init: InitKind::Seeded,
            mode: PlannerMode::Extended,
            max_control_points: 24,
            elitism: 2,
            stall_generations: None,
            time_limit: None,
            islands: 1,
            migration_interval: 20,
            migrants: 2,
        }
    }
}

/// Which global planner runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "lowercase")]
pub enum PlannerMode {
    /// The paper's planner: one GA run with `control_points` fixed.
    Paper,
    /// The paper's GA run first; when its path is infeasible, runs with more control
    /// points from several distinct A* routes, and a final polish (an extension beyond the
    /// paper, docs/method.md §6).
    #[default]
    Extended,
}

impl PlannerMode {
    /// The mode's name in files and results.
    pub fn as_str(&self) -> &'static str {
        match self {
            PlannerMode::Paper => "paper",
            PlannerMode::Extended => "extended",
        }
    }

    /// The planner's name in a sentence ("the paper's planner").
    pub fn planner_name(&self) -> &'static str {
        match self {
            PlannerMode::Paper => "paper's",
            PlannerMode::Extended => "extended",
        }
    }
}

/// How the genetic algorithm makes its first generation.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "lowercase")]
pub enum InitKind {
    /// Uniformly random control points, as in the paper.
    Random,
    /// A quarter of the population around the control polygon of a coarse A* route over
    /// the free grid nodes, jittered; the rest random. Converges faster and more reliably
    /// than the paper's random start, with the same GA otherwise.
    #[default]
    Seeded,
}

impl InitKind {
    /// The kind's name in files and results.
    pub fn as_str(&self) -> &'static str {
        match self {
            InitKind::Random => "random",
            InitKind::Seeded => "seeded",
        }
    }
}

/// Settings of the decision algorithm (paper section 4.1) and of the local planner's
/// detour (section 4.2 B). The defaults are the paper's thresholds.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields, default)]
pub struct DecisionConfig {
    /// Time to collision at and above which an obstacle has no effect (seconds, >
    /// `ttc_critical`). Default 10.0, the paper's.
    pub ttc_warning: f64,
    /// Time to collision below which the robot brakes at once (seconds, >= 0). Default 1.0,
    /// the paper's.
    #[schemars(range(min = 0.0))]
    pub ttc_critical: f64,
    /// The robot and an obstacle are said to collide when their TTC is below this
    /// (seconds, >= 0, paper eq. 9), and the robot then brakes at once, as below
    /// `ttc_critical`; larger is more conservative. Default 1.0.
    #[schemars(range(min = 0.0))]
    pub delta: f64,
    /// Which future of the robot the decision uses. Default "paper".
    pub mode: DecisionMode,
    /// How much the collision area is grown before the speed profile is checked against
    /// it (world units, >= 0). Default 0.1.
    #[schemars(range(min = 0.0))]
    pub safety_margin: f64,
    /// Control points of a detour's B-spline, its ends included (>= 3). Default 5, the
    /// paper's.
    #[schemars(range(min = 3))]
    pub detour_control_points: usize,
    /// Chromosomes per generation of the detour's genetic algorithm (>= 2, and more than
    /// the planner's `elitism`). Default 40.
    #[schemars(range(min = 2))]
    pub detour_population: usize,
    /// Generations of the detour's genetic algorithm (>= 1). Default 40.
    #[schemars(range(min = 1))]
    pub detour_generations: usize,
}

impl Default for DecisionConfig {
    fn default() -> Self {
        DecisionConfig {
            ttc_warning: 10.0,
            ttc_critical: 1.0,
            delta: 1.0,
            mode: DecisionMode::Paper,
            safety_margin: 0.1,
            detour_control_points: 5,
            detour_population: 40,
            detour_generations: 40,
        }
    }
}

/// Which future of the robot the decision algorithm assumes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum DecisionMode {
    /// The robot keeps its current heading, as in the paper.
    #[default]
    Paper,
    /// The robot follows its planned path, which it knows: fewer false alarms on curves.
    PathAware,
}

/// Settings of the fixed-step simulation of the dynamic phase.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields, default)]
pub struct SimConfig {
    /// Time step (seconds, > 0). Default 0.05.
    #[schemars(extend("exclusiveMinimum" = 0.0))]
    pub dt: f64,
    /// When to give up if the goal is not reached (seconds, > 0), or null to derive it from
    /// the path's length and the robot's speed. Default null.
    #[schemars(extend("exclusiveMinimum" = 0.0))]
    pub t_max: Option<f64>,
    /// Arc spacing of the routes the robot drives, in units of the robot's smaller side
    /// (0.02 for the default 0.25-wide robot). Default 0.08.
    #[schemars(extend("exclusiveMinimum" = 0.0))]
    pub route_spacing: f64,
    /// What counts as standing, for the robot and for the movers it senses.
    pub standing: Standing,
    /// The escape search's motions and retry (docs/method.md §4.4).
    pub escape: EscapeTunables,
    /// The detour's retry and attempts (docs/method.md §4.2).
    pub detour: DetourTunables,
    /// The new global path's search (docs/method.md §4.4).
    pub replan: ReplanTunables,
    /// The reactive movers' parameters, for all of them (docs/method.md §4.6).
    pub traffic: TrafficTunables,
}

impl Default for SimConfig {
    fn default() -> Self {
        SimConfig {
            dt: 0.05,
            t_max: None,
            route_spacing: 0.08,
            standing: Standing::default(),
            escape: EscapeTunables::default(),
            detour: DetourTunables::default(),
            replan: ReplanTunables::default(),
            traffic: TrafficTunables::default(),
        }
    }
}
