//! The decision algorithm of the dynamic phase (paper, section "Decision Algorithm",
//! eqs. 8-9 and Figs. 7-9; docs/method.md §4.1).
//!
//! When the robot senses a moving obstacle, [`assess`] decides whether the two are closing,
//! where their paths conflict, how much time separates them there, how likely a collision
//! is, and which action the local planner should take. Both vehicles are assumed to keep
//! their current heading and speed (Assumption 5 for the obstacle; for the robot this is
//! the paper's straight-line mode), and both are rectangles ([`Footprint`]).
//!
//! # Steps
//! 1. **Closing speed** (eq. 8): `u_ro = (u⃗ - v⃗_i) · n̂_ro`, `n̂_ro` the unit vector from the
//!    robot's reference point to the obstacle's. `u_ro <= 0` means the two are separating
//!    and no action is needed ([`Encounter::Separating`]), unless step 7 finds that their
//!    rectangles will touch anyway (see *Soundness*).
//! 2. **Collision area** (Fig. 7): each vehicle sweeps a *strip*, its footprint extended
//!    forward along its heading, `width + 2·safety_margin` wide, so the area already holds
//!    the safety margin. Two crossing strips meet in a parallelogram whose four corners are
//!    the paper's four collision points; its centre is the collision point `(cx, cy)`, the
//!    crossing of the two centre lines ([`Encounter::Crossing`]).
//! 3. **Times**: `ct_r`, `ct_i`, the times each footprint's centre needs to reach the
//!    projection of `(cx, cy)` on its heading, and the occupancy windows `[entry, exit]`
//!    during which each (margin-grown) footprint overlaps the area along its heading
//!    ([`Window`]), for the local planner.
//! 4. **TTC** (eq. 9): `TTC = |ct_r - ct_i|`; the two are said to collide when `TTC < δ`.
//! 5. **Probability** (Fig. 8): 1 below `ttc_critical`, 0 from `ttc_warning` on, linear in
//!    between (the paper's `(10 - TTC) / 9`), see [`probability_of_collision`].
//! 6. **Action** (paper, "Local Motion Planner"; docs/method.md §4.2): no risk → nothing;
//!    `TTC < ttc_critical` → emergency brake; in the warning band a head-on encounter
//!    (Fig. 9) is re-planned around, a following one is resolved by a speed change, and a
//!    crossing one by accelerating when the robot reaches the collision point first
//!    (`ct_r <= ct_i`) or is already in the area, by decelerating otherwise.
//! 7. **Contact** (this crate's addition, see *Soundness*): the exact time interval during
//!    which the two margin-grown rectangles overlap, from a swept separating-axis test on
//!    their four edge normals ([`Assessment::contact`]).
//!
//! # Choices where the paper leaves room
//! - **Safety margin on every side.** A vehicle's footprint is grown by `safety_margin` on
//!   all four sides: across (the strip's width, as above) and along (the windows use the
//!   grown front and rear, and the head-on gap loses `2·safety_margin`). So "the rectangles
//!   overlap" always means "they come closer than the margins allow".
//! - **The area is the intersection of the strips' infinite bands.** The part of it behind
//!   a vehicle's rear is kept when that vehicle is already inside it (its entry time is
//!   then 0). If the area lies wholly behind a vehicle, or ahead of a stationary one, that
//!   vehicle never reaches it: [`Encounter::NoConflict`].
//! - **Times.** `ct = (s_c - centre_offset) / speed`, clamped at 0 when the centre has
//!   already passed the collision point while the footprint is still in the area, and
//!   `INFINITY` at speed 0 (and `|ct_r - ct_i|` is `INFINITY` when either is). Speeds are
//!   non-negative (the robot drives forward only, eq. 1), inputs finite.
//! - **A robot already in the area.** In the warning band a crossing robot whose window
//!   has already begun (entry 0: its grown front is in the obstacle's strip) is told to
//!   accelerate even when the obstacle would reach the collision point first: stopping
//!   there would leave it in the obstacle's way, and it can only clear the strip forward.
//! - **Lanes** (docs/method.md §4.1, the shared lane). When the headings are
//!   parallel or anti-parallel within [`LANE_ANGLE_TOLERANCE`] (10°), the four-point
//!   construction is either impossible or gives an area many vehicle lengths long, whose
//!   centre says little about when the two meet. There the two share a
//!   lane if and only if their grown rectangles will touch: opposite headings are
//!   [`Encounter::HeadOn`] (Fig. 9), equal ones [`Encounter::Following`] (also when the
//!   obstacle comes from behind, overtaking). Their TTC is the *time to contact* (the gap
//!   between the facing ends minus `2·safety_margin`, over the closing speed along the lane,
//!   for exactly parallel tracks), and `ct_r = ct_i` = that time. The collision area is the
//!   rectangle, aligned with the lane (the bisector of the two headings), bounding both
//!   grown footprints at first contact: the lane's width (the union of the two strips
//!   across) times the stretch the two vehicles cover when they touch, which is what a
//!   detour must avoid (4.2 B). Lanes that do not touch (parallel tracks far apart, or not
//!   closing along the lane) are [`Encounter::NoConflict`]. An exact-parallel test
//!   `|sin| <= 1e-9` is the zero-tolerance limit of this rule; the tolerance exists because
//!   the robot follows a curved path and is never exactly anti-parallel to an obstacle that
//!   comes head-on along it (the paper's second experiment).
//! - **Following from behind.** In the warning band, a following encounter decelerates the
//!   robot when the obstacle is ahead of it (slower, being caught up), but accelerates it
//!   when the obstacle comes from behind: braking in front of a faster "fair player" that
//!   does not react would only hasten the contact.
//! - **Coincident reference points.** `n̂_ro` then joins the footprints' centres; if those
//!   coincide too, the two are treated as closing with `closing_speed = |u⃗ - v⃗_i|`, and
//!   since their rectangles overlap the TTC is 0 and the action an emergency brake.
//!
//! # Soundness
//! The paper's test misses collisions of extended vehicles in two ways, which the brute
//! force test of `assess.rs` exhibits on random configurations (and two unit tests on one
//! configuration each):
//! - eq. 8 looks at the reference points only: a long robot can see an obstacle's
//!   reference point recede while the obstacle cuts in across its front half;
//! - `|ct_r - ct_i|` compares the times to the *centre* of the area: for long vehicles
//!   crossing at a shallow angle the area is long, and the two can overlap at one end of it
//!   while their times to the centre differ by more than `ttc_warning`; likewise a
//!   stationary vehicle has `ct = INFINITY` even when the other drives into it.
//!
//! In that test's sample (4000 random pairs, long and short vehicles, a third at shallow
//! angles) 469 pairs come within the margins of each other later in the 10 s horizon; the
//! paper's tests alone would call 15 of them separating and 85 crossings without risk (24
//! of these with both vehicles moving, the rest with one standing still).
//!
//! So [`assess`] also computes the exact contact interval (step 7), and (a) does not report
//! *separating* when a contact lies ahead, and (b) lowers the TTC to the time until first
//! contact when that is smaller: `TTC = min(|ct_r - ct_i|, t_contact)`. The paper's number
//! is kept whenever it is the smaller (for the paper's own scenarios it is), so a collision
//! within the warning horizon always gives a probability above 0, and one within
//! `ttc_critical` always an emergency brake. The times `ct_r`, `ct_i` stay the paper's.
//!
//! # Cost
//! One `sin_cos` per vehicle and a few dozen flops; no allocation. [`assess`] is meant to
//! run every simulation step for every obstacle in view.

mod assess;
mod collision_area;
pub mod path_aware;

use std::fmt;

pub use assess::{assess, probability_of_collision, Assessment};
pub use path_aware::assess_along_path;

use crate::geometry::{Footprint, Pose2};

/// Half-angle (radians, 10°) of the cones around "same heading" and "opposite heading"
/// within which two vehicles are treated as sharing a lane rather than crossing (see the
/// module documentation, *Lanes*).
pub const LANE_ANGLE_TOLERANCE: f64 = 10.0 * std::f64::consts::PI / 180.0;

/// A vehicle as the decision algorithm sees it: where it is, where it goes, how fast, its
/// shape. The obstacle is a "fair player" (Assumption 5) that keeps `pose.theta` and
/// `speed`; the robot is assumed to do the same over the assessment (the paper's mode).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Mover {
    /// Reference point (middle of the rear axle) and heading.
    pub pose: Pose2,
    /// Speed along the heading (world units per second, >= 0).
    pub speed: f64,
    /// The vehicle's rectangle (Assumption 4: obstacles are rectangles too).
    pub footprint: Footprint,
    /// How fast its true velocity may depart from `speed` along `pose.theta` (world
    /// units per second²): 0 for a fair player (Assumption 5); for a mover whose
    /// velocity is an estimate, what the robot's passive-safety check allows for.
    pub accel_bound: f64,
}

impl Mover {
    /// A mover from its pose, speed and footprint, keeping its velocity (Assumption 5).
    pub const fn new(pose: Pose2, speed: f64, footprint: Footprint) -> Self {
        Mover {
            pose,
            speed,
            footprint,
            accel_bound: 0.0,
        }
    }

    /// The same mover, its velocity known only up to `accel_bound` (see the field).
    pub const fn with_accel_bound(self, accel_bound: f64) -> Self {
        Mover {
            accel_bound,
            ..self
        }
    }
}

/// Whether `obstacle`'s lane ahead of it (its width grown by `margin` on each side, from
/// its rear, less `margin`, on) meets the rectangle `footprint` at `pose`. A fair player
/// (Assumption 5) only ever occupies its lane.
pub fn in_lane_of(pose: &Pose2, footprint: &Footprint, obstacle: &Mover, margin: f64) -> bool {
    let u = obstacle.pose.heading();
    let n = parry2d_f64::na::Vector2::new(-u.y, u.x);
    let o = obstacle.pose.position();
    let half = 0.5 * obstacle.footprint.width + margin;
    let rear = -obstacle.footprint.rear_overhang - margin;
    let corners = footprint.corners(pose);
    let (lo, hi) = corners
        .iter()
        .map(|c| (c - o).dot(&n))
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), x| {
            (lo.min(x), hi.max(x))
        });
    let ahead = corners
        .iter()
        .map(|c| (c - o).dot(&u))
        .fold(f64::NEG_INFINITY, f64::max);
    lo <= half && hi >= -half && ahead >= rear
}

/// Thresholds of the decision algorithm, from the scenario's `decision` section.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DecisionParams {
    /// TTC at and above which an obstacle has no effect (seconds; ARCOS, paper: 10).
    pub ttc_warning: f64,
    /// TTC below which a collision is imminent and the robot brakes (seconds; paper: 1).
    pub ttc_critical: f64,
    /// eq. 9's `δ`: the two are said to collide when `TTC < delta` (seconds; paper: 1),
    /// and a predicted collision brakes at once, as an imminent one does: a `delta`
    /// above `ttc_critical` brakes earlier (more conservative).
    pub delta: f64,
    /// Clearance added on every side of each footprint (world units; default 0.1).
    pub safety_margin: f64,
}

impl DecisionParams {
    /// The thresholds of `scenario`'s `decision` section.
    pub fn of_scenario(scenario: &crate::scenario::Scenario) -> Self {
        let d = &scenario.decision;
        DecisionParams {
            ttc_warning: d.ttc_warning,
            ttc_critical: d.ttc_critical,
            delta: d.delta,
            safety_margin: d.safety_margin,
        }
    }
}

impl Default for DecisionParams {
    /// The paper's thresholds (10 s, 1 s, δ = 1 s) and the crate's default margin 0.1.
    fn default() -> Self {
        DecisionParams {
            ttc_warning: 10.0,
            ttc_critical: 1.0,
            delta: 1.0,
            safety_margin: 0.1,
        }
    }
}

/// What the local planner should do about one obstacle (paper, "Local Motion Planner";
/// docs/method.md §4.2). With several obstacles the most restrictive action wins.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Action {
    /// No risk (probability 0): keep driving the path at cruise speed.
    None,
    /// Speed up to leave the collision area before the obstacle arrives (4.2 A,
    /// `ct_r <= ct_i`, or the robot already in the area), or away from an obstacle closing
    /// from behind in the same lane.
    Accelerate,
    /// Slow down so the obstacle passes the collision area first (4.2 A, `ct_r > ct_i`),
    /// or behind a slower obstacle ahead.
    Decelerate,
    /// Plan a local detour around the collision area (4.2 B, head-on, Fig. 9).
    Replan,
    /// Collision imminent (`TTC < ttc_critical`) or predicted by eq. 9 (`TTC < delta`):
    /// maximum deceleration.
    EmergencyBrake,
}

impl Action {
    /// The action's name in reports: "none", "accelerate", "decelerate", "replan",
    /// "emergency_brake".
    pub const fn as_str(self) -> &'static str {
        match self {
            Action::None => "none",
            Action::Accelerate => "accelerate",
            Action::Decelerate => "decelerate",
            Action::Replan => "replan",
            Action::EmergencyBrake => "emergency_brake",
        }
    }
}

impl fmt::Display for Action {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

/// How the two vehicles' futures relate (which case of the algorithm applied).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Encounter {
    /// eq. 8's closing speed is `<= 0` and no contact lies ahead.
    Separating,
    /// Closing, but the strips never meet ahead of both vehicles (parallel tracks apart,
    /// the area behind one of them, a stationary vehicle short of it, or a shared lane
    /// without contact).
    NoConflict,
    /// The strips cross (Fig. 7): the paper's four-point collision area.
    Crossing,
    /// Sharing a lane with opposite headings (Fig. 9).
    HeadOn,
    /// Sharing a lane with the same heading: following or being overtaken.
    Following,
}

impl Encounter {
    /// The encounter's name in reports: "separating", "no_conflict", "crossing",
    /// "head_on", "following".
    pub const fn as_str(self) -> &'static str {
        match self {
            Encounter::Separating => "separating",
            Encounter::NoConflict => "no_conflict",
            Encounter::Crossing => "crossing",
            Encounter::HeadOn => "head_on",
            Encounter::Following => "following",
        }
    }
}

impl fmt::Display for Encounter {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

/// A time interval (seconds from now): when a vehicle's margin-grown footprint overlaps
/// the collision area along its heading, or when the two grown rectangles overlap.
/// `exit` may be `INFINITY` (a stationary vehicle inside the area stays there).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Window {
    /// First time of overlap (>= 0).
    pub entry: f64,
    /// Last time of overlap (> `entry`).
    pub exit: f64,
}

impl Window {
    /// Whether the two intervals share a moment: the local planner's test that the robot
    /// is not in the area while the obstacle is (docs/method.md §4.2 A).
    pub fn overlaps(&self, other: &Window) -> bool {
        self.entry < other.exit && other.entry < self.exit
    }

    /// The time between the two intervals, 0 when they overlap: the area's
    /// post-encroachment time, to which `|ct_r - ct_i|` reduces for point-like vehicles.
    pub fn gap(&self, other: &Window) -> f64 {
        (other.entry - self.exit)
            .max(self.entry - other.exit)
            .max(0.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_are_the_report_strings() {
        let actions = [
            (Action::None, "none"),
            (Action::Accelerate, "accelerate"),
            (Action::Decelerate, "decelerate"),
            (Action::Replan, "replan"),
            (Action::EmergencyBrake, "emergency_brake"),
        ];
        for (a, s) in actions {
            assert_eq!(a.as_str(), s);
            assert_eq!(a.to_string(), s);
        }
        let encounters = [
            (Encounter::Separating, "separating"),
            (Encounter::NoConflict, "no_conflict"),
            (Encounter::Crossing, "crossing"),
            (Encounter::HeadOn, "head_on"),
            (Encounter::Following, "following"),
        ];
        for (e, s) in encounters {
            assert_eq!(e.as_str(), s);
            assert_eq!(e.to_string(), s);
        }
    }

    #[test]
    fn default_params_are_the_papers() {
        let p = DecisionParams::default();
        assert_eq!(
            (p.ttc_warning, p.ttc_critical, p.delta, p.safety_margin),
            (10.0, 1.0, 1.0, 0.1)
        );
    }

    #[test]
    fn windows_overlap_and_gap() {
        let a = Window {
            entry: 1.0,
            exit: 3.0,
        };
        let b = Window {
            entry: 2.5,
            exit: f64::INFINITY,
        };
        let c = Window {
            entry: 4.0,
            exit: 5.0,
        };
        assert!(a.overlaps(&b) && b.overlaps(&a));
        assert!(!a.overlaps(&c));
        assert_eq!(a.gap(&b), 0.0);
        // [1, 3] and [4, 5] are 1 s apart, whichever comes first.
        assert_eq!(a.gap(&c), 1.0);
        assert_eq!(c.gap(&a), 1.0);
        // Touching intervals do not overlap.
        let d = Window {
            entry: 3.0,
            exit: 4.0,
        };
        assert!(!a.overlaps(&d));
    }
}
