//! One step after another (docs/method.md §4, "one step"): the robot's pose is recorded
//! and checked for contact, then what it senses is computed once and handed on through
//! the stages, each in its own file, each returning its result as data: perception and
//! the passive-safety guard (`passive.rs`), decision (`decide.rs`), its execution as a
//! route (`carry_out.rs`), active avoidance (`escape.rs`, `unblock.rs`); the executor
//! (`execute.rs`) applies each; then the speed is integrated, and between two steps
//! conservative advancement looks for a contact a coarse step would skip; the reactive
//! movers choose their motion at each step's start (`traffic.rs`).

use std::collections::VecDeque;
use std::sync::Arc;

use super::contact::{contact_in_step, touches, ContactOptions};
use super::driven::RouteIntent;
use super::event::What;
use super::event_data::UnavoidableCause;
use super::handoff::event;
use super::intent::Shared;
use super::legs::{rests_at_end, Leg};
use super::profile::BrakingProfile;
use super::result::Outcome;
use super::sensing::Perception;
use super::state::Stepper;
use super::timetable::Timetable;
use super::traffic::{Traffic, TruthInStep};
use crate::decision::Mover;
use crate::geometry::Pose2;
use crate::local::Command;
use crate::path::Route;
use crate::traffic::{RoadUser, Role};
use crate::{Error, Result};

/// What a step starts from: the movers present, where they truly are, and what each
/// fleet robot that drives shares of its motion (`intent.rs`).
#[derive(Debug, Clone)]
pub(crate) struct Observed {
    movers: Vec<Option<Mover>>,
    intents: Vec<Option<RouteIntent>>,
}

/// Where one robot's run stands between two steps: the global path, the route it
/// drives now (a detour or an escape changes it) and the path its detours rejoin, its
/// arc, speed and time, and the time limit. The route is also held shared, for a fleet's
/// other robots to read (see [`Course::shared_route`]).
pub(crate) struct Course {
    global: Route,
    pub(super) route: Route,
    planned: Route,
    shared: Arc<Route>,
    pub(crate) s: f64,
    pub(crate) v: f64,
    pub(crate) t: f64,
    pub(super) t_max: f64,
    /// Whether the route driven now is a reversing leg (`legs.rs`).
    pub(super) reversing: bool,
    /// Whether the route driven now is a staging move (`legs.rs`): a reversing leg, or
    /// a forward move of a turn in several moves.
    pub(super) staging: bool,
    /// The legs still to drive after this one, each begun at rest where it ends.
    pub(super) then: VecDeque<Leg>,
    /// Where the robot is due along each leg (the one driven now first) on a schedule
    /// planned together (`schedule.rs`); empty where it decides alone.
    pub(super) due: VecDeque<Timetable>,
    /// Which schedule planned together it drives (counted through the run), where it
    /// drives one.
    pub(super) schedule: usize,
}

impl Course {
    /// Whether the way has more than the leg driven now (`legs.rs`).
    pub(crate) fn has_legs(&self) -> bool {
        // a way of one leg ends at its goal at any speed; one of several at rest
        self.stops_at_end()
    }

    /// The route driven now.
    pub(crate) fn route(&self) -> &Route {
        &self.route
    }

    /// The route driven now, shared: a new one only where the route changed.
    pub(crate) fn shared_route(&mut self) -> Arc<Route> {
        if *self.shared != self.route {
            self.shared = Arc::new(self.route.clone());
        }
        Arc::clone(&self.shared)
    }

    /// The robot's pose now (for a reversing leg, the pose of the forward drive that
    /// sweeps the same rectangle: `legs.rs`).
    pub(crate) fn pose(&self) -> Pose2 {
        self.route.pose_at(self.s)
    }

    /// The robot's poses from where it is along the rest of its way (the route driven
    /// now, then the legs after it), every `step`, `reach` ahead at most (for a reversing
    /// leg, the poses of the forward drive that sweeps the same rectangles).
    pub(crate) fn poses_ahead(&self, step: f64, reach: f64) -> Vec<Pose2> {
        let mut poses = Vec::new();
        let mut left = reach;
        let legs =
            std::iter::once((&self.route, self.s)).chain(self.then.iter().map(|l| (&l.route, 0.0)));
        for (route, from) in legs {
            let end = route.length().min(from + left);
            poses.extend(
                (0..)
                    .map(|k| from + k as f64 * step)
                    .take_while(|&s| s <= end)
                    .map(|s| route.pose_at(s)),
            );
            left -= end - from;
            if left <= 0.0 {
                break;
            }
        }
        poses
    }

    /// Whether the leg driven now is the way's last: its end is the goal.
    pub(crate) fn on_last_leg(&self) -> bool {
        self.then.is_empty()
    }

    /// Whether the leg driven now ends at rest: a reversing leg, one another follows, or
    /// one on a schedule.
    fn stops_at_end(&self) -> bool {
        self.staging || !self.then.is_empty() || self.on_schedule()
    }

    /// The next leg, where the one driven now is over (at its end, at rest): true where
    /// there was one.
    fn next_leg(&mut self) -> bool {
        if !self.stops_at_end() || !rests_at_end(&self.route, self.s, self.v) {
            return false;
        }
        let Some(leg) = self.then.pop_front() else {
            return false;
        };
        self.due.pop_front();
        if !leg.staging {
            self.global = leg.route.clone();
            self.planned = leg.route.clone();
        }
        self.route = leg.route;
        self.reversing = leg.reversing;
        self.staging = leg.staging;
        (self.s, self.v) = (0.0, 0.0);
        true
    }
}

impl Stepper<'_> {
    /// The run alone (no other robot): a step after another until the goal, a contact or
    /// the time limit, the movers moving as the scenario says.
    pub(super) fn run(&mut self, global: Route) -> Result<()> {
        let mut traffic = Traffic::new(self.env.scenario);
        let mut course = self.course(global)?;
        loop {
            self.env.cancel.check()?;
            let Some(truth) = self.observe(&mut course, &traffic) else {
                break;
            };
            let robots = [self.road_user(&course)];
            self.react(&mut traffic, course.t, &robots);
            let a = self.step(&mut course, &truth)?;
            if !self.integrate(&mut course, a, &traffic) {
                break;
            }
            traffic.advance(course.t, &self.env.scenario.moving_obstacles);
        }
        Ok(())
    }

    /// The run along `global` before its first step: at its start, at cruise speed.
    pub(crate) fn course(&self, global: Route) -> Result<Course> {
        self.course_of(vec![Leg::forward(global)])
    }

    /// The run along `legs` (a reversing leg, the path, a reversing leg: `legs.rs`)
    /// before its first step: at its start, at cruise speed.
    pub(crate) fn course_of(&self, legs: Vec<Leg>) -> Result<Course> {
        let mut then: VecDeque<Leg> = legs.into();
        let reversed: f64 = (then.iter().filter(|l| l.staging))
            .map(|l| l.route.length())
            .sum();
        let Some(first) = then.pop_front() else {
            return Err(Error::argument("legs", "a run drives at least one leg"));
        };
        let global = std::iter::once(&first)
            .chain(&then)
            .find(|l| !l.staging)
            .unwrap_or(&first)
            .route
            .clone();
        let t_max = self.t_max(&global, reversed)?;
        Ok(Course {
            shared: Arc::new(first.route.clone()),
            route: first.route,
            // the path detours rejoin: the global path, or one planned again on the way
            planned: global.clone(),
            global,
            s: 0.0,
            v: self.env.limits.cruise,
            t: 0.0,
            t_max,
            reversing: first.reversing,
            staging: first.staging,
            then,
            due: VecDeque::new(),
            schedule: 0,
        })
    }

    /// One step at the course's time, the movers at `truth`, in its stages
    /// (docs/method.md §4): sense, decide, carry out, the guards, each applied by the
    /// executor; the acceleration to integrate.
    pub(crate) fn step(&mut self, course: &mut Course, truth: &Observed) -> Result<f64> {
        if course.on_schedule() {
            return Ok(self.step_on_schedule(course, truth));
        }
        if course.staging {
            let a = self.reversing_acceleration(course.v);
            return Ok(self.step_guarded(course, truth, a));
        }
        let a = self.step_forward(course, truth)?;
        Ok(self.stop_at_end(course, a))
    }

    /// A step at acceleration `a` with no decision: sensed, under the passive-safety
    /// guard, stopping at the leg's end and short of a goal held. A reversing leg is
    /// driven so (no detour, escape or replan backs: the leg is a straight certified
    /// clear), and a schedule planned together (`schedule.rs`); a mover that would touch
    /// the robot once it stands is flagged, there being no escape.
    pub(super) fn step_guarded(&mut self, course: &mut Course, truth: &Observed, a: f64) -> f64 {
        let (t, s, v) = (course.t, course.s, course.v);
        let cause = if course.staging {
            UnavoidableCause::Backing
        } else {
            UnavoidableCause::OnSchedule
        };
        let pose = course.route.pose_at(s);
        let (mut seen, mut intents) = self.sense(t, &pose, v, truth);
        course.leave_out_own_schedule(&mut seen.known, &mut intents);
        let known = seen.known;
        let (route, planned) = (&mut course.route, &mut course.planned);
        let mut passive = self
            .view()
            .passive_guard(a, t, (route, s), &pose, v, (&known, &intents));
        if passive.unavoidable.is_none() {
            passive.unavoidable = (self.view()).standing_threat(t, (route, s), v, &known, cause);
        }
        let a = self.apply(t, passive, route, planned);
        self.settle(t, s, v);
        let a = self.held_short(t, s, v, a);
        self.stop_at_end(course, a)
    }

    /// What the robot senses at `t` from `pose` at speed `v` (kept by the executor), and
    /// the intents of the fleet robots among the movers it knows of.
    fn sense<'o>(
        &mut self,
        t: f64,
        pose: &Pose2,
        v: f64,
        truth: &'o Observed,
    ) -> (Perception, Vec<Shared<'o>>) {
        let sensed = self.view().perceive(t, pose, &truth.movers);
        let seen = self.sensed(v, sensed);
        let intents = self.view().intents_of(&seen.known, &truth.intents);
        (seen, intents)
    }

    /// `a`, or less where the leg driven ends at rest and `a` would overrun its end.
    fn stop_at_end(&self, course: &Course, a: f64) -> f64 {
        if !course.stops_at_end() {
            return a;
        }
        (self.stopping_before(course.s, course.v, a, course.route.length())).unwrap_or(a)
    }

    /// A step forward along the path (or a detour, an escape, a replan).
    fn step_forward(&mut self, course: &mut Course, truth: &Observed) -> Result<f64> {
        let (t, s, v) = (course.t, course.s, course.v);
        let (route, planned) = (&mut course.route, &mut course.planned);
        let pose = route.pose_at(s);
        // contact is checked on the true movers, decided on the sensed ones
        let (seen, intents) = self.sense(t, &pose, v, truth);
        let decision = self.view().decide(t, (route, s), &pose, v, &seen.movers);
        let carried = self
            .view()
            .carry_out(&decision, t, s, &pose, &seen, route, planned)?;
        let a = self.acceleration(carried.command, v);
        self.carry(t, s, decision, carried, route);
        let passive =
            self.view()
                .passive_guard(a, t, (route, s), &pose, v, (&seen.known, &intents));
        let a = self.apply(t, passive, route, planned);
        self.settle(t, s, v);
        let active = self.view().active_guard(a, t, route, s, v, &seen.known)?;
        let a = self.apply(t, active, route, planned);
        Ok(self.held_short(t, s, v, a))
    }

    /// The step's motion from the course's state at acceleration `a`: one control step,
    /// then braking to rest (what the robot publishes to a fleet's other robots).
    pub(crate) fn profile(&self, course: &Course, a: f64) -> BrakingProfile {
        self.view().profile(course.s, course.v, a)
    }

    /// Records that the robot begins the leg `course` drives now.
    pub(crate) fn begin_leg(&mut self, course: &Course) {
        let what = What::Leg {
            reversing: course.reversing,
            length: course.route().length(),
        };
        self.result.events.push(event(course.t, None, None, what));
    }

    /// The step from the course's state integrated at acceleration `a`, the movers as
    /// `traffic` moves them: the course moved on to the next arc, speed and time; false
    /// where the robot touches something on the way (recorded where it does).
    pub(crate) fn integrate(&mut self, course: &mut Course, a: f64, traffic: &Traffic) -> bool {
        let (t, s, v, route) = (course.t, course.s, course.v, &course.route);
        // the same kinematics as the safety check's: the speed stops at its bounds
        let profile = self.view().profile(s, v, a);
        // a step that reaches the goal ends there: the run is over at that moment (a
        // leg that ends at rest stops there by itself)
        let dt = self.env.scenario.sim.dt;
        let step = if course.stops_at_end() {
            dt
        } else {
            goal_within(&profile, route.length(), dt)
        };
        // Between two steps as well: no contact may slip through a coarse dt.
        let (world, footprint) = (self.env.world, &self.env.footprint);
        let truth = self.truth_in_step(traffic);
        let options = ContactOptions::within(step, 0.0);
        if let Some(contact) = contact_in_step(world, truth, route, footprint, t, &profile, options)
        {
            let movers = self.movers_at(traffic, contact.t);
            let reversing = course.reversing;
            self.record_pose(contact.t, (route, contact.s), contact.v, reversing, &movers);
            let pose = route.pose_at(contact.s);
            let touch = touches(world, &self.env.footprint, &pose, &movers);
            if self.record_touch(contact.t, touch) {
                course.s = contact.s;
                return false;
            }
        }
        (course.s, course.v) = profile.at(step);
        course.t = t + step;
        true
    }

    /// The movers' truth during a step, as the contact checks read it.
    fn truth_in_step<'t>(&'t self, traffic: &'t Traffic) -> TruthInStep<'t> {
        TruthInStep {
            traffic,
            specs: &self.env.scenario.moving_obstacles,
            shapes: &self.env.shapes,
            own: self.env.own,
        }
    }

    /// Records the robot where the course stands, and how far it is from the global path;
    /// the movers present (as `traffic` moves them), unless the run ends here: a contact,
    /// the goal reached, or the time limit.
    pub(crate) fn observe(&mut self, course: &mut Course, traffic: &Traffic) -> Option<Observed> {
        // a leg over at rest: the next one begins where it ends
        let arrived = if course.stops_at_end() {
            let next = course.next_leg();
            if next {
                self.begin_leg(course);
            }
            !next && rests_at_end(&course.route, course.s, course.v)
        } else {
            course.s >= course.route.length() - 1e-9
        };
        let (t, s, v) = (course.t, course.s, course.v);
        let (route, global, t_max) = (&course.route, &course.global, course.t_max);
        let movers = self.movers_at(traffic, t);
        self.record_pose(t, (route, s), v, course.reversing, &movers);
        let pose = route.pose_at(s);
        if !course.staging {
            let deviation = global.project(&pose.position()).1;
            self.result.max_path_deviation = self.result.max_path_deviation.max(deviation);
        }
        if self.record_touch(
            t,
            touches(self.env.world, &self.env.footprint, &pose, &movers),
        ) {
            return None;
        }
        if arrived {
            self.result.outcome = Outcome::ReachedGoal;
            self.result.time_to_goal = Some(t);
            self.result.events.push(event(t, None, None, What::Goal));
            return None;
        }
        if t >= t_max {
            self.result
                .events
                .push(event(t, None, None, What::Timeout { t_max }));
            return None;
        }
        let intents = (0..movers.len())
            .map(|i| {
                let theirs = i >= self.env.robots_from && self.env.own != Some(i);
                theirs.then(|| traffic.intent_at(i, t)).flatten()
            })
            .collect();
        Some(Observed { movers, intents })
    }

    /// The acceleration that carries out `command` from speed `v` over one step.
    fn acceleration(&self, command: Command, v: f64) -> f64 {
        let (l, dt) = (&self.env.limits, self.env.scenario.sim.dt);
        match command {
            Command::EmergencyBrake => -l.max_decel,
            Command::Decelerate(d) => -d.applied,
            Command::Accelerate(a) => a.applied,
            Command::Hold => 0.0,
            Command::Cruise | Command::Detour { .. } => {
                ((l.cruise - v) / dt).clamp(-l.max_decel, l.max_accel)
            }
        }
    }

    /// The movers present at `t` (within the step under way), as `traffic` truly moves
    /// them; never the robot itself.
    pub(super) fn movers_at(&self, traffic: &Traffic, t: f64) -> Vec<Option<Mover>> {
        let movers = &self.env.scenario.moving_obstacles;
        let shapes = &self.env.shapes;
        (movers.iter().zip(shapes).enumerate())
            .map(|(i, (m, shape))| {
                if self.env.own == Some(i) {
                    return None;
                }
                let (pose, speed) = traffic.pose_at(i, m, t)?;
                Some(Mover::new(pose, speed, *shape))
            })
            .collect()
    }

    /// The robot as the reactive movers see it where the course stands.
    pub(crate) fn road_user(&self, course: &Course) -> RoadUser {
        let pose = course.pose();
        RoadUser {
            pose,
            footprint: self.env.footprint,
            velocity: pose.heading() * course.v,
            role: Role::Robot,
            max_decel: self.env.scenario.robot.max_decel,
        }
    }

    /// The reactive movers of `traffic` choose their accelerations for the step from `t`,
    /// seeing the `robots` where they are (docs/method.md §4.6).
    pub(crate) fn react(&self, traffic: &mut Traffic, t: f64, robots: &[RoadUser]) {
        let truth = (
            &self.env.scenario.moving_obstacles[..],
            &self.env.shapes[..],
        );
        let dt = self.env.scenario.sim.dt;
        traffic.choose(t, truth, robots, self.env.world, dt);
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
