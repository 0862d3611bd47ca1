//! A standoff broken by planning together from where the robots stand (docs/fleet.md):
//! where every robot of a fleet deciding alone that is not at its goal has stood for
//! [`super::alone::DEADLOCK_AFTER`], the fleet of those robots is planned together
//! ([`super::together`]) from their poses to their goals, every robot whose run is over
//! standing where it ended as an obstacle, the movers as they go on from now. Each robot
//! then drives its part of the schedule (`sim/schedule.rs`); only where planning together
//! from there finds no schedule is the deadlock named, with the reason.
//!
//! Robots in a standoff often stand closer than `d_safe` to one another or to an obstacle
//! (the guards keep contact off, not `d_safe`): the fleet from there is planned keeping
//! the clearance they have, [`KEPT`] of the smallest gap at their poses, where that is
//! less than `d_safe`. Robots nose to nose cannot pass one another from where they stand:
//! where no schedule is found from there, the fleet is planned again with every robot
//! backing off straight first as far as it stays clear (up to two turning radii), room
//! for the others to pass.

use super::together::{plan_together_staged, FleetPlan};
use crate::cancel::Cancel;
use crate::geometry::{rect_distance, Bounds, Clearance, Footprint, Pose2};
use crate::scenario::{
    Behaviour, Fleet, FleetRobot, MovingObstacle, Pose, StaticObstacle, TrajectoryPoint,
};
use crate::Result;

/// The share of the smallest gap at the robots' poses that planning from a standoff
/// keeps, where that is less than `d_safe`.
pub const KEPT: f64 = 0.5;

/// The fleet of the robots `stuck` (each robot's index in `fleet` and its pose now), from
/// their poses to their goals, at time `t` of the run: the robots of `standing` (their
/// rectangles and poses) as static obstacles, the movers shifted to begin at `t`; or why
/// planning together cannot start from there (a mover that reacts: its motion is not known
/// beforehand).
pub(super) fn fleet_from_here(
    fleet: &Fleet,
    stuck: &[(usize, Pose2)],
    standing: &[(Footprint, Pose2)],
    t: f64,
) -> Result<std::result::Result<Fleet, String>> {
    if let Some(i) = (fleet.moving_obstacles.iter()).position(|m| m.behaviour != Behaviour::Replay)
    {
        return Ok(Err(format!(
            "mover {i} reacts to the robots: planned together, its motion is not known beforehand"
        )));
    }
    let robots = (stuck.iter())
        .map(|&(i, pose)| {
            let member = fleet.member(i)?;
            Ok(FleetRobot {
                name: Some(fleet.robot_name(i)),
                robot: Some(member.robot),
                start: Pose {
                    x: pose.x,
                    y: pose.y,
                    theta: pose.theta,
                },
                goal: member.goal,
            })
        })
        .collect::<Result<_>>()?;
    let mut static_obstacles = fleet.static_obstacles.clone();
    static_obstacles.extend(standing.iter().map(|(footprint, pose)| StaticObstacle {
        polygon: footprint.corners(pose).map(|c| [c.x, c.y]).to_vec(),
    }));
    let moving_obstacles = (fleet.moving_obstacles.iter())
        .filter_map(|m| from_time(m, t))
        .collect();
    Ok(Ok(Fleet {
        name: fleet.name.clone(),
        description: fleet.description.clone(),
        world: fleet.world.clone(),
        robot: None,
        robots,
        static_obstacles,
        moving_obstacles,
        planner: fleet.planner.clone(),
        decision: fleet.decision.clone(),
        sim: fleet.sim.clone(),
    }))
}

/// The robots of a standoff (each robot's index and its pose now), and those standing
/// for good (their rectangles and poses).
pub(super) type Standoff<'a> = (&'a [(usize, Pose2)], &'a [(Footprint, Pose2)]);

/// The fleet `stuck` planned together from where it stands (see [`fleet_from_here`]):
/// the plan where it is solved, with the clearance it keeps between the robots (`d_safe`,
/// or less where they stand closer), else why not.
pub(super) fn plan_from_here(
    fleet: &Fleet,
    (stuck, standing): Standoff,
    t: f64,
    cancel: &Cancel,
) -> Result<std::result::Result<(FleetPlan, f64), String>> {
    let mut here = match fleet_from_here(fleet, stuck, standing, t)? {
        Ok(here) => here,
        Err(why) => return Ok(Err(why)),
    };
    let (gap, between) = least_gap(&here)?;
    if gap <= 0.0 {
        return Ok(Err(format!(
            "no room to plan from where the robots stand: {between} touch"
        )));
    }
    here.planner.d_safe = here.planner.d_safe.min(KEPT * gap);
    if let Err(e) = here.validate() {
        return Ok(Err(format!("planned together refuses the poses: {e}")));
    }
    // from where they stand; then each backing off first, where that finds none
    let kept = here.planner.d_safe;
    let plan = plan_together_staged(&here, cancel, false)?;
    let Some(why) = plan.reason.clone() else {
        return Ok(Ok((plan, kept)));
    };
    let backed = plan_together_staged(&here, cancel, true)?;
    Ok(match backed.reason {
        None => Ok((backed, kept)),
        Some(backing) => Err(format!(
            "planned together from here: {why}; each backing off first: {backing}"
        )),
    })
}

/// The smallest gap of `fleet`'s robots at their starts and goals: to the obstacles and
/// the border, and to one another's (starts to starts, goals to goals); and between what.
fn least_gap(fleet: &Fleet) -> Result<(f64, String)> {
    let members = fleet.members()?;
    let pose = |p: &Pose| Pose2::new(p.x, p.y, p.theta);
    let w = &fleet.world;
    let bounds = Bounds::new(w.xmin, w.ymin, w.xmax, w.ymax);
    let obstacles = members[0].static_obstacle_set()?;
    let mut least = (f64::INFINITY, String::new());
    let mut keep = |gap: f64, between: &dyn Fn() -> String| {
        if gap < least.0 {
            least = (gap, between());
        }
    };
    for (i, m) in members.iter().enumerate() {
        let footprint = m.robot.footprint();
        let clearance = Clearance {
            obstacles: &obstacles,
            field: None,
            bounds: &bounds,
            footprint: &footprint,
        };
        for (which, p) in [("start", &m.start), ("goal", &m.goal)] {
            keep(clearance.at(&pose(p), f64::INFINITY), &|| {
                format!(
                    "{}'s {which} and an obstacle, the border or a robot standing for good",
                    fleet.robot_name(i)
                )
            });
        }
    }
    for (j, b) in members.iter().enumerate() {
        for (i, a) in members[..j].iter().enumerate() {
            let (fa, fb) = (a.robot.footprint(), b.robot.footprint());
            for (which, pa, pb) in [("start", &a.start, &b.start), ("goal", &a.goal, &b.goal)] {
                let (ia, ib) = (fa.isometry(&pose(pa)), fb.isometry(&pose(pb)));
                keep(rect_distance(&ia, &fa.cuboid(), &ib, &fb.cuboid()), &|| {
                    let (ni, nj) = (fleet.robot_name(i), fleet.robot_name(j));
                    format!("{ni}'s {which} and {nj}'s")
                });
            }
        }
    }
    Ok(least)
}

/// Mover `m` as it goes on from time `t`, with `t` as time 0; `None` where it is gone by
/// then (a recording over).
fn from_time(m: &MovingObstacle, t: f64) -> Option<MovingObstacle> {
    let mut shifted = m.clone();
    match &m.trajectory {
        None if m.t0 >= t => shifted.t0 = m.t0 - t,
        None => {
            let d = m.speed * (t - m.t0);
            (shifted.x, shifted.y) = (m.x + d * m.theta.cos(), m.y + d * m.theta.sin());
            shifted.t0 = 0.0;
        }
        Some(points) => {
            let last = points.last()?;
            if last.t <= t {
                return None;
            }
            let after = points.iter().position(|p| p.t > t)?;
            let mut kept: Vec<TrajectoryPoint> = Vec::with_capacity(points.len() - after + 1);
            if after > 0 {
                // where it is at t, on the leg under way
                let (a, b) = (&points[after - 1], &points[after]);
                let u = (t - a.t) / (b.t - a.t);
                let turn = (b.theta - a.theta + std::f64::consts::PI)
                    .rem_euclid(2.0 * std::f64::consts::PI)
                    - std::f64::consts::PI;
                kept.push(TrajectoryPoint {
                    t,
                    x: a.x + u * (b.x - a.x),
                    y: a.y + u * (b.y - a.y),
                    theta: a.theta + u * turn,
                    speed: a.speed,
                });
            }
            kept.extend(points[after..].iter().cloned());
            if kept.len() < 2 {
                return None;
            }
            for p in &mut kept {
                p.t -= t;
            }
            let first = &kept[0];
            (shifted.x, shifted.y, shifted.theta, shifted.t0) =
                (first.x, first.y, first.theta, first.t);
            shifted.trajectory = Some(kept);
        }
    }
    Some(shifted)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn mover(json: &str) -> MovingObstacle {
        serde_json::from_str(json).expect("a mover")
    }

    #[test]
    fn a_mover_from_a_later_time_is_where_it_was_then() {
        // constant velocity: moved on, appearing at once; or appearing later, sooner
        let m = mover(r#"{"x": 1, "y": 2, "theta": 0, "speed": 2, "t0": 1}"#);
        let on = from_time(&m, 4.0).expect("it goes on");
        assert_eq!((on.x, on.y, on.t0), (7.0, 2.0, 0.0));
        let later = from_time(&m, 0.25).expect("it appears");
        assert_eq!((later.x, later.t0), (1.0, 0.75));
        // recorded: cut at t, the first point where it is then
        let r = mover(
            r#"{"trajectory": [{"t": 0, "x": 0, "y": 0, "theta": 0},
                               {"t": 2, "x": 4, "y": 0, "theta": 0},
                               {"t": 3, "x": 4, "y": 2, "theta": 1.5}]}"#,
        );
        let cut = from_time(&r, 1.0).expect("still recorded");
        let points = cut.trajectory.expect("a recording");
        assert_eq!(points.len(), 3);
        assert_eq!((points[0].t, points[0].x), (0.0, 2.0));
        assert_eq!((points[1].t, points[2].t), (1.0, 2.0));
        assert!(from_time(&r, 3.0).is_none());
    }
}
