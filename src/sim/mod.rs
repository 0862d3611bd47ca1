//! The dynamic phase (docs/method.md §1 and §4): the robot drives its global path
//! among moving obstacles in fixed time steps, senses them, assesses each one with the
//! decision algorithm and lets the local planner pick its speed or a detour.
//!
//! Kinematics (paper eq. 1): the robot follows its route exactly, heading along the
//! tangent, steering `φ = atan(l κ)` from the route's curvature; only its speed is a
//! control, `0 ≤ u ≤ u_max`, changed at most by `max_accel` / `max_decel`. Moving
//! obstacles appear at `(x, y)` at `t0` and keep their heading and speed (Assumption 5).
//! The robot senses an obstacle once their reference points are within `sensor_range`,
//! and re-senses it every step. Every step the robot's rectangle is checked against every
//! obstacle, moving (oriented boxes through parry) and static, and a collision is reported
//! as it happened: the simulation stops there.

use parry2d_f64::na::Point2;
use parry2d_f64::query;
use serde_json::{json, Value};

pub use crate::path::Route;

use crate::cancel::Cancel;
use crate::decision::{
    assess, assess_along_path, Action, Assessment, DecisionParams, Encounter, Mover,
};
use crate::ga::GaConfig;
use crate::geometry::{Footprint, Pose2};
use crate::local::detour::{keeps_clear, passing, plan_detour, DetourConfig};
use crate::local::{respond, speed_cannot_help, Command, SpeedLimits};
use crate::planner::{PlanRequest, PlanResult};
use crate::scenario::MAX_SIM_STEPS;
use crate::scenario::{DecisionMode, MovingObstacle, Scenario};
use crate::world::World;
use crate::{Error, Result};

/// Arc spacing of the route's samples, in units of the robot's smaller side (0.02 for the
/// default 0.25-wide robot): relative, so that a scenario in millimetres is sampled as the
/// same one in metres.
const ROUTE_SPACING: f64 = 0.08;
/// How far ahead of the robot's front the obstacle's lane stops, in robot lengths, so the
/// detour has room to leave the lane.
const CLEAR_AHEAD_LENGTHS: f64 = 5.0;

/// The detour attempts, in order: (passing buffer in robot lengths, multiples of the
/// configured generations, multiples of the configured population).
const DETOUR_ATTEMPTS: [(f64, usize, usize); 6] = [
    (2.0, 1, 1),
    (2.0, 3, 1),
    (2.0, 2, 2),
    (4.0, 2, 2),
    (2.0, 4, 2),
    (6.0, 3, 1),
];

/// One thing that happened.
#[derive(Debug, Clone, PartialEq)]
pub struct Event {
    /// When (s).
    pub t: f64,
    /// Which moving obstacle (index in the scenario), if any.
    pub obstacle: Option<usize>,
    /// `detected`, `assessed`, `accelerate`, `decelerate`, `replan`, `emergency_brake`,
    /// `resume`, `cleared`, `collision`, `goal`.
    pub kind: &'static str,
    /// The obstacle's TTC then, if assessed.
    pub ttc: Option<f64>,
    /// The obstacle's probability of collision then, if assessed.
    pub probability: Option<f64>,
    /// A short explanation.
    pub detail: String,
}

impl Event {
    /// The event as one line of a log: time, who, what, TTC and P when assessed, detail.
    pub fn line(&self) -> String {
        let who = self
            .obstacle
            .map_or("robot".to_string(), |i| format!("obstacle {i}"));
        let ttc = self
            .ttc
            .filter(|x| x.is_finite())
            .map_or(String::new(), |x| format!(" ttc {x:.2} s"));
        let p = self
            .probability
            .map_or(String::new(), |x| format!(" P {x:.2}"));
        format!(
            "t {:6.2}  {:<11} {:<16}{ttc}{p}  {}",
            self.t, who, self.kind, self.detail
        )
    }
}

/// A recorded motion: one row per step.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Track {
    /// Time (s).
    pub t: Vec<f64>,
    /// Reference point x.
    pub x: Vec<f64>,
    /// Reference point y.
    pub y: Vec<f64>,
    /// Heading.
    pub theta: Vec<f64>,
}

impl Track {
    fn push(&mut self, t: f64, pose: &Pose2) {
        self.t.push(t);
        self.x.push(pose.x);
        self.y.push(pose.y);
        self.theta.push(pose.theta);
    }
}

/// What the decision algorithm said about one obstacle, step by step while in view.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct AssessmentTrack {
    /// Time (s).
    pub t: Vec<f64>,
    /// TTC (INFINITY when no risk).
    pub ttc: Vec<f64>,
    /// Probability of collision.
    pub probability: Vec<f64>,
    /// Action for this obstacle alone.
    pub action: Vec<&'static str>,
    /// The collision area (four corners) when there is one.
    pub collision_area: Vec<Option<[Point2<f64>; 4]>>,
}

/// A detour the robot planned and drove.
#[derive(Debug, Clone)]
pub struct LocalPath {
    /// When it was planned.
    pub t: f64,
    /// For which obstacle.
    pub obstacle: usize,
    /// The obstacle's lane, the virtual obstacle it avoided.
    pub lane: Vec<Point2<f64>>,
    /// The detour as planned.
    pub plan: PlanResult,
}

/// The outcome of a simulation.
#[derive(Debug, Clone)]
pub struct SimResult {
    /// Whether the robot reached the goal.
    pub reached_goal: bool,
    /// Whether the robot's rectangle touched an obstacle.
    pub collided: bool,
    /// `reached_goal`, `collision`, `timeout` or `no_path` (no feasible global path).
    pub outcome: &'static str,
    /// Why the encounter could not be avoided by the method, when that was found out (an
    /// oncoming obstacle in the robot's lane and no feasible detour: braking cannot help).
    pub unavoidable: Option<String>,
    /// Time of arrival at the goal.
    pub time_to_goal: Option<f64>,
    /// Smallest distance between the robot's rectangle and a moving obstacle's.
    pub min_separation: f64,
    /// Largest distance of the robot's reference point from the global path.
    pub max_path_deviation: f64,
    /// The robot's poses, one per step.
    pub trajectory: Track,
    /// Speed per step.
    pub speed: Vec<f64>,
    /// Steering angle per step, `atan(wheelbase · κ)`.
    pub steer: Vec<f64>,
    /// Each moving obstacle's poses while present.
    pub obstacles: Vec<Track>,
    /// Each moving obstacle's assessments while in view.
    pub assessments: Vec<AssessmentTrack>,
    /// What happened, in order.
    pub events: Vec<Event>,
    /// The global path.
    pub global_plan: PlanResult,
    /// The detours.
    pub local_paths: Vec<LocalPath>,
    /// Wall-clock time of the whole run (planning included), seconds.
    pub elapsed_s: f64,
}

/// Plans the global path of a scenario, then simulates it.
///
/// # Example
///
/// The crossing of `scenarios/crossing.json`: the robot reaches the crossing first and
/// accelerates through it.
///
/// ```
/// let file = concat!(env!("CARGO_MANIFEST_DIR"), "/scenarios/crossing.json");
/// let mut scenario = bumpsurf::scenario::Scenario::load(file)?;
/// scenario.planner.generations = 30; // a straight path needs few
/// let run = bumpsurf::sim::simulate(&scenario)?;
/// assert!(run.reached_goal && !run.collided);
/// assert!(run.events.iter().any(|e| e.kind == "accelerate"));
/// println!("{}", run.report()); // what `bumpsurf simulate` prints
/// # Ok::<(), bumpsurf::Error>(())
/// ```
pub fn simulate(scenario: &Scenario) -> Result<SimResult> {
    simulate_cancellable(scenario, None, &Cancel::new())
}

/// [`simulate`] (or, with `global`, [`simulate_with_plan`]) that `cancel` may stop: it is
/// looked at for every scored piece of the global plan and of a detour, and every step of
/// the run; once raised the call ends with [`Error::Interrupted`] (how the Python face
/// heeds Ctrl-C).
pub fn simulate_cancellable(
    scenario: &Scenario,
    global: Option<PlanResult>,
    cancel: &Cancel,
) -> Result<SimResult> {
    let started = std::time::Instant::now();
    let global = match global {
        Some(global) => global,
        None => crate::planner::plan_with_observer(
            scenario,
            &mut |_| std::ops::ControlFlow::Continue(()),
            cancel,
        )?,
    };
    let mut result = drive(scenario, global, cancel)?;
    result.elapsed_s = started.elapsed().as_secs_f64();
    Ok(result)
}

/// The obstacle's pose at time `t`, `None` before it appears.
pub fn mover_pose(m: &MovingObstacle, t: f64) -> Option<Pose2> {
    (t >= m.t0).then(|| {
        let d = m.speed * (t - m.t0);
        Pose2::new(m.x + d * m.theta.cos(), m.y + d * m.theta.sin(), m.theta)
    })
}

/// Where and when a contact may happen within a step.
#[derive(Debug, Clone, Copy)]
struct Contact {
    t: f64,
    s: f64,
}

/// Conservative-advancement iterations within one step at most.
const MAX_ADVANCES: usize = 10_000;

/// Simulates a scenario along an already planned global path.
pub fn simulate_with_plan(scenario: &Scenario, global: PlanResult) -> Result<SimResult> {
    drive(scenario, global, &Cancel::new())
}

/// Drives `global` in `scenario`, looking at `cancel` every step.
fn drive(scenario: &Scenario, global: PlanResult, cancel: &Cancel) -> Result<SimResult> {
    let started = std::time::Instant::now();
    // A plan of another scenario would be driven from the wrong start.
    if let Some(path) = &global.path {
        crate::planner::check_solves(scenario, &path.control_points)
            .map_err(|e| Error::argument("plan", format!("is not a plan of this scenario: {e}")))?;
    }
    let world = World::new(scenario)?;
    let r = &scenario.robot;
    let footprint = Footprint::new(r.length, r.width, r.rear_overhang);
    let shapes: Vec<Footprint> = scenario
        .moving_obstacles
        .iter()
        .map(|m| Footprint::new(m.length_or(r), m.width_or(r), m.rear_overhang_or(r)))
        .collect();
    let n_obstacles = scenario.moving_obstacles.len();
    let mut sim = Stepper {
        scenario,
        world: &world,
        cancel,
        footprint,
        shapes,
        params: DecisionParams {
            ttc_warning: scenario.decision.ttc_warning,
            ttc_critical: scenario.decision.ttc_critical,
            delta: scenario.decision.delta,
            safety_margin: scenario.decision.safety_margin,
        },
        limits: SpeedLimits {
            cruise: r.speed,
            max_speed: r.max_speed,
            max_accel: r.max_accel,
            max_decel: r.max_decel,
        },
        result: SimResult {
            reached_goal: false,
            collided: false,
            outcome: "timeout",
            unavoidable: None,
            time_to_goal: None,
            min_separation: f64::INFINITY,
            max_path_deviation: 0.0,
            trajectory: Track::default(),
            speed: Vec::new(),
            steer: Vec::new(),
            obstacles: vec![Track::default(); n_obstacles],
            assessments: vec![AssessmentTrack::default(); n_obstacles],
            events: Vec::new(),
            global_plan: global.clone(),
            local_paths: Vec::new(),
            elapsed_s: 0.0,
        },
        detected: vec![false; n_obstacles],
        last_action: vec![None; n_obstacles],
        risky: vec![false; n_obstacles],
        held: vec![false; n_obstacles],
        detour_for: None,
        last_command: Command::Cruise,
        last_speed: r.speed,
        fallback: None,
    };
    let Some(path) = global.path.as_ref().filter(|p| p.evaluation.feasible) else {
        sim.result.outcome = "no_path";
        sim.result.elapsed_s = started.elapsed().as_secs_f64();
        return Ok(sim.result);
    };
    let global_route = Route::from_control_points(&path.control_points, sim.route_spacing())?;
    sim.run(global_route)?;
    sim.result.elapsed_s = started.elapsed().as_secs_f64();
    Ok(sim.result)
}

/// The state of one run.
struct Stepper<'a> {
    scenario: &'a Scenario,
    world: &'a World,
    cancel: &'a Cancel,
    footprint: Footprint,
    shapes: Vec<Footprint>,
    params: DecisionParams,
    limits: SpeedLimits,
    result: SimResult,
    detected: Vec<bool>,
    last_action: Vec<Option<Action>>,
    risky: Vec<bool>,
    /// Obstacles for which the robot brakes until they are clear.
    held: Vec<bool>,
    /// The obstacle a detour is being driven for, and the route arc where it ends.
    detour_for: Option<(usize, f64)>,
    last_command: Command,
    /// The robot's speed at the current step.
    last_speed: f64,
    /// The speed command to keep if the detour tried instead of it cannot be planned.
    fallback: Option<Command>,
}

impl Stepper<'_> {
    /// The arc spacing of the routes the robot drives (see [`ROUTE_SPACING`]).
    fn route_spacing(&self) -> f64 {
        ROUTE_SPACING * self.footprint.width.min(self.footprint.length)
    }

    fn event(
        &mut self,
        t: f64,
        obstacle: Option<usize>,
        kind: &'static str,
        a: Option<&Assessment>,
        detail: String,
    ) {
        self.result.events.push(Event {
            t,
            obstacle,
            kind,
            ttc: a.map(|a| a.ttc),
            probability: a.map(|a| a.probability),
            detail,
        });
    }

    fn run(&mut self, global: Route) -> Result<()> {
        let dt = self.scenario.sim.dt;
        let cruise = self.limits.cruise.max(1e-3);
        let t_max = self
            .scenario
            .sim
            .t_max
            .unwrap_or(3.0 * global.length() / cruise + 30.0);
        // The trajectory holds a pose a step: refuse a run it could not hold.
        let steps = t_max / dt;
        if steps > MAX_SIM_STEPS as f64 {
            return Err(Error::argument(
                "sim.dt",
                format!(
                    "a run of {t_max:.1} s at dt = {dt} takes {steps:.0} steps, over the cap of \
                     {MAX_SIM_STEPS}: sim.dt must be at least {}",
                    t_max / MAX_SIM_STEPS as f64
                ),
            ));
        }
        let mut route = global.clone();
        let (mut s, mut v, mut t) = (0.0_f64, self.limits.cruise, 0.0_f64);
        let wheelbase = self.scenario.robot.wheelbase;
        loop {
            self.cancel.check()?;
            let pose = route.pose_at(s);
            self.result.trajectory.push(t, &pose);
            self.result.speed.push(v);
            self.result
                .steer
                .push((wheelbase * route.curvature_at(s)).atan());
            let deviation = global.project(&pose.position()).1;
            self.result.max_path_deviation = self.result.max_path_deviation.max(deviation);
            let movers = self.movers_at(t);
            if self.check_collision(t, &pose, &movers) {
                break;
            }
            if s >= route.length() - 1e-9 {
                self.result.reached_goal = true;
                self.result.outcome = "reached_goal";
                self.result.time_to_goal = Some(t);
                self.event(
                    t,
                    None,
                    "goal",
                    None,
                    format!("goal reached at t = {t:.2} s"),
                );
                break;
            }
            if t >= t_max {
                self.event(
                    t,
                    None,
                    "timeout",
                    None,
                    format!("t_max = {t_max:.1} s reached"),
                );
                break;
            }
            self.last_speed = v;
            self.fallback = None;
            let command = self.decide(t, (&route, s), &pose, v, &movers);
            let command = self.carry_out(command, t, s, &pose, &movers, &mut route, &global)?;
            if let Some((obstacle, end)) = self.detour_for {
                if s >= end {
                    self.detour_for = None;
                    self.event(
                        t,
                        Some(obstacle),
                        "resume",
                        None,
                        "rejoined the global path".into(),
                    );
                }
            }
            let a = match command {
                Command::EmergencyBrake => -self.limits.max_decel,
                Command::Decelerate(d) => -d,
                Command::Accelerate(a) => a,
                Command::Hold => 0.0,
                Command::Cruise | Command::Detour { .. } => ((self.limits.cruise - v) / dt)
                    .clamp(-self.limits.max_decel, self.limits.max_accel),
            };
            let v_next = (v + a * dt).clamp(0.0, self.limits.max_speed);
            let s_next = s + 0.5 * (v + v_next) * dt;
            // Between two steps as well: no contact may slip through a coarse dt.
            if let Some(contact) =
                self.contact_within_step(&route, (t, s), (t + dt, s_next), v.max(v_next))
            {
                let pose = route.pose_at(contact.s);
                self.result.trajectory.push(contact.t, &pose);
                self.result
                    .speed
                    .push(v + (v_next - v) * (contact.t - t) / dt);
                self.result
                    .steer
                    .push((wheelbase * route.curvature_at(contact.s)).atan());
                let movers = self.movers_at(contact.t);
                if self.check_collision(contact.t, &pose, &movers) {
                    break;
                }
            }
            s = s_next;
            v = v_next;
            t += dt;
        }
        Ok(())
    }

    /// The first moment within a step, from `(t0, s0)` to `(t1, s1)` (time, arc), at which
    /// the robot may touch a static obstacle or a mover, found by conservative advancement:
    /// a separation `d` cannot close faster than the robot's points move (at most
    /// `v (1 + κ r)`, `r` its reach) plus the mover's speed, so the next `d / rate` is free
    /// of contact. `None` when the whole step is. The robot's arc is taken as linear in
    /// time within the step (the step's own approximation).
    fn contact_within_step(
        &self,
        route: &Route,
        (t0, s0): (f64, f64),
        (t1, s1): (f64, f64),
        top_speed: f64,
    ) -> Option<Contact> {
        let dt = t1 - t0;
        if dt <= 0.0 {
            return None;
        }
        let kappa = route.max_curvature();
        let robot_rate = top_speed * (1.0 + kappa * self.footprint.reach());
        let pose_at = |tau: f64| route.pose_at(s0 + (s1 - s0) * tau / dt);
        // The step's start was checked; so is its end at the next step.
        let fp = &self.footprint;
        let smallest = fp.width.min(fp.length);
        let floor = dt * 1e-4;
        let mut tau = 0.0_f64;
        for _ in 0..MAX_ADVANCES {
            let pose = pose_at(tau);
            let mut step = f64::INFINITY;
            let d = self.world.clearance(&pose, false);
            if d <= 0.0 {
                return Some(Contact {
                    t: t0 + tau,
                    s: s0 + (s1 - s0) * tau / dt,
                });
            }
            if robot_rate > 0.0 {
                step = step.min(d / robot_rate);
            }
            let (iso, cuboid) = (fp.isometry(&pose), fp.cuboid());
            for (i, m) in self.scenario.moving_obstacles.iter().enumerate() {
                let Some(mp) = mover_pose(m, t0 + tau) else {
                    // Not there yet: free until it appears.
                    if m.t0 > t0 + tau {
                        step = step.min(m.t0 - (t0 + tau));
                    }
                    continue;
                };
                let shape = &self.shapes[i];
                let d = query::distance(&iso, &cuboid, &shape.isometry(&mp), &shape.cuboid())
                    .unwrap_or(f64::INFINITY);
                if d <= 0.0 {
                    return Some(Contact {
                        t: t0 + tau,
                        s: s0 + (s1 - s0) * tau / dt,
                    });
                }
                let rate = robot_rate + m.speed;
                if rate > 0.0 {
                    step = step.min(d / rate);
                }
            }
            // Near contact the advance is floored: what it may skip is a sliver far below
            // the robot's size.
            tau += step.max(floor.min(smallest * 1e-3 / (robot_rate + 1.0)));
            if tau >= dt {
                return None;
            }
        }
        None
    }

    fn movers_at(&mut self, t: f64) -> Vec<Option<Mover>> {
        let mut out = Vec::with_capacity(self.shapes.len());
        for (i, m) in self.scenario.moving_obstacles.iter().enumerate() {
            let pose = mover_pose(m, t);
            if let Some(p) = &pose {
                self.result.obstacles[i].push(t, p);
            }
            out.push(pose.map(|p| Mover::new(p, m.speed, self.shapes[i])));
        }
        out
    }

    /// Checks the robot against every obstacle; records the separation; true on contact.
    fn check_collision(&mut self, t: f64, pose: &Pose2, movers: &[Option<Mover>]) -> bool {
        let fp = &self.footprint;
        let (iso, cuboid) = (fp.isometry(pose), fp.cuboid());
        if self.world.clearance(pose, false) <= 0.0 {
            self.result.collided = true;
            self.result.outcome = "collision";
            self.event(
                t,
                None,
                "collision",
                None,
                "the robot touched a static obstacle".into(),
            );
            return true;
        }
        for (i, m) in movers.iter().enumerate() {
            let Some(m) = m else { continue };
            let other = (m.footprint.isometry(&m.pose), m.footprint.cuboid());
            let d = query::distance(&iso, &cuboid, &other.0, &other.1).unwrap_or(f64::INFINITY);
            self.result.min_separation = self.result.min_separation.min(d);
            if d <= 0.0 {
                self.result.collided = true;
                self.result.outcome = "collision";
                self.event(
                    t,
                    Some(i),
                    "collision",
                    None,
                    "the robot touched a moving obstacle".into(),
                );
                return true;
            }
        }
        false
    }

    /// Senses and assesses every obstacle and combines the local planner's commands.
    fn decide(
        &mut self,
        t: f64,
        (route, s): (&Route, f64),
        pose: &Pose2,
        v: f64,
        movers: &[Option<Mover>],
    ) -> Command {
        let robot = Mover::new(*pose, v, self.footprint);
        let range = self.scenario.robot.sensor_range;
        let mut command = Command::Cruise;
        for (i, m) in movers.iter().enumerate() {
            let Some(m) = m else { continue };
            if (m.pose.position() - pose.position()).norm() > range {
                if self.risky[i] || self.held[i] {
                    self.risky[i] = false;
                    self.held[i] = false;
                    self.event(t, Some(i), "cleared", None, "left the sensor range".into());
                }
                continue;
            }
            if !self.detected[i] {
                self.detected[i] = true;
                let d = (m.pose.position() - pose.position()).norm();
                self.event(
                    t,
                    Some(i),
                    "detected",
                    None,
                    format!("in sensor range at distance {d:.2}"),
                );
            }
            let a = self.assess_at(&robot, (route, s), m);
            let track = &mut self.result.assessments[i];
            track.t.push(t);
            track.ttc.push(a.ttc);
            track.probability.push(a.probability);
            track.action.push(a.action.as_str());
            track.collision_area.push(a.collision_area);
            if self.last_action[i] != Some(a.action) {
                self.last_action[i] = Some(a.action);
                let mut detail = format!("{}: {}", a.encounter.as_str(), a.action.as_str());
                if self.detour_for.is_some_and(|(o, _)| o == i) && a.action != Action::None {
                    // the detour was checked against this obstacle in space and time
                    detail.push_str(" (not taken: on the detour planned for it)");
                }
                self.event(t, Some(i), "assessed", Some(&a), detail);
            }
            // Clear means clear at cruise speed too: a robot that slowed down (or sped up)
            // for this obstacle keeps its speed until resuming cannot bring the risk back.
            let off_cruise = (v - self.limits.cruise).abs() > 1e-9;
            let resume_risky = a.probability <= 0.0
                && off_cruise
                && self
                    .assess_at(
                        &Mover::new(*pose, self.limits.cruise, self.footprint),
                        (route, s),
                        m,
                    )
                    .probability
                    > 0.0;
            let clear = matches!(a.encounter, Encounter::Separating | Encounter::NoConflict)
                && !resume_risky;
            if a.probability > 0.0 {
                self.risky[i] = true;
            } else if self.risky[i] && clear {
                self.risky[i] = false;
                self.held[i] = false;
                self.event(
                    t,
                    Some(i),
                    "cleared",
                    Some(&a),
                    a.encounter.as_str().to_string(),
                );
            }
            if self.detour_for.is_some_and(|(o, _)| o == i) {
                continue;
            }
            let mut c = respond(i, &a, &robot, m, &self.limits, self.params.safety_margin);
            if c == Command::Cruise && resume_risky {
                c = Command::Hold;
            }
            let speed_only = matches!(
                c,
                Command::EmergencyBrake | Command::Decelerate(_) | Command::Accelerate(_)
            );
            if speed_only && speed_cannot_help(&robot, m, &self.limits, self.params.safety_margin) {
                // try a detour; should none be found, the speed command still stands
                self.fallback = Some(c);
                c = Command::Detour { obstacle: i };
            }
            if c == Command::EmergencyBrake {
                self.held[i] = true;
            } else if self.held[i] {
                c = if clear {
                    Command::Cruise
                } else {
                    Command::EmergencyBrake
                };
                self.held[i] = !clear;
            }
            command = command.most_restrictive(c);
        }
        command
    }

    /// The decision algorithm for `robot` and one obstacle, in the scenario's mode (the
    /// path-aware mode drives `robot` along the route from arc `s` at its speed).
    fn assess_at(&self, robot: &Mover, (route, s): (&Route, f64), m: &Mover) -> Assessment {
        match self.scenario.decision.mode {
            DecisionMode::Paper => assess(robot, m, &self.params),
            DecisionMode::PathAware => {
                let v = robot.speed;
                let future = |dt: f64| route.pose_at(s + v * dt);
                assess_along_path(robot, &future, m, &self.params)
            }
        }
    }

    /// Turns a detour command into a new route (or a brake when none can be planned), and
    /// logs a change of command.
    #[allow(clippy::too_many_arguments)]
    fn carry_out(
        &mut self,
        command: Command,
        t: f64,
        s: f64,
        pose: &Pose2,
        movers: &[Option<Mover>],
        route: &mut Route,
        global: &Route,
    ) -> Result<Command> {
        let mut command = command;
        if let Command::Detour { obstacle } = command {
            match self.detour(t, s, pose, movers, obstacle, route, global)? {
                Ok(detail) => {
                    self.event(t, Some(obstacle), "replan", None, detail);
                    // the detour is driven at cruise speed
                    command = Command::Cruise;
                    self.last_command = command;
                    return Ok(command);
                }
                Err(why) => {
                    command = self.fallback.take().unwrap_or(Command::EmergencyBrake);
                    self.held[obstacle] = command == Command::EmergencyBrake;
                    let robot = Mover::new(*pose, self.last_speed, self.footprint);
                    let futile = movers[obstacle].is_some_and(|m| {
                        speed_cannot_help(&robot, &m, &self.limits, self.params.safety_margin)
                    });
                    if futile && self.result.unavoidable.is_none() {
                        self.result.unavoidable = Some(format!(
                            "obstacle {obstacle} comes along the robot's lane and {why}: braking cannot help"
                        ));
                    }
                    self.event(
                        t,
                        Some(obstacle),
                        command.kind(),
                        None,
                        format!("no detour: {why}"),
                    );
                }
            }
        } else if command.kind() != self.last_command.kind() {
            let detail = match command {
                Command::Accelerate(a) => format!("a = {a:.3}"),
                Command::Decelerate(d) => format!("a = -{d:.3}"),
                Command::EmergencyBrake => format!("a = -{}", self.limits.max_decel),
                Command::Hold => format!("keeps {:.2} until cruise speed is safe", self.last_speed),
                _ => "back to cruise speed".into(),
            };
            self.event(t, None, command.kind(), None, detail);
        }
        self.last_command = command;
        Ok(command)
    }

    /// Plans and splices a detour around `obstacle`'s lane; `Err(why)` when none is found.
    #[allow(clippy::too_many_arguments)]
    fn detour(
        &mut self,
        t: f64,
        s: f64,
        pose: &Pose2,
        movers: &[Option<Mover>],
        obstacle: usize,
        route: &mut Route,
        global: &Route,
    ) -> Result<std::result::Result<String, String>> {
        let Some(m) = movers[obstacle] else {
            return Ok(Err("obstacle vanished".into()));
        };
        let robot = Mover::new(*pose, self.limits.cruise, self.footprint);
        let margin = self.params.safety_margin;
        let clear_ahead = CLEAR_AHEAD_LENGTHS * self.footprint.length;
        let (here_s, _) = global.project(&pose.position());
        let p = &self.scenario.planner;
        let d = &self.scenario.decision;
        let request = PlanRequest::from_scenario(self.scenario);
        let config = DetourConfig {
            control_points: d.detour_control_points,
            limits: request.limits,
            grid: p.grid,
            ga: GaConfig {
                population: d.detour_population,
                generations: d.detour_generations,
                seed: p.seed.wrapping_add(obstacle as u64 + 1),
                stall_generations: None,
                time_limit: None,
                ..request.ga
            },
        };
        let mut why = String::from("too close to leave the obstacle's line");
        // more generations, a larger population, a wider passing buffer, before giving up
        // (each attempt with its own seed; the first usually succeeds)
        for (k, &(buffer, generations, population)) in DETOUR_ATTEMPTS.iter().enumerate() {
            let Some(pass) = passing(&robot, &m, margin, clear_ahead, buffer) else {
                break;
            };
            let (rejoin_s, _) = global.project(&pass.rejoin);
            if rejoin_s <= here_s + clear_ahead {
                why = "no point of the global path to rejoin beyond the obstacle".into();
                continue;
            }
            let mut attempt = config.clone();
            attempt.ga.generations *= generations;
            attempt.ga.population *= population;
            attempt.ga.seed = attempt.ga.seed.wrapping_add(k as u64);
            let rejoin = global.pose_at(rejoin_s);
            let planned = plan_detour(
                self.world,
                *pose,
                rejoin,
                pass.lane.clone(),
                &attempt,
                self.cancel,
            )?;
            let Some(path) = planned.path.as_ref().filter(|p| p.evaluation.feasible) else {
                why = format!(
                    "no feasible detour: {}",
                    planned.reason.clone().unwrap_or_default()
                );
                continue;
            };
            let detour = Route::from_control_points(&path.control_points, self.route_spacing())?;
            let candidate = route.spliced(s, &detour, global, rejoin_s);
            let horizon =
                (detour.length() + 2.0 * self.footprint.length) / self.limits.cruise.max(0.1);
            if !keeps_clear(
                &candidate,
                s,
                self.limits.cruise,
                &self.footprint,
                &m,
                margin,
                horizon,
            ) {
                why = "the detour would meet the obstacle on its way".into();
                continue;
            }
            let detail = format!(
                "detour of {} control points, length {:.2}, planned in {:.1} ms",
                path.control_points.len(),
                path.evaluation.length,
                planned.elapsed_s * 1e3
            );
            *route = candidate;
            self.detour_for = Some((obstacle, s + detour.length()));
            self.result.local_paths.push(LocalPath {
                t,
                obstacle,
                lane: pass.lane,
                plan: planned,
            });
            return Ok(Ok(detail));
        }
        Ok(Err(why))
    }
}

impl SimResult {
    /// The outcome in one line.
    pub fn outcome_line(&self) -> String {
        let mut line = format!(
            "{}: reached goal {}, collided {}, time to goal {}, min separation {:.3}, max path deviation {:.3}, {} detour(s), {:.2} s",
            self.outcome,
            self.reached_goal,
            self.collided,
            self.time_to_goal
                .map_or("-".to_string(), |t| format!("{t:.2} s")),
            self.min_separation,
            self.max_path_deviation,
            self.local_paths.len(),
            self.elapsed_s
        );
        if let Some(why) = &self.unavoidable {
            line.push_str("\nunavoidable: ");
            line.push_str(why);
        }
        line
    }

    /// A short report of the run: the global plan, every event, the outcome.
    pub fn report(&self) -> String {
        let mut lines = vec![format!("plan      {}", self.global_plan.summary())];
        lines.extend(self.events.iter().map(Event::line));
        lines.push(self.outcome_line());
        lines.join("\n")
    }

    /// The result as JSON: the trajectory and tracks as columns.
    pub fn to_value(&self) -> Value {
        let finite = |x: f64| if x.is_finite() { Some(x) } else { None };
        json!({
            "reached_goal": self.reached_goal,
            "collided": self.collided,
            "outcome": self.outcome,
            "unavoidable": self.unavoidable,
            "time_to_goal": self.time_to_goal,
            "min_separation": finite(self.min_separation),
            "max_path_deviation": self.max_path_deviation,
            "trajectory": {
                "t": self.trajectory.t, "x": self.trajectory.x, "y": self.trajectory.y,
                "theta": self.trajectory.theta, "v": self.speed, "steer": self.steer,
            },
            "obstacles": self.obstacles.iter().map(|o| json!({
                "t": o.t, "x": o.x, "y": o.y, "theta": o.theta,
            })).collect::<Vec<_>>(),
            "assessments": self.assessments.iter().map(|a| json!({
                "t": a.t,
                "ttc": a.ttc.iter().map(|&x| finite(x)).collect::<Vec<_>>(),
                "probability": a.probability, "action": a.action,
                "collision_area": a.collision_area.iter().map(|c| c.map(|c| c.map(|p| [p.x, p.y]))).collect::<Vec<_>>(),
            })).collect::<Vec<_>>(),
            "events": self.events.iter().map(|e| json!({
                "t": e.t, "obstacle": e.obstacle, "kind": e.kind,
                "ttc": e.ttc.and_then(finite), "probability": e.probability, "detail": e.detail,
            })).collect::<Vec<_>>(),
            "global_path": self.global_plan.to_value(),
            "local_paths": self.local_paths.iter().map(|l| {
                let mut v = l.plan.to_value();
                v["t"] = json!(l.t);
                v["obstacle"] = json!(l.obstacle);
                v["lane"] = json!(l.lane.iter().map(|p| [p.x, p.y]).collect::<Vec<_>>());
                v
            }).collect::<Vec<_>>(),
            "elapsed_s": self.elapsed_s,
        })
    }
}
