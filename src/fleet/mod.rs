//! Several robots sharing one world (docs/fleet.md), the paper's future work. A fleet
//! ([`crate::scenario::Fleet`]) is planned together here: each robot's path by the
//! method, then a speed profile per robot in priority order that keeps `d_safe` from the
//! robots before it at every moment ([`together`]). Each robot's problem is a single
//! robot's [`crate::scenario::Scenario`], so every stage reads it as it reads a robot
//! alone.

pub mod alone;
pub mod manoeuvre;
mod order;
pub mod report;
pub mod reversing;
pub mod separation;
mod standoff;
pub mod timed;
pub mod together;

pub use alone::{simulate_alone, simulate_alone_cancellable, FleetRun};
pub use separation::{first_conflict, KnownMover, Occupant};
pub use timed::{Drive, Leg, SpeedProfile, TimedPath};
pub use together::{plan_together, plan_together_cancellable, FleetPlan, RobotPlan, DEPART_STEP};
