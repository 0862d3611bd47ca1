//! The tunables of the dynamic phase (docs/method.md §4): what counts as standing, how
//! often a failed search is tried again, and the motions the escape, detour and replan
//! searches try, each a field of the scenario's `sim` section with today's value as its
//! default, so that a study can sweep them. Each is relative to the robot's size or its
//! cruise speed where it is a length or a speed, so that a scenario in millimetres runs
//! as the same one in metres.

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

/// What counts as standing (docs/method.md §4, "standing"), one rule for the robot and
/// the movers it senses: a speed stands when it is below a fraction of the robot's
/// cruise speed.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields, default)]
pub struct Standing {
    /// The robot stands at speeds up to this fraction of cruise speed (a robot creeping
    /// on behind what blocks it is as stuck as one that stands). Default 0.05.
    #[schemars(extend("minimum" = 0.0))]
    pub robot: f64,
    /// A sensed mover stands below this fraction of cruise speed: the replan plans around
    /// it as a static obstacle, and the robot that would drive into it looks for a way
    /// past. Default 0.02.
    #[schemars(extend("minimum" = 0.0))]
    pub mover: f64,
    /// How long the robot stands with nothing threatening it before it looks for a way
    /// on (s), and how long it waits to look again when there is none. Default 1.
    #[schemars(extend("minimum" = 0.0))]
    pub stuck_time: f64,
}

impl Default for Standing {
    fn default() -> Self {
        Standing {
            robot: 0.05,
            mover: 0.02,
            stuck_time: 1.0,
        }
    }
}

/// The escape search (docs/method.md §4.4): the motions it tries, and when it tries again.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields, default)]
pub struct EscapeTunables {
    /// How long after a failed search the next may start (s). Default 0.25.
    #[schemars(extend("minimum" = 0.0))]
    pub retry: f64,
    /// The separation a way out keeps from every mover, in robot widths: a way out that
    /// grazes a mover is lost to the smallest deviation. An escape is let go only once a
    /// way out with twice this separation is kept without it. Default 0.1.
    #[schemars(extend("minimum" = 0.0))]
    pub way_out_gap: f64,
    /// Lateral offsets of the shifted routes, in robot widths, nearest first; each to
    /// either side. Default [1.4, 2.8, 4, 6].
    #[schemars(extend("minItems" = 1))]
    pub offsets: Vec<f64>,
    /// How far a turn-out drives on its arc before it stands, in robot lengths (turned by
    /// about 20° to 120° at the default steering limit). Default [0.8, 1.4, 2, 2.8].
    pub turn_out_arcs: Vec<f64>,
    /// Over how much of its route a turn-out's way back eases onto it, in robot lengths.
    /// Default [4, 7, 10].
    pub turn_out_back: Vec<f64>,
    /// A turn-out's arc curvature as a fraction of the bound (the way back has the rest).
    /// Default 0.95.
    #[schemars(extend("exclusiveMinimum" = 0.0, "maximum" = 1.0))]
    pub turn_out_curvature: f64,
    /// Lateral offsets of the sharp shifts (turning out on arcs and back parallel), in
    /// robot widths. Default [1.4, 2.8, 4].
    pub sharp_offsets: Vec<f64>,
    /// How long a sharp shift holds its offset, in robot lengths. Default [0, 4].
    pub sharp_holds: Vec<f64>,
    /// The curvatures of a sharp shift's arcs, as fractions of the bound: the sharpest
    /// first, then one that leaves room for the route's own bending. Default [0.95, 0.75].
    pub sharp_curvatures: Vec<f64>,
    /// Waits of the stop-and-go motions (s). Default [1, 2, 4].
    pub waits: Vec<f64>,
    /// The paces of the keep-pace escapes, as factors of a mover's speed along the robot's
    /// heading: a little faster opens the gap to a mover behind, a little slower to one
    /// ahead. Default [1.1, 0.9].
    pub pace_factors: Vec<f64>,
    /// Movers slower than this fraction of cruise speed along the robot's heading are not
    /// paced (standing behind them is among the escapes already). Default 0.05.
    #[schemars(extend("minimum" = 0.0))]
    pub pace_min: f64,
    /// How many robot lengths further back, one at a time, a race-and-stand escape may set
    /// its standing point short of what the race would run into. Default 3.
    pub race_back_offs: usize,
    /// How far (in robot widths) a new route's position at the robot's arc may be from the
    /// robot's: the resampling of a route spliced in, far below the smallest shift a route
    /// that does not start there is off by. Default 0.02.
    #[schemars(extend("minimum" = 0.0))]
    pub join_tolerance: f64,
}

impl Default for EscapeTunables {
    fn default() -> Self {
        EscapeTunables {
            retry: 0.25,
            way_out_gap: 0.1,
            offsets: vec![1.4, 2.8, 4.0, 6.0],
            turn_out_arcs: vec![0.8, 1.4, 2.0, 2.8],
            turn_out_back: vec![4.0, 7.0, 10.0],
            turn_out_curvature: 0.95,
            sharp_offsets: vec![1.4, 2.8, 4.0],
            sharp_holds: vec![0.0, 4.0],
            sharp_curvatures: vec![0.95, 0.75],
            waits: vec![1.0, 2.0, 4.0],
            pace_factors: vec![1.1, 0.9],
            pace_min: 0.05,
            race_back_offs: 3,
            join_tolerance: 0.02,
        }
    }
}

/// The detour (docs/method.md §4.2): when it is tried again and how hard.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields, default)]
pub struct DetourTunables {
    /// How long after a failed detour search for a mover the next one may start (s).
    /// Default 0.5.
    #[schemars(extend("minimum" = 0.0))]
    pub retry: f64,
    /// How far ahead of the robot's front the obstacle's lane stops, in robot lengths, so
    /// the detour has room to leave the lane. Default 5.
    #[schemars(extend("minimum" = 0.0))]
    pub clear_ahead: f64,
    /// The attempts, in order: the passing buffer in robot lengths, and multiples of the
    /// configured generations and population. Default [[2, 1, 1], [2, 3, 1], [2, 2, 2],
    /// [4, 2, 2], [2, 4, 2], [6, 3, 1]].
    pub attempts: Vec<(f64, usize, usize)>,
}

impl Default for DetourTunables {
    fn default() -> Self {
        DetourTunables {
            retry: 0.5,
            clear_ahead: 5.0,
            attempts: vec![
                (2.0, 1, 1),
                (2.0, 3, 1),
                (2.0, 2, 2),
                (4.0, 2, 2),
                (2.0, 4, 2),
                (6.0, 3, 1),
            ],
        }
    }
}

/// A new global path around what stands in the way (docs/method.md §4.4).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields, default)]
pub struct ReplanTunables {
    /// How much longer than the rest of its route a new path may be while the robot is
    /// still slowing down behind what blocks it (once it has stood a while, any length).
    /// Default 1.25.
    #[schemars(extend("minimum" = 0.0))]
    pub longer_before_stuck: f64,
    /// The searches, in multiples of the planner's generations and population: the
    /// scenario's first, then a larger one (a standing robot's start is a hard one).
    /// Default [[1, 1], [3, 2]].
    #[schemars(extend("minItems" = 1))]
    pub effort: Vec<(usize, usize)>,
    /// How much the seed of a replan's GA differs from the global plan's, per replan.
    /// Default 7919.
    pub seed_stride: u64,
    /// A robot standing closer than `d_safe` to an obstacle plans with this fraction of
    /// the room it has as the margin, unless the room is below `least_room`. Default 0.9.
    #[schemars(extend("exclusiveMinimum" = 0.0))]
    pub room_kept: f64,
    /// The least room, as a fraction of `d_safe`, a path may start with. Default 0.2.
    #[schemars(extend("minimum" = 0.0))]
    pub least_room: f64,
}

impl Default for ReplanTunables {
    fn default() -> Self {
        ReplanTunables {
            longer_before_stuck: 1.25,
            effort: vec![(1, 1), (3, 2)],
            seed_stride: 7_919,
            room_kept: 0.9,
            least_room: 0.2,
        }
    }
}
