//! Each robot deciding alone (docs/fleet.md, "each deciding alone"): every robot of a
//! fleet runs the paper's dynamic phase along its own path and senses the other robots
//! as movers, in lockstep with them and with the scenario's movers.
//!
//! One step of the fleet, at a shared time `t`:
//! 1. every robot observes (its pose recorded and checked for contact, the movers and the
//!    other robots where they truly are);
//! 2. the reactive movers choose their accelerations, seeing every robot;
//! 3. every robot runs its stages (sense, decide, carry out, the guards) and settles on
//!    an acceleration for the step;
//! 4. every robot publishes its intent: the route it drives and the step's motion on it
//!    (that acceleration, held, then braking to rest), which the others read as its truth
//!    within the step and as what it shares;
//! 5. every robot integrates its step, the contact check between two steps reading the
//!    others' published motions;
//! 6. the movers advance to `t + dt`.
//!
//! Every robot starts at rest (a robot alone starts at cruise speed, as the paper's does:
//! a fleet is parked side by side). A robot whose run is over (at its goal, after a contact or at its time limit) stands
//! where it ended and says so: the others plan around it as around a parked mover.
//! Where every robot not at its goal has stood for [`DEADLOCK_AFTER`] seconds (a
//! standoff), the fleet plans those robots together from where they stand and each drives
//! its part of that schedule (`standoff.rs`), up to [`MAX_STANDOFFS`] times. The fleet ends
//! when every run is over, or in a deadlock: a standoff planning together cannot break.
//!
//! What the robots share (their intent) is their state as it is (pose, heading and
//! speed, sensed exactly within sensor range) and a bound on how far they may depart from
//! going straight on at it: braking or accelerating at their limits, turning along their
//! routes at their top speed. The passive-safety guard of every robot holds against that
//! bound ([`intent_bound`]). The reciprocal rules are the paper's decision run by both
//! robots on the same shared state (docs/fleet.md).

use std::time::Instant;

use super::order::{order_line, OnSchedule};
use super::reversing::{forward_between, StagingMove};
use super::standoff::plan_from_here;
use super::together::{plan_robots, RobotPlan};
use crate::cancel::Cancel;
use crate::geometry::rect_distance;
use crate::geometry::{Footprint, Pose2};
use crate::na::Isometry2;
use crate::path::Route;
use crate::planner::plan_with_observer;
use crate::scenario::{Behaviour, Fleet, MovingObstacle, Robot, Scenario};
use crate::sim::{
    hold_short_at, Course, EventKind, HoldFor, Outcome, SimResult, Stepper, StopLine, Timetable,
    Traffic,
};
use crate::traffic::{RoadUser, Role};
use crate::world::{World, WorldInputs};
use crate::{Error, Result};

/// How long every robot not at its goal must have stood for the fleet to be in a
/// deadlock (s): longer than any wait the decision rules or the guards ask for in the
/// scenarios and studies (a crossing mover passes in a few seconds; a robot that waits
/// for a standing one looks for a way past after `sim.replan` and `sim.escape`'s times).
pub const DEADLOCK_AFTER: f64 = 30.0;

/// How far ahead two robots' ways are looked along for the rule of the way, in lengths
/// beyond their braking distances (docs/fleet.md).
pub const WAY_AHEAD: f64 = 4.0;

/// How many standoffs a fleet's run breaks by planning together from where its robots
/// stand, at most: a schedule lost again and again is a deadlock.
pub const MAX_STANDOFFS: usize = 3;

/// The fleet's run, each robot deciding alone.
#[derive(Debug, Clone)]
pub struct FleetRun {
    /// Every robot's name, in the fleet's order.
    pub names: Vec<String>,
    /// Every robot's run: its events, trajectory and outcome. In robot `i`'s, mover
    /// `movers + j` is robot `j` (its own entry stays empty).
    pub robots: Vec<SimResult>,
    /// How many of the scenario's movers come before the robots in each run's indices.
    pub movers: usize,
    /// The deadlock the fleet ended in, if it did.
    pub deadlock: Option<Deadlock>,
    /// Wall-clock time of the whole run (planning included), seconds.
    pub elapsed_s: f64,
}

/// A deadlock: from `t` on, every robot of `robots` (those not at their goals) had stood
/// for [`DEADLOCK_AFTER`] seconds, and planning together from where they stood found no
/// schedule (`why`).
#[derive(Debug, Clone, PartialEq)]
pub struct Deadlock {
    /// When it was named (s).
    pub t: f64,
    /// The robots in it.
    pub robots: Vec<usize>,
    /// Why planning them together from where they stood broke no standoff.
    pub why: String,
}

/// Who a robot touched.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Party {
    /// Another robot of the fleet.
    Robot(usize),
    /// A mover of the scenario.
    Mover(usize),
    /// A static obstacle.
    Static,
}

/// The fleet's first contact: when, which robot, with whom.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FleetContact {
    /// When (s).
    pub t: f64,
    /// The robot that touched.
    pub robot: usize,
    /// What it touched.
    pub with: Party,
}

impl FleetRun {
    /// Whether every robot reached its goal.
    pub fn all_at_goal(&self) -> bool {
        self.robots.iter().all(SimResult::reached_goal)
    }

    /// The time the last robot arrived, where all did.
    pub fn makespan(&self) -> Option<f64> {
        let times: Option<Vec<f64>> = self.robots.iter().map(|r| r.time_to_goal).collect();
        times.map(|t| t.into_iter().fold(0.0, f64::max))
    }

    /// The sum of the arrival times, where all arrived.
    pub fn flowtime(&self) -> Option<f64> {
        let times: Option<Vec<f64>> = self.robots.iter().map(|r| r.time_to_goal).collect();
        times.map(|t| t.into_iter().sum())
    }

    /// The first contact of any robot, if there was one.
    pub fn first_contact(&self) -> Option<FleetContact> {
        let contacts = self.robots.iter().enumerate().filter_map(|(robot, run)| {
            let e = run
                .events
                .iter()
                .find(|e| e.kind() == EventKind::Collision)?;
            let with = match e.obstacle {
                None => Party::Static,
                Some(i) if i >= self.movers => Party::Robot(i - self.movers),
                Some(i) => Party::Mover(i),
            };
            Some(FleetContact {
                t: e.t,
                robot,
                with,
            })
        });
        contacts.min_by(|a, b| a.t.total_cmp(&b.t))
    }
}

/// Plans every robot's path and runs the fleet, each robot deciding alone.
pub fn simulate_alone(fleet: &Fleet) -> Result<FleetRun> {
    simulate_alone_cancellable(fleet, None, &Cancel::new())
}

/// [`simulate_alone`] along already planned paths (`plans`, one per robot, as
/// [`plan_each`] gives them), `cancel` looked at every step.
pub fn simulate_alone_cancellable(
    fleet: &Fleet,
    plans: Option<Vec<RobotPlan>>,
    cancel: &Cancel,
) -> Result<FleetRun> {
    let started = Instant::now();
    fleet.validate()?;
    let members = fleet.members()?;
    let plans = match plans {
        Some(plans) if plans.len() == members.len() => plans,
        Some(plans) => {
            return Err(Error::argument(
                "plans",
                format!(
                    "must hold one plan per robot ({}), got {}",
                    members.len(),
                    plans.len()
                ),
            ))
        }
        None => plan_each(fleet, cancel)?,
    };
    // each robot's run drives its forward path between its staging poses
    let forward: Vec<Scenario> = (members.iter().zip(&plans))
        .map(|(m, p)| forward_between(m, &p.leave, &p.arrive))
        .collect();
    for (i, (member, plan)) in forward.iter().zip(&plans).enumerate() {
        if let Some(path) = &plan.plan.path {
            crate::planner::check_solves(member, &path.control_points).map_err(|e| {
                Error::argument(
                    format!("plans[{i}]"),
                    format!("is not a plan of robot {i}: {e}"),
                )
            })?;
        }
    }
    let seen = seen_by_each(&members, &forward);
    // robots alike share the world's build (it reads no start nor goal)
    let mut built: Vec<(WorldInputs, World)> = Vec::new();
    for m in &members {
        let inputs = WorldInputs::of(m);
        if !built.iter().any(|(known, _)| *known == inputs) {
            built.push((inputs, World::new(m)?));
        }
    }
    let worlds: Vec<&World> = (members.iter())
        .map(|m| {
            let inputs = WorldInputs::of(m);
            let (_, world) = (built.iter())
                .find(|(known, _)| *known == inputs)
                .expect("every robot's world is built");
            world
        })
        .collect();
    let n = fleet.moving_obstacles.len();
    let together = members.len() > 1;
    let legs: Vec<Staging> = (plans.iter())
        .map(|p| (p.leave.clone(), p.arrive.clone()))
        .collect();
    let mut robots: Vec<Stepper> = (seen.iter().zip(&worlds).zip(plans).enumerate())
        .map(|(i, ((scenario, world), plan))| {
            let stepper = Stepper::new(scenario, world, cancel, plan.plan);
            if together {
                stepper.in_fleet(n + i, n)
            } else {
                stepper
            }
        })
        .collect();
    let mut run = Lockstep::start(&mut robots, (&members, &legs), together)?;
    let deadlock = run.drive(&mut robots, fleet, cancel)?;
    let elapsed_s = started.elapsed().as_secs_f64();
    Ok(FleetRun {
        names: (0..fleet.len()).map(|i| fleet.robot_name(i)).collect(),
        robots: robots
            .into_iter()
            .map(|r| SimResult {
                elapsed_s,
                ..r.result
            })
            .collect(),
        movers: n,
        deadlock,
        elapsed_s,
    })
}

/// A robot's staging moves out of its start and into its goal (empty where it has none).
type Staging = (Vec<StagingMove>, Vec<StagingMove>);

/// Every robot's path by the method, for each to drive alone, as the fleet planned
/// together has them: with the reversing legs out of a start and into a goal a robot
/// cannot leave or reach driving forward, its path planned around the other robots'
/// start and goal rectangles where that finds one (a robot at its goal stands there for
/// good). A fleet of one plans as the robot alone, without legs.
pub fn plan_each(fleet: &Fleet, cancel: &Cancel) -> Result<Vec<RobotPlan>> {
    let members = fleet.members()?;
    if members.len() > 1 {
        return plan_robots(fleet, &members, cancel, false);
    }
    let plan = plan_with_observer(
        &members[0],
        &mut |_| std::ops::ControlFlow::Continue(()),
        cancel,
    )?;
    Ok(vec![RobotPlan {
        name: fleet.robot_name(0),
        plan,
        around_others: false,
        leave: Vec::new(),
        arrive: Vec::new(),
        timed: None,
    }])
}

/// Each robot's scenario as its run reads it (its `forward` problem, between its
/// staging poses): in a fleet of several, the other robots
/// are movers after the scenario's own (every robot's entry in every list, its own one
/// never present to itself), each shaped as that robot and sharing its intent; a mover
/// without a size of its own takes the first robot's, the same in every run.
fn seen_by_each(members: &[Scenario], forward: &[Scenario]) -> Vec<Scenario> {
    if members.len() == 1 {
        return forward.to_vec();
    }
    let first = &members[0].robot;
    let sized: Vec<MovingObstacle> = (members[0].moving_obstacles.iter())
        .map(|m| {
            let shape = m.footprint(first);
            MovingObstacle {
                length: Some(shape.length),
                width: Some(shape.width),
                rear_overhang: Some(shape.rear_overhang),
                ..m.clone()
            }
        })
        .collect();
    let robots: Vec<MovingObstacle> = members.iter().map(as_mover).collect();
    forward
        .iter()
        .map(|m| {
            let mut seen = m.clone();
            seen.moving_obstacles = sized.iter().chain(&robots).cloned().collect();
            seen
        })
        .collect()
}

/// A fleet robot as the others' runs know it: its rectangle at its start, its intent's
/// bound as the bound on how its velocity may depart from the sensed one.
fn as_mover(member: &Scenario) -> MovingObstacle {
    let r = &member.robot;
    MovingObstacle {
        x: member.start.x,
        y: member.start.y,
        theta: member.start.theta,
        speed: 0.0,
        t0: 0.0,
        length: Some(r.length),
        width: Some(r.width),
        rear_overhang: Some(r.rear_overhang),
        max_accel: Some(intent_bound(r)),
        trajectory: None,
        // not predicted exactly (it decides), so waited for rather than planned around
        // while it has not said it stands for good
        behaviour: Behaviour::Idm,
        idm: None,
        social_force: None,
    }
}

/// How fast a robot's velocity may depart from going straight on at its present one
/// (world units per second²): braking or accelerating at its limits, and turning on its
/// route at its top speed and tightest turn (`v² κ`). A prediction widened by `½ b τ²`
/// holds the robot's reference point whichever way it goes on its route.
pub fn intent_bound(r: &Robot) -> f64 {
    let turn = r.max_speed * r.max_speed * r.max_steer.tan() / r.wheelbase;
    r.max_accel.max(r.max_decel) + turn
}

/// The fleet's runs between two steps: each robot's course while its run lasts, the
/// movers' and the robots' truth.
struct Lockstep {
    courses: Vec<Option<Course>>,
    /// Each robot's last pose, where its run is over (it stands there).
    ended: Vec<Option<Pose2>>,
    traffic: Traffic,
    /// The index of the first robot's entry among the movers.
    robots_from: usize,
    together: bool,
    /// How many standoffs were broken by planning together.
    standoffs: usize,
    /// The clearance the last of those schedules keeps between the robots.
    kept: f64,
}

impl Lockstep {
    /// Every robot at its start (a robot without a path stands there for good).
    fn start(
        robots: &mut [Stepper],
        (members, staging): (&[Scenario], &[Staging]),
        together: bool,
    ) -> Result<Self> {
        let n = members[0].moving_obstacles.len();
        let traffic = if together {
            Traffic::with_robots(&members[0], members.len())
        } else {
            Traffic::new(&members[0])
        };
        let mut run = Lockstep {
            courses: Vec::with_capacity(robots.len()),
            ended: Vec::with_capacity(robots.len()),
            traffic,
            robots_from: n,
            together,
            standoffs: 0,
            kept: 0.0,
        };
        for ((robot, member), (out, into)) in robots.iter_mut().zip(members).zip(staging) {
            let plan = robot.result.global_plan.clone();
            match robot.route_of(&plan)? {
                Some(route) => {
                    let legs = robot.legs_of(route, out, into)?;
                    let mut course = robot.course_of(legs)?;
                    if course.has_legs() {
                        robot.begin_leg(&course);
                    }
                    if together {
                        // parked side by side, a fleet starts at rest (a robot alone
                        // starts at cruise speed, as the paper's does)
                        course.v = 0.0;
                    }
                    run.courses.push(Some(course));
                    run.ended.push(None);
                }
                None => {
                    robot.result.outcome = Outcome::NoPath;
                    let s = &member.start;
                    run.courses.push(None);
                    run.ended.push(Some(Pose2::new(s.x, s.y, s.theta)));
                }
            }
        }
        for (i, robot) in robots.iter().enumerate() {
            run.publish(i, robot, 0.0, 0.0);
        }
        run.say_parked(robots);
        Ok(run)
    }

    /// The steps until every run is over, or a deadlock (returned).
    fn drive(
        &mut self,
        robots: &mut [Stepper],
        fleet: &Fleet,
        cancel: &Cancel,
    ) -> Result<Option<Deadlock>> {
        let mut t = 0.0;
        loop {
            cancel.check()?;
            // 1. observe: where a run ends, its robot stands from now on
            let mut truths = vec![None; robots.len()];
            let mut ended = Vec::new();
            for (i, robot) in robots.iter_mut().enumerate() {
                let Some(course) = self.courses[i].as_mut() else {
                    continue;
                };
                match robot.observe(course, &self.traffic) {
                    Some(truth) => truths[i] = Some(truth),
                    None => ended.push((i, course.pose())),
                }
            }
            if !ended.is_empty() {
                for (i, pose) in ended {
                    self.end(i, pose);
                }
                self.say_parked(robots);
            }
            let running: Vec<usize> = (0..robots.len())
                .filter(|&i| self.courses[i].is_some())
                .collect();
            if running.is_empty() {
                return Ok(None);
            }
            if let Some(mut deadlock) = self.deadlock(robots, &running, t) {
                // broken, the step goes on from the same truth on the new courses (each
                // begins where its robot stands, as observed)
                if let Err(why) = self.break_standoff(robots, &running, (fleet, t), cancel)? {
                    deadlock.why = why;
                    return Ok(Some(deadlock));
                }
            }
            // 2. the reactive movers choose, seeing every robot
            let users: Vec<RoadUser> = (0..robots.len())
                .map(|i| self.road_user(i, &robots[i]))
                .collect();
            robots[0].react(&mut self.traffic, t, &users);
            // the arrival rule: short of a goal another robot's route still crosses
            self.set_stop_lines(robots, &running);
            // 3. every running robot's stages
            let mut accelerations = vec![0.0; robots.len()];
            for &i in &running {
                let (Some(course), Some(truth)) = (self.courses[i].as_mut(), truths[i].as_ref())
                else {
                    continue;
                };
                accelerations[i] = robots[i].step(course, truth)?;
            }
            // 4. their intents, published before anyone moves
            for &i in &running {
                self.publish(i, &robots[i], t, accelerations[i]);
            }
            // 5. every step integrated against the others' published motions
            let mut touched = Vec::new();
            for &i in &running {
                let Some(course) = self.courses[i].as_mut() else {
                    continue;
                };
                if !robots[i].integrate(course, accelerations[i], &self.traffic) {
                    touched.push(i);
                }
            }
            t += robots[0].dt();
            if !touched.is_empty() {
                for i in touched {
                    if let Some(pose) = self.courses[i].as_ref().map(Course::pose) {
                        self.end(i, pose);
                    }
                }
                self.say_parked(robots);
            }
            // 6. the movers on to the next step
            let specs = &robots[0].scenario().moving_obstacles;
            self.traffic.advance(t, specs);
        }
    }

    /// Every running robot's stop line for the step (docs/fleet.md): the nearest of
    /// - the arrival rule's: where its goal rectangle comes within its clearance of another
    ///   running robot's remaining route (that route's part within a few lengths of the
    ///   goal), the last arc before the goal, not behind the robot, that leaves it clear;
    /// - the rule of the way: where its route ahead comes within its clearance of the way
    ///   a running robot earlier in the fleet's order may drive next (its braking
    ///   distance and [`WAY_AHEAD`] lengths, its legs after this one included), the last
    ///   arc before it does (where it is not in that one's way already).
    fn set_stop_lines(&self, robots: &mut [Stepper], running: &[usize]) {
        if !self.together {
            return;
        }
        let lines: Vec<Option<StopLine>> = (running.iter())
            .map(|&i| {
                if self.courses[i].as_ref().is_some_and(Course::on_schedule) {
                    return self.order_line(robots, running, i);
                }
                let goal = self.stop_line(robots, running, i);
                let way = self.way_line(robots, running, i);
                way.map_or(goal, |w| nearest(goal, w))
            })
            .collect();
        for (&i, line) in running.iter().zip(lines) {
            robots[i].hold_short(line);
        }
    }

    /// Robot `j`'s poses along the rest of its way (its route, then its legs after it),
    /// `reach` ahead at most, every quarter of its length (or its route's spacing, if
    /// coarser).
    fn route_ahead(&self, robots: &[Stepper], j: usize, reach: f64) -> Vec<Pose2> {
        let Some(theirs) = self.courses[j].as_ref() else {
            return Vec::new();
        };
        let (other, _, spacing) = robots[j].arrival_geometry();
        theirs.poses_ahead(spacing.max(0.25 * other.length), reach)
    }

    /// Robot `i`'s stop line on a schedule: short of where another robot on the same
    /// schedule is yet to pass first (`order.rs`), within the distance it may drive in a
    /// step and brake in after it, and a length; judged to a quarter of the clearance the
    /// schedule keeps, over how fast the rectangles' points sweep.
    fn order_line(&self, robots: &[Stepper], running: &[usize], i: usize) -> Option<StopLine> {
        let mine = self.courses[i].as_ref()?;
        let on_schedule = |j: usize| {
            let course = self.courses[j].as_ref().filter(|c| c.on_schedule())?;
            Some(OnSchedule::new(
                robots[j].body().0,
                course.legs_on_schedule(),
            ))
        };
        let me = on_schedule(i)?;
        let others: Vec<(usize, OnSchedule)> = (running.iter())
            .filter(|&&j| j != i)
            .filter_map(|&j| Some((j, on_schedule(j)?)))
            .collect();
        let (footprint, limits) = robots[i].body();
        let dt = robots[i].dt();
        let fast = mine.v + limits.max_accel * dt;
        let ahead = fast * dt + fast * fast / (2.0 * limits.max_decel) + footprint.length;
        let fastest = (std::iter::once(&me).chain(others.iter().map(|(_, o)| o)))
            .flat_map(|o| o.sweeps.iter().copied())
            .fold(1.0, f64::max);
        let resolution = (0.25 * self.kept / fastest).max(1e-6 * footprint.length);
        let mut line: Option<StopLine> = None;
        for (j, other) in &others {
            if let Some(at) = order_line(&me, std::slice::from_ref(other), ahead, resolution) {
                line = self.nearer(line, at, *j, HoldFor::Order);
            }
        }
        line
    }

    /// The nearer of `line` and a stop line at arc `at` for robot `j`, held for `why`.
    fn nearer(&self, line: Option<StopLine>, at: f64, j: usize, why: HoldFor) -> Option<StopLine> {
        let robot = self.robots_from + j;
        nearest(line, StopLine { at, robot, why })
    }

    /// Robot `i`'s stop line by the rule of the way (see [`Lockstep::set_stop_lines`]).
    fn way_line(&self, robots: &[Stepper], running: &[usize], i: usize) -> Option<StopLine> {
        let mine = self.courses[i].as_ref()?;
        let (footprint, keep, _) = robots[i].arrival_geometry();
        let max_decel = robots[i].body().1.max_decel;
        let route = mine.route();
        let ahead = mine.v * mine.v / (2.0 * max_decel) + WAY_AHEAD * footprint.length;
        let step = 0.25 * footprint.length;
        let mut line: Option<StopLine> = None;
        for &j in running.iter().filter(|&&j| j < i) {
            let (other, _, _) = robots[j].arrival_geometry();
            // the part of its way it may drive next: its braking distance and a few lengths
            let speed = self.courses[j].as_ref().map_or(0.0, |c| c.v);
            let reach =
                speed * speed / (2.0 * robots[j].body().1.max_decel) + WAY_AHEAD * other.length;
            let samples: Vec<Isometry2<f64>> = (self.route_ahead(robots, j, reach).iter())
                .map(|p| other.isometry(p))
                .collect();
            let clear = clear_of(route, (&footprint, keep), (&samples, &other));
            if !clear(mine.s) {
                continue; // in its way already: drive on out of it
            }
            let end = route.length().min(mine.s + ahead);
            let first = (1..)
                .map(|k| mine.s + k as f64 * step)
                .take_while(|&s| s <= end)
                .find(|&s| !clear(s));
            if let Some(conflict) = first {
                let at = (conflict - step).max(mine.s);
                line = self.nearer(line, at, j, HoldFor::Way);
            }
        }
        line
    }

    /// Robot `i`'s stop line by the arrival rule (see [`Lockstep::set_stop_lines`]).
    fn stop_line(&self, robots: &[Stepper], running: &[usize], i: usize) -> Option<StopLine> {
        // only the last leg ends at the goal
        let mine = self.courses[i].as_ref().filter(|c| c.on_last_leg())?;
        let (footprint, keep, _) = robots[i].arrival_geometry();
        let route = mine.route();
        let max_decel = robots[i].body().1.max_decel;
        // the other's route counts within a few lengths of the goal, and the braking
        let reach = mine.v * mine.v / (2.0 * max_decel) + 4.0 * footprint.length;
        let goal = route.pose_at(route.length());
        let mut line: Option<StopLine> = None;
        for &j in running.iter().filter(|&&j| j != i) {
            let (other, _, _) = robots[j].arrival_geometry();
            let near = footprint.reach() + other.reach() + keep + reach;
            let samples: Vec<_> = (self.route_ahead(robots, j, f64::INFINITY).iter())
                .filter(|p| (p.position() - goal.position()).norm() <= near)
                .map(|p| other.isometry(p))
                .collect();
            if samples.is_empty() {
                continue;
            }
            let clear = clear_of(route, (&footprint, keep), (&samples, &other));
            let held = hold_short_at(route, mine.s, 0.25 * footprint.length, &clear);
            if let Some(at) = held {
                line = self.nearer(line, at, j, HoldFor::Goal);
            }
        }
        line
    }

    /// Robot `i`'s intent from `t`: its route and the step's motion at acceleration
    /// `a`; where its run is over, where it stands.
    fn publish(&mut self, i: usize, robot: &Stepper, t: f64, a: f64) {
        if !self.together {
            return;
        }
        let entry = self.robots_from + i;
        match self.courses[i].as_mut() {
            Some(course) => {
                let route = course.shared_route();
                let profile = robot.profile(course, a);
                let (footprint, limits) = robot.body();
                // on a schedule: where it waits to depart, or the end of its leg
                let scheduled = course.on_schedule().then(|| {
                    if course.waits_to_depart(t) {
                        course.s
                    } else {
                        course.route().length()
                    }
                });
                // and its stop line, where nearer (a schedule's order holds it short too)
                let line = robot.stop_line().map(|l| l.at);
                let stop_at = match (scheduled, line) {
                    (Some(end), Some(line)) => Some(end.min(line)),
                    (end, line) => end.or(line),
                };
                let motion = (profile, stop_at, robot.schedule_shared(course));
                self.traffic
                    .publish(entry, (&route, t), motion, (footprint.reach(), limits));
            }
            None => {
                if let Some(pose) = self.ended[i] {
                    self.traffic.park(entry, pose);
                }
            }
        }
    }

    /// Robot `i`'s run is over at `pose`: it stands there from now on.
    fn end(&mut self, i: usize, pose: Pose2) {
        self.courses[i] = None;
        self.ended[i] = Some(pose);
        if self.together {
            self.traffic.park(self.robots_from + i, pose);
        }
    }

    /// Every running robot told which robots stand for good.
    fn say_parked(&self, robots: &mut [Stepper]) {
        if !self.together {
            return;
        }
        for j in 0..robots.len() {
            if self.courses[j].is_none() {
                for robot in robots.iter_mut() {
                    robot.parked(self.robots_from + j);
                }
            }
        }
    }

    /// Robot `i` as the reactive movers see it.
    fn road_user(&self, i: usize, robot: &Stepper) -> RoadUser {
        match (&self.courses[i], self.ended[i]) {
            (Some(course), _) => robot.road_user(course),
            (None, pose) => {
                let pose = pose.unwrap_or_else(|| Pose2::new(0.0, 0.0, 0.0));
                let (footprint, limits) = robot.body();
                RoadUser {
                    pose,
                    footprint,
                    velocity: pose.heading() * 0.0,
                    role: Role::Robot,
                    max_decel: limits.max_decel,
                }
            }
        }
    }

    /// The standoff at `t`, if every running robot not at its goal has stood for
    /// [`DEADLOCK_AFTER`] seconds, none of them waiting to depart on a schedule (a fleet of
    /// one is never in one: it times out): the deadlock, unless it is broken.
    fn deadlock(&self, robots: &[Stepper], running: &[usize], t: f64) -> Option<Deadlock> {
        if !self.together {
            return None;
        }
        let stuck = running.iter().all(|&i| {
            let waits = (self.courses[i].as_ref()).is_some_and(|c| c.waits_to_depart(t));
            !waits
                && robots[i]
                    .standing_since()
                    .is_some_and(|since| t - since >= DEADLOCK_AFTER)
        });
        stuck.then(|| Deadlock {
            t,
            robots: running.to_vec(),
            why: String::new(),
        })
    }

    /// Breaks the standoff of the `running` robots at `t` (see the module's note): the
    /// fleet of them planned together from where they stand (`standoff.rs`), each given
    /// its part of the schedule; or why that found none.
    fn break_standoff(
        &mut self,
        robots: &mut [Stepper],
        running: &[usize],
        (fleet, t): (&Fleet, f64),
        cancel: &Cancel,
    ) -> Result<std::result::Result<(), String>> {
        if self.standoffs >= MAX_STANDOFFS {
            return Ok(Err(format!(
                "{MAX_STANDOFFS} standoffs were broken by planning together already"
            )));
        }
        let stuck: Vec<(usize, Pose2)> = (running.iter())
            .filter_map(|&i| {
                let course = self.courses[i].as_ref()?;
                Some((i, course.body_pose(&robots[i].body().0)))
            })
            .collect();
        let standing: Vec<(Footprint, Pose2)> = (0..robots.len())
            .filter(|&j| self.courses[j].is_none())
            .filter_map(|j| Some((robots[j].body().0, self.ended[j]?)))
            .collect();
        let (plan, kept) = match plan_from_here(fleet, (&stuck, &standing), t, cancel)? {
            Ok(plan) => plan,
            Err(why) => return Ok(Err(why)),
        };
        (self.standoffs, self.kept) = (self.standoffs + 1, kept);
        for ((i, _), part) in stuck.iter().zip(&plan.robots) {
            let robot = &mut robots[*i];
            let (Some(route), Some(timed)) = (robot.route_of(&part.plan)?, part.timed.as_ref())
            else {
                return Err(Error::argument(
                    "plan",
                    "a solved fleet plan gives every robot a path in time",
                ));
            };
            let legs = robot.legs_of(route, &part.leave, &part.arrive)?;
            // each leg's timetable, from now, over the leg's length as the run drives it
            let due = (legs.iter().zip(&timed.legs)).map(|(leg, theirs)| {
                let (profile, scale) =
                    (theirs.profile, leg.route.length() / profile_length(theirs));
                let window = (t + profile.depart, t + profile.arrival());
                let due = move |now: f64| {
                    let (s, v) = profile.at(now - t);
                    (s * scale, v * scale)
                };
                Timetable::new(due, window)
            });
            let due: Vec<Timetable> = due.collect();
            let times = (t + timed.depart(), t + timed.arrival());
            let legs = legs.into_iter().zip(due).collect();
            let course = robot.course_on_schedule(legs, t, times, self.standoffs)?;
            self.courses[*i] = Some(course);
        }
        Ok(Ok(()))
    }
}

/// The length a leg in time drives (never 0, for the scale of a timetable).
fn profile_length(leg: &super::timed::Leg) -> f64 {
    leg.profile.length.max(1e-12)
}

/// Whether a robot of `footprint` at arc `s` of `route` keeps `keep` from every rectangle
/// of another robot's (`other`) at `samples`.
fn clear_of<'a>(
    route: &'a Route,
    (footprint, keep): (&'a Footprint, f64),
    (samples, other): (&'a [Isometry2<f64>], &'a Footprint),
) -> impl Fn(f64) -> bool + 'a {
    let (cuboid, other_cuboid) = (footprint.cuboid(), other.cuboid());
    move |s: f64| {
        let iso = footprint.isometry(&route.pose_at(s));
        (samples.iter()).all(|o| rect_distance(&iso, &cuboid, o, &other_cuboid) >= keep)
    }
}

/// The nearer of a stop line and another (the first one where they tie).
fn nearest(line: Option<StopLine>, other: StopLine) -> Option<StopLine> {
    match line {
        Some(l) if l.at <= other.at => Some(l),
        _ => Some(other),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn crossing() -> Fleet {
        Fleet::from_json(
            r#"{"world": {"xmin": 0, "ymin": 0, "xmax": 20, "ymax": 20},
                "robot": {"length": 1.0, "width": 0.5, "wheelbase": 0.7,
                          "rear_overhang": 0.15, "max_steer": 0.6},
                "robots": [
                  {"start": {"x": 2, "y": 10, "theta": 0}, "goal": {"x": 18, "y": 10, "theta": 0}},
                  {"start": {"x": 10, "y": 2, "theta": 1.5707963267948966},
                   "goal": {"x": 10, "y": 18, "theta": 1.5707963267948966}}],
                "planner": {"generations": 30}}"#,
        )
        .expect("a valid fleet")
    }

    #[test]
    fn two_robots_at_a_crossing_at_once_arrive_the_first_in_order_first() {
        let run = simulate_alone(&crossing()).expect("the run");
        assert!(run.all_at_goal(), "{}", run.outcome_line());
        assert_eq!(run.first_contact(), None);
        assert!(run.deadlock.is_none());
        let (a, b) = (run.robots[0].time_to_goal, run.robots[1].time_to_goal);
        assert!(a.unwrap() < b.unwrap(), "{a:?} {b:?}");
        // each sees the other as the mover after the scenario's (none here)
        assert_eq!(run.movers, 0);
        assert!(run.robots[0].obstacles[0].t.is_empty());
        assert!(!run.robots[0].obstacles[1].t.is_empty());
        // the other's true pose is its own run's, step for step (but the last, where
        // the first arrives within a step)
        let (seen, own) = (&run.robots[0].obstacles[1], &run.robots[1].trajectory);
        for k in 0..seen.t.len().min(own.t.len()) - 1 {
            assert_eq!(seen.t[k], own.t[k]);
            assert!((seen.x[k] - own.x[k]).abs() < 1e-12 && (seen.y[k] - own.y[k]).abs() < 1e-12);
        }
    }

    #[test]
    fn plans_of_another_count_are_refused_naming_the_field() {
        let fleet = crossing();
        let err = simulate_alone_cancellable(&fleet, Some(Vec::new()), &Cancel::new())
            .expect_err("no plans for two robots");
        assert!(err.to_string().contains("plans"), "{err}");
    }

    #[test]
    fn the_intent_bound_adds_the_turn_at_top_speed_to_the_hardest_speed_change() {
        let fleet = crossing();
        let r = fleet.member(0).expect("robot 0").robot;
        let turn = r.max_speed * r.max_speed * r.max_steer.tan() / r.wheelbase;
        assert!((intent_bound(&r) - (r.max_decel.max(r.max_accel) + turn)).abs() < 1e-12);
    }
}
