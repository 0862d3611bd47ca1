//! The run's tunables, in one place (docs/method.md §4): how the routes are sampled, how
//! often a failed search is tried again, what counts as standing, and the motions the
//! escape, detour and replan searches try. Each is relative to the robot's size or its
//! cruise speed where it is a length or a speed, so that a scenario in millimetres runs
//! as the same one in metres.

/// Arc spacing of the route's samples, in units of the robot's smaller side (0.02 for the
/// default 0.25-wide robot): relative, so that a scenario in millimetres is sampled as the
/// same one in metres.
pub(super) const ROUTE_SPACING: f64 = 0.08;

/// How long after a failed detour search for a mover the next one may start (s).
pub(super) const DETOUR_RETRY: f64 = 0.5;

/// Lateral offsets of the shifted routes, in robot widths (0.35 to 1.5 for the default
/// 0.25-wide robot), nearest first; each to either side.
pub(super) const OFFSETS_IN_WIDTHS: [f64; 4] = [1.4, 2.8, 4.0, 6.0];

/// How long a shifted route holds its offset, in robot lengths; the last stands for "as
/// long as the route allows" (back just before the goal).
pub(super) const HOLDS_IN_LENGTHS: [f64; 3] = [4.0, 12.0, f64::INFINITY];

/// How far a turn-out drives on its arc before it stands, in robot lengths (turned by
/// about 20° to 120° at the default steering limit).
pub(super) const TURN_OUT_ARCS_IN_LENGTHS: [f64; 4] = [0.8, 1.4, 2.0, 2.8];

/// Over how much of its route a turn-out's way back eases onto it, in robot lengths.
pub(super) const TURN_OUT_BACK_IN_LENGTHS: [f64; 3] = [4.0, 7.0, 10.0];

/// A turn-out's arc curvature as a fraction of the bound (the way back has the rest).
pub(super) const TURN_OUT_CURVATURE: f64 = 0.95;

/// Lateral offsets of the sharp shifts (turning out on arcs and back parallel), in robot
/// widths.
pub(super) const SHARP_OFFSETS_IN_WIDTHS: [f64; 3] = [1.4, 2.8, 4.0];

/// How long a sharp shift holds its offset, in robot lengths.
pub(super) const SHARP_HOLDS_IN_LENGTHS: [f64; 2] = [0.0, 4.0];

/// The curvatures of a sharp shift's arcs, as fractions of the bound: the sharpest
/// first, then one that leaves room for the route's own bending.
pub(super) const SHARP_CURVATURES: [f64; 2] = [0.95, 0.75];

/// Waits of the stop-and-go motions (s).
pub(super) const WAITS: [f64; 3] = [1.0, 2.0, 4.0];

/// The paces of the keep-pace escapes, as factors of a mover's speed along the robot's
/// heading: a little faster opens the gap to a mover behind, a little slower to one
/// ahead.
pub(super) const PACE_FACTORS: [f64; 2] = [1.1, 0.9];

/// Movers slower than this fraction of cruise speed along the robot's heading are not
/// paced (standing behind them is among the escapes already).
pub(super) const PACE_MIN_IN_CRUISE: f64 = 0.05;

/// How many robot lengths further back, one at a time, a race-and-stand escape may set
/// its standing point short of what the race would run into.
pub(super) const RACE_BACK_OFFS: usize = 3;

/// How long after a failed search the next may start (s).
pub(super) const ESCAPE_RETRY: f64 = 0.25;

/// Speeds below this fraction of cruise speed count as standing (a robot creeping on
/// behind what blocks it is as stuck as one that stands).
pub(super) const STANDING: f64 = 0.05;

/// How long the robot stands with nothing threatening it before it looks for a way on
/// (s), and how long it waits to look again when there is none.
pub(super) const STUCK_TIME: f64 = 1.0;

/// The separation a way out keeps from every mover, in robot widths: a way out that
/// grazes a mover is lost to the smallest deviation. An escape is let go only once a
/// way out with twice this separation is kept without it (hysteresis).
pub(super) const WAY_OUT_GAP_IN_WIDTHS: f64 = 0.1;

/// How far (in robot widths) a new route's position at the robot's arc may be from the
/// robot's: the resampling of a route spliced in (a few ten-thousandths of a width), far
/// below the smallest shift (1.4 widths) a route that does not start there is off by.
pub(super) const JOIN_TOLERANCE: f64 = 0.02;

/// Movers slower than this fraction of cruise speed count as standing for the replan.
pub(super) const STATIONARY: f64 = 0.02;

/// How much longer than the rest of its route a new path may be while the robot is
/// still slowing down behind what blocks it (once it has stood a while, any length).
pub(super) const LONGER_BEFORE_STUCK: f64 = 1.25;

/// The search of a replan, in multiples of the planner's generations and population:
/// the scenario's first, then a larger one (a standing robot's start is a hard one: its
/// heading is fixed, often towards what blocks it).
pub(super) const REPLAN_EFFORT: [(usize, usize); 2] = [(1, 1), (3, 2)];

/// How much the seed of a replan's GA differs from the global plan's, per replan (each
/// replan its own stream of random numbers, the same in every run of the scenario).
pub(super) const SEED_STRIDE: u64 = 7_919;

/// A robot standing closer than `d_safe` to an obstacle plans with this fraction of the
/// room it has as the margin,
pub(super) const ROOM_KEPT: f64 = 0.9;

/// unless the room is below this fraction of `d_safe`: no path starts that close.
pub(super) const LEAST_ROOM: f64 = 0.2;

/// How far ahead of the robot's front the obstacle's lane stops, in robot lengths, so the
/// detour has room to leave the lane.
pub(super) const CLEAR_AHEAD_LENGTHS: f64 = 5.0;

/// The detour attempts, in order: (passing buffer in robot lengths, multiples of the
/// configured generations, multiples of the configured population).
pub(super) const DETOUR_ATTEMPTS: [(f64, usize, usize); 6] = [
    (2.0, 1, 1),
    (2.0, 3, 1),
    (2.0, 2, 2),
    (4.0, 2, 2),
    (2.0, 4, 2),
    (6.0, 3, 1),
];
