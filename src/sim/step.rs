//! One step after another (docs/method.md §4, "one step"): the robot's pose is recorded
//! and checked for contact, then what it senses is computed once and handed on through
//! the stages, each in its own file: decision (`decide.rs`), its execution as a route
//! (`carry_out.rs`), the passive-safety guard (`passive.rs`) and active avoidance
//! (`escape.rs`), and the speed is integrated; between two steps, conservative
//! advancement looks for a contact a coarse step would skip.

use parry2d_f64::query;

use super::event::{Event, What};

use super::event_data::ResumeWhy;
use super::motion::mover_pose;
use super::result::Outcome;
use super::safety::BrakingProfile;
use super::settings::ROUTE_SPACING;
use super::state::Stepper;
use crate::decision::{Assessment, Mover};
use crate::geometry::Pose2;
use crate::local::Command;
use crate::path::Route;
use crate::scenario::MAX_SIM_STEPS;
use crate::{Error, Result};

/// Where and when a contact may happen within a step.
#[derive(Debug, Clone, Copy)]
pub(super) struct Contact {
    t: f64,
    s: f64,
    v: f64,
}

/// Conservative-advancement iterations within one step at most.
const MAX_ADVANCES: usize = 10_000;

impl Stepper<'_> {
    /// The arc spacing of the routes the robot drives (see [`ROUTE_SPACING`]).
    pub(super) fn route_spacing(&self) -> f64 {
        ROUTE_SPACING * self.footprint.width.min(self.footprint.length)
    }

    /// Records an event.
    pub(super) fn event(
        &mut self,
        t: f64,
        obstacle: Option<usize>,
        a: Option<&Assessment>,
        what: What,
    ) {
        self.result.events.push(Event {
            t,
            obstacle,
            ttc: a.map(|a| a.ttc),
            probability: a.map(|a| a.probability),
            what,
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
                self.result.outcome = Outcome::ReachedGoal;
                self.result.time_to_goal = Some(t);
                self.event(t, None, None, What::Goal);
                break;
            }
            if t >= t_max {
                self.event(t, None, None, What::Timeout { t_max });
                break;
            }
            self.last_speed = v;
            self.fallback = None;
            // contact is checked on the true movers, decided on the sensed ones
            let seen = self.perceive(t, &pose, &movers);
            let command = self.decide(t, (&route, s), &pose, v, &seen.movers);
            let command = self.carry_out(command, t, s, &pose, &seen, &mut route, &planned)?;
            if let Some((obstacle, end)) = self.detour_for {
                if s >= end {
                    self.detour_for = None;
                    let why = What::Resume(ResumeWhy::RejoinedGlobalPath);
                    self.event(t, Some(obstacle), None, why);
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
            let a = self.passively_safe(a, t, (&route, s), &pose, v, &seen.known);
            let a = self.actively_safe(a, t, &mut route, s, v, &seen.known)?;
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
    pub(super) fn contact_within_step(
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

    pub(super) fn movers_at(&mut self, t: f64) -> Vec<Option<Mover>> {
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
    pub(super) fn check_collision(
        &mut self,
        t: f64,
        pose: &Pose2,
        movers: &[Option<Mover>],
    ) -> bool {
        let fp = &self.footprint;
        let (iso, cuboid) = (fp.isometry(pose), fp.cuboid());
        if self.world.clearance(pose, false) <= 0.0 {
            self.result.outcome = Outcome::Collision;
            self.event(t, None, None, What::Collision { with_static: true });
            return true;
        }
        for (i, m) in movers.iter().enumerate() {
            let Some(m) = m else { continue };
            let other = (m.footprint.isometry(&m.pose), m.footprint.cuboid());
            let d = query::distance(&iso, &cuboid, &other.0, &other.1).unwrap_or(f64::INFINITY);
            self.result.min_separation = self.result.min_separation.min(d);
            if d <= 0.0 {
                self.result.outcome = Outcome::Collision;
                let what = What::Collision { with_static: false };
                self.event(t, Some(i), None, what);
                return true;
            }
        }
        false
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
