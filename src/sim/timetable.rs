//! Where a robot on a schedule planned together is due (docs/fleet.md, "a standoff
//! broken"), leg by leg: what it tracks and what it shares of its schedule.

use std::sync::Arc;

/// Where along a leg the robot is due at time `t` (the run's clock), on a schedule
/// planned together (`schedule.rs`): its arc from the leg's start and its speed; `(0, 0)`
/// before the leg departs, its length at rest after it arrives. Shared: the robot drives
/// by it, and the others read from it how far on it may be (`driven.rs`).
#[derive(Clone)]
pub(crate) struct Timetable(Arc<dyn Fn(f64) -> (f64, f64) + Send + Sync>);

impl Timetable {
    /// The timetable `due`.
    pub(crate) fn new(due: impl Fn(f64) -> (f64, f64) + Send + Sync + 'static) -> Self {
        Timetable(Arc::new(due))
    }

    /// The arc and speed the robot is due at at time `t`.
    pub(crate) fn at(&self, t: f64) -> (f64, f64) {
        (self.0)(t)
    }
}

impl std::fmt::Debug for Timetable {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("Timetable")
    }
}
