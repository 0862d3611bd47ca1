//! What the robot keeps of each mover it has sensed: one record per mover, read and
//! written only by the run that owns it. Nothing in it comes from a mover's future.

use crate::decision::{Action, Mover};

/// The robot's memory of one mover.
#[derive(Debug, Clone, Default)]
pub(super) struct MoverMemory {
    /// Whether it has come into sensor range yet (a `detected` event once).
    pub(super) detected: bool,
    /// The decision algorithm's last action for it (an `assessed` event when it changes).
    pub(super) last_action: Option<Action>,
    /// Whether it was a risk (probability above 0) and is not yet cleared.
    pub(super) risky: bool,
    /// Whether the robot brakes for it until it is clear.
    pub(super) held: bool,
    /// The time before which no new detour is searched for it (one failed search is not
    /// repeated every step).
    pub(super) detour_retry: f64,
    /// When the robot last sensed it and as what (a tracker's track).
    pub(super) track: Option<(f64, Mover)>,
    /// Whether the path being driven was planned around it standing, as a static
    /// obstacle: while it stands, nothing is decided for it.
    pub(super) planned_around: bool,
}
