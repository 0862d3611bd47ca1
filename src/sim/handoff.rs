//! The typed hand-offs between the stages of one step (docs/method.md §4, "one step"):
//! what perception senses ([`Sensed`]), what the decision decides ([`Decision`]), what
//! carrying it out makes of it ([`Carried`]), and what each guard returns ([`Guarded`],
//! with its [`Override`]). The stages compute them from the state without changing it;
//! the executor (`execute.rs`) applies them, in the step's order, and records the events.

use super::event::{Event, What};
use super::event_data::{Manoeuvre, Unavoidable};
use super::memory::MoverMemory;
use super::result::LocalPath;
use super::sensing::{Perception, Sensor};
use super::state::{Escape, Replan};
use crate::decision::{Assessment, Mover};
use crate::local::Command;
use crate::path::Route;

/// An event at `t` about `obstacle`, with its assessment where it has one.
pub(super) fn event(t: f64, obstacle: Option<usize>, a: Option<&Assessment>, what: What) -> Event {
    Event {
        t,
        obstacle,
        ttc: a.map(|a| a.ttc),
        probability: a.map(|a| a.probability),
        what,
    }
}

/// What the robot senses this step: the perception every later stage reads, and the
/// sensor's and the tracks' new state.
pub(super) struct Sensed {
    pub(super) perception: Perception,
    pub(super) sensor: Sensor,
    /// The movers sensed in range, with when and as what (their tracks from now on).
    pub(super) tracks: Vec<(usize, (f64, Mover))>,
}

/// The decision stage's result: the speed commands of every mover in range combined, the
/// detour asked for (the combined command its fallback), and what the robot now keeps of
/// every mover, with the events and assessments to record.
pub(super) struct Decision {
    /// The speed commands combined, the most restrictive one.
    pub(super) command: Command,
    /// The obstacle a detour is asked for, checked against every mover before it is taken;
    /// `command` stands where none is found.
    pub(super) detour: Option<usize>,
    /// The memory of every mover after this step's decisions.
    pub(super) memory: Vec<MoverMemory>,
    /// The detour being driven, where the decision keeps it (a change of speed may break
    /// the check it was taken on).
    pub(super) detour_for: Option<(usize, f64)>,
    /// Every mover assessed, in order.
    pub(super) assessments: Vec<(usize, Assessment)>,
    pub(super) events: Vec<Event>,
}

impl Decision {
    /// The command asked for: the detour, or else the speed command.
    pub(super) fn asked(&self) -> Command {
        match self.detour {
            Some(obstacle) => Command::Detour { obstacle },
            None => self.command,
        }
    }
}

/// A detour planned and checked: the route it makes, where it ends, and what it records.
pub(super) struct DetourTaken {
    pub(super) route: Route,
    /// The obstacle it is for and the route arc where it ends.
    pub(super) detour_for: (usize, f64),
    pub(super) local_path: LocalPath,
}

/// The decision carried out: the command to drive, and what changes with it.
pub(super) struct Carried {
    pub(super) command: Command,
    /// The obstacle a detour was asked for and the route drives on past (see
    /// [`super::state::RobotState::route_kept`]).
    pub(super) route_kept: Option<usize>,
    /// The detour taken, if one was.
    pub(super) detour: Option<DetourTaken>,
    /// The obstacle no detour was found for: the next search waits until the time given,
    /// and whether the robot brakes for it until it is clear.
    pub(super) no_detour: Option<(usize, f64, bool)>,
    pub(super) events: Vec<Event>,
}

/// What a replan tried, as the record keeps it (see [`super::replan`]).
pub(super) struct ReplanRecord {
    /// The attempt to remember (none where the path was planned but could not be driven
    /// yet: it is tried again when the movers allow).
    pub(super) tried: Option<Replan>,
    pub(super) events: Vec<Event>,
    pub(super) local_path: Option<LocalPath>,
    /// The movers the new path was planned around, standing.
    pub(super) planned_around: Vec<usize>,
}

/// What a guard does to the step's acceleration, and what changes with it.
#[derive(Debug, Clone, PartialEq)]
pub(super) enum Override {
    /// The acceleration stands.
    Keep,
    /// Passive safety holds (docs/method.md §4.3): the acceleration stands, and a
    /// safety brake held until now is released.
    Safe,
    /// The passive-safety brake (docs/method.md §4.3): the hardest braking for
    /// `obstacle`, whose contact comes `within` seconds of braking one step later.
    SafetyBrake {
        obstacle: usize,
        overridden: f64,
        within: f64,
    },
    /// The escape being driven goes on.
    KeepEscape,
    /// A new escape from a threat (docs/method.md §4.4), on `route` where it leaves the
    /// route driven.
    Escape {
        escape: Escape,
        route: Option<Route>,
        manoeuvre: Manoeuvre,
    },
    /// No escape from the threat: the trap rule, standing (or driving `motion`, on
    /// which every contact finds the robot at rest, where braking now can be touched
    /// while it moves), and no new search before `retry`; `unavoidable` to flag (the
    /// executor keeps the run's first flag).
    Trapped {
        unavoidable: Unavoidable,
        retry: f64,
        motion: Option<Escape>,
    },
    /// A threat before the next search may start: the robot stands if it is trapped.
    Wait,
    /// No way on for the robot held back: none is looked for before `until`.
    Delay { until: f64 },
    /// A motion that gets the robot going again, past `blocker` (on `route` where it
    /// leaves the route driven), after standing for `stood`.
    Unblock {
        escape: Escape,
        route: Option<Route>,
        manoeuvre: Manoeuvre,
        blocker: usize,
        stood: Option<f64>,
    },
    /// A new global path: the route driven and the one detours rejoin from then on,
    /// driven by `escape` where it keeps clear, else stood on until `retry`.
    NewRoute {
        route: Route,
        escape: Option<Escape>,
        retry: Option<f64>,
    },
}

/// A guard's result: the acceleration after it, its override, and what it found on the
/// way, in the order the executor applies it.
#[derive(Debug)]
pub(super) struct Guarded {
    pub(super) a: f64,
    /// The encounter found unavoidable, for the executor to flag unless the run is (the passive
    /// guard: braking cannot keep a mover off).
    pub(super) unavoidable: Option<Unavoidable>,
    /// The escape driven until now, let go: the mover it was for, and whether the threat
    /// is over (its release is logged).
    pub(super) let_go: Option<(usize, bool)>,
    /// Whether the robot has a way out: not trapped, any `unavoidable` flag withdrawn.
    pub(super) way_out: bool,
    /// A replan tried on the way, whatever the override.
    pub(super) replan: Option<ReplanRecord>,
    pub(super) over: Override,
}

impl Guarded {
    /// `a` with `over`, nothing else found.
    pub(super) fn of(a: f64, over: Override) -> Self {
        Guarded {
            a,
            unavoidable: None,
            let_go: None,
            way_out: false,
            replan: None,
            over,
        }
    }
}

impl std::fmt::Debug for ReplanRecord {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ReplanRecord")
            .field("tried", &self.tried)
            .field("events", &self.events)
            .field("planned_around", &self.planned_around)
            .finish()
    }
}
