//! Out of a start it cannot turn away from, into a goal it cannot arrive at driving
//! forward (docs/fleet.md). The method's paths drive forward, and a car-like robot boxed
//! in at its start cannot leave driving forward: facing the world's border, a path of
//! curvature at most `1/R` that starts square to it advances at least `R` towards it
//! before its heading lies along it (`∫ cos θ ds ≥ ∫₀^{π/2} R cos θ dθ`), and the rectangle
//! then reaches half its width beyond, so with less than `R + w/2` ahead every forward
//! path leaves the world; obstacles close in a start the same way. A goal boxed in behind
//! cannot be reached driving forward, the path run backwards.
//!
//! So where neither a quarter turn left or right a little wider than full lock
//! ([`WIDE_TURN`]) nor a straight of three turning radii keeps [`TURN_MARGIN`] `d_safe`
//! from the start ([`can_turn`]), the robot reverses straight back, in steps of
//! [`BACK_STEP`] up to three turning radii, to the first pose from which one does (and
//! [`TURN_ROOM`] further, where the straight stays clear); and
//! where that holds for the goal run backwards (the rectangle turned end for end), it
//! arrives at the pose as far out in front of the goal and reverses straight into it, as
//! a driver parks. A leg is kept only where it keeps `d_safe` from every obstacle
//! (certified: along a straight every point of the rectangle moves as the reference
//! point does, so clearances sampled `h` apart that are at least `d_safe + h/2` keep
//! `d_safe` between). The forward path then runs between the two staging poses.

use std::f64::consts::{FRAC_PI_2, PI};

use crate::geometry::{Bounds, Clearance, Footprint, Pose2};
pub use crate::path::StagingMove;
use crate::scenario::{Pose, Scenario};
use crate::Result;

/// The step of the straight back off a start (or out of a goal), in world units.
pub const BACK_STEP: f64 = 0.25;
/// How much further it backs off than the first pose it can turn from, where the
/// straight stays clear: room for the GA, which rarely finds a path at the bound.
pub const TURN_ROOM: f64 = 1.0;
/// How much wider than full lock the quarter turn of [`can_turn`] is: a path at the
/// curvature bound exactly is one the GA rarely finds.
pub const WIDE_TURN: f64 = 1.15;
/// The clearance the turn of [`can_turn`] keeps, in multiples of `d_safe`.
pub const TURN_MARGIN: f64 = 2.0;

/// A robot's staging: the moves out of its start, its forward problem between the
/// staging poses, the moves into its goal (each list empty where none is needed).
pub type Staged = (Vec<StagingMove>, Scenario, Vec<StagingMove>);

/// How `member`'s robot leaves its start and reaches its goal: the straight reversing
/// legs its start and goal need (see the module's note), and its forward problem between
/// the staging poses. A leg that would not keep `d_safe` is left out (the forward path
/// then fails honestly where the pose is boxed in), but where no straight leg frees a
/// boxed-in pose, a turn in several moves does where one is found
/// ([`super::manoeuvre`]).
pub fn staged(member: &Scenario) -> Result<Staged> {
    staged_by(member, Staging::WhereBoxedIn { turns: true })
}

/// [`staged`] backing off both the start and the goal as far as the straight stays
/// clear, up to `reach`, whether or not the robot could turn there: the fallback where
/// no forward path joins the poses [`staged`] gives (a manoeuvre at full lock between
/// close obstacles, which room to start from and to arrive in turns into an easy one).
pub fn staged_far(member: &Scenario, reach: f64) -> Result<Staged> {
    staged_by(member, Staging::AsFarAs(reach))
}

/// [`staged`] turning both the start and the goal, in several moves where it takes them,
/// until the robot faces the other pose (within [`FACING`]) where it can turn away: the
/// last fallback where no forward path joins the poses [`staged`] and [`staged_far`]
/// give (a goal behind a start that can turn, but not round in the room it has).
pub fn staged_facing(member: &Scenario) -> Result<Staged> {
    staged_by(member, Staging::Facing)
}

/// How far off the direction to the other pose a turn of [`staged_facing`] may leave the
/// robot facing.
pub const FACING: f64 = std::f64::consts::FRAC_PI_4;

/// Where the staging poses go.
#[derive(Debug, Clone, Copy)]
enum Staging {
    /// Only where the robot cannot turn forward ([`stage`]); by a turn in several moves
    /// where no straight leg does and `turns`.
    WhereBoxedIn { turns: bool },
    /// As far back as the straight stays clear, up to this.
    AsFarAs(f64),
    /// Turned to face the other pose ([`staged_facing`]).
    Facing,
}

fn staged_by(member: &Scenario, staging: Staging) -> Result<Staged> {
    let obstacles = member.static_obstacle_set()?;
    let w = &member.world;
    let bounds = Bounds::new(w.xmin, w.ymin, w.xmax, w.ymax);
    let footprint = member.robot.footprint();
    // the goal's check runs its path backwards: the rectangle turned end for end
    let mirrored = Footprint {
        rear_overhang: footprint.length - footprint.rear_overhang,
        ..footprint
    };
    let clearance_of = |footprint| Clearance {
        obstacles: &obstacles,
        field: None,
        bounds: &bounds,
        footprint,
    };
    let (ahead, behind) = (clearance_of(&footprint), clearance_of(&mirrored));
    let radius = member.robot.turning_radius();
    let d_safe = member.planner.d_safe;
    let pose = |p: &Pose| Pose2::new(p.x, p.y, p.theta);
    let (start, goal) = (pose(&member.start), pose(&member.goal));
    let stage = |clearance: &Clearance, pose: &Pose2| match staging {
        Staging::WhereBoxedIn { .. } => stage(clearance, pose, radius, d_safe),
        Staging::AsFarAs(reach) => farthest_back(clearance, pose, reach, d_safe),
        Staging::Facing => None,
    };
    // a turn in several moves: where the pose is boxed in and no straight leg frees it,
    // or to face `other`
    let turn = |clearance: &Clearance, pose: &Pose2, other: &Pose2| {
        let free = |p: &Pose2| can_turn(clearance, p, radius, d_safe);
        let facing = |p: &Pose2| {
            let to = other.position() - p.position();
            to.norm() > 0.0 && p.heading().dot(&to) >= FACING.cos() * to.norm() && free(p)
        };
        match staging {
            Staging::WhereBoxedIn { turns: true } if !free(pose) => {
                super::manoeuvre::turn_free(clearance, pose, radius, d_safe, &free)
            }
            Staging::Facing if !facing(pose) => {
                super::manoeuvre::turn_free(clearance, pose, radius, d_safe, &facing)
            }
            _ => None,
        }
    };
    let out: Vec<StagingMove> = match stage(&ahead, &start)
        .map(|to| StagingMove::straight_back(start, to))
        .filter(|leg| straight_clear(&ahead, leg, d_safe))
    {
        Some(leg) => vec![leg],
        None => turn(&ahead, &start, &goal).unwrap_or_default(),
    };
    let flipped = Pose2::new(goal.x, goal.y, goal.theta + PI);
    let into: Vec<StagingMove> = match stage(&behind, &flipped)
        .map(|p| StagingMove::straight_back(Pose2::new(p.x, p.y, goal.theta), goal))
        .filter(|leg| straight_clear(&ahead, leg, d_safe))
    {
        Some(leg) => vec![leg],
        // the turn out of the goal run backwards is the turn into it
        None => (turn(&behind, &flipped, &start)
            .unwrap_or_default()
            .iter()
            .rev())
        .map(run_backwards)
        .collect(),
    };
    let forward = forward_between(member, &out, &into);
    Ok((out, forward, into))
}

/// The move of the robot that the move `m` of the robot turned end for end (its heading
/// and rectangle turned, as the goal's check has them) is the time reversal of: from
/// where `m` ends to where it begins, forward where `m` is forward (driving forward
/// turned round is backing, and backing run backwards is driving forward), its heading
/// turning the other way.
fn run_backwards(m: &StagingMove) -> StagingMove {
    let unturned = |p: &Pose2| Pose2::new(p.x, p.y, p.theta - PI);
    StagingMove {
        from: unturned(&m.to),
        to: unturned(&m.from),
        reverse: m.reverse,
        curvature: -m.curvature,
        length: m.length,
    }
}

/// `member`'s forward problem between the staging moves `out` and `into`: from where
/// the first list ends to where the second begins (its own start and goal where empty).
pub fn forward_between(member: &Scenario, out: &[StagingMove], into: &[StagingMove]) -> Scenario {
    let mut forward = member.clone();
    let as_pose = |p: &Pose2| Pose {
        x: p.x,
        y: p.y,
        theta: p.theta,
    };
    if let Some(leg) = out.last() {
        forward.start = as_pose(&leg.to);
    }
    if let Some(leg) = into.first() {
        forward.goal = as_pose(&leg.from);
    }
    forward
}

/// The farthest pose straight behind `pose`, in steps of [`BACK_STEP`] up to `reach`,
/// with the straight to it clear; `None` where not even one step is.
fn farthest_back(clearance: &Clearance, pose: &Pose2, reach: f64, d_safe: f64) -> Option<Pose2> {
    let steps = (reach / BACK_STEP).floor() as usize;
    (1..=steps)
        .map(|k| {
            let back = pose.position() - pose.heading() * (k as f64 * BACK_STEP);
            Pose2::new(back.x, back.y, pose.theta)
        })
        .take_while(|to| straight_clear(clearance, &StagingMove::straight_back(*pose, *to), d_safe))
        .last()
}

/// Where a robot at `pose` that cannot turn away driving forward ([`can_turn`]) backs off
/// to, straight back in steps of [`BACK_STEP`] up to three turning radii: the first pose
/// from which it can, with the straight behind it clear; `None` where it can turn
/// already, or no such pose is found.
fn stage(clearance: &Clearance, pose: &Pose2, radius: f64, d_safe: f64) -> Option<Pose2> {
    if can_turn(clearance, pose, radius, d_safe) {
        return None;
    }
    let steps = (3.0 * radius / BACK_STEP).ceil() as usize;
    for k in 1..=steps {
        let back = pose.position() - pose.heading() * (k as f64 * BACK_STEP);
        let to = Pose2::new(back.x, back.y, pose.theta);
        if !straight_clear(clearance, &StagingMove::straight_back(*pose, to), d_safe) {
            return None;
        }
        if can_turn(clearance, &to, radius, d_safe) {
            // and [`TURN_ROOM`] further where the straight stays clear: room to spare
            let room = (1..=(TURN_ROOM / BACK_STEP).round() as usize)
                .map(|j| {
                    let p = back - pose.heading() * (j as f64 * BACK_STEP);
                    Pose2::new(p.x, p.y, pose.theta)
                })
                .take_while(|p| {
                    straight_clear(clearance, &StagingMove::straight_back(*pose, *p), d_safe)
                })
                .last();
            return Some(room.unwrap_or(to));
        }
    }
    None
}

/// Whether a robot at `pose` can turn away driving forward: a quarter turn left or right
/// at [`WIDE_TURN`] times its turning radius, or a straight of three turning radii, along
/// which its rectangle keeps [`TURN_MARGIN`] times `d_safe` (room for the path to stray
/// from that arc).
fn can_turn(clearance: &Clearance, pose: &Pose2, radius: f64, d_safe: f64) -> bool {
    let needed = TURN_MARGIN * d_safe;
    let wide = WIDE_TURN * radius;
    let h = 0.5 * d_safe.max(0.02);
    let clear_along = |curvature: f64, length: f64| {
        let n = (length / h).ceil() as usize;
        (1..=n).all(|k| {
            let p = pose.driven(curvature, length * k as f64 / n as f64);
            clearance.at(&p, needed) >= needed
        })
    };
    let quarter = FRAC_PI_2 * wide;
    clear_along(1.0 / wide, quarter)
        || clear_along(-1.0 / wide, quarter)
        || clear_along(0.0, 3.0 * radius)
}

/// Whether the rectangle keeps `d_safe` along the whole straight leg.
fn straight_clear(clearance: &Clearance, leg: &StagingMove, d_safe: f64) -> bool {
    let (a, b) = (leg.from.position(), leg.to.position());
    let length = (b - a).norm();
    let h = 0.5 * d_safe;
    let n = ((length / h).ceil() as usize).max(1);
    let heading = leg.from.heading();
    (0..=n).all(|k| {
        let p = a + (b - a) * (k as f64 / n as f64);
        clearance.at_heading(&p, &heading, f64::INFINITY) >= d_safe + 0.5 * length / n as f64
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::import::clcbs_car;

    /// Staging by straight reversing legs only, as before turns in several moves.
    const STRAIGHT_ONLY: Staging = Staging::WhereBoxedIn { turns: false };

    /// `check` run with the clearance of `s`'s robot in its 50 × 50 world.
    fn with_clearance(s: &Scenario, check: impl FnOnce(&Clearance)) {
        let obstacles = s.static_obstacle_set().unwrap();
        let bounds = Bounds::new(0.0, 0.0, 50.0, 50.0);
        let fp = s.robot.footprint();
        check(&Clearance {
            obstacles: &obstacles,
            field: None,
            bounds: &bounds,
            footprint: &fp,
        });
    }

    /// The one straight reversing leg of a staging.
    fn one(moves: &[StagingMove]) -> StagingMove {
        assert_eq!(moves.len(), 1, "{moves:?}");
        assert!(moves[0].is_straight_back());
        moves[0]
    }

    fn member(start: (f64, f64, f64), goal: (f64, f64, f64)) -> Scenario {
        let mut s = Scenario::from_json(
            r#"{"world": {"xmin": 0, "ymin": 0, "xmax": 50, "ymax": 50},
                "robot": {"length": 3, "width": 2, "wheelbase": 2, "rear_overhang": 1,
                          "max_steer": 0.5},
                "start": {"x": 10, "y": 10, "theta": 0}, "goal": {"x": 40, "y": 40, "theta": 0}}"#,
        )
        .unwrap();
        s.robot = clcbs_car();
        s.start = Pose {
            x: start.0,
            y: start.1,
            theta: start.2,
        };
        s.goal = Pose {
            x: goal.0,
            y: goal.1,
            theta: goal.2,
        };
        s
    }

    #[test]
    fn a_start_facing_the_border_backs_off_and_a_goal_backed_against_it_is_reversed_into() {
        let up = std::f64::consts::FRAC_PI_2;
        // 3 below the top border facing it, in the corner: no turn keeps clear, so it
        // backs straight down until one does; the goal 2 above the bottom facing away
        // from it is reached backing straight down into it
        let s = member((47.0, 47.0, up), (20.0, 2.0, up));
        let (out, forward, into) = staged_by(&s, STRAIGHT_ONLY).unwrap();
        let out = one(&out);
        assert!(out.to.y < 47.0 && out.to.y > 47.0 - 9.0 && out.to.x == 47.0);
        assert_eq!(out.to.theta, up);
        assert_eq!((forward.start.x, forward.start.y), (out.to.x, out.to.y));
        let into = one(&into);
        assert!(into.from.y > 2.0 && into.to.y == 2.0 && into.from.x == 20.0);
        assert_eq!((forward.goal.x, forward.goal.y), (into.from.x, into.from.y));
        // TURN_ROOM beyond the first pose back from which a turn is clear: one step
        // short of that first pose, none is
        let radius = s.robot.turning_radius();
        with_clearance(&s, |clearance| {
            assert!(can_turn(clearance, &out.to, radius, 0.05));
            let short = Pose2::new(out.to.x, out.to.y + TURN_ROOM + BACK_STEP, up);
            assert!(!can_turn(clearance, &short, radius, 0.05));
        });
        // room enough, or a turn away along the border: no leg
        let (out, forward, into) =
            staged_by(&member((20.0, 40.0, up), (30.0, 30.0, 0.0)), STRAIGHT_ONLY).unwrap();
        assert!(out.is_empty() && into.is_empty());
        assert_eq!(forward, member((20.0, 40.0, up), (30.0, 30.0, 0.0)));
        let (out, ..) =
            staged_by(&member((20.0, 47.0, 0.0), (30.0, 30.0, 0.0)), STRAIGHT_ONLY).unwrap();
        assert!(out.is_empty());
    }

    #[test]
    fn a_start_closed_in_by_obstacles_ahead_backs_off_too() {
        let up = std::f64::consts::FRAC_PI_2;
        // a wall 2 ahead of the car's front, wider than any turn: it backs off
        let mut s = member((25.0, 20.0, up), (30.0, 5.0, 0.0));
        s.static_obstacles.push(crate::scenario::StaticObstacle {
            polygon: vec![[15.0, 24.0], [35.0, 24.0], [35.0, 25.0], [15.0, 25.0]],
        });
        let (out, ..) = staged_by(&s, STRAIGHT_ONLY).unwrap();
        let out = one(&out);
        assert!(out.to.y < 20.0 && out.to.x == 25.0);
    }

    #[test]
    fn a_leg_that_would_not_keep_d_safe_is_left_out() {
        let up = std::f64::consts::FRAC_PI_2;
        let mut s = member((47.0, 47.0, up), (30.0, 30.0, 0.0));
        // a block 0.5 behind the car's back (at y = 46)
        s.static_obstacles.push(crate::scenario::StaticObstacle {
            polygon: vec![[45.0, 44.5], [49.0, 44.5], [49.0, 45.5], [45.0, 45.5]],
        });
        let (out, forward, _) = staged_by(&s, STRAIGHT_ONLY).unwrap();
        assert!(out.is_empty());
        assert_eq!(forward.start, s.start);
    }

    #[test]
    fn staged_far_backs_off_as_far_as_the_straight_stays_clear() {
        // open all round: 6 back from the start, and in from 6 in front of the goal
        let s = member((25.0, 25.0, 0.0), (10.0, 40.0, 0.0));
        let (out, forward, into) = staged_far(&s, 6.0).unwrap();
        let (out, into) = (one(&out), one(&into));
        assert!((out.to.x - 19.0).abs() < 1e-9 && out.to.y == 25.0);
        assert!((into.from.x - 16.0).abs() < 1e-9 && into.to.x == 10.0);
        assert_eq!((forward.start.x, forward.goal.x), (out.to.x, into.from.x));
        // the start's back 2.5 from the left border (its rear overhang is 1): it backs
        // off 2 at least and keeps d_safe
        let s = member((3.5, 25.0, 0.0), (40.0, 40.0, 0.0));
        let (out, _, _) = staged_far(&s, 6.0).unwrap();
        let back = 3.5 - one(&out).to.x;
        assert!(back >= 2.0 && back <= 2.5 - s.planner.d_safe, "{back}");
    }

    /// A start boxed in at both ends, as CL-CBS's `map_50by50_obst25_agents10_ex4` has
    /// one, closer: the car 1 from the right border facing it, a block 1.2 behind its back and
    /// one below it; and the goal in the same box turned round.
    fn boxed_in() -> Scenario {
        let mut s = member((47.0, 27.0, 0.0), (20.0, 20.0, 0.0));
        let block = |x0: f64, y0: f64, x1: f64, y1: f64| crate::scenario::StaticObstacle {
            polygon: vec![[x0, y0], [x1, y0], [x1, y1], [x0, y1]],
        };
        s.static_obstacles.push(block(43.8, 25.5, 44.8, 28.5));
        s.static_obstacles.push(block(45.0, 22.5, 49.0, 23.9));
        s
    }

    /// Checks a staging's moves: one after the other from `from` to `to`, forward and
    /// backing in turn, none tighter than the robot turns, each ending where it says.
    fn assert_chain(moves: &[StagingMove], from: &Pose2, to: &Pose2, radius: f64) {
        let near = |a: &Pose2, b: &Pose2| {
            (a.position() - b.position()).norm() < 1e-9 && a.turn_to(b).abs() < 1e-9
        };
        assert!(near(&moves[0].from, from), "{moves:?}");
        assert!(near(&moves[moves.len() - 1].to, to), "{moves:?}");
        for w in moves.windows(2) {
            assert!(near(&w[0].to, &w[1].from));
            assert_ne!(w[0].reverse, w[1].reverse);
        }
        for m in moves {
            assert!(m.curvature.abs() <= 1.0 / radius && m.length > 0.0);
            assert!(near(&m.pose_at(m.length), &m.to), "{m:?}");
        }
    }

    #[test]
    fn a_start_boxed_in_at_both_ends_is_left_turning_in_several_moves() {
        let s = boxed_in();
        let start = Pose2::new(47.0, 27.0, 0.0);
        let radius = s.robot.turning_radius();
        // no straight leg frees it: without turns it stays boxed in
        let (out, forward, _) = staged_by(&s, STRAIGHT_ONLY).unwrap();
        assert!(out.is_empty() && forward.start == s.start);
        let (out, forward, into) = staged(&s).unwrap();
        assert!(into.is_empty());
        assert!(out.len() >= 2, "{out:?}");
        let end = out[out.len() - 1].to;
        assert_chain(&out, &start, &end, radius);
        assert_eq!((forward.start.x, forward.start.y), (end.x, end.y));
        // from where it ends it can turn away, and it could not where it began
        with_clearance(&s, |clearance| {
            assert!(!can_turn(clearance, &start, radius, 0.05));
            assert!(can_turn(clearance, &end, radius, 0.05));
            // every move keeps d_safe, sampled every millimetre
            for m in &out {
                let n = (m.length / 1e-3).ceil() as usize;
                for k in 0..=n {
                    let p = m.pose_at(m.length * k as f64 / n as f64);
                    assert!(clearance.at(&p, 1.0) >= s.planner.d_safe, "{m:?} at {k}");
                }
            }
        });
    }

    #[test]
    fn a_goal_boxed_in_at_both_ends_is_reached_turning_in_several_moves() {
        // the same box, the goal facing away from the border: arriving forward would
        // need the car to come through the border, backing in it would need room in
        // front that the block leaves not
        let mut s = boxed_in();
        s.start = Pose {
            x: 20.0,
            y: 20.0,
            theta: 0.0,
        };
        s.goal = Pose {
            x: 47.0 + 1.0,
            y: 27.0,
            theta: PI,
        };
        let goal = Pose2::new(48.0, 27.0, PI);
        let (out, forward, into) = staged(&s).unwrap();
        assert!(out.is_empty());
        assert!(into.len() >= 2, "{into:?}");
        let begin = into[0].from;
        assert_chain(&into, &begin, &goal, s.robot.turning_radius());
        assert_eq!((forward.goal.x, forward.goal.y), (begin.x, begin.y));
        let (_, _, straight) = staged_by(&s, STRAIGHT_ONLY).unwrap();
        assert!(straight.is_empty());
    }

    #[test]
    fn staged_facing_turns_the_start_round_to_face_a_goal_behind_it() {
        // facing the left border 4 away, the goal 8 behind it, between two blocks 4
        // above and below its sides: turned round in several moves it faces the goal
        let mut s = member((10.0, 25.0, PI), (18.0, 25.0, 0.0));
        let block = |y0: f64, y1: f64| crate::scenario::StaticObstacle {
            polygon: vec![[2.0, y0], [16.0, y0], [16.0, y1], [2.0, y1]],
        };
        s.static_obstacles.push(block(19.0, 20.0));
        s.static_obstacles.push(block(30.0, 31.0));
        let (out, forward, into) = staged_facing(&s).unwrap();
        assert!(
            into.is_empty(),
            "the goal faces away from the start already"
        );
        let start = Pose2::new(10.0, 25.0, PI);
        let end = out[out.len() - 1].to;
        assert_chain(&out, &start, &end, s.robot.turning_radius());
        let to_goal = Pose2::new(18.0, 25.0, 0.0).position() - end.position();
        assert!(
            end.heading().dot(&to_goal) >= FACING.cos() * to_goal.norm(),
            "{end:?}"
        );
        assert_eq!((forward.start.x, forward.start.y), (end.x, end.y));
    }
}
