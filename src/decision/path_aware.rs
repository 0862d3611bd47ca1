//! The path-aware mode (`decision.mode = "path_aware"`): the paper assumes the robot keeps
//! its current heading, but the robot's own future is known, it is its path. This mode
//! follows the robot along its path to the moment it would enter the obstacle's lane (or,
//! if later on the path runs along the obstacle's line, to that moment) and runs the
//! paper's assessment there, with both vehicles advanced to that moment.
//!
//! On a straight path it gives the paper's answer. On a curved one it sees the encounter
//! the robot will actually have: a head-on meeting on a bend is a head-on meeting (the
//! paper's mode may see a shallow crossing, or nothing, from the robot's heading before the
//! bend), and an obstacle whose lane the path never enters is no risk.

use super::{
    assess, in_lane_of, probability_of_collision, Action, Assessment, DecisionParams, Encounter,
    Mover, Window, LANE_ANGLE_TOLERANCE,
};
use crate::geometry::Pose2;

/// Time step of the search along the path (s).
const STEP: f64 = 0.1;

/// The decision algorithm with the robot on its path: `future(t)` is the robot's pose
/// after `t` seconds at its current speed.
pub fn assess_along_path(
    robot: &Mover,
    future: &dyn Fn(f64) -> Pose2,
    obstacle: &Mover,
    params: &DecisionParams,
) -> Assessment {
    let margin = params.safety_margin;
    let steps = (params.ttc_warning / STEP).ceil() as usize;
    let times = || (0..=steps).map(|k| k as f64 * STEP);
    // the robot's rectangle grown by the margin against the obstacle's grown lane
    let inside = |t: f64| {
        in_lane_of(
            &future(t),
            &robot.footprint,
            &advance(obstacle, t),
            2.0 * margin,
        )
    };
    let Some(entry) = times().find(|&t| inside(t)) else {
        // the path never enters the obstacle's lane within the horizon: the paper's view
        // still decides whether the obstacle comes for the robot itself
        return assess(robot, obstacle, params);
    };
    // where the path runs along the obstacle's line, the meeting is in a shared lane: take
    // the first such moment; otherwise the moment the robot enters the lane
    let along_line = |t: f64| {
        let cos = future(t).heading().dot(&obstacle.pose.heading()).abs();
        inside(t) && cos >= LANE_ANGLE_TOLERANCE.cos()
    };
    let at = times().find(|&t| along_line(t)).unwrap_or(entry);
    let there = Mover::new(future(at), robot.speed, robot.footprint);
    let mut a = assess(&there, &advance(obstacle, at), params);
    if at == 0.0 {
        return a;
    }
    let shift = |w: Option<Window>| {
        w.map(|w| Window {
            entry: w.entry + at,
            exit: w.exit + at,
        })
    };
    a.ct_robot += at;
    a.ct_obstacle += at;
    a.robot_window = shift(a.robot_window);
    a.obstacle_window = shift(a.obstacle_window);
    a.contact = shift(a.contact);
    if a.ttc.is_finite() {
        a.ttc = match a.encounter {
            Encounter::HeadOn | Encounter::Following => a.ttc + at,
            _ => {
                let gap = (a.ct_robot - a.ct_obstacle).abs();
                a.contact.map_or(gap, |c| gap.min(c.entry))
            }
        };
    }
    a.probability = probability_of_collision(a.ttc, params);
    a.collision_predicted = a.ttc < params.delta;
    a.action = if a.probability == 0.0 {
        Action::None
    } else if a.ttc < params.ttc_critical || a.collision_predicted {
        Action::EmergencyBrake
    } else {
        match a.encounter {
            Encounter::HeadOn => Action::Replan,
            Encounter::Crossing if a.ct_robot <= a.ct_obstacle => Action::Accelerate,
            Encounter::Crossing => Action::Decelerate,
            _ if a.action == Action::EmergencyBrake || a.action == Action::None => {
                Action::Decelerate
            }
            _ => a.action,
        }
    };
    a
}

fn advance(m: &Mover, t: f64) -> Mover {
    let d = m.speed * t;
    let p = &m.pose;
    Mover::new(
        Pose2::new(p.x + d * p.theta.cos(), p.y + d * p.theta.sin(), p.theta),
        m.speed,
        m.footprint,
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::Footprint;

    const FP: Footprint = Footprint::new(0.5, 0.25, 0.075);

    #[test]
    fn on_a_straight_path_it_is_the_papers_assessment() {
        let robot = Mover::new(Pose2::new(0.0, 0.0, 0.0), 1.0, FP);
        let obstacle = Mover::new(Pose2::new(6.0, -10.0, std::f64::consts::FRAC_PI_2), 1.4, FP);
        let straight = |t: f64| Pose2::new(t, 0.0, 0.0);
        let params = DecisionParams::default();
        let paper = assess(&robot, &obstacle, &params);
        let along = assess_along_path(&robot, &straight, &obstacle, &params);
        assert_eq!(paper.action, along.action);
        assert!(
            (paper.ttc - along.ttc).abs() < 1e-9,
            "{} {}",
            paper.ttc,
            along.ttc
        );
        assert!((paper.ct_robot - along.ct_robot).abs() < 1e-9);
    }

    #[test]
    fn a_head_on_meeting_after_a_bend_is_head_on() {
        // The robot heads +y, then its path turns onto the x axis at (0, 0) heading +x;
        // the obstacle comes along the x axis from x = 9 towards -x.
        let robot = Mover::new(Pose2::new(0.0, -2.0, std::f64::consts::FRAC_PI_2), 1.0, FP);
        let bend = |t: f64| {
            if t < 2.0 {
                Pose2::new(0.0, -2.0 + t, std::f64::consts::FRAC_PI_2)
            } else {
                Pose2::new(t - 2.0, 0.0, 0.0)
            }
        };
        let obstacle = Mover::new(Pose2::new(9.0, 0.0, std::f64::consts::PI), 1.4, FP);
        let params = DecisionParams::default();
        let paper = assess(&robot, &obstacle, &params);
        let along = assess_along_path(&robot, &bend, &obstacle, &params);
        assert_ne!(paper.encounter, Encounter::HeadOn);
        assert_eq!(along.encounter, Encounter::HeadOn);
        assert_eq!(along.action, Action::Replan);
    }
}
