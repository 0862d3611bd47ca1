//! The data each kind of event carries (see [`super::event`]): the speed commands and
//! why they were taken, why a detour failed, the routes planned, the escapes taken, why
//! the robot resumed, and the record of a contact found unavoidable.

use crate::local::Rate;

/// What an [`Event`] records: the kinds a user filters on (their names in JSON, Python
/// and the CLI). The data of each is in [`super::event::What`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum EventKind {
    /// A moving obstacle came into sensor range.
    Detected,
    /// The decision algorithm's action for an obstacle changed.
    Assessed,
    /// The robot speeds up.
    Accelerate,
    /// The robot slows down.
    Decelerate,
    /// The robot keeps its speed until cruising is safe again.
    Hold,
    /// The robot brakes at its hardest.
    EmergencyBrake,
    /// The passive-safety check overrides the command: one more step of it would leave
    /// the robot unable to stop before touching a sensed mover.
    SafetyBrake,
    /// Contact while moving cannot be avoided any more by braking: logged before it.
    Unavoidable,
    /// Neither braking to rest nor driving on keeps clear of a mover: the robot takes
    /// an escape (a shift to one side, a speed) that does.
    Escape,
    /// A detour was planned and is driven, or a new global path around standing
    /// obstacles was planned (or found to be missing): see [`Replanned`].
    Replan,
    /// Back to cruise speed, back on the global path, or a guard lets go: see
    /// [`ResumeWhy`].
    Resume,
    /// An obstacle no longer threatens the robot.
    Cleared,
    /// The robot touched an obstacle.
    Collision,
    /// A fleet robot begins a leg of its way: backing, or forward along its path.
    Leg,
    /// A fleet robot in a standoff takes a schedule planned together.
    Schedule,
    /// The robot reached the goal.
    Goal,
    /// `t_max` passed.
    Timeout,
}

impl EventKind {
    /// The name used in JSON, Python and the CLI.
    pub fn as_str(self) -> &'static str {
        match self {
            EventKind::Detected => "detected",
            EventKind::Assessed => "assessed",
            EventKind::Accelerate => "accelerate",
            EventKind::Decelerate => "decelerate",
            EventKind::Hold => "hold",
            EventKind::EmergencyBrake => "emergency_brake",
            EventKind::SafetyBrake => "safety_brake",
            EventKind::Unavoidable => "unavoidable",
            EventKind::Escape => "escape",
            EventKind::Replan => "replan",
            EventKind::Resume => "resume",
            EventKind::Cleared => "cleared",
            EventKind::Collision => "collision",
            EventKind::Leg => "leg",
            EventKind::Schedule => "schedule",
            EventKind::Goal => "goal",
            EventKind::Timeout => "timeout",
        }
    }
}

/// A speed command as it was logged: the rate applied (and the formula's, where one
/// gave it), or the speed held.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum SpeedCommand {
    /// Speed up at this rate.
    Accelerate(Rate),
    /// Slow down at this (positive) rate.
    Decelerate(Rate),
    /// Brake at `max_decel`.
    EmergencyBrake {
        /// The deceleration (positive).
        max_decel: f64,
    },
    /// Keep the speed the robot has.
    Hold {
        /// The speed kept.
        speed: f64,
    },
    /// Back to cruise speed.
    Cruise,
}

impl SpeedCommand {
    pub(super) fn kind(&self) -> EventKind {
        match self {
            SpeedCommand::Accelerate(_) => EventKind::Accelerate,
            SpeedCommand::Decelerate(_) => EventKind::Decelerate,
            SpeedCommand::EmergencyBrake { .. } => EventKind::EmergencyBrake,
            SpeedCommand::Hold { .. } => EventKind::Hold,
            SpeedCommand::Cruise => EventKind::Resume,
        }
    }

    pub(super) fn name(&self) -> &'static str {
        match self {
            SpeedCommand::Cruise => "cruise",
            other => other.kind().as_str(),
        }
    }

    /// The acceleration it applies (negative braking), where it sets one.
    pub(super) fn acceleration(&self) -> Option<f64> {
        match self {
            SpeedCommand::Accelerate(r) => Some(r.applied),
            SpeedCommand::Decelerate(r) => Some(-r.applied),
            SpeedCommand::EmergencyBrake { max_decel } => Some(-max_decel),
            SpeedCommand::Hold { .. } => Some(0.0),
            SpeedCommand::Cruise => None,
        }
    }

    /// What the paper's formula gave, signed as the acceleration.
    pub(super) fn formula(&self) -> Option<f64> {
        match self {
            SpeedCommand::Accelerate(r) => r.formula,
            SpeedCommand::Decelerate(r) => r.formula.map(|f| -f),
            _ => None,
        }
    }
}

/// Why a speed command was logged.
#[derive(Debug, Clone, PartialEq)]
pub enum SpeedCause {
    /// The decision algorithm's combined command changed.
    Decision,
    /// A detour was asked for and none could be driven: the speed command stands.
    NoDetour(DetourFailure),
    /// A detour was asked for and not needed: driving on along the route at this speed
    /// keeps the safety margin from every sensed mover.
    RouteSuffices {
        /// The speed that keeps it.
        speed: f64,
    },
    /// A fleet robot holds short of its goal, which another robot's route still crosses
    /// (docs/fleet.md, the arrival rule): it stops before this arc of its route.
    ArrivalHeld {
        /// The arc it stops before.
        stop_at: f64,
    },
    /// A fleet robot holds short of another's route ahead, which comes first (docs/fleet.md,
    /// the rule of the way): it stops before this arc of its route.
    GivesWay {
        /// The arc it stops before.
        stop_at: f64,
    },
    /// A fleet robot on a schedule planned together holds short of where another robot
    /// on it is yet to pass first (docs/fleet.md, the schedule's order): it stops before
    /// this arc of its leg.
    KeepsOrder {
        /// The arc it stops before.
        stop_at: f64,
    },
}

/// Why a detour was not driven.
#[derive(Debug, Clone, PartialEq)]
pub enum DetourFailure {
    /// The obstacle was no longer there.
    Vanished,
    /// The robot is too close to leave the obstacle's line.
    TooClose,
    /// No point of the global path to rejoin lies beyond the obstacle.
    NoRejoin,
    /// The local planner found no feasible detour.
    Infeasible {
        /// The planner's reason.
        reason: String,
    },
    /// The detour would take away the way out the route keeps.
    NoWayOut,
    /// The detour would meet a sensed mover.
    Meets {
        /// The mover it would meet.
        obstacle: usize,
        /// Whether that is the obstacle the detour was for.
        own: bool,
    },
}

impl DetourFailure {
    /// The failure's name in JSON.
    pub fn as_str(&self) -> &'static str {
        match self {
            DetourFailure::Vanished => "vanished",
            DetourFailure::TooClose => "too_close",
            DetourFailure::NoRejoin => "no_rejoin",
            DetourFailure::Infeasible { .. } => "infeasible",
            DetourFailure::NoWayOut => "no_way_out",
            DetourFailure::Meets { .. } => "meets_mover",
        }
    }
}

/// A new route planned on the way.
#[derive(Debug, Clone, PartialEq)]
pub enum Replanned {
    /// A detour around the obstacle's lane, spliced into the route.
    Detour {
        /// Its control points.
        control_points: usize,
        /// Its length.
        length: f64,
        /// How long planning it took (ms).
        planning_ms: f64,
    },
    /// A new global path around the standing movers `around`.
    GlobalPath {
        /// The standing movers, planned around as static obstacles.
        around: Vec<usize>,
        /// Its control points.
        control_points: usize,
        /// Its length.
        length: f64,
        /// How long planning it took (ms).
        planning_ms: f64,
        /// The margin kept from obstacles where the robot stood closer than `d_safe`.
        kept: Option<f64>,
        /// The scenario's `d_safe`.
        d_safe: f64,
    },
    /// No new global path around the standing movers `around`.
    NoGlobalPath {
        /// The standing movers.
        around: Vec<usize>,
        /// Why.
        failure: GlobalPathFailure,
        /// The margin the search kept, where the robot stood closer than `d_safe`.
        kept: Option<f64>,
        /// The scenario's `d_safe`.
        d_safe: f64,
    },
}

/// Why no new global path was found.
#[derive(Debug, Clone, PartialEq)]
pub enum GlobalPathFailure {
    /// The robot stands too close to an obstacle to start a path.
    TooClose {
        /// Its clearance.
        room: f64,
    },
    /// The planner found none.
    NotFound {
        /// The planner's reason.
        reason: String,
    },
}

/// The route an escape drives on.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Manoeuvre {
    /// Its own route.
    OnRoute,
    /// Its own route, on past the threat, standing short of what the drive would run into.
    Race,
    /// A copy of the route shifted sideways and back.
    Shift {
        /// Signed offset (left positive).
        offset: f64,
        /// How long the offset is held.
        hold: f64,
        /// Whether it turns out on arcs at the steering limit.
        sharp: bool,
    },
    /// Out of the route's line on an arc, standing, then back.
    TurnOut {
        /// Whether to the left.
        left: bool,
        /// The arc's length.
        over: f64,
    },
}

/// Why an escape was taken.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum EscapeWhy {
    /// A mover would leave the robot no way out.
    Threat,
    /// Something stands in the robot's way: how long it stood (`None`: it was slowing
    /// down behind it).
    Unblock {
        /// How long it stood (s).
        stood: Option<f64>,
    },
    /// No escape keeps clear, and braking now can be touched while the robot moves:
    /// the trap rule's motion, on which every contact finds it at rest.
    Trap,
}

/// Why the robot resumed (besides the speed commands, which carry their own cause).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ResumeWhy {
    /// The detour ended: back on the global path.
    RejoinedGlobalPath,
    /// Stopping in time is possible again: the safety brake lets go.
    SafetyBrakeReleased,
    /// A way out is kept without the escape: the decision algorithm drives again.
    EscapeReleased,
    /// A way out exists again: the encounter is no longer unavoidable.
    WayOutAgain,
    /// An escape exists: the encounter is no longer unavoidable.
    EscapeExists,
}

impl ResumeWhy {
    pub(super) fn as_str(self) -> &'static str {
        match self {
            ResumeWhy::RejoinedGlobalPath => "rejoined_global_path",
            ResumeWhy::SafetyBrakeReleased => "safety_brake_released",
            ResumeWhy::EscapeReleased => "escape_released",
            ResumeWhy::WayOutAgain => "way_out_again",
            ResumeWhy::EscapeExists => "escape_exists",
        }
    }
}

/// A contact while moving that the method found it could not avoid, before it came.
#[derive(Debug, Clone, PartialEq)]
pub struct Unavoidable {
    /// When it was found (s).
    pub t: f64,
    /// The mover that would touch the robot.
    pub obstacle: usize,
    /// In how long (s).
    pub within: f64,
    /// What was tried.
    pub cause: UnavoidableCause,
}

/// What could not keep a contact off.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum UnavoidableCause {
    /// Braking at the hardest at once is still hit while moving.
    BrakingHitWhileMoving,
    /// On a staging move (a reversing leg, or a turn's forward move), the robot has no
    /// escape: braking leaves it standing where the mover would touch it.
    Backing,
    /// Driving a schedule planned together, the robot has no escape: braking leaves it
    /// standing where the mover would touch it.
    OnSchedule,
    /// No escape keeps clear of every sensed mover.
    NoEscape {
        /// The widest shift tried, to either side.
        widest_shift: f64,
        /// The fastest speed tried.
        max_speed: f64,
    },
}

impl Unavoidable {
    /// The cause's name in JSON.
    pub fn cause_str(&self) -> &'static str {
        match self.cause {
            UnavoidableCause::BrakingHitWhileMoving => "braking_hit_while_moving",
            UnavoidableCause::Backing => "backing",
            UnavoidableCause::OnSchedule => "on_schedule",
            UnavoidableCause::NoEscape { .. } => "no_escape",
        }
    }
}
