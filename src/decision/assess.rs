//! [`assess`]: the decision algorithm for one robot-obstacle pair (closing speed eq. 8,
//! collision area Fig. 7 / Fig. 9, TTC eq. 9, probability Fig. 8, action), and
//! [`probability_of_collision`]. The module documentation of [`crate::decision`] states
//! the steps and every choice.

use parry2d_f64::na::Point2;

use super::collision_area::{contact_interval, lane_area, parallelogram, Track};
use super::{Action, DecisionParams, Encounter, Mover, Window};

/// `sin(LANE_ANGLE_TOLERANCE)`: at or below this `|sin|` between the headings the two
/// vehicles are in lane mode (checked against the constant in a test).
const LANE_SIN: f64 = 0.173_648_177_666_930_33;

/// Reference points (or centres) closer than this (world units) count as coincident for
/// eq. 8's direction `n̂_ro`.
const COINCIDENT: f64 = 1e-12;

/// What the decision algorithm concludes about one obstacle: every intermediate number
/// of the paper's steps, so that the local planner and the reports need not recompute
/// them.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Assessment {
    /// Which case applied.
    pub encounter: Encounter,
    /// eq. 8: `(u⃗ - v⃗_i) · n̂_ro`, positive when closing (world units per second).
    pub closing_speed: f64,
    /// The collision area, counter-clockwise: for a crossing the paper's four collision
    /// points (Fig. 7), margins included; for a shared lane the rectangle bounding both
    /// grown footprints at first contact (Fig. 9). `None` when there is no conflict.
    pub collision_area: Option<[Point2<f64>; 4]>,
    /// The collision point `(cx, cy)`: the area's centre.
    pub collision_point: Option<Point2<f64>>,
    /// Time for the robot's footprint centre to reach the collision point along its
    /// heading (the paper's `ct_r`; in a lane, the time to contact); `INFINITY` when never.
    pub ct_robot: f64,
    /// The same for the obstacle (the paper's `ct_i`).
    pub ct_obstacle: f64,
    /// When the robot's grown footprint overlaps the collision area along its heading.
    pub robot_window: Option<Window>,
    /// When the obstacle's grown footprint overlaps the collision area along its heading.
    pub obstacle_window: Option<Window>,
    /// When the two grown rectangles overlap (exact, for constant velocities); `None` if
    /// they never will. A crate addition that keeps the TTC sound (module documentation).
    pub contact: Option<Window>,
    /// eq. 9's TTC (seconds): `|ct_r - ct_i|` for a crossing, lowered to the time to first
    /// contact when that is smaller; the time to contact in a lane; `INFINITY` when there
    /// is no risk.
    pub ttc: f64,
    /// Probability of collision (Fig. 8), from [`probability_of_collision`].
    pub probability: f64,
    /// eq. 9: `ttc < delta`.
    pub collision_predicted: bool,
    /// What the local planner should do.
    pub action: Action,
}

impl Assessment {
    /// Whether the obstacle calls for an action at all (`probability > 0`).
    pub fn is_risky(&self) -> bool {
        self.probability > 0.0
    }

    /// The verdict when there is nothing to avoid.
    fn no_risk(encounter: Encounter, closing_speed: f64) -> Self {
        Assessment {
            encounter,
            closing_speed,
            collision_area: None,
            collision_point: None,
            ct_robot: f64::INFINITY,
            ct_obstacle: f64::INFINITY,
            robot_window: None,
            obstacle_window: None,
            contact: None,
            ttc: f64::INFINITY,
            probability: 0.0,
            collision_predicted: false,
            action: Action::None,
        }
    }
}

/// Probability of collision for a TTC (Fig. 8): 1 below `ttc_critical`, 0 from
/// `ttc_warning` on, and linear in between, `(ttc_warning - ttc) / (ttc_warning -
/// ttc_critical)` (the paper's `(10 - TTC) / 9`). A NaN TTC counts as imminent (1), and
/// with `ttc_warning <= ttc_critical` there is no linear band.
pub fn probability_of_collision(ttc: f64, params: &DecisionParams) -> f64 {
    if ttc.is_nan() || ttc < params.ttc_critical {
        1.0
    } else if ttc >= params.ttc_warning {
        0.0
    } else {
        (params.ttc_warning - ttc) / (params.ttc_warning - params.ttc_critical)
    }
}

/// The decision algorithm for the robot and one moving obstacle, both on straight lines
/// along their current headings (the paper's mode): closing speed (eq. 8), collision
/// area (Fig. 7, or a shared lane, Fig. 9), times to the collision point, TTC (eq. 9),
/// probability (Fig. 8) and action. Swapping the two arguments swaps the per-vehicle
/// numbers and keeps the TTC and the probability. No allocation; one `sin_cos` per
/// vehicle.
///
/// # Example
///
/// A mover crossing the robot's line from the right: the robot reaches the collision
/// point first, 1.19 s ahead (the warning band), so it accelerates.
///
/// ```
/// use bumpsurf::decision::{assess, Action, DecisionParams, Encounter, Mover};
/// use bumpsurf::geometry::{Footprint, Pose2};
///
/// let shape = Footprint::new(0.5, 0.25, 0.075);
/// let robot = Mover::new(Pose2::new(0.0, 0.0, 0.0), 1.0, shape);
/// let mover = Mover::new(Pose2::new(6.0, -10.0, std::f64::consts::FRAC_PI_2), 1.4, shape);
/// let a = assess(&robot, &mover, &DecisionParams::default());
/// assert_eq!(a.encounter, Encounter::Crossing);
/// assert!(a.ct_robot < a.ct_obstacle);
/// assert!((a.ttc - 1.193).abs() < 1e-3);
/// assert!((a.probability - (10.0 - a.ttc) / 9.0).abs() < 1e-12); // Fig. 8
/// assert_eq!(a.action, Action::Accelerate);
/// ```
pub fn assess(robot: &Mover, obstacle: &Mover, params: &DecisionParams) -> Assessment {
    let r = Track::new(robot, params.safety_margin);
    let o = Track::new(obstacle, params.safety_margin);
    let cos = r.t.dot(&o.t);
    let sin = r.t.perp(&o.t);
    let closing = closing_speed(&r, &o);
    let contact = contact_interval(&r, &o, cos, sin);
    // eq. 8: separating, unless the rectangles will touch anyway (module doc, Soundness).
    if closing <= 0.0 && contact.is_none() {
        return Assessment::no_risk(Encounter::Separating, closing);
    }
    let found = if sin.abs() <= LANE_SIN {
        lane(&r, &o, cos, closing, contact)
    } else {
        crossing(&r, &o, cos, sin, closing, contact)
    };
    let Some(mut a) = found else {
        return Assessment::no_risk(Encounter::NoConflict, closing);
    };
    a.probability = probability_of_collision(a.ttc, params);
    a.collision_predicted = a.ttc < params.delta;
    a.action = choose_action(&a, &r, &o, params);
    a
}

/// eq. 8 with the fall-backs for coincident reference points (module documentation).
fn closing_speed(r: &Track, o: &Track) -> f64 {
    let rel = r.velocity() - o.velocity();
    let mut d = o.p - r.p;
    if d.norm_squared() <= COINCIDENT * COINCIDENT {
        d = o.centre() - r.centre();
    }
    let dist = d.norm();
    if dist <= COINCIDENT {
        rel.norm()
    } else {
        rel.dot(&d) / dist
    }
}

/// Crossing strips (Fig. 7): the paper's four-point area, `ct_r`, `ct_i`, and `TTC =
/// |ct_r - ct_i|` lowered to the time to contact when that is smaller. `None` when one
/// vehicle never reaches the area (then the rectangles cannot touch: every common point
/// lies in both strips, hence in the area).
fn crossing(
    r: &Track,
    o: &Track,
    cos: f64,
    sin: f64,
    closing: f64,
    contact: Option<Window>,
) -> Option<Assessment> {
    let area = parallelogram(r, o, cos, sin);
    let robot_window = r
        .window(
            area.robot_s - area.robot_half_span,
            area.robot_s + area.robot_half_span,
        )
        // Only at a tangency can rounding disagree with the contact test; trust contact.
        .or(contact)?;
    let obstacle_window = o
        .window(
            area.obstacle_s - area.obstacle_half_span,
            area.obstacle_s + area.obstacle_half_span,
        )
        .or(contact)?;
    let ct_robot = r.time_to(area.robot_s);
    let ct_obstacle = o.time_to(area.obstacle_s);
    let paper = if ct_robot.is_finite() && ct_obstacle.is_finite() {
        (ct_robot - ct_obstacle).abs()
    } else {
        f64::INFINITY
    };
    let ttc = contact.map_or(paper, |c| paper.min(c.entry));
    Some(Assessment {
        encounter: Encounter::Crossing,
        closing_speed: closing,
        collision_area: Some(area.corners),
        collision_point: Some(area.centre),
        ct_robot,
        ct_obstacle,
        robot_window: Some(robot_window),
        obstacle_window: Some(obstacle_window),
        contact,
        ttc,
        ..Assessment::no_risk(Encounter::Crossing, closing)
    })
}

/// A shared lane (headings within the lane tolerance, Fig. 9): conflict only if the
/// rectangles will touch; TTC = `ct_r` = `ct_i` = time to first contact; the area bounds
/// both grown footprints at that moment, aligned with the lane.
fn lane(
    r: &Track,
    o: &Track,
    cos: f64,
    closing: f64,
    contact: Option<Window>,
) -> Option<Assessment> {
    let c = contact?;
    let corners = lane_area(r, o, cos, c.entry);
    let centre = Point2::from((corners[0].coords + corners[2].coords) * 0.5);
    let (rs, re) = r.span(&corners);
    let (os, oe) = o.span(&corners);
    let encounter = if cos < 0.0 {
        Encounter::HeadOn
    } else {
        Encounter::Following
    };
    Some(Assessment {
        encounter,
        closing_speed: closing,
        collision_area: Some(corners),
        collision_point: Some(centre),
        ct_robot: c.entry,
        ct_obstacle: c.entry,
        // Both footprints lie in the area at contact, so both windows exist.
        robot_window: Some(r.window(rs, re).unwrap_or(c)),
        obstacle_window: Some(o.window(os, oe).unwrap_or(c)),
        contact,
        ttc: c.entry,
        ..Assessment::no_risk(encounter, closing)
    })
}

/// The local planner's choice (paper, "Local Motion Planner"; docs/method.md §4.2).
fn choose_action(a: &Assessment, r: &Track, o: &Track, params: &DecisionParams) -> Action {
    if a.probability <= 0.0 {
        return Action::None;
    }
    // imminent (the band below `ttc_critical`), or a collision by eq. 9 (`TTC < δ`)
    if a.ttc.is_nan() || a.ttc < params.ttc_critical || a.collision_predicted {
        return Action::EmergencyBrake;
    }
    match a.encounter {
        Encounter::HeadOn => Action::Replan,
        Encounter::Following => {
            // Behind a slower obstacle: slow down; ahead of a faster one: speed up.
            if r.t.dot(&(o.centre() - r.centre())) > 0.0 {
                Action::Decelerate
            } else {
                Action::Accelerate
            }
        }
        Encounter::Crossing => {
            // 4.2 A: the robot first accelerates through; and a robot already in the area
            // (entry 0) can only clear it forward.
            let inside = a.robot_window.is_some_and(|w| w.entry <= 0.0);
            if a.ct_robot <= a.ct_obstacle || inside {
                Action::Accelerate
            } else {
                Action::Decelerate
            }
        }
        Encounter::Separating | Encounter::NoConflict => Action::None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::decision::LANE_ANGLE_TOLERANCE;
    use crate::geometry::{Footprint, Pose2};
    use parry2d_f64::na::Vector2;
    use std::f64::consts::{FRAC_PI_2, PI};

    /// The example robot's shape: length 0.5, width 0.25, rear overhang 0.075. With the
    /// margin 0.1 its grown rectangle spans s in [-0.175, 0.525] and |lateral| <= 0.225;
    /// its centre is 0.175 ahead of the reference point.
    const FP: Footprint = Footprint::new(0.5, 0.25, 0.075);

    fn params() -> DecisionParams {
        DecisionParams::default()
    }

    fn mover(x: f64, y: f64, theta: f64, speed: f64) -> Mover {
        Mover::new(Pose2::new(x, y, theta), speed, FP)
    }

    fn close(a: f64, b: f64) -> bool {
        (a - b).abs() <= 1e-9 * a.abs().max(1.0)
    }

    fn same(a: f64, b: f64) -> bool {
        (a.is_infinite() && b.is_infinite() && a.signum() == b.signum()) || close(a, b)
    }

    fn same_window(a: Option<Window>, b: Option<Window>) -> bool {
        match (a, b) {
            (None, None) => true,
            (Some(a), Some(b)) => same(a.entry, b.entry) && same(a.exit, b.exit),
            _ => false,
        }
    }

    fn assert_corners(a: &Assessment, expected: [(f64, f64); 4]) {
        let c = a.collision_area.expect("an area");
        for (p, (x, y)) in c.iter().zip(expected) {
            assert!((p - Point2::new(x, y)).norm() < 1e-9, "{c:?}");
        }
    }

    /// The perpendicular crossings below: robot at (0, 0) heading +x at speed 1; obstacle
    /// at (6, y0) heading +y at 1.4. The strips |y| <= 0.225 and |x - 6| <= 0.225 meet in
    /// the square [5.775, 6.225] x [-0.225, 0.225] centred on (6, 0). The robot's centre
    /// reaches x = 6 after ct_r = (6 - 0.175) / 1 = 5.825 s; its grown front 0.525 reaches
    /// 5.775 after 5.25 s, its grown rear -0.175 passes 6.225 after 6.4 s.
    fn perpendicular(y0: f64) -> Assessment {
        assess(
            &mover(0.0, 0.0, 0.0, 1.0),
            &mover(6.0, y0, FRAC_PI_2, 1.4),
            &params(),
        )
    }

    #[test]
    fn perpendicular_crossing_robot_first_accelerates() {
        // Obstacle from y0 = -10: ct_i = (10 - 0.175) / 1.4 = 7.017857 s, so
        // TTC = 7.017857 - 5.825 = 1.192857 s, in the warning band [1, 10):
        // P = (10 - 1.192857) / 9 = 0.978571; ct_r <= ct_i: accelerate. Its window:
        // entry (9.775 - 0.525) / 1.4 = 6.607143, exit (10.225 + 0.175) / 1.4 = 7.428571,
        // disjoint from the robot's [5.25, 6.4], so no contact. eq. 8: n̂ = (6, -10) / √136,
        // u⃗ - v⃗ = (1, -1.4): u_ro = 20 / √136.
        let a = perpendicular(-10.0);
        assert_eq!(a.encounter, Encounter::Crossing);
        assert!(close(a.closing_speed, 20.0 / 136f64.sqrt()));
        assert_corners(
            &a,
            [
                (6.225, -0.225),
                (6.225, 0.225),
                (5.775, 0.225),
                (5.775, -0.225),
            ],
        );
        assert!((a.collision_point.unwrap() - Point2::new(6.0, 0.0)).norm() < 1e-9);
        assert!(close(a.ct_robot, 5.825));
        assert!(close(a.ct_obstacle, 9.825 / 1.4));
        assert!(close(a.ttc, 9.825 / 1.4 - 5.825));
        assert!(close(a.probability, (10.0 - (9.825 / 1.4 - 5.825)) / 9.0));
        assert!(close(a.probability, 0.978_571_428_571_428_6));
        assert!(same_window(
            a.robot_window,
            Some(Window {
                entry: 5.25,
                exit: 6.4
            })
        ));
        assert!(same_window(
            a.obstacle_window,
            Some(Window {
                entry: 9.25 / 1.4,
                exit: 10.4 / 1.4
            })
        ));
        assert!(a.contact.is_none());
        assert!(!a.collision_predicted); // 1.19 >= δ = 1
        assert_eq!(a.action, Action::Accelerate);
    }

    #[test]
    fn perpendicular_crossing_obstacle_first_decelerates() {
        // Obstacle from y0 = -5: ct_i = (5 - 0.175) / 1.4 = 3.446429 s, TTC = 5.825 -
        // 3.446429 = 2.378571 s, P = (10 - 2.378571) / 9 = 0.846825; ct_r > ct_i:
        // decelerate. Windows [5.25, 6.4] and [(4.775 - 0.525) / 1.4, (5.225 + 0.175) / 1.4]
        // = [3.035714, 3.857143]: disjoint, no contact. u_ro = 13 / √61.
        let a = perpendicular(-5.0);
        assert_eq!(a.encounter, Encounter::Crossing);
        assert!(close(a.closing_speed, 13.0 / 61f64.sqrt()));
        assert!(close(a.ct_obstacle, 4.825 / 1.4));
        assert!(close(a.ttc, 5.825 - 4.825 / 1.4));
        assert!(close(a.probability, 0.846_825_396_825_396_8));
        assert!(same_window(
            a.obstacle_window,
            Some(Window {
                entry: 4.25 / 1.4,
                exit: 5.4 / 1.4
            })
        ));
        assert!(a.contact.is_none());
        assert_eq!(a.action, Action::Decelerate);
    }

    #[test]
    fn crossing_under_a_second_brakes() {
        // Obstacle from y0 = -8: ct_i = 7.825 / 1.4 = 5.589286 s, TTC = 5.825 - 5.589286 =
        // 0.235714 s < 1: P = 1, eq. 9 predicts a collision (< δ = 1), emergency brake.
        // The windows [5.25, 6.4] and [7.25 / 1.4, 8.4 / 1.4] = [5.178571, 6.0] overlap, and
        // the rectangles really touch: x-overlap needs t in (5.25, 6.4), y-overlap
        // -8 + 1.4 t + 0.525 > -0.225 and -8 + 1.4 t - 0.175 < 0.225, t in (5.178571, 6.0):
        // contact (5.25, 6.0), later than the paper's TTC, which therefore stands.
        let a = perpendicular(-8.0);
        assert!(close(a.ttc, 5.825 - 7.825 / 1.4));
        assert_eq!(a.probability, 1.0);
        assert!(a.collision_predicted);
        assert!(same_window(
            a.contact,
            Some(Window {
                entry: 5.25,
                exit: 6.0
            })
        ));
        assert_eq!(a.action, Action::EmergencyBrake);
    }

    #[test]
    fn parallel_tracks_far_apart_never_meet() {
        // Head-on but 2 apart sideways: 2 >= (0.25 + 0.25) / 2 + 2 * 0.1 = 0.45. Closing
        // by eq. 8 (u_ro = 2.4 * 10 / √104 > 0), yet no conflict.
        let a = assess(
            &mover(0.0, 0.0, 0.0, 1.0),
            &mover(10.0, 2.0, PI, 1.4),
            &params(),
        );
        assert!(a.closing_speed > 0.0);
        assert_eq!(a.encounter, Encounter::NoConflict);
        assert_eq!(a.action, Action::None);
        assert_eq!((a.probability, a.ttc), (0.0, f64::INFINITY));
        assert!(a.collision_area.is_none() && a.contact.is_none());
        // Exactly at the limit 0.45 the grown rectangles only touch: still no conflict;
        // just inside it they share the lane.
        let b = assess(
            &mover(0.0, 0.0, 0.0, 1.0),
            &mover(10.0, 0.45, PI, 1.4),
            &params(),
        );
        assert_eq!(b.encounter, Encounter::NoConflict);
        let c = assess(
            &mover(0.0, 0.0, 0.0, 1.0),
            &mover(10.0, 0.449, PI, 1.4),
            &params(),
        );
        assert_eq!(c.encounter, Encounter::HeadOn);
        // Same direction, side by side 1 apart, same speed: no conflict either.
        let d = assess(
            &mover(0.0, 0.0, 0.0, 1.0),
            &mover(-1.0, 1.0, 0.0, 1.0),
            &params(),
        );
        assert!(matches!(
            d.encounter,
            Encounter::NoConflict | Encounter::Separating
        ));
        assert_eq!(d.action, Action::None);
    }

    #[test]
    fn separating_vehicles_need_nothing() {
        // Obstacle behind-left, driving away (-x): u⃗ - v⃗ = (2.4, 0), n̂ = (-5, 3) / √34,
        // u_ro = -12 / √34 < 0.
        let a = assess(
            &mover(0.0, 0.0, 0.0, 1.0),
            &mover(-5.0, 3.0, PI, 1.4),
            &params(),
        );
        assert_eq!(a.encounter, Encounter::Separating);
        assert!(close(a.closing_speed, -12.0 / 34f64.sqrt()));
        assert_eq!(a.action, Action::None);
        assert_eq!((a.probability, a.ttc), (0.0, f64::INFINITY));
        assert!(a.collision_area.is_none());
    }

    #[test]
    fn head_on_replans_then_brakes() {
        // Same line, 10 apart, speeds 1 and 1.4. Fronts at 0.425 and 10 - 0.425: gap
        // 10 - 0.85 = 9.15, minus 2 margins 8.95, closing at 2.4: TTC = 8.95 / 2.4 =
        // 3.729167 s, P = (10 - 3.729167) / 9 = 0.696759: replan (4.2 B).
        let a = assess(
            &mover(0.0, 0.0, 0.0, 1.0),
            &mover(10.0, 0.0, PI, 1.4),
            &params(),
        );
        let t = 8.95 / 2.4;
        assert_eq!(a.encounter, Encounter::HeadOn);
        assert!(close(a.closing_speed, 2.4));
        assert!(close(a.ttc, t) && close(a.ct_robot, t) && close(a.ct_obstacle, t));
        assert!(close(a.probability, (10.0 - t) / 9.0));
        assert!(close(a.probability, 0.696_759_259_259_259_3));
        assert!(!a.collision_predicted);
        assert_eq!(a.action, Action::Replan);
        // The area bounds both grown footprints at contact: the robot's from t - 0.175 =
        // 3.554167, the obstacle's to 10 - 1.4 t + 0.175 = 4.954167, the fronts meeting at
        // t + 0.525 = 4.254167 (the collision point); across, the lane |y| <= 0.225.
        let (lo, hi) = (t - 0.175, 10.0 - 1.4 * t + 0.175);
        assert_corners(&a, [(lo, -0.225), (hi, -0.225), (hi, 0.225), (lo, 0.225)]);
        assert!((a.collision_point.unwrap() - Point2::new(t + 0.525, 0.0)).norm() < 1e-9);
        // Windows: the robot's front 0.525 reaches lo after lo - 0.525 = 3.029167 s, its
        // rear passes hi after hi + 0.175 = 5.129167 s; the obstacle's coordinate is
        // 10 - x, the area spans [10 - hi, 10 - lo] in it.
        assert!(same_window(
            a.robot_window,
            Some(Window {
                entry: lo - 0.525,
                exit: hi + 0.175
            })
        ));
        assert!(same_window(
            a.obstacle_window,
            Some(Window {
                entry: (10.0 - hi - 0.525) / 1.4,
                exit: (10.0 - lo + 0.175) / 1.4
            })
        ));
        // 3 apart: (3 - 0.85 - 0.2) / 2.4 = 0.8125 s < 1: emergency brake.
        let b = assess(
            &mover(0.0, 0.0, 0.0, 1.0),
            &mover(3.0, 0.0, PI, 1.4),
            &params(),
        );
        assert_eq!(b.encounter, Encounter::HeadOn);
        assert!(close(b.ttc, 0.8125));
        assert_eq!(b.probability, 1.0);
        assert!(b.collision_predicted);
        assert_eq!(b.action, Action::EmergencyBrake);
    }

    #[test]
    fn nearly_head_on_is_still_a_lane() {
        // The obstacle's heading is 3° off the opposite one (a robot on a curved path is
        // never exactly anti-parallel): lane mode, head-on, replan; TTC = time to contact.
        let a = assess(
            &mover(0.0, 0.0, 0.0, 1.0),
            &mover(8.0, 0.3, PI + 3f64.to_radians(), 1.4),
            &params(),
        );
        assert_eq!(a.encounter, Encounter::HeadOn);
        assert_eq!(a.action, Action::Replan);
        let c = a.contact.unwrap();
        assert!(close(a.ttc, c.entry));
        // Fronts 8 - 0.85 apart, minus the margins, at a closing speed near 2.4.
        assert!(a.ttc > 2.7 && a.ttc < 3.1, "{}", a.ttc);
        assert!((LANE_ANGLE_TOLERANCE.sin() - LANE_SIN).abs() < 1e-16);
    }

    #[test]
    fn following_slower_decelerates_faster_is_no_risk() {
        // Obstacle 5 ahead at 0.4: its grown rear 5 - 0.175 = 4.825, the robot's grown front
        // 0.525: gap 4.3, closing at 0.6: TTC = 7.166667 s, P = (10 - 7.166667) / 9 =
        // 0.314815: decelerate.
        let a = assess(
            &mover(0.0, 0.0, 0.0, 1.0),
            &mover(5.0, 0.0, 0.0, 0.4),
            &params(),
        );
        assert_eq!(a.encounter, Encounter::Following);
        assert!(close(a.closing_speed, 0.6));
        assert!(close(a.ttc, 4.3 / 0.6));
        assert!(close(a.probability, 0.314_814_814_814_814_8));
        assert_eq!(a.action, Action::Decelerate);
        // At 1.4 it draws away: u_ro = (1 - 1.4) * 1 < 0, separating.
        let b = assess(
            &mover(0.0, 0.0, 0.0, 1.0),
            &mover(5.0, 0.0, 0.0, 1.4),
            &params(),
        );
        assert_eq!(b.encounter, Encounter::Separating);
        assert_eq!((b.probability, b.action), (0.0, Action::None));
        // A faster obstacle 5 behind at 1.6: its grown front -5 + 0.525 = -4.475, the robot's
        // grown rear -0.175: gap 4.3 at 0.6, TTC 7.166667 s; speed up rather than brake in
        // front of it.
        let c = assess(
            &mover(0.0, 0.0, 0.0, 1.0),
            &mover(-5.0, 0.0, 0.0, 1.6),
            &params(),
        );
        assert_eq!(c.encounter, Encounter::Following);
        assert!(close(c.ttc, 4.3 / 0.6));
        assert_eq!(c.action, Action::Accelerate);
    }

    #[test]
    fn probability_follows_figure_8() {
        let p = params();
        assert_eq!(probability_of_collision(10.0, &p), 0.0);
        assert_eq!(probability_of_collision(f64::INFINITY, &p), 0.0);
        assert_eq!(probability_of_collision(0.5, &p), 1.0);
        assert_eq!(probability_of_collision(0.0, &p), 1.0);
        assert!(close(probability_of_collision(5.5, &p), 0.5));
        assert!(close(probability_of_collision(1.0, &p), 1.0));
        assert!(close(probability_of_collision(9.0, &p), 1.0 / 9.0));
        assert_eq!(probability_of_collision(f64::NAN, &p), 1.0);
        // No band when the thresholds coincide.
        let q = DecisionParams {
            ttc_warning: 2.0,
            ttc_critical: 2.0,
            ..p
        };
        assert_eq!(probability_of_collision(1.9, &q), 1.0);
        assert_eq!(probability_of_collision(2.0, &q), 0.0);
    }

    #[test]
    fn coincident_vehicles_brake() {
        // Same pose and heading, speeds 1 and 0.5: reference points and centres coincide,
        // so the closing speed is |u⃗ - v⃗| = 0.5; the rectangles overlap now: TTC 0.
        let a = assess(
            &mover(1.0, 1.0, 0.0, 1.0),
            &mover(1.0, 1.0, 0.0, 0.5),
            &params(),
        );
        assert!(close(a.closing_speed, 0.5));
        assert_eq!(a.encounter, Encounter::Following);
        assert_eq!(a.ttc, 0.0);
        assert_eq!(a.action, Action::EmergencyBrake);
        // Same reference point, opposite headings: n̂ joins the centres (0.175, 0) and
        // (-0.175, 0), along which they move apart (u_ro = (2, 0) · (-1, 0) = -2); but they
        // overlap now, so this is no separation: TTC 0, brake.
        let b = assess(
            &mover(0.0, 0.0, 0.0, 1.0),
            &mover(0.0, 0.0, PI, 1.0),
            &params(),
        );
        assert!(close(b.closing_speed, -2.0));
        assert_eq!(b.encounter, Encounter::HeadOn);
        assert_eq!(b.ttc, 0.0);
        assert_eq!(b.action, Action::EmergencyBrake);
        // Same pose, crossing headings: the centres (1.175, 1) and (1, 1.175) differ.
        let c = assess(
            &mover(1.0, 1.0, 0.0, 1.0),
            &mover(1.0, 1.0, FRAC_PI_2, 1.0),
            &params(),
        );
        assert_eq!(c.encounter, Encounter::Crossing);
        assert_eq!((c.ttc, c.action), (0.0, Action::EmergencyBrake));
    }

    #[test]
    fn stationary_robot_in_the_way_is_not_ignored() {
        // The robot stands still (ct_r = INFINITY, so the paper's |ct_r - ct_i| is infinite)
        // across the path of an obstacle coming up along x = 0.175 at 1.4. Its grown front
        // -5 + 0.525 reaches the robot's grown side -0.225 after 4.25 / 1.4 = 3.035714 s:
        // TTC = 3.035714, P = (10 - 3.035714) / 9; the robot is inside the area, so it can
        // only get out forward: accelerate.
        let a = assess(
            &mover(0.0, 0.0, 0.0, 0.0),
            &mover(0.175, -5.0, FRAC_PI_2, 1.4),
            &params(),
        );
        assert_eq!(a.encounter, Encounter::Crossing);
        assert_eq!(a.ct_robot, f64::INFINITY);
        assert!(close(a.ttc, 4.25 / 1.4));
        assert!(close(a.probability, (10.0 - 4.25 / 1.4) / 9.0));
        assert_eq!(a.action, Action::Accelerate);
        // A stationary robot short of the area never reaches it.
        let b = assess(
            &mover(0.0, 0.0, 0.0, 0.0),
            &mover(3.0, -5.0, FRAC_PI_2, 1.4),
            &params(),
        );
        assert_eq!(b.encounter, Encounter::NoConflict);
    }

    // ---- brute force and properties -------------------------------------------------

    /// A tiny linear congruential generator (Knuth's MMIX constants).
    struct Lcg(u64);

    impl Lcg {
        fn next(&mut self) -> f64 {
            self.0 = self
                .0
                .wrapping_mul(6_364_136_223_846_793_005)
                .wrapping_add(1_442_695_040_888_963_407);
            (self.0 >> 11) as f64 / (1u64 << 53) as f64
        }
        fn range(&mut self, lo: f64, hi: f64) -> f64 {
            lo + (hi - lo) * self.next()
        }
    }

    /// A random pair: the robot at the origin, the obstacle within 12, shapes from small
    /// to long (up to 8 x 2), speeds from 0 to 2.5 (sometimes exactly 0), and a third of the
    /// obstacles at shallow angles (10° to 30° off the robot's heading or its opposite).
    fn random_pair(g: &mut Lcg) -> (Mover, Mover, DecisionParams) {
        let shape = |g: &mut Lcg| {
            let length = if g.next() < 0.5 {
                g.range(0.3, 1.0)
            } else {
                g.range(1.0, 8.0)
            };
            let width = g.range(0.2, 2.0);
            Footprint::new(length, width, g.range(0.0, length))
        };
        let speed = |g: &mut Lcg| {
            if g.next() < 0.1 {
                0.0
            } else {
                g.range(0.1, 2.5)
            }
        };
        let theta_r = g.range(-PI, PI);
        let robot = Mover::new(Pose2::new(0.0, 0.0, theta_r), speed(g), shape(g));
        let (dist, bearing) = (g.range(0.0, 12.0), g.range(-PI, PI));
        let theta_o = if g.next() < 0.33 {
            let off = g.range(10.5, 30.0).to_radians() * if g.next() < 0.5 { -1.0 } else { 1.0 };
            theta_r + off + if g.next() < 0.5 { PI } else { 0.0 }
        } else {
            g.range(-PI, PI)
        };
        let obstacle = Mover::new(
            Pose2::new(dist * bearing.cos(), dist * bearing.sin(), theta_o),
            speed(g),
            shape(g),
        );
        let margin = [0.0, 0.1, 0.3][(g.next() * 3.0) as usize % 3];
        let params = DecisionParams {
            safety_margin: margin,
            ..DecisionParams::default()
        };
        (robot, obstacle, params)
    }

    /// The rectangle of `m` grown by `margin` on every side, at time `t`: an independent
    /// construction through [`Footprint::corners_at`].
    fn grown_at(m: &Mover, margin: f64, t: f64) -> [Point2<f64>; 4] {
        let fp = m.footprint;
        let grown = Footprint::new(
            fp.length + 2.0 * margin,
            fp.width + 2.0 * margin,
            fp.rear_overhang + margin,
        );
        let h = m.pose.heading();
        grown.corners_at(&(m.pose.position() + h * (m.speed * t)), &h)
    }

    /// Separating-axis overlap depth of two rectangles given by their corners: positive
    /// when they overlap (the smallest overlap of the projections on the four edge
    /// normals), negative when a separating axis exists.
    fn overlap_depth(a: &[Point2<f64>; 4], b: &[Point2<f64>; 4]) -> f64 {
        let axes = [a[1] - a[0], a[3] - a[0], b[1] - b[0], b[3] - b[0]];
        let mut depth = f64::INFINITY;
        for axis in axes {
            let k: Vector2<f64> = axis.normalize();
            let proj = |c: &[Point2<f64>; 4]| {
                c.iter()
                    .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), p| {
                        let s = k.dot(&p.coords);
                        (lo.min(s), hi.max(s))
                    })
            };
            let ((alo, ahi), (blo, bhi)) = (proj(a), proj(b));
            depth = depth.min(ahi.min(bhi) - alo.max(blo));
        }
        depth
    }

    /// Point-in-strip (as a band): within the grown half-width of the centre line.
    fn in_strip(m: &Mover, margin: f64, q: &Point2<f64>) -> bool {
        let h = m.pose.heading();
        let n = Vector2::new(-h.y, h.x);
        n.dot(&(q - m.pose.position())).abs() <= 0.5 * m.footprint.width + margin + 1e-9
    }

    /// The sampled overlap of two grown movers over time: the separating-axis test of
    /// [`overlap_depth`] with the corners' projections computed once, since the headings
    /// (hence the axes) do not change and every projection moves linearly with time.
    type Interval = (f64, f64);

    struct Sampled {
        /// Per axis: both rectangles' projected intervals at t = 0 and their rates.
        axes: [(Interval, f64, Interval, f64); 4],
    }

    impl Sampled {
        fn new(r: &Mover, o: &Mover, margin: f64) -> Self {
            let (a, b) = (grown_at(r, margin, 0.0), grown_at(o, margin, 0.0));
            let (va, vb) = (r.pose.heading() * r.speed, o.pose.heading() * o.speed);
            let dirs = [a[1] - a[0], a[3] - a[0], b[1] - b[0], b[3] - b[0]];
            let axes = dirs.map(|d| {
                let k: Vector2<f64> = d.normalize();
                let proj = |c: &[Point2<f64>; 4]| {
                    c.iter()
                        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), p| {
                            let s = k.dot(&p.coords);
                            (lo.min(s), hi.max(s))
                        })
                };
                (proj(&a), k.dot(&va), proj(&b), k.dot(&vb))
            });
            Sampled { axes }
        }

        fn depth(&self, t: f64) -> f64 {
            self.axes
                .iter()
                .map(|&((alo, ahi), ra, (blo, bhi), rb)| {
                    (ahi + ra * t).min(bhi + rb * t) - (alo + ra * t).max(blo + rb * t)
                })
                .fold(f64::INFINITY, f64::min)
        }
    }

    #[test]
    fn brute_force_overlap_implies_risk() {
        // For random pairs, step both grown rectangles along their headings (dt = 0.01 s
        // over the warning horizon, 10 s) and test them for overlap on the four edge
        // normals. Whenever they overlap, the assessment must see a risk (P > 0, an
        // action); the exact contact interval must agree with the sampled overlaps; and the
        // TTC must not exceed the time to contact. Also count how often the paper's tests
        // alone (eq. 8's gate, |ct_r - ct_i| >= ttc_warning) would have said "no risk".
        let mut g = Lcg(0x5eed_0001);
        let (mut overlapping, mut now, mut lanes) = (0, 0, 0);
        let (mut gate_misses, mut ttc_misses, mut ttc_misses_moving) = (0, 0, 0);
        let configs = 4000;
        for i in 0..configs {
            // Nine pairs in ten apart at t = 0 (redrawn until they are).
            let (robot, obstacle, p) = loop {
                let (r, o, p) = random_pair(&mut g);
                let m = p.safety_margin;
                if i % 10 == 0 || overlap_depth(&grown_at(&r, m, 0.0), &grown_at(&o, m, 0.0)) < 0.0
                {
                    break (r, o, p);
                }
            };
            let a = assess(&robot, &obstacle, &p);
            let m = p.safety_margin;
            // The sampled check agrees with the plain one at t = 0.
            let sampled = Sampled::new(&robot, &obstacle, m);
            let plain = overlap_depth(&grown_at(&robot, m, 0.0), &grown_at(&obstacle, m, 0.0));
            assert!((sampled.depth(0.0) - plain).abs() < 1e-9);
            let mut first = None;
            for step in 0..=1000 {
                let t = step as f64 * 0.01;
                let depth = sampled.depth(t);
                let inside = a
                    .contact
                    .is_some_and(|c| t > c.entry + 1e-7 && t < c.exit - 1e-7);
                let outside = a
                    .contact
                    .is_none_or(|c| t < c.entry - 1e-7 || t > c.exit + 1e-7);
                assert!(
                    !(depth > 1e-9 && outside),
                    "overlap at t = {t} outside contact {:?}: {robot:?} {obstacle:?} {p:?}",
                    a.contact
                );
                assert!(
                    !(depth < -1e-9 && inside),
                    "contact {:?} but apart at t = {t}: {robot:?} {obstacle:?} {p:?}",
                    a.contact
                );
                if depth > 1e-9 && first.is_none() {
                    first = Some(t);
                }
            }
            let Some(t_first) = first else { continue };
            overlapping += 1;
            assert!(
                a.is_risky() && a.action != Action::None,
                "overlap at t = {t_first} but no risk: {a:?} {robot:?} {obstacle:?} {p:?}"
            );
            assert!(a.ttc <= a.contact.unwrap().entry + 1e-12);
            if t_first == 0.0 {
                // Already within the margins: not what the paper's tests are about.
                now += 1;
                continue;
            }
            if a.closing_speed <= 0.0 {
                gate_misses += 1;
            }
            let paper = (a.ct_robot - a.ct_obstacle).abs();
            if a.encounter == Encounter::Crossing && (paper.is_nan() || paper >= p.ttc_warning) {
                ttc_misses += 1;
                if robot.speed > 0.0 && obstacle.speed > 0.0 {
                    ttc_misses_moving += 1;
                }
            }
            if matches!(a.encounter, Encounter::HeadOn | Encounter::Following) {
                lanes += 1;
            }
        }
        eprintln!(
            "brute force: {configs} pairs, {overlapping} overlap within 10 s, {now} of them \
             already at t = 0; of the {} others ({lanes} in a lane) the paper's tests alone \
             would call {gate_misses} separating (eq. 8) and {ttc_misses} crossings no risk \
             (|ct_r - ct_i| >= 10 s or infinite; {ttc_misses_moving} with both moving)",
            overlapping - now
        );
        assert!(
            overlapping - now > 200,
            "too few pairs: {overlapping} - {now}"
        );
    }

    #[test]
    fn swapping_the_vehicles_swaps_their_numbers() {
        // For random pairs: swapping robot and obstacle swaps ct and the windows and keeps
        // the encounter, closing speed, contact, TTC, probability and the area's four points;
        // a crossing's area lies inside both strips.
        let mut g = Lcg(0x5eed_0002);
        let mut crossings = 0;
        for _ in 0..4000 {
            let (robot, obstacle, p) = random_pair(&mut g);
            let a = assess(&robot, &obstacle, &p);
            let b = assess(&obstacle, &robot, &p);
            let ctx = format!("{robot:?} {obstacle:?} {p:?}\n{a:?}\n{b:?}");
            assert_eq!(a.encounter, b.encounter, "{ctx}");
            assert!(same(a.closing_speed, b.closing_speed), "{ctx}");
            assert!(same(a.ttc, b.ttc), "{ctx}");
            assert!(same(a.probability, b.probability), "{ctx}");
            assert!(same(a.ct_robot, b.ct_obstacle), "{ctx}");
            assert!(same(a.ct_obstacle, b.ct_robot), "{ctx}");
            assert!(same_window(a.robot_window, b.obstacle_window), "{ctx}");
            assert!(same_window(a.obstacle_window, b.robot_window), "{ctx}");
            assert!(same_window(a.contact, b.contact), "{ctx}");
            assert_eq!(
                a.collision_area.is_some(),
                b.collision_area.is_some(),
                "{ctx}"
            );
            if let (Some(ca), Some(cb)) = (a.collision_area, b.collision_area) {
                for q in &ca {
                    let scale = q.coords.norm().max(1.0);
                    assert!(cb.iter().any(|r| (r - q).norm() < 1e-9 * scale), "{ctx}");
                }
            }
            if a.encounter == Encounter::Crossing {
                crossings += 1;
                let m = p.safety_margin;
                for q in &a.collision_area.unwrap() {
                    assert!(in_strip(&robot, m, q) && in_strip(&obstacle, m, q), "{ctx}");
                }
            }
        }
        assert!(crossings > 500, "too few crossings: {crossings}");
    }

    #[test]
    fn eq8_gate_alone_misses_a_cut_in() {
        // A 10-long robot (rear overhang 0) at the origin heading +x at 1; a small obstacle
        // at (1, -2) with velocity (3.5, 1.2) (speed 3.7, heading 18.9°). Relative to the
        // robot it moves by w = (2.5, 1.2) from d = (1, -2): d · w = 0.1 > 0, so eq. 8 gives
        // u_ro = -0.1 / √5 < 0, "separating", yet its path (1 + 2.5 t, -2 + 1.2 t) reaches the
        // robot's side (y ≈ -0.2) at x ≈ 4.7, along the robot's body.
        let robot = Mover::new(
            Pose2::new(0.0, 0.0, 0.0),
            1.0,
            Footprint::new(10.0, 0.25, 0.0),
        );
        let obstacle = mover(1.0, -2.0, 1.2f64.atan2(3.5), 3.7);
        let p = params();
        let a = assess(&robot, &obstacle, &p);
        assert!(close(a.closing_speed, -0.1 / 5f64.sqrt()));
        assert_ne!(a.encounter, Encounter::Separating);
        let c = a.contact.expect("a contact");
        let first = (0..=1000)
            .map(|i| i as f64 * 0.01)
            .find(|&t| overlap_depth(&grown_at(&robot, 0.1, t), &grown_at(&obstacle, 0.1, t)) > 0.0)
            .expect("the rectangles overlap");
        assert!((first - c.entry).abs() <= 0.01, "{first} vs {c:?}");
        assert!(a.ttc <= c.entry && a.is_risky());
        assert_ne!(a.action, Action::None);
    }

    #[test]
    fn centre_times_alone_miss_a_shallow_merge() {
        // A 20 x 1 robot (rear overhang 0) heading +x at 1 overtakes a slow small obstacle at
        // (10, -1.5) merging at 15° at 0.25. The centre lines cross at x = 10 + 1.5 / tan 15°
        // = 15.598: ct_r = 15.598 - 10 = 5.598 s, ct_i = (1.5 / sin 15° - 0.175) / 0.25 =
        // 22.48 s, so |ct_r - ct_i| = 16.9 s >= 10 s: the paper sees no risk. But relative to
        // the robot the obstacle drifts by (0.25 cos 15° - 1, 0.25 sin 15°) = (-0.759, 0.0647)
        // per second; its grown top corner (0.308 above its centre at y = -1.455) must climb
        // 0.547 to the robot's grown side y = -0.6: after about 8.45 s, at x ≈ 3.8, still
        // along the robot's body. The TTC becomes that time to contact: P > 0.
        let robot = Mover::new(
            Pose2::new(0.0, 0.0, 0.0),
            1.0,
            Footprint::new(20.0, 1.0, 0.0),
        );
        let obstacle = mover(10.0, -1.5, 15f64.to_radians(), 0.25);
        let p = params();
        let a = assess(&robot, &obstacle, &p);
        assert_eq!(a.encounter, Encounter::Crossing);
        let paper = (a.ct_robot - a.ct_obstacle).abs();
        assert!(paper > 16.8 && paper < 17.0, "{paper}");
        let c = a.contact.expect("a contact");
        assert!(c.entry > 8.3 && c.entry < 8.6, "{c:?}");
        assert!(close(a.ttc, c.entry));
        assert!(a.probability > 0.1 && a.probability < 0.2);
        assert_eq!(a.action, Action::Accelerate);
        let first = (0..=1000)
            .map(|i| i as f64 * 0.01)
            .find(|&t| overlap_depth(&grown_at(&robot, 0.1, t), &grown_at(&obstacle, 0.1, t)) > 0.0)
            .expect("the rectangles overlap");
        assert!((first - c.entry).abs() <= 0.01, "{first} vs {c:?}");
    }
}
