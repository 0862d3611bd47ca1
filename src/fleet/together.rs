//! Planned together (docs/fleet.md): prioritised planning with path-velocity
//! decomposition (K. Kant and S. W. Zucker, "Toward efficient trajectory planning: the
//! path-velocity decomposition", IJRR 5(3), 1986, doi:10.1177/027836498600500304;
//! M. Čáp, P. Novák, A. Kleiner and M. Selecký, "Prioritized planning algorithms for
//! trajectory coordination of multiple mobile robots", IEEE T-ASE 12(3), 2015,
//! doi:10.1109/TASE.2015.2445780).
//!
//! 1. Each robot's path by the method (the Bump-Surface and the GA, as the scenario's
//!    planner mode says), around the other robots' start and goal rectangles, so that
//!    no path runs over a robot that waits at its start or stands at its goal (Čáp et
//!    al.'s well-formed infrastructure); where no such path is found, around the static
//!    obstacles alone. A start that faces the border too close to turn is left, and a
//!    goal backed against it reached, by a straight reversing leg ([`super::reversing`]),
//!    and one boxed in at both ends, that no straight leg frees, by a turn in several
//!    moves ([`super::manoeuvre`]); the path runs between the staging poses. Where no
//!    forward path joins them, the robot backs off its start and arrives in front of its
//!    goal as far as the straight stays clear, up to [`FAR_BACK`] turning radii, and its
//!    path is planned again between those poses (room to start from and to arrive in
//!    turns a manoeuvre at full lock between close obstacles into one the method finds);
//!    where not even that finds one, the start and goal are turned to face each other
//!    (in several moves where need be) and the path planned between those.
//! 2. Robot by robot in priority order, the time-optimal speed profile along its path
//!    that keeps `d_safe` from every earlier robot at every moment (certified between
//!    samples, [`super::separation`]), from every later robot waiting at its start and
//!    from every mover while it is present (movers are replayed: their motion is known
//!    beforehand; a reacting one is refused, its motion depending on the robots'):
//!    the earliest departure, in steps of [`DEPART_STEP`], after which the profile from
//!    rest to rest is clear. Once every earlier robot stands at its goal nothing changes
//!    any more, so a robot still in conflict then cannot be scheduled at all.
//! 3. A robot that cannot be scheduled because its path passes a later robot waiting at
//!    its start lets that robot go just before it; any other that cannot be scheduled
//!    goes first (the revised prioritised planning of Čáp et al.); and the scheduling
//!    starts again, at most `2n + 1` times and never twice in one order. Then the fleet
//!    is reported unsolved, with the robot and why.

use std::time::Instant;

use super::reversing::{staged, staged_facing, staged_far, Staged, StagingMove};
use super::separation::{first_conflict, KnownMover, Occupant};
use super::timed::{Drive, TimedPath};
use crate::cancel::Cancel;
use crate::geometry::Pose2;
use crate::path::Route;
use crate::planner::{plan_with_observer, PlanResult, PlanStatus};
use crate::scenario::{Behaviour, Fleet, Scenario, StaticObstacle};
use crate::{Error, Result};

/// The step of the departures tried (s).
pub const DEPART_STEP: f64 = 0.25;

/// How far back a robot with no forward path between its poses backs off its start
/// and arrives in front of its goal, in turning radii (as far as the straight stays
/// clear).
pub const FAR_BACK: f64 = 2.0;

/// One robot's part of a fleet's plan.
#[derive(Debug, Clone)]
pub struct RobotPlan {
    /// Its name.
    pub name: String,
    /// Its path's planning, as a single robot's.
    pub plan: PlanResult,
    /// Whether its path keeps clear of the other robots' starts and goals (else it was
    /// planned around the static obstacles alone).
    pub around_others: bool,
    /// The moves out of its start before its path (a straight reversing leg where it
    /// faces something too close to turn, a turn in several moves where that is not
    /// enough, planned together); empty where it leaves driving forward.
    pub leave: Vec<StagingMove>,
    /// The moves into its goal after its path, likewise; empty where it arrives forward.
    pub arrive: Vec<StagingMove>,
    /// Its path in time, once scheduled.
    pub timed: Option<TimedPath>,
}

/// A fleet's plan, planned together.
#[derive(Debug, Clone)]
pub struct FleetPlan {
    /// Each robot's part, in the fleet's order.
    pub robots: Vec<RobotPlan>,
    /// The priority order that scheduled them (the last one tried where unsolved).
    pub order: Vec<usize>,
    /// Why it is not solved; `None` where every robot has a path in time.
    pub reason: Option<String>,
    /// Wall-clock time of the whole plan (s).
    pub elapsed_s: f64,
}

impl FleetPlan {
    /// Whether every robot has a path in time that keeps `d_safe` from every other.
    pub fn solved(&self) -> bool {
        self.reason.is_none()
    }

    /// When the last robot stands at its goal (s), where solved.
    pub fn makespan(&self) -> Option<f64> {
        let arrivals = self.arrivals()?;
        Some(arrivals.into_iter().fold(0.0, f64::max))
    }

    /// The sum of the robots' arrival times (s), where solved.
    pub fn flowtime(&self) -> Option<f64> {
        Some(self.arrivals()?.into_iter().sum())
    }

    fn arrivals(&self) -> Option<Vec<f64>> {
        (self.robots.iter())
            .map(|r| r.timed.as_ref().map(TimedPath::arrival))
            .collect()
    }
}

/// Plans `fleet` together (see the module's note). A fleet that cannot be solved gives
/// an unsolved plan with the reason; only a fleet that cannot be read as one (a bad
/// member) is an error.
pub fn plan_together(fleet: &Fleet) -> Result<FleetPlan> {
    plan_together_cancellable(fleet, &Cancel::new())
}

/// [`plan_together`] with a flag another thread may raise to stop it
/// ([`crate::Error::Interrupted`]).
pub fn plan_together_cancellable(fleet: &Fleet, cancel: &Cancel) -> Result<FleetPlan> {
    plan_together_staged(fleet, cancel, false)
}

/// [`plan_together_cancellable`], every robot backing off its start first as far as the
/// straight stays clear (up to [`FAR_BACK`] turning radii) where `back_off` and a path is
/// found from there: room for the others to pass where it stands (`standoff.rs`).
pub(super) fn plan_together_staged(
    fleet: &Fleet,
    cancel: &Cancel,
    back_off: bool,
) -> Result<FleetPlan> {
    let started = Instant::now();
    if let Some((i, m)) =
        (fleet.moving_obstacles.iter().enumerate()).find(|(_, m)| m.behaviour != Behaviour::Replay)
    {
        return Err(Error::scenario(
            format!("moving_obstacles[{i}].behaviour"),
            format!(
                "must be \"replay\" for a fleet planned together (its motion is scheduled \
                 round beforehand), got \"{}\"",
                m.behaviour.as_str()
            ),
        ));
    }
    let members = fleet.members()?;
    let mut robots = plan_robots(fleet, &members, cancel, back_off)?;
    let no_path: Vec<String> = (robots.iter())
        .filter(|r| !r.plan.feasible())
        .map(|r| {
            let why = r.plan.reason.clone().unwrap_or_default();
            format!("{}: no path ({why})", r.name)
        })
        .collect();
    let mut order: Vec<usize> = (0..members.len()).collect();
    if !no_path.is_empty() {
        return Ok(FleetPlan {
            robots,
            order,
            reason: Some(no_path.join("; ")),
            elapsed_s: started.elapsed().as_secs_f64(),
        });
    }
    let ways: Vec<Way> = (robots.iter())
        .zip(&members)
        .map(|(r, m)| way_of(r, m))
        .collect::<Result<_>>()?;
    let d_safe = fleet.planner.d_safe;
    let movers: Vec<Vec<Occupant>> = (members.iter())
        .map(|m| {
            (m.moving_obstacles.iter())
                .map(|o| Occupant::Mover(KnownMover::new(o, o.footprint(&m.robot), &m.world)))
                .collect()
        })
        .collect();
    let mut reason = None;
    let mut tried = vec![order.clone()];
    for _ in 0..2 * members.len() + 1 {
        cancel.check()?;
        match schedule_in_order(&order, &members, (&ways, &movers), d_safe) {
            Ok(timed) => {
                for (r, t) in robots.iter_mut().zip(timed) {
                    r.timed = Some(t);
                }
                reason = None;
                break;
            }
            Err(stuck) => {
                reason = Some(format!("{}: {}", fleet.robot_name(stuck.robot), stuck.why));
                match stuck.waiting_for {
                    // the robot it cannot pass while that one waits goes just before it
                    Some(first) => {
                        order.retain(|&k| k != first);
                        let at = (order.iter().position(|&k| k == stuck.robot))
                            .expect("the stuck robot is in the order");
                        order.insert(at, first);
                    }
                    // otherwise it goes first
                    None => {
                        order.retain(|&k| k != stuck.robot);
                        order.insert(0, stuck.robot);
                    }
                }
                if tried.contains(&order) {
                    break;
                }
                tried.push(order.clone());
            }
        }
    }
    Ok(FleetPlan {
        robots,
        order,
        reason,
        elapsed_s: started.elapsed().as_secs_f64(),
    })
}

/// Every robot's path by the method, with the straight reversing legs its start and goal
/// need (`reversing.rs`): planned around the other robots' start and goal rectangles
/// where that finds one, else around the world alone; where no forward path joins the
/// poses, staged further back (first, where `back_off`), then turned to face each other.
/// Two robots at a time, each GA on
/// one thread (a fleet of one plans as the robot alone). What both ways of coordinating
/// start from.
pub(super) fn plan_robots(
    fleet: &Fleet,
    members: &[Scenario],
    cancel: &Cancel,
    back_off: bool,
) -> Result<Vec<RobotPlan>> {
    let plan =
        |s: &Scenario| plan_with_observer(s, &mut |_| std::ops::ControlFlow::Continue(()), cancel);
    // several robots' paths are planned two at a time, each GA on one thread: a GA's
    // generation is short, and two threads score one only 1.2-1.5 times as fast (a path
    // does not depend on the thread count); a fleet of one plans as the robot alone
    let together = members.len() > 1;
    let pool = planning_pool(fleet)?;
    let one = |i: usize| -> Result<RobotPlan> {
        let mut member = members[i].clone();
        if together {
            member.planner.threads = 1;
        }
        let path_between = |(out, forward, into): Staged| -> Result<RobotPlan> {
            let around = around_others(&forward, members, i);
            let planned = plan(&around)?;
            let (plan, around_others) = if planned.feasible() {
                (planned, true)
            } else {
                (plan(&forward)?, false)
            };
            Ok(RobotPlan {
                name: fleet.robot_name(i),
                plan,
                around_others,
                leave: out,
                arrive: into,
                timed: None,
            })
        };
        let far = || staged_far(&member, FAR_BACK * member.robot.turning_radius());
        if back_off {
            let backed = path_between(far()?)?;
            if backed.plan.feasible() {
                return Ok(backed);
            }
        }
        let first = path_between(staged(&member)?)?;
        if first.plan.feasible() || first.plan.status == PlanStatus::Timeout {
            return Ok(first);
        }
        // no forward path between the poses: room to start from and to arrive in
        let far = far()?;
        if far.0 == first.leave && far.2 == first.arrive {
            return Ok(first);
        }
        let second = path_between(far)?;
        if second.plan.feasible() {
            return Ok(if second.plan.feasible() {
                second
            } else {
                first
            });
        }
        // nor from there: turned to face the other pose, in several moves where need be
        let facing = staged_facing(&member)?;
        if facing.0.is_empty() && facing.2.is_empty() {
            return Ok(first);
        }
        let third = path_between(facing)?;
        Ok(if third.plan.feasible() { third } else { first })
    };
    let planned: Vec<Result<RobotPlan>> = pool.install(|| {
        use rayon::prelude::*;
        (0..members.len()).into_par_iter().map(one).collect()
    });
    // the first robot's error, whichever finished first
    planned.into_iter().collect()
}

/// A robot's way: its legs `(route, reverse)` and the largest curvature of any.
type Way = (Vec<(Route, bool)>, f64);

/// The legs of a robot's plan: its moves out of its start, its path, its moves into its
/// goal; the largest curvature is its path's or a move's.
fn way_of(r: &RobotPlan, m: &Scenario) -> Result<Way> {
    let path = r.plan.path.as_ref().expect("a feasible plan has a path");
    let spacing = m.sim.route_spacing * m.robot.width.min(m.robot.length);
    let moves = |list: &[StagingMove]| -> Result<Vec<(Route, bool)>> {
        list.iter()
            .map(|leg| Ok((leg.route(spacing)?, leg.reverse)))
            .collect()
    };
    let mut legs = moves(&r.leave)?;
    legs.push((
        Route::from_control_points(&path.control_points, spacing)?,
        false,
    ));
    legs.extend(moves(&r.arrive)?);
    let curvature = (r.leave.iter().chain(&r.arrive))
        .map(|leg| leg.curvature.abs())
        .fold(path.evaluation.max_curvature, f64::max);
    Ok((legs, curvature))
}

/// The pool several robots' paths are planned in, two at a time at most
/// (`planner.threads`, capped as a GA's threads are).
pub(super) fn planning_pool(fleet: &Fleet) -> Result<rayon::ThreadPool> {
    crate::ga::pool(fleet.planner.threads, "planner.threads")
}

/// Robot `i`'s problem with the other robots' start and goal rectangles as obstacles,
/// but for those within `d_safe` of its own start or goal (it could not leave or arrive).
pub(super) fn around_others(member: &Scenario, members: &[Scenario], i: usize) -> Scenario {
    let own = member.robot.footprint();
    let pose = |p: &crate::scenario::Pose| Pose2::new(p.x, p.y, p.theta);
    let (start, goal) = (pose(&member.start), pose(&member.goal));
    let mut around = member.clone();
    for (j, other) in members.iter().enumerate() {
        if j == i {
            continue;
        }
        let theirs = other.robot.footprint();
        for p in [&other.start, &other.goal] {
            let at = pose(p);
            let near = [start, goal].iter().any(|mine| {
                crate::geometry::rect_distance(
                    &own.isometry(mine),
                    &own.cuboid(),
                    &theirs.isometry(&at),
                    &theirs.cuboid(),
                ) < member.planner.d_safe
            });
            if !near {
                let polygon = theirs.corners(&at).map(|c| [c.x, c.y]).to_vec();
                around.static_obstacles.push(StaticObstacle { polygon });
            }
        }
    }
    around
}

/// Each robot of `order` scheduled after the ones before it (see the module's note), or
/// the first that cannot be and why.
/// A robot that cannot be scheduled: why, and the robot waiting at its start that it
/// cannot pass, where that is the reason.
struct Stuck {
    robot: usize,
    why: String,
    waiting_for: Option<usize>,
}

fn schedule_in_order(
    order: &[usize],
    members: &[Scenario],
    (ways, movers): (&[Way], &[Vec<Occupant>]),
    d_safe: f64,
) -> std::result::Result<Vec<TimedPath>, Stuck> {
    let mut timed: Vec<Option<TimedPath>> = vec![None; members.len()];
    for (k, &i) in order.iter().enumerate() {
        let earlier: Vec<&TimedPath> = order[..k]
            .iter()
            .map(|&j| timed[j].as_ref().expect("scheduled before"))
            .collect();
        let waiting: Vec<Occupant> = (order[k + 1..].iter())
            .map(|&j| {
                let s = &members[j].start;
                Occupant::Standing(members[j].robot.footprint(), Pose2::new(s.x, s.y, s.theta))
            })
            .collect();
        let around = Around {
            earlier: &earlier,
            waiting: &waiting,
            movers: &movers[i],
        };
        let one = schedule(&members[i], &ways[i], around, d_safe).map_err(|(why, w)| Stuck {
            robot: i,
            why,
            waiting_for: w.map(|w| order[k + 1 + w]),
        })?;
        timed[i] = Some(one);
    }
    Ok(timed
        .into_iter()
        .map(|t| t.expect("every robot scheduled"))
        .collect())
}

/// Whom a robot being scheduled keeps clear of.
struct Around<'s, 'a> {
    /// The robots scheduled before it.
    earlier: &'s [&'a TimedPath],
    /// The robots after it, waiting at their starts.
    waiting: &'s [Occupant<'a>],
    /// The movers.
    movers: &'s [Occupant<'a>],
}

/// The earliest departure (in steps of [`DEPART_STEP`]) after which `member` drives its
/// path from rest to rest clear of every robot and mover `around` it; or why not, with the
/// waiting robot (its index in `around.waiting`) it cannot pass, where that is why (it
/// waits the whole time, so leaving later does not help).
fn schedule(
    member: &Scenario,
    (legs, max_curvature): &Way,
    around: Around,
    d_safe: f64,
) -> std::result::Result<TimedPath, (String, Option<usize>)> {
    let Around {
        earlier,
        waiting,
        movers,
    } = around;
    let r = &member.robot;
    // once every earlier robot stands at its goal and every mover that goes has gone,
    // nothing changes any more
    let gone = (movers.iter())
        .filter_map(|m| match m {
            Occupant::Mover(k) => Some(k.gone()).filter(|g| g.is_finite()),
            _ => None,
        })
        .fold(0.0, f64::max);
    let settled = earlier.iter().map(|e| e.arrival()).fold(gone, f64::max);
    let drive = Drive {
        top: r.speed,
        accel: r.max_accel,
        decel: r.max_decel,
    };
    let mut depart = 0.0;
    loop {
        let timed = TimedPath::new(legs, r.footprint(), depart, drive, *max_curvature);
        let end = timed.arrival().max(settled);
        let blocked = (waiting.iter().enumerate())
            .find_map(|(w, o)| first_conflict(&timed, o, (0.0, end), d_safe).map(|at| (w, at)));
        if let Some((w, at)) = blocked {
            return Err((
                format!("cannot be scheduled: it passes closer than d_safe = {d_safe} to a robot waiting at its start (t = {at:.2} s)"),
                Some(w),
            ));
        }
        let clash = (earlier.iter())
            .map(|e| Occupant::Timed(e))
            .chain(movers.iter().copied())
            .find_map(|o| first_conflict(&timed, &o, (0.0, end), d_safe));
        let Some(at) = clash else {
            return Ok(timed);
        };
        if at <= depart {
            // while it waits at its start: leaving later does not help
            return Err((
                format!("cannot be scheduled: another robot or a mover comes closer than d_safe = {d_safe} to its start at t = {at:.2} s, before it can leave"),
                None,
            ));
        }
        if depart > settled {
            return Err((
                format!("cannot be scheduled: closer than d_safe = {d_safe} to another robot or a mover at t = {at:.2} s whenever it leaves (the others stand at their goals and the movers have gone from t = {settled:.2} s)"),
                None,
            ));
        }
        depart += DEPART_STEP;
    }
}
