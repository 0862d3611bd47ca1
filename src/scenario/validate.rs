//! The rules a parsed scenario must satisfy before anything is computed from it.
//!
//! Parsing only guarantees types; these rules catch the values the method cannot use (a
//! negative width, a steering limit of 90°, a grid that would need gigabytes), so that
//! every later stage may assume them. The first violation in file order is reported, as
//! `path: must be <requirement>, got <value>`.

use std::f64::consts::FRAC_PI_2;
use std::fmt::Display;

use super::types::{
    DecisionConfig, MovingObstacle, PlannerConfig, Pose, Robot, Scenario, SimConfig,
    StaticObstacle, TrajectoryPoint, WorldBounds,
};
use crate::error::{Error, Result};
use crate::geometry::polygon::check_simple_polygon;
use crate::geometry::{Bounds, Clearance, Pose2};

/// The most memory the Bump-Surface's control net may take (256 MiB); a larger `grid` is
/// refused before anything is allocated, so that a typo cannot exhaust the machine.
pub const MAX_GRID_BYTES: usize = 256 * 1024 * 1024;

/// Bytes per point of the control net: three `f64` (`u`, `v`, `z`).
const NET_POINT_BYTES: usize = 3 * std::mem::size_of::<f64>();

/// The most chromosomes of a population (the planner's or a detour's): each is scored
/// every generation, so more is hours of work, and a typo must not allocate terabytes.
pub const MAX_POPULATION: usize = 100_000;
/// The most generations of a search. The history grows as the search goes, so this bounds
/// its memory (about 40 bytes a generation) and a typo's run time.
pub const MAX_GENERATIONS: usize = 10_000_000;
/// The most control points of a path or a detour.
pub const MAX_CONTROL_POINTS: usize = 256;
/// The most samples a path's evaluation may be asked for.
pub const MAX_SAMPLES: usize = 65_536;
/// The most steps of a simulation (`t_max / dt`): its trajectory holds one pose a step.
pub const MAX_SIM_STEPS: usize = 10_000_000;
/// The most vertices of all static obstacles together: every step of the world's build is
/// `O(n log n)` in them, and this many take seconds (a 256 × 256 grid map traced into
/// polygons needs at most about 130,000).
pub const MAX_OBSTACLE_VERTICES: usize = 250_000;

/// The largest `planner.grid` whose control net fits in [`MAX_GRID_BYTES`], for callers
/// that choose a grid automatically or want to say what the limit is.
pub fn max_grid() -> usize {
    (MAX_GRID_BYTES / NET_POINT_BYTES).isqrt()
}

/// Checks every rule on `scenario` and returns the first violation as
/// [`Error::Scenario`]. Every constructor of [`Scenario`] calls it; call it yourself after
/// building or editing a `Scenario` in Rust.
pub fn validate(scenario: &Scenario) -> Result<()> {
    check_world(&scenario.world)?;
    check_robot(&scenario.robot)?;
    check_pose_in_world("start", &scenario.start, &scenario.world)?;
    check_pose_in_world("goal", &scenario.goal, &scenario.world)?;
    let vertices: usize = scenario
        .static_obstacles
        .iter()
        .map(|o| o.polygon.len())
        .sum();
    if vertices > MAX_OBSTACLE_VERTICES {
        return Err(Error::scenario(
            "static_obstacles",
            format!("must have at most {MAX_OBSTACLE_VERTICES} vertices in all, got {vertices}"),
        ));
    }
    for (i, obstacle) in scenario.static_obstacles.iter().enumerate() {
        check_static_obstacle(&format!("static_obstacles[{i}]"), obstacle)?;
    }
    for (i, obstacle) in scenario.moving_obstacles.iter().enumerate() {
        let at = format!("moving_obstacles[{i}]");
        check_moving_obstacle(&at, obstacle, &scenario.robot, &scenario.world)?;
    }
    check_planner(&scenario.planner)?;
    check_decision(&scenario.decision, &scenario.planner)?;
    check_sim(&scenario.sim)?;
    check_poses_clear(scenario)
}

/// The start and goal rectangles must touch no obstacle nor the border and keep
/// `planner.d_safe` from them: no path can leave or reach a pose that is already unsafe.
fn check_poses_clear(scenario: &Scenario) -> Result<()> {
    let obstacles = scenario.static_obstacle_set()?;
    let w = &scenario.world;
    let bounds = Bounds::new(w.xmin, w.ymin, w.xmax, w.ymax);
    let r = &scenario.robot;
    let footprint = r.footprint();
    let d_safe = scenario.planner.d_safe;
    let clearance_of = Clearance {
        obstacles: &obstacles,
        field: None,
        bounds: &bounds,
        footprint: &footprint,
    };
    for (name, pose) in [("start", &scenario.start), ("goal", &scenario.goal)] {
        let pose = Pose2::new(pose.x, pose.y, pose.theta);
        let clearance = clearance_of.at(&pose, f64::INFINITY);
        if clearance == 0.0 {
            return Err(Error::scenario(
                name,
                "the robot's rectangle touches an obstacle or the world's border",
            ));
        }
        if clearance < d_safe {
            return Err(Error::scenario(
                name,
                format!(
                    "the robot's rectangle is {clearance} from the nearest obstacle or border, closer than planner.d_safe = {d_safe}"
                ),
            ));
        }
    }
    Ok(())
}

fn check_world(world: &WorldBounds) -> Result<()> {
    finite("world.xmin", world.xmin)?;
    finite("world.ymin", world.ymin)?;
    finite("world.xmax", world.xmax)?;
    finite("world.ymax", world.ymax)?;
    greater_than_field("world.xmax", world.xmax, "world.xmin", world.xmin)?;
    greater_than_field("world.ymax", world.ymax, "world.ymin", world.ymin)?;
    // Far apart finite bounds can still have an extent beyond f64.
    require(
        (world.xmax - world.xmin).is_finite(),
        "world.xmax",
        "at a finite distance from world.xmin",
        format!("{:e}", world.xmax),
    )?;
    require(
        (world.ymax - world.ymin).is_finite(),
        "world.ymax",
        "at a finite distance from world.ymin",
        format!("{:e}", world.ymax),
    )
}

fn check_robot(robot: &Robot) -> Result<()> {
    positive("robot.length", robot.length)?;
    positive("robot.width", robot.width)?;
    positive("robot.wheelbase", robot.wheelbase)?;
    non_negative("robot.rear_overhang", robot.rear_overhang)?;
    less_than_field(
        "robot.rear_overhang",
        robot.rear_overhang,
        "robot.length",
        robot.length,
    )?;
    finite("robot.max_steer", robot.max_steer)?;
    require(
        robot.max_steer > 0.0 && robot.max_steer < FRAC_PI_2,
        "robot.max_steer",
        "in (0, pi/2)",
        robot.max_steer,
    )?;
    // A cruise speed of 0 never reaches the goal.
    positive("robot.speed", robot.speed)?;
    positive("robot.max_speed", robot.max_speed)?;
    require(
        robot.speed <= robot.max_speed,
        "robot.speed",
        format!("<= robot.max_speed = {}", robot.max_speed),
        robot.speed,
    )?;
    positive("robot.max_accel", robot.max_accel)?;
    positive("robot.max_decel", robot.max_decel)?;
    positive("robot.sensor_range", robot.sensor_range)
}

fn check_pose_in_world(name: &str, pose: &Pose, world: &WorldBounds) -> Result<()> {
    within_world(&format!("{name}.x"), pose.x, world.xmin, world.xmax)?;
    within_world(&format!("{name}.y"), pose.y, world.ymin, world.ymax)?;
    finite(&format!("{name}.theta"), pose.theta)
}

fn check_static_obstacle(at: &str, obstacle: &StaticObstacle) -> Result<()> {
    let polygon = format!("{at}.polygon");
    for (j, vertex) in obstacle.polygon.iter().enumerate() {
        for (k, &coordinate) in vertex.iter().enumerate() {
            finite(&format!("{polygon}[{j}][{k}]"), coordinate)?;
        }
    }
    check_simple_polygon(&obstacle.polygon).map_err(|problem| Error::scenario(polygon, problem))
}

fn check_moving_obstacle(
    at: &str,
    obstacle: &MovingObstacle,
    robot: &Robot,
    world: &WorldBounds,
) -> Result<()> {
    let field = |name: &str| format!("{at}.{name}");
    if let Some(points) = &obstacle.trajectory {
        check_trajectory(&field("trajectory"), points, world)?;
    }
    finite(&field("x"), obstacle.x)?;
    finite(&field("y"), obstacle.y)?;
    within_reach(at, obstacle.x, obstacle.y, world)?;
    finite(&field("theta"), obstacle.theta)?;
    non_negative(&field("speed"), obstacle.speed)?;
    non_negative(&field("t0"), obstacle.t0)?;
    if let Some(a) = obstacle.max_accel {
        non_negative(&field("max_accel"), a)?;
    }
    if let Some(length) = obstacle.length {
        positive(&field("length"), length)?;
    }
    if let Some(width) = obstacle.width {
        positive(&field("width"), width)?;
    }
    super::traffic::check_reaction(at, obstacle)?;
    let length = obstacle.length_or(robot);
    match obstacle.rear_overhang {
        Some(rear_overhang) => {
            non_negative(&field("rear_overhang"), rear_overhang)?;
            require(
                rear_overhang < length,
                &field("rear_overhang"),
                format!("< its length = {length}"),
                rear_overhang,
            )
        }
        // Its own length with the robot's overhang: the pair must still make a body.
        None => require(
            length > robot.rear_overhang,
            &field("length"),
            format!(
                "> the rear_overhang it takes from the robot = {}",
                robot.rear_overhang
            ),
            length,
        ),
    }
}

/// A recorded trajectory: at least 2 points, finite poses, times from 0 on, increasing.
fn check_trajectory(at: &str, points: &[TrajectoryPoint], world: &WorldBounds) -> Result<()> {
    require(
        points.len() >= 2,
        at,
        "at least 2 points",
        points.len() as f64,
    )?;
    for (i, p) in points.iter().enumerate() {
        let field = |name: &str| format!("{at}[{i}].{name}");
        non_negative(&field("t"), p.t)?;
        finite(&field("x"), p.x)?;
        finite(&field("y"), p.y)?;
        finite(&field("theta"), p.theta)?;
        if let Some(speed) = p.speed {
            non_negative(&field("speed"), speed)?;
        }
        within_reach(&format!("{at}[{i}]"), p.x, p.y, world)?;
        if i > 0 {
            let before = &points[i - 1];
            require(
                p.t > before.t,
                &field("t"),
                format!("> the time before it = {}", before.t),
                p.t,
            )?;
            // a leg crossed in no time has no velocity to estimate or interpolate
            let speed = (p.x - before.x).hypot(p.y - before.y) / (p.t - before.t);
            require(
                speed.is_finite(),
                &field("t"),
                format!(
                    "far enough after the time before it = {} for a finite speed on the leg",
                    before.t
                ),
                p.t,
            )?;
        }
    }
    Ok(())
}

/// A mover's position must be at a finite distance from the world, with room to spare:
/// four times its distance from the world's centre finite, so that every difference of
/// two positions the simulation forms (mover to robot, one point to the next, a point
/// interpolated between two) stays finite. Scale-free, as the format's other rules:
/// `(x, y)` may be as far as the world's own size allows.
fn within_reach(path: &str, x: f64, y: f64, world: &WorldBounds) -> Result<()> {
    let (cx, cy) = (
        0.5 * world.xmin + 0.5 * world.xmax,
        0.5 * world.ymin + 0.5 * world.ymax,
    );
    let reach =
        4.0 * (x - cx).hypot(y - cy) + (world.xmax - world.xmin) + (world.ymax - world.ymin);
    require(
        reach.is_finite(),
        path,
        "at a finite distance from the world (four times its distance from the world's \
         centre, plus the world's size, finite)",
        format!("({x:e}, {y:e})"),
    )
}

/// Every island has more chromosomes than the elites it keeps, and, where there are
/// several, more than it sends.
fn check_islands(planner: &PlannerConfig) -> Result<()> {
    at_least("planner.islands", planner.islands, 1)?;
    at_least("planner.migration_interval", planner.migration_interval, 1)?;
    // the smallest island's share (the first ones take the remainder)
    let share = planner.population / planner.islands;
    require(
        share > planner.elitism,
        "planner.islands",
        format!(
            "at most planner.population / (planner.elitism + 1) = {} (each island has more \
             chromosomes than the elitism = {} it keeps)",
            planner.population / (planner.elitism + 1),
            planner.elitism
        ),
        planner.islands,
    )?;
    if planner.islands == 1 {
        return Ok(()); // one population: nothing migrates
    }
    require(
        planner.migrants < share,
        "planner.migrants",
        format!("< an island's share of the population = {share}"),
        planner.migrants,
    )
}

fn check_planner(planner: &PlannerConfig) -> Result<()> {
    within("planner.population", planner.population, 2, MAX_POPULATION)?;
    within(
        "planner.generations",
        planner.generations,
        1,
        MAX_GENERATIONS,
    )?;
    probability("planner.crossover_rate", planner.crossover_rate)?;
    probability("planner.mutation_rate", planner.mutation_rate)?;
    within(
        "planner.control_points",
        planner.control_points,
        3,
        MAX_CONTROL_POINTS,
    )?;
    require(
        planner.max_control_points >= planner.control_points,
        "planner.max_control_points",
        format!(">= planner.control_points = {}", planner.control_points),
        planner.max_control_points,
    )?;
    within(
        "planner.max_control_points",
        planner.max_control_points,
        3,
        MAX_CONTROL_POINTS,
    )?;
    if let Some(samples) = planner.samples {
        within("planner.samples", samples, 3, MAX_SAMPLES)?;
    }
    check_grid(planner.grid)?;
    non_negative("planner.d_safe", planner.d_safe)?;
    at_least("planner.threads", planner.threads, 1)?;
    require(
        planner.elitism < planner.population,
        "planner.elitism",
        format!("< planner.population = {}", planner.population),
        planner.elitism,
    )?;
    check_islands(planner)?;
    if let Some(stall) = planner.stall_generations {
        at_least("planner.stall_generations", stall, 1)?;
    }
    if let Some(time_limit) = planner.time_limit {
        positive("planner.time_limit", time_limit)?;
    }
    Ok(())
}

/// The grid must be fine enough for a bi-quadratic surface and small enough for memory;
/// the byte count uses checked arithmetic so that a huge value cannot wrap around.
fn check_grid(grid: usize) -> Result<()> {
    at_least("planner.grid", grid, 4)?;
    let needed = match net_bytes(grid) {
        Some(bytes) if bytes <= MAX_GRID_BYTES => return Ok(()),
        Some(bytes) => bytes.to_string(),
        None => format!("more than {}", usize::MAX),
    };
    Err(Error::scenario(
        "planner.grid",
        format!(
            "{grid} needs {needed} bytes for the Bump-Surface net, over the cap of \
             {MAX_GRID_BYTES} bytes"
        ),
    ))
}

/// Bytes of a `grid × grid` control net, or `None` when that overflows `usize`.
fn net_bytes(grid: usize) -> Option<usize> {
    grid.checked_mul(grid)?.checked_mul(NET_POINT_BYTES)
}

/// The detour reuses the planner's genetic algorithm with its `elitism` on a population of
/// its own, so that population must be larger than the elite too.
fn check_decision(decision: &DecisionConfig, planner: &PlannerConfig) -> Result<()> {
    finite("decision.ttc_warning", decision.ttc_warning)?;
    non_negative("decision.ttc_critical", decision.ttc_critical)?;
    greater_than_field(
        "decision.ttc_warning",
        decision.ttc_warning,
        "decision.ttc_critical",
        decision.ttc_critical,
    )?;
    non_negative("decision.delta", decision.delta)?;
    non_negative("decision.safety_margin", decision.safety_margin)?;
    within(
        "decision.detour_control_points",
        decision.detour_control_points,
        3,
        MAX_CONTROL_POINTS,
    )?;
    within(
        "decision.detour_population",
        decision.detour_population,
        2,
        MAX_POPULATION,
    )?;
    require(
        decision.detour_population > planner.elitism,
        "decision.detour_population",
        format!("> planner.elitism = {}", planner.elitism),
        decision.detour_population,
    )?;
    within(
        "decision.detour_generations",
        decision.detour_generations,
        1,
        MAX_GENERATIONS,
    )
}

fn check_sim(sim: &SimConfig) -> Result<()> {
    positive("sim.dt", sim.dt)?;
    positive("sim.route_spacing", sim.route_spacing)?;
    non_negative("sim.standing.robot", sim.standing.robot)?;
    non_negative("sim.standing.mover", sim.standing.mover)?;
    non_negative("sim.standing.stuck_time", sim.standing.stuck_time)?;
    non_negative("sim.escape.retry", sim.escape.retry)?;
    non_negative("sim.escape.way_out_gap", sim.escape.way_out_gap)?;
    non_negative("sim.detour.retry", sim.detour.retry)?;
    positive("sim.replan.room_kept", sim.replan.room_kept)?;
    super::traffic::check_idm("sim.traffic.idm", &sim.traffic.idm)?;
    super::traffic::check_social_force("sim.traffic.social_force", &sim.traffic.social_force)?;
    let offsets = sim.escape.offsets.len();
    require(
        offsets > 0,
        "sim.escape.offsets",
        "at least one offset",
        offsets,
    )?;
    let efforts = sim.replan.effort.len();
    require(
        efforts > 0,
        "sim.replan.effort",
        "at least one search",
        efforts,
    )?;
    if let Some(t_max) = sim.t_max {
        positive("sim.t_max", t_max)?;
        let steps = t_max / sim.dt;
        require(
            steps <= MAX_SIM_STEPS as f64,
            "sim.dt",
            format!(
                "at least sim.t_max / {MAX_SIM_STEPS} = {} (the run would take {steps:.0} \
                 steps, over the cap of {MAX_SIM_STEPS})",
                t_max / MAX_SIM_STEPS as f64
            ),
            sim.dt,
        )?;
    }
    Ok(())
}

/// `path: must be between min and max, got value` unless `min <= value <= max`.
fn within(path: &str, value: usize, min: usize, max: usize) -> Result<()> {
    at_least(path, value, min)?;
    require(value <= max, path, format!("<= {max}"), value)
}

/// `path: must be <requirement>, got <value>` unless the rule `holds`.
pub(super) fn require(
    holds: bool,
    path: &str,
    requirement: impl Display,
    value: impl Display,
) -> Result<()> {
    if holds {
        Ok(())
    } else {
        Err(Error::scenario(
            path,
            format!("must be {requirement}, got {value}"),
        ))
    }
}

/// NaN and infinities pass no comparison meaningfully, so they get their own message and
/// are checked before any other rule on the same number.
pub(super) fn finite(path: &str, value: f64) -> Result<()> {
    require(value.is_finite(), path, "a finite number", value)
}

pub(super) fn positive(path: &str, value: f64) -> Result<()> {
    finite(path, value)?;
    require(value > 0.0, path, "> 0", value)
}

pub(super) fn non_negative(path: &str, value: f64) -> Result<()> {
    finite(path, value)?;
    require(value >= 0.0, path, ">= 0", value)
}

pub(super) fn probability(path: &str, value: f64) -> Result<()> {
    finite(path, value)?;
    require((0.0..=1.0).contains(&value), path, "in [0, 1]", value)
}

fn at_least(path: &str, value: usize, min: usize) -> Result<()> {
    require(value >= min, path, format!(">= {min}"), value)
}

/// Both numbers are already known to be finite.
fn greater_than_field(path: &str, value: f64, other_path: &str, other: f64) -> Result<()> {
    require(
        value > other,
        path,
        format!("> {other_path} = {other}"),
        value,
    )
}

/// Both numbers are already known to be finite.
fn less_than_field(path: &str, value: f64, other_path: &str, other: f64) -> Result<()> {
    require(
        value < other,
        path,
        format!("< {other_path} = {other}"),
        value,
    )
}

fn within_world(path: &str, value: f64, min: f64, max: f64) -> Result<()> {
    finite(path, value)?;
    require(
        (min..=max).contains(&value),
        path,
        format!("within world [{min}, {max}]"),
        value,
    )
}

#[cfg(test)]
mod tests {
    use serde_json::{json, Value};

    use super::*;
    use crate::scenario::{DecisionMode, InitKind, EXAMPLES};

    /// The paper-like example as a JSON value: it has every kind of section and list.
    fn good() -> Value {
        serde_json::from_str(EXAMPLES[0].1).unwrap()
    }

    /// Sets the value at a JSON pointer, creating missing object keys on the way.
    fn set(value: &mut Value, pointer: &str, new: Value) {
        let mut target = value;
        for key in pointer.split('/').skip(1) {
            target = match target {
                Value::Array(items) => &mut items[key.parse::<usize>().unwrap()],
                absent_or_object => {
                    if absent_or_object.is_null() {
                        *absent_or_object = json!({});
                    }
                    let map = absent_or_object.as_object_mut().unwrap();
                    map.entry(key).or_insert(Value::Null)
                }
            };
        }
        *target = new;
    }

    /// The error `Scenario::from_value` gives for the good scenario changed at `pointer`.
    fn error_with(pointer: &str, new: Value) -> String {
        let mut value = good();
        set(&mut value, pointer, new);
        Scenario::from_value(value).unwrap_err().to_string()
    }

    fn assert_rejected(pointer: &str, new: Value, expected: &str) {
        assert_eq!(error_with(pointer, new), expected, "setting {pointer}");
    }

    /// The error `validate` gives for the good scenario changed in Rust.
    fn struct_error(change: impl FnOnce(&mut Scenario)) -> String {
        let mut scenario = Scenario::from_value(good()).unwrap();
        change(&mut scenario);
        validate(&scenario).unwrap_err().to_string()
    }

    #[test]
    fn examples_load_and_round_trip() {
        for (name, text) in EXAMPLES {
            let scenario = Scenario::from_json(text).unwrap_or_else(|e| panic!("{name}: {e}"));
            assert_eq!(
                Scenario::from_json(&scenario.to_json()).unwrap(),
                scenario,
                "{name}"
            );
            assert_eq!(
                Scenario::from_value(scenario.to_value()).unwrap(),
                scenario,
                "{name}"
            );
        }
    }

    #[test]
    fn absent_sections_get_their_defaults() {
        let mut value = good();
        let map = value.as_object_mut().unwrap();
        for section in [
            "planner",
            "decision",
            "sim",
            "static_obstacles",
            "moving_obstacles",
        ] {
            map.remove(section);
        }
        for field in [
            "speed",
            "max_speed",
            "max_accel",
            "max_decel",
            "sensor_range",
        ] {
            map["robot"].as_object_mut().unwrap().remove(field);
        }
        let scenario = Scenario::from_value(value).unwrap();
        assert_eq!(scenario.planner, PlannerConfig::default());
        assert_eq!(scenario.decision, DecisionConfig::default());
        assert_eq!(scenario.sim, SimConfig::default());
        assert!(scenario.static_obstacles.is_empty() && scenario.moving_obstacles.is_empty());
        let robot = &scenario.robot;
        assert_eq!(
            [
                robot.speed,
                robot.max_speed,
                robot.max_accel,
                robot.max_decel,
                robot.sensor_range
            ],
            [1.0, 2.0, 1.0, 2.0, 6.0]
        );
    }

    #[test]
    fn absent_fields_of_a_section_get_their_defaults() {
        let mut value = good();
        set(&mut value, "/planner", json!({"population": 40}));
        set(
            &mut value,
            "/moving_obstacles/0",
            json!({"x": 1, "y": 2, "theta": 0, "speed": 1}),
        );
        let scenario = Scenario::from_value(value).unwrap();
        let expected = PlannerConfig {
            population: 40,
            ..PlannerConfig::default()
        };
        assert_eq!(scenario.planner, expected);
        let mover = &scenario.moving_obstacles[0];
        assert_eq!(
            (mover.t0, mover.length, mover.width, mover.rear_overhang),
            (0.0, None, None, None)
        );
        assert_eq!(mover.length_or(&scenario.robot), scenario.robot.length);
        assert_eq!(mover.width_or(&scenario.robot), scenario.robot.width);
        assert_eq!(
            mover.rear_overhang_or(&scenario.robot),
            scenario.robot.rear_overhang
        );
    }

    #[test]
    fn serialization_omits_absent_names_and_writes_automatic_settings_as_null() {
        let mut scenario = Scenario::from_value(good()).unwrap();
        scenario.name = None;
        scenario.description = None;
        let value = scenario.to_value();
        assert!(value.get("name").is_none() && value.get("description").is_none());
        assert_eq!(value["planner"]["samples"], Value::Null);
        assert_eq!(value["sim"]["t_max"], Value::Null);
        assert_eq!(value["planner"]["init"], "seeded");
        assert_eq!(value["decision"]["mode"], "paper");
        assert!(value["moving_obstacles"][0].get("length").is_none());
    }

    #[test]
    fn enums_use_their_file_names() {
        let mut value = good();
        set(&mut value, "/planner/init", json!("seeded"));
        set(&mut value, "/decision/mode", json!("path_aware"));
        let scenario = Scenario::from_value(value).unwrap();
        assert_eq!(scenario.planner.init, InitKind::Seeded);
        assert_eq!(scenario.decision.mode, DecisionMode::PathAware);
        let error = error_with("/planner/init", json!("clever"));
        assert!(
            error.starts_with("planner.init: unknown variant `clever`"),
            "{error}"
        );
    }

    #[test]
    fn missing_key_gives_its_path() {
        let mut value = good();
        value.as_object_mut().unwrap().remove("world");
        let error = Scenario::from_value(value).unwrap_err().to_string();
        assert_eq!(error, "world: missing required field");
        let mut value = good();
        value["static_obstacles"][2]
            .as_object_mut()
            .unwrap()
            .remove("polygon");
        let error = Scenario::from_value(value).unwrap_err().to_string();
        assert_eq!(error, "static_obstacles[2].polygon: missing required field");
    }

    #[test]
    fn unknown_key_gives_its_path() {
        let error = error_with("/robot/colour", json!("red"));
        assert!(
            error.starts_with("robot.colour: unknown field; expected one of `length`"),
            "{error}"
        );
        let error = error_with("/colour", json!("red"));
        assert!(error.starts_with("colour: unknown field"), "{error}");
    }

    #[test]
    fn wrong_type_gives_its_path() {
        let error = error_with("/robot/width", json!("wide"));
        assert!(
            error.starts_with("robot.width: invalid type: string \"wide\""),
            "{error}"
        );
        let error = error_with("/static_obstacles/2/polygon/0", json!([1, "a"]));
        assert!(
            error.starts_with("static_obstacles[2].polygon[0][1]: invalid type"),
            "{error}"
        );
        let error = error_with("/planner/threads", json!(-1));
        assert!(
            error.starts_with("planner.threads: invalid value: integer `-1`"),
            "{error}"
        );
    }

    #[test]
    fn text_errors_keep_the_path_first_and_the_position_last() {
        let text = EXAMPLES[0]
            .1
            .replacen("\"width\": 0.25", "\"width\": \"wide\"", 1);
        let error = Scenario::from_json(&text).unwrap_err().to_string();
        assert!(error.starts_with("robot.width: invalid type"), "{error}");
        assert!(error.ends_with("at line 12 column 17"), "{error}");
        let error = Scenario::from_json("{\"world\": {")
            .unwrap_err()
            .to_string();
        assert!(error.starts_with("world: EOF while parsing"), "{error}");
        let error = Scenario::from_json("{").unwrap_err().to_string();
        assert!(error.starts_with("<root>: EOF while parsing"), "{error}");
        let error = Scenario::from_json("\"a scenario\"")
            .unwrap_err()
            .to_string();
        assert!(error.starts_with("<root>: invalid type: string"), "{error}");
        let error = Scenario::from_json(&format!("{} x", EXAMPLES[0].1)).unwrap_err();
        assert!(
            error.to_string().starts_with("<root>: trailing characters"),
            "{error}"
        );
    }

    #[test]
    fn load_reads_a_written_scenario_back() {
        let scenario = Scenario::from_value(good()).unwrap();
        let file =
            std::env::temp_dir().join(format!("bumpsurf_scenario_{}.json", std::process::id()));
        std::fs::write(&file, scenario.to_json()).unwrap();
        let loaded = Scenario::load(&file);
        std::fs::remove_file(&file).unwrap();
        assert_eq!(loaded.unwrap(), scenario);
    }

    #[test]
    fn load_reports_unreadable_files_with_their_path() {
        let error = Scenario::load("/nonexistent/scenario.json").unwrap_err();
        assert!(matches!(&error, Error::Io { path, .. } if path == "/nonexistent/scenario.json"));
    }

    #[test]
    fn world_must_have_positive_extent() {
        assert_rejected(
            "/world/xmin",
            json!(10),
            "world.xmax: must be > world.xmin = 10, got 10",
        );
        assert_rejected(
            "/world/ymax",
            json!(-1),
            "world.ymax: must be > world.ymin = 0, got -1",
        );
    }

    #[test]
    fn robot_dimensions_must_be_positive() {
        assert_rejected(
            "/robot/length",
            json!(0),
            "robot.length: must be > 0, got 0",
        );
        assert_rejected(
            "/robot/width",
            json!(-1),
            "robot.width: must be > 0, got -1",
        );
        assert_rejected(
            "/robot/wheelbase",
            json!(-0.5),
            "robot.wheelbase: must be > 0, got -0.5",
        );
    }

    #[test]
    fn rear_overhang_must_lie_within_the_body() {
        assert_rejected(
            "/robot/rear_overhang",
            json!(-0.1),
            "robot.rear_overhang: must be >= 0, got -0.1",
        );
        assert_rejected(
            "/robot/rear_overhang",
            json!(0.5),
            "robot.rear_overhang: must be < robot.length = 0.5, got 0.5",
        );
    }

    #[test]
    fn max_steer_must_be_strictly_between_zero_and_a_right_angle() {
        assert_rejected(
            "/robot/max_steer",
            json!(0),
            "robot.max_steer: must be in (0, pi/2), got 0",
        );
        let right_angle = json!(FRAC_PI_2);
        let expected = format!("robot.max_steer: must be in (0, pi/2), got {FRAC_PI_2}");
        assert_rejected("/robot/max_steer", right_angle, &expected);
    }

    #[test]
    fn sizes_that_would_exhaust_memory_or_time_are_refused_before_any_work() {
        assert_rejected(
            "/planner/generations",
            json!(1_000_000_000u64),
            "planner.generations: must be <= 10000000, got 1000000000",
        );
        assert_rejected(
            "/planner/population",
            json!(1u64 << 63),
            "planner.population: must be <= 100000, got 9223372036854775808",
        );
        assert_rejected(
            "/planner/control_points",
            json!(1u64 << 63),
            "planner.control_points: must be <= 256, got 9223372036854775808",
        );
        assert_rejected(
            "/planner/samples",
            json!(1u64 << 62),
            "planner.samples: must be <= 65536, got 4611686018427387904",
        );
        assert_rejected(
            "/decision/detour_generations",
            json!(1u64 << 62),
            "decision.detour_generations: must be <= 10000000, got 4611686018427387904",
        );
        assert_rejected(
            "/decision/detour_population",
            json!(10_000_000),
            "decision.detour_population: must be <= 100000, got 10000000",
        );
        assert_rejected(
            "/sim",
            json!({"dt": 1e-9, "t_max": 35.0}),
            "sim.dt: must be at least sim.t_max / 10000000 = 0.0000035 (the run would take \
             35000000000 steps, over the cap of 10000000), got 0.000000001",
        );
        let far = error_with(
            "/world",
            json!({"xmin": -1e308, "ymin": 0.0, "xmax": 1e308, "ymax": 10.0}),
        );
        assert!(far.starts_with("world."), "{far}");
    }

    #[test]
    fn speeds_and_rates_must_be_usable() {
        assert_rejected(
            "/robot/speed",
            json!(-1),
            "robot.speed: must be > 0, got -1",
        );
        assert_rejected("/robot/speed", json!(0), "robot.speed: must be > 0, got 0");
        assert_rejected(
            "/robot/max_speed",
            json!(0),
            "robot.max_speed: must be > 0, got 0",
        );
        assert_rejected(
            "/robot/speed",
            json!(3),
            "robot.speed: must be <= robot.max_speed = 2, got 3",
        );
        assert_rejected(
            "/robot/max_accel",
            json!(0),
            "robot.max_accel: must be > 0, got 0",
        );
        assert_rejected(
            "/robot/max_decel",
            json!(-2),
            "robot.max_decel: must be > 0, got -2",
        );
        assert_rejected(
            "/robot/sensor_range",
            json!(0),
            "robot.sensor_range: must be > 0, got 0",
        );
    }

    #[test]
    fn start_and_goal_must_lie_in_the_world() {
        assert_rejected(
            "/start/x",
            json!(12),
            "start.x: must be within world [0, 10], got 12",
        );
        assert_rejected(
            "/goal/y",
            json!(-0.5),
            "goal.y: must be within world [0, 10], got -0.5",
        );
    }

    #[test]
    fn non_finite_numbers_are_caught_for_rust_callers() {
        let error = struct_error(|s| s.robot.width = f64::NAN);
        assert_eq!(error, "robot.width: must be a finite number, got NaN");
        let error = struct_error(|s| s.world.xmax = f64::INFINITY);
        assert_eq!(error, "world.xmax: must be a finite number, got inf");
        let error = struct_error(|s| s.start.theta = f64::NAN);
        assert_eq!(error, "start.theta: must be a finite number, got NaN");
        let error = struct_error(|s| s.static_obstacles[1].polygon[3][0] = f64::NEG_INFINITY);
        assert_eq!(
            error,
            "static_obstacles[1].polygon[3][0]: must be a finite number, got -inf"
        );
        let error = struct_error(|s| s.moving_obstacles[0].theta = f64::NAN);
        assert_eq!(
            error,
            "moving_obstacles[0].theta: must be a finite number, got NaN"
        );
        let error = struct_error(|s| s.sim.t_max = Some(f64::INFINITY));
        assert_eq!(error, "sim.t_max: must be a finite number, got inf");
    }

    #[test]
    fn polygons_must_be_simple() {
        assert_rejected(
            "/static_obstacles/1/polygon",
            json!([[0, 0], [1, 0]]),
            "static_obstacles[1].polygon: needs at least 3 vertices, got 2",
        );
        assert_rejected(
            "/static_obstacles/1/polygon",
            json!([[0, 0], [1, 1], [1, 0], [0, 1]]),
            "static_obstacles[1].polygon: self-intersecting (edges 0 and 2 cross)",
        );
        assert_rejected(
            "/static_obstacles/0/polygon",
            json!([[0, 0], [1, 0], [2, 0]]),
            "static_obstacles[0].polygon: has zero area",
        );
        let error = error_with(
            "/static_obstacles/0/polygon",
            json!([[0, 0], [1, 0], [0, 1], [0, 0]]),
        );
        assert!(
            error.starts_with("static_obstacles[0].polygon: vertex 3 coincides"),
            "{error}"
        );
    }

    #[test]
    fn moving_obstacles_must_be_usable() {
        let mover = "/moving_obstacles/1";
        assert_rejected(
            &format!("{mover}/speed"),
            json!(-1),
            "moving_obstacles[1].speed: must be >= 0, got -1",
        );
        assert_rejected(
            &format!("{mover}/t0"),
            json!(-2),
            "moving_obstacles[1].t0: must be >= 0, got -2",
        );
        assert_rejected(
            &format!("{mover}/length"),
            json!(0),
            "moving_obstacles[1].length: must be > 0, got 0",
        );
        assert_rejected(
            &format!("{mover}/width"),
            json!(-1),
            "moving_obstacles[1].width: must be > 0, got -1",
        );
        assert_rejected(
            &format!("{mover}/max_accel"),
            json!(-1.5),
            "moving_obstacles[1].max_accel: must be >= 0, got -1.5",
        );
        assert_rejected(
            &format!("{mover}/rear_overhang"),
            json!(-0.1),
            "moving_obstacles[1].rear_overhang: must be >= 0, got -0.1",
        );
        assert_rejected(
            &format!("{mover}/rear_overhang"),
            json!(0.6),
            "moving_obstacles[1].rear_overhang: must be < its length = 0.5, got 0.6",
        );
        assert_rejected(
            &format!("{mover}/length"),
            json!(0.05),
            "moving_obstacles[1].length: must be > the rear_overhang it takes from the robot = 0.075, got 0.05",
        );
    }

    #[test]
    fn planner_counts_must_be_usable() {
        assert_rejected(
            "/planner/population",
            json!(1),
            "planner.population: must be >= 2, got 1",
        );
        assert_rejected(
            "/planner/generations",
            json!(0),
            "planner.generations: must be >= 1, got 0",
        );
        assert_rejected(
            "/planner/control_points",
            json!(2),
            "planner.control_points: must be >= 3, got 2",
        );
        assert_rejected(
            "/planner/samples",
            json!(2),
            "planner.samples: must be >= 3, got 2",
        );
        assert_rejected(
            "/planner/threads",
            json!(0),
            "planner.threads: must be >= 1, got 0",
        );
        assert_rejected(
            "/planner/elitism",
            json!(250),
            "planner.elitism: must be < planner.population = 250, got 250",
        );
        assert_rejected(
            "/planner/stall_generations",
            json!(0),
            "planner.stall_generations: must be >= 1, got 0",
        );
    }

    #[test]
    fn planner_rates_and_distances_must_be_usable() {
        assert_rejected(
            "/planner/crossover_rate",
            json!(1.5),
            "planner.crossover_rate: must be in [0, 1], got 1.5",
        );
        assert_rejected(
            "/planner/mutation_rate",
            json!(-0.1),
            "planner.mutation_rate: must be in [0, 1], got -0.1",
        );
        assert_rejected(
            "/planner/d_safe",
            json!(-0.05),
            "planner.d_safe: must be >= 0, got -0.05",
        );
        assert_rejected(
            "/planner/time_limit",
            json!(0),
            "planner.time_limit: must be > 0, got 0",
        );
    }

    #[test]
    fn grid_must_be_fine_enough_and_fit_in_memory() {
        assert_rejected(
            "/planner/grid",
            json!(3),
            "planner.grid: must be >= 4, got 3",
        );
        assert_rejected(
            "/planner/grid",
            json!(4000),
            "planner.grid: 4000 needs 384000000 bytes for the Bump-Surface net, over the cap of 268435456 bytes",
        );
        let error = error_with("/planner/grid", json!(u64::MAX));
        assert!(error.contains("needs more than"), "{error}");
        let largest = max_grid();
        assert!(net_bytes(largest).unwrap() <= MAX_GRID_BYTES);
        assert!(net_bytes(largest + 1).unwrap() > MAX_GRID_BYTES);
        let mut value = good();
        set(&mut value, "/planner/grid", json!(largest));
        assert!(Scenario::from_value(value).is_ok());
    }

    #[test]
    fn decision_thresholds_must_be_ordered() {
        assert_rejected(
            "/decision/ttc_critical",
            json!(-1),
            "decision.ttc_critical: must be >= 0, got -1",
        );
        assert_rejected(
            "/decision/ttc_warning",
            json!(0.5),
            "decision.ttc_warning: must be > decision.ttc_critical = 1, got 0.5",
        );
        assert_rejected(
            "/decision/delta",
            json!(-1),
            "decision.delta: must be >= 0, got -1",
        );
        assert_rejected(
            "/decision/safety_margin",
            json!(-0.1),
            "decision.safety_margin: must be >= 0, got -0.1",
        );
    }

    #[test]
    fn detour_settings_must_be_usable() {
        assert_rejected(
            "/decision/detour_control_points",
            json!(2),
            "decision.detour_control_points: must be >= 3, got 2",
        );
        assert_rejected(
            "/decision/detour_population",
            json!(1),
            "decision.detour_population: must be >= 2, got 1",
        );
        assert_rejected(
            "/decision/detour_population",
            json!(2),
            "decision.detour_population: must be > planner.elitism = 2, got 2",
        );
        assert_rejected(
            "/decision/detour_generations",
            json!(0),
            "decision.detour_generations: must be >= 1, got 0",
        );
    }

    #[test]
    fn simulation_times_must_be_positive() {
        assert_rejected("/sim/dt", json!(0), "sim.dt: must be > 0, got 0");
        assert_rejected("/sim/t_max", json!(-1), "sim.t_max: must be > 0, got -1");
    }

    #[test]
    fn the_dynamic_phases_tunables_default_to_their_documented_values_and_are_checked() {
        let sim = SimConfig::default();
        assert_eq!(sim.standing.robot, 0.05);
        assert_eq!(sim.standing.mover, 0.02);
        assert_eq!(sim.escape.offsets, [1.4, 2.8, 4.0, 6.0]);
        assert_eq!(sim.replan.effort, [(1, 1), (3, 2)]);
        assert_rejected(
            "/sim/escape/offsets",
            json!([]),
            "sim.escape.offsets: must be at least one offset, got 0",
        );
        assert_rejected(
            "/sim/standing/robot",
            json!(-0.1),
            "sim.standing.robot: must be >= 0, got -0.1",
        );
        let mut value = good();
        set(&mut value, "/sim/detour/attempts", json!([[3.0, 1, 1]]));
        let scenario = Scenario::from_value(value).unwrap();
        assert_eq!(scenario.sim.detour.attempts, [(3.0, 1, 1)]);
    }

    #[test]
    fn the_first_violation_in_file_order_is_reported() {
        let mut value = good();
        set(&mut value, "/sim/dt", json!(0));
        set(&mut value, "/robot/width", json!(-1));
        let error = Scenario::from_value(value).unwrap_err().to_string();
        assert_eq!(error, "robot.width: must be > 0, got -1");
    }

    #[test]
    fn a_recorded_point_near_the_largest_float_is_refused_by_its_distance() {
        let point = |t: f64, x: f64| json!({"t": t, "x": x, "y": 1.0, "theta": 0.0});
        let far = f64::MAX / 2.0;
        let error = error_with(
            "/moving_obstacles/0",
            json!({"trajectory": [point(0.0, 1.0), point(1.0, far)]}),
        );
        assert!(
            error.starts_with(
                "moving_obstacles[0].trajectory[1]: must be at a finite distance from the world"
            ),
            "{error}"
        );
        // a leg crossed in (almost) no time has no finite speed
        let error = error_with(
            "/moving_obstacles/0",
            json!({"trajectory": [point(0.0, 1.0), point(1e-320, 1e10)]}),
        );
        assert!(
            error.starts_with("moving_obstacles[0].trajectory[1].t: must be far enough after"),
            "{error}"
        );
        let error = error_with("/moving_obstacles/0/x", json!(-far));
        assert!(error.starts_with("moving_obstacles[0]: must be at a finite distance"));
    }
}
