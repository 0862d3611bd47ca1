//! The stepping loop: every step the robot's pose is recorded and checked for contact,
//! every obstacle in sensor range is assessed, the commands are combined and carried out,
//! and the speed is integrated; between two steps, conservative advancement looks for a
//! contact a coarse step would skip.

use parry2d_f64::query;

use super::safety::{first_contact_while_moving, BrakingProfile};
use super::sensing::Sensor;
use super::{mover_pose, Event, EventKind, Outcome, SimResult};
use crate::cancel::Cancel;
use crate::decision::{
    assess, assess_along_path, Action, Assessment, DecisionParams, Encounter, Mover,
};
use crate::geometry::{Footprint, Pose2};
use crate::local::detour::{keeps_clear, towards_cruise};
use crate::local::{
    is_passable, is_pursuer, respond, speed_cannot_help, Command, Rate, SpeedLimits,
};
use crate::path::Route;
use crate::planner::{PlanRequest, PlanResult};
use crate::scenario::{DecisionMode, Scenario, MAX_SIM_STEPS};
use crate::world::World;
use crate::{Error, Result};

/// Arc spacing of the route's samples, in units of the robot's smaller side (0.02 for the
/// default 0.25-wide robot): relative, so that a scenario in millimetres is sampled as the
/// same one in metres.
const ROUTE_SPACING: f64 = 0.08;

/// Where and when a contact may happen within a step.
#[derive(Debug, Clone, Copy)]
struct Contact {
    t: f64,
    s: f64,
    v: f64,
}

/// How long after a failed detour search for a mover the next one may start (s).
const DETOUR_RETRY: f64 = 0.5;

/// Conservative-advancement iterations within one step at most.
const MAX_ADVANCES: usize = 10_000;

/// The state of one run.
pub(super) struct Stepper<'a> {
    pub(super) scenario: &'a Scenario,
    pub(super) world: &'a World,
    pub(super) cancel: &'a Cancel,
    pub(super) footprint: Footprint,
    pub(super) shapes: Vec<Footprint>,
    pub(super) params: DecisionParams,
    pub(super) limits: SpeedLimits,
    pub(super) result: SimResult,
    pub(super) detected: Vec<bool>,
    pub(super) last_action: Vec<Option<Action>>,
    pub(super) risky: Vec<bool>,
    /// Obstacles for which the robot brakes until they are clear.
    pub(super) held: Vec<bool>,
    /// The obstacle a detour is being driven for, and the route arc where it ends.
    pub(super) detour_for: Option<(usize, f64)>,
    pub(super) last_command: Command,
    /// The robot's speed at the current step.
    pub(super) last_speed: f64,
    /// The speed command to keep if the detour tried instead of it cannot be planned.
    pub(super) fallback: Option<Command>,
    /// The obstacle a detour was asked for and not needed, the route keeping clear of
    /// every sensed mover (see [`Stepper::route_suffices`]): the robot drives on along it
    /// while that holds and the obstacle is not clear.
    pub(super) route_kept: Option<usize>,
    /// The mover the passive-safety check brakes for, while it does.
    pub(super) safety_braking: Option<usize>,
    /// For every mover, the time before which no new detour is searched for it (one
    /// failed search is not repeated every step).
    pub(super) detour_retry: Vec<f64>,
    /// The escape being driven, if any (see [`super::escape`]).
    pub(super) escape: Option<super::escape::Escape>,
    /// The time before which no new escape is searched after a failed search.
    pub(super) escape_retry: f64,
    /// The route's curvature bound, `tan(max_steer) / wheelbase`.
    pub(super) max_curvature: f64,
    /// Since when the robot has stood still, if it does.
    pub(super) standing_since: Option<f64>,
    /// The shifted lane an escape put the robot in, until it is back on its route.
    pub(super) lane: Option<super::escape::Lane>,
    /// For every mover, when the robot last sensed it and as what.
    pub(super) tracks: Vec<Option<(f64, Mover)>>,
    /// What the robot senses of the movers: the decisions read them through it.
    pub(super) sensor: Sensor,
    /// The new global paths tried so far (see [`super::replan`]).
    pub(super) replans: Vec<super::replan::Replan>,
    /// For every mover, whether the path being driven was planned around it standing,
    /// as a static obstacle: while it stands, nothing is decided for it.
    pub(super) planned_around: Vec<bool>,
    /// A new global path from the last step's replan, for the loop to take up: the route
    /// that detours rejoin from then on.
    pub(super) new_global: Option<Route>,
}

impl<'a> Stepper<'a> {
    /// A run of `scenario` in `world` along `global`, before its first step: every
    /// setting read from the scenario in one place.
    pub(super) fn new(
        scenario: &'a Scenario,
        world: &'a World,
        cancel: &'a Cancel,
        global: PlanResult,
    ) -> Self {
        let r = &scenario.robot;
        let n = scenario.moving_obstacles.len();
        Stepper {
            scenario,
            world,
            cancel,
            footprint: r.footprint(),
            shapes: scenario
                .moving_obstacles
                .iter()
                .map(|m| m.footprint(r))
                .collect(),
            params: DecisionParams::of_scenario(scenario),
            limits: SpeedLimits::of_robot(r),
            result: SimResult::before_start(global, n),
            detected: vec![false; n],
            last_action: vec![None; n],
            risky: vec![false; n],
            held: vec![false; n],
            detour_for: None,
            last_command: Command::Cruise,
            last_speed: r.speed,
            fallback: None,
            route_kept: None,
            safety_braking: None,
            detour_retry: vec![0.0; n],
            escape: None,
            escape_retry: 0.0,
            max_curvature: PlanRequest::from_scenario(scenario).limits.max_curvature,
            standing_since: None,
            lane: None,
            tracks: vec![None; n],
            sensor: Sensor::new(n, r.sensor_range),
            replans: Vec::new(),
            planned_around: vec![false; n],
            new_global: None,
        }
    }
}

impl Stepper<'_> {
    /// The arc spacing of the routes the robot drives (see [`ROUTE_SPACING`]).
    pub(super) fn route_spacing(&self) -> f64 {
        ROUTE_SPACING * self.footprint.width.min(self.footprint.length)
    }

    pub(super) fn event(
        &mut self,
        t: f64,
        obstacle: Option<usize>,
        kind: EventKind,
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

    pub(super) fn run(&mut self, global: Route) -> Result<()> {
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
        // the path detours rejoin: the global path, or one planned again on the way
        let mut planned = global.clone();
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
                self.result.outcome = Outcome::ReachedGoal;
                self.result.time_to_goal = Some(t);
                self.event(
                    t,
                    None,
                    EventKind::Goal,
                    None,
                    format!("goal reached at t = {t:.2} s"),
                );
                break;
            }
            if t >= t_max {
                self.event(
                    t,
                    None,
                    EventKind::Timeout,
                    None,
                    format!("t_max = {t_max:.1} s reached"),
                );
                break;
            }
            self.last_speed = v;
            self.fallback = None;
            // contact is checked on the true movers, decided on the sensed ones
            let movers = self
                .sensor
                .sense(t, &pose, &self.scenario.moving_obstacles, &movers);
            let command = self.decide(t, (&route, s), &pose, v, &movers);
            let command = self.carry_out(command, t, s, &pose, &movers, &mut route, &planned)?;
            if let Some((obstacle, end)) = self.detour_for {
                if s >= end {
                    self.detour_for = None;
                    self.event(
                        t,
                        Some(obstacle),
                        EventKind::Resume,
                        None,
                        "rejoined the global path".into(),
                    );
                }
            }
            let a = match command {
                Command::EmergencyBrake => -self.limits.max_decel,
                Command::Decelerate(d) => -d.applied,
                Command::Accelerate(a) => a.applied,
                Command::Hold => 0.0,
                Command::Cruise | Command::Detour { .. } => ((self.limits.cruise - v) / dt)
                    .clamp(-self.limits.max_decel, self.limits.max_accel),
            };
            let a = self.passively_safe(a, t, (&route, s), &pose, v, &movers);
            let a = self.actively_safe(a, t, &mut route, s, &pose, v, &movers)?;
            if let Some(new) = self.new_global.take() {
                planned = new;
            }
            // the same kinematics as the safety check's: the speed stops at its bounds
            let profile = self.profile(s, v, a);
            // a step that reaches the goal ends there: the run is over at that moment
            let step = goal_within(&profile, route.length(), dt);
            let (s_next, v_next) = profile.at(step);
            // Between two steps as well: no contact may slip through a coarse dt.
            if let Some(contact) = self.contact_within_step(&route, t, &profile, step) {
                let pose = route.pose_at(contact.s);
                self.result.trajectory.push(contact.t, &pose);
                self.result.speed.push(contact.v);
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
            t += step;
        }
        Ok(())
    }

    /// The first moment within a step from time `t0`, along `profile` (its first `step`
    /// seconds: `dt`, or less when the goal comes first), at
    /// which the robot may touch a static obstacle or a mover, found by conservative
    /// advancement: a separation `d` cannot close faster than the robot's points move (at
    /// most `v (1 + κ r)`, `r` its reach) plus the mover's speed, so the next `d / rate` is
    /// free of contact. `None` when the whole step is. The robot moves as the profile
    /// says, the same kinematics as the step's.
    fn contact_within_step(
        &self,
        route: &Route,
        t0: f64,
        profile: &BrakingProfile,
        step: f64,
    ) -> Option<Contact> {
        let dt = step;
        let top_speed = profile.top_speed();
        let kappa = route.max_curvature();
        let robot_rate = top_speed * (1.0 + kappa * self.footprint.reach());
        let contact_at = |tau: f64| {
            let (s, v) = profile.at(tau);
            Contact { t: t0 + tau, s, v }
        };
        // The step's start was checked; so is its end at the next step.
        let fp = &self.footprint;
        let smallest = fp.width.min(fp.length);
        let floor = dt * 1e-4;
        let mut tau = 0.0_f64;
        for _ in 0..MAX_ADVANCES {
            let pose = route.pose_at(profile.at(tau).0);
            let mut step = f64::INFINITY;
            let d = self.world.clearance(&pose, false);
            if d <= 0.0 {
                return Some(contact_at(tau));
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
                    return Some(contact_at(tau));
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
            self.result.outcome = Outcome::Collision;
            self.event(
                t,
                None,
                EventKind::Collision,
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
                self.result.outcome = Outcome::Collision;
                self.event(
                    t,
                    Some(i),
                    EventKind::Collision,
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
        let mut detour: Option<usize> = None;
        for (i, m) in movers.iter().enumerate() {
            let Some(m) = m else { continue };
            if (m.pose.position() - pose.position()).norm() > range {
                if self.risky[i] || self.held[i] {
                    self.risky[i] = false;
                    self.held[i] = false;
                    self.event(
                        t,
                        Some(i),
                        EventKind::Cleared,
                        None,
                        "left the sensor range".into(),
                    );
                }
                continue;
            }
            if !self.detected[i] {
                self.detected[i] = true;
                let d = (m.pose.position() - pose.position()).norm();
                self.event(
                    t,
                    Some(i),
                    EventKind::Detected,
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
            let around = self.planned_around[i] && self.stands(m);
            self.planned_around[i] = around;
            if self.last_action[i] != Some(a.action) {
                self.last_action[i] = Some(a.action);
                let mut detail = format!("{}: {}", a.encounter.as_str(), a.action.as_str());
                if around && a.action != Action::None {
                    detail.push_str(
                        " (not taken: the path driven was planned around it standing, a static \
                         obstacle kept d_safe from)",
                    );
                }
                if self.detour_for.is_some_and(|(o, _)| o == i) && a.action != Action::None {
                    // the detour was checked against this obstacle in space and time, and is
                    // checked again every step (`detour_still_clear`)
                    detail.push_str(
                        " (not taken: the detour planned for it keeps the safety margin from it \
                         at the speed driven, checked every step)",
                    );
                }
                self.event(t, Some(i), EventKind::Assessed, Some(&a), detail);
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
            // no risk now and none at cruise speed: a crossing that has passed is clear
            // before it is classified as separating
            let clear = (a.probability <= 0.0
                || matches!(a.encounter, Encounter::Separating | Encounter::NoConflict))
                && !resume_risky;
            if a.probability > 0.0 {
                self.risky[i] = true;
            } else if self.risky[i] && clear {
                self.risky[i] = false;
                self.held[i] = false;
                self.event(
                    t,
                    Some(i),
                    EventKind::Cleared,
                    Some(&a),
                    a.encounter.as_str().to_string(),
                );
            }
            if around {
                continue;
            }
            if self.detour_for.is_some_and(|(o, _)| o == i) {
                if self.detour_still_clear(m, (route, s), v) {
                    continue;
                }
                // a change of speed (for another obstacle) broke the check it was taken on
                self.detour_for = None;
                self.event(
                    t,
                    Some(i),
                    EventKind::Assessed,
                    Some(&a),
                    "the detour no longer keeps clear of it at this speed: assessed again".into(),
                );
            }
            let mut c = respond(i, &a, &robot, m, &self.limits, self.params.safety_margin);
            if c == Command::Cruise && resume_risky {
                c = Command::Hold;
            }
            let speed_only = matches!(
                c,
                Command::EmergencyBrake | Command::Decelerate(_) | Command::Accelerate(_)
            );
            let slows_down = matches!(
                c,
                Command::EmergencyBrake | Command::Decelerate(_) | Command::Hold
            );
            let margin = self.params.safety_margin;
            let detour_helps = (speed_only && speed_cannot_help(&robot, m, &self.limits, margin))
                || (slows_down && self.blocks_the_way(m, (route, s), &robot))
                || self.cannot_outrun(m, &robot);
            if detour_helps && t >= self.detour_retry[i] && detour.is_none() {
                // a detour, checked against every sensed mover; should none be found, the
                // speed command for this obstacle still stands
                detour = Some(i);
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
        // Decided together: the detour (checked against every mover in view before it is
        // taken) over the speed commands, which remain the fallback.
        match detour {
            Some(obstacle) => {
                self.fallback = Some(command);
                Command::Detour { obstacle }
            }
            None => command,
        }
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
        if matches!(command, Command::Detour { .. }) && self.escape.is_some() {
            // an escape is being driven: it keeps clear of every sensed mover already
            command = self.fallback.take().unwrap_or(Command::Cruise);
        }
        if let Some(on_route) = self.kept_on_route(command, t, (route, s), pose, movers) {
            self.last_command = on_route;
            return Ok(on_route);
        }
        if let Command::Detour { obstacle } = command {
            match self.detour(t, s, pose, movers, obstacle, route, global)? {
                Ok(detail) => {
                    self.event(t, Some(obstacle), EventKind::Replan, None, detail);
                    // an escape's policy and lane belong to the route it was checked on
                    self.escape = None;
                    self.lane = None;
                    // the detour is driven at cruise speed
                    command = Command::Cruise;
                    self.last_command = command;
                    return Ok(command);
                }
                Err(why) => {
                    self.detour_retry[obstacle] = t + DETOUR_RETRY;
                    command = self.fallback.take().unwrap_or(Command::EmergencyBrake);
                    self.held[obstacle] = command == Command::EmergencyBrake;
                    self.event(
                        t,
                        Some(obstacle),
                        EventKind::of_command(&command),
                        None,
                        format!("no detour: {why}"),
                    );
                }
            }
        } else if EventKind::of_command(&command) != EventKind::of_command(&self.last_command) {
            let detail = match command {
                Command::Accelerate(a) => {
                    rate_detail(a, 1.0, "the paper's a = 2 (d_rmin + h_c - u ct_i) / ct_i²")
                }
                Command::Decelerate(d) => rate_detail(
                    d,
                    -1.0,
                    "the deceleration that lets the obstacle pass first",
                ),
                Command::EmergencyBrake => format!("a = -{}", self.limits.max_decel),
                Command::Hold => format!("keeps {:.2} until cruise speed is safe", self.last_speed),
                _ => "back to cruise speed".into(),
            };
            self.event(t, None, EventKind::of_command(&command), None, detail);
        }
        self.last_command = command;
        Ok(command)
    }
}

impl Stepper<'_> {
    /// Where a detour is asked for, or the robot drives on since one was asked for by an
    /// obstacle not yet clear: the command to drive on along the route, where that keeps
    /// clear of every sensed mover (see [`Stepper::route_suffices`]), superseding the
    /// detour and the speed commands; `None` otherwise, and while an escape is driven.
    fn kept_on_route(
        &mut self,
        command: Command,
        t: f64,
        (route, s): (&Route, f64),
        pose: &Pose2,
        movers: &[Option<Mover>],
    ) -> Option<Command> {
        self.route_kept = self.route_kept.filter(|&o| self.risky[o]);
        let asked = match command {
            Command::Detour { obstacle } => Some(obstacle),
            _ => self.route_kept,
        };
        let obstacle = asked.filter(|_| self.escape.is_none())?;
        let sensed = self.sensed(t, pose, movers);
        let Some(speed) = self.route_suffices(t, (route, s), self.last_speed, &sensed) else {
            self.route_kept = None;
            return None;
        };
        let command = if speed > self.limits.cruise {
            Command::Accelerate(Rate::set(self.limits.max_accel))
        } else {
            Command::Cruise
        };
        if self.route_kept != Some(obstacle) {
            self.route_kept = Some(obstacle);
            self.event(
                t,
                Some(obstacle),
                EventKind::of_command(&command),
                None,
                format!(
                    "no detour: driving on along the route at {speed:.2} keeps the safety \
                     margin from every sensed mover"
                ),
            );
        }
        Some(command)
    }
}

impl Stepper<'_> {
    /// What the robot knows of the movers at time `t`, with their indices: those in
    /// sensor range of `pose` as sensed, and those sensed before and out of range since,
    /// predicted from their last sensing at constant velocity (a track, as a vehicle's
    /// tracker keeps one) while they may still come within twice the range. Updates the
    /// tracks.
    pub(super) fn sensed(
        &mut self,
        t: f64,
        pose: &Pose2,
        movers: &[Option<Mover>],
    ) -> Vec<(usize, Mover)> {
        let range = self.scenario.robot.sensor_range;
        let here = pose.position();
        let mut out = Vec::new();
        for (i, m) in movers.iter().enumerate() {
            if let Some(m) = m.filter(|m| (m.pose.position() - here).norm() <= range) {
                self.tracks[i] = Some((t, m));
                out.push((i, m));
            } else if let Some((seen, last)) = self.tracks[i] {
                let mut m = last;
                let d = last.speed * (t - seen);
                m.pose.x += d * last.pose.heading().x;
                m.pose.y += d * last.pose.heading().y;
                if (m.pose.position() - here).norm() <= 2.0 * range {
                    out.push((i, m));
                }
            }
        }
        out
    }

    /// One control step at `a` from arc `s` at speed `v`, then braking to rest.
    pub(super) fn profile(&self, s: f64, v: f64, a: f64) -> BrakingProfile {
        let l = &self.limits;
        BrakingProfile::new(s, v, a, self.scenario.sim.dt, l.max_speed, l.max_decel)
    }

    /// The passive-safety check (see [`super::safety`]): `a` when, after one step at it,
    /// the robot can still brake to rest touching no sensed mover; the hardest braking
    /// otherwise, logged, and flagged `unavoidable` when even that cannot stop in time.
    /// Where even braking at once cannot keep a mover coming from behind off, and `a`
    /// keeps a way out, `a` stands: passive safety is out of reach there, and the way out
    /// is the safer motion.
    fn passively_safe(
        &mut self,
        a: f64,
        t: f64,
        (route, s): (&Route, f64),
        pose: &Pose2,
        v: f64,
        movers: &[Option<Mover>],
    ) -> f64 {
        let sensed = self.sensed(t, pose, movers);
        let brake = -self.limits.max_decel;
        let (footprint, profile_of, seen) =
            (self.footprint, |a: f64| self.profile(s, v, a), &sensed);
        let contact =
            move |a: f64| first_contact_while_moving(route, &profile_of(a), &footprint, seen);
        let threat = if a > brake { contact(a) } else { None };
        // even braking at once: asked only when the command brakes or must be overridden
        let when_braking = (a <= brake || threat.is_some())
            .then(|| contact(brake))
            .flatten();
        // Braking cannot keep a mover coming from behind off while the robot moves: the
        // brake only brings it sooner, so the command stands where it keeps a way out,
        // and the active check takes over. (Ahead, braking at least slows the contact.)
        let from_behind = |j: usize| {
            sensed.iter().any(|(i, m)| {
                *i == j && (m.pose.position() - pose.position()).dot(&pose.heading()) < 0.0
            })
        };
        let active = when_braking.is_some_and(|(j, _)| from_behind(j))
            && self.way_out_after(a, route, s, v, &sensed);
        if let Some((j, when)) = when_braking.filter(|_| !active) {
            if self.result.unavoidable.is_none() {
                let why = format!(
                    "obstacle {j} can touch the robot in {when:.2} s while it still moves, \
                     even braking at its hardest from t = {t:.2} s"
                );
                self.event(t, Some(j), EventKind::Unavoidable, None, why.clone());
                self.result.unavoidable = Some(why);
            }
        }
        let threat = threat.filter(|_| !active);
        let Some((i, when)) = threat else {
            if let Some(i) = self.safety_braking.take() {
                self.event(
                    t,
                    Some(i),
                    EventKind::Resume,
                    None,
                    "stopping in time is possible again: the safety brake lets go".into(),
                );
            }
            return a;
        };
        if self.safety_braking.is_none() {
            self.event(
                t,
                Some(i),
                EventKind::SafetyBrake,
                None,
                format!(
                    "after one more step at a = {a:.3} the robot could not stop before touching \
                     obstacle {i} (in {when:.2} s): brakes at a = {brake}"
                ),
            );
        }
        self.safety_braking = Some(i);
        brake
    }
}

impl Stepper<'_> {
    /// Whether `m` stands or creeps in the robot's way: passable (see
    /// [`crate::local::is_passable`]) and within the safety margin of the robot driving
    /// its route at cruise speed as far as the sensor reaches.
    fn blocks_the_way(&self, m: &Mover, (route, s): (&Route, f64), robot: &Mover) -> bool {
        let cruise = self.limits.cruise.max(1e-3);
        is_passable(robot, m, &self.limits)
            && !keeps_clear(
                route,
                s,
                &|t| cruise * t,
                &self.footprint,
                m,
                self.params.safety_margin,
                self.scenario.robot.sensor_range / cruise,
            )
    }

    /// Whether `m` pursues the robot in its lane and speeding up will not keep it off:
    /// it is faster than the robot may go, or the robot is braking (for it or another).
    fn cannot_outrun(&self, m: &Mover, robot: &Mover) -> bool {
        let l = &self.limits;
        let braking = self.safety_braking.is_some()
            || matches!(
                self.last_command,
                Command::EmergencyBrake | Command::Decelerate(_) | Command::Hold
            );
        is_pursuer(robot, m, l, self.params.safety_margin)
            && (m.speed * m.pose.heading().dot(&robot.pose.heading()) >= l.max_speed || braking)
    }

    /// Whether the rest of the detour, driven from speed `v` back to cruise speed, still
    /// keeps the safety margin from `m`, the obstacle it was planned for: a detour is
    /// valid only for the speed profile it was checked with.
    fn detour_still_clear(&self, m: &Mover, (route, s): (&Route, f64), v: f64) -> bool {
        let Some((_, end)) = self.detour_for else {
            return false;
        };
        let l = &self.limits;
        let driven = towards_cruise(v, l.cruise, l.max_accel, l.max_decel);
        let horizon = ((end - s).max(0.0) + 2.0 * self.footprint.length) / l.cruise.max(0.1);
        keeps_clear(
            route,
            s,
            &driven,
            &self.footprint,
            m,
            self.params.safety_margin,
            horizon,
        )
    }
}

/// The event line of a speed change: the rate applied, and what the formula gave where
/// the floor at `P · max_accel` or a limit made them differ (the paper's value kept in
/// view).
fn rate_detail(rate: Rate, sign: f64, formula_name: &str) -> String {
    let applied = sign * rate.applied;
    match rate.formula {
        Some(f) if (f - rate.applied).abs() > 1e-9 => format!(
            "a = {applied:.3} ({formula_name} is {:.3}; applied at the floor P · max_accel or \
             within the limits)",
            sign * f
        ),
        _ => format!("a = {applied:.3}"),
    }
}

/// How long the step from `profile`'s start lasts: `dt`, or the moment within it at which
/// the robot reaches the route's end `length` (the goal), found by bisection on the
/// profile's arc (which never decreases).
fn goal_within(profile: &BrakingProfile, length: f64, dt: f64) -> f64 {
    if profile.at(dt).0 < length - 1e-9 {
        return dt;
    }
    let (mut lo, mut hi) = (0.0, dt);
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if profile.at(mid).0 >= length - 1e-9 {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    hi
}
