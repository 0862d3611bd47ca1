//! What a plan is worth.

use serde::Serialize;

/// What a plan is worth, after OMPL's `PlannerStatus`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum PlanStatus {
    /// A feasible path: every constraint holds (also when the time limit ended the search
    /// early; a warning says so).
    Exact,
    /// No feasible path was found; the best infeasible one is returned with its violations.
    Approximate,
    /// The start pose violates the clearance bound (e.g. it lies in a virtual obstacle).
    InvalidStart,
    /// The goal pose violates the clearance bound.
    InvalidGoal,
    /// The time limit ended the search before any feasible path was found; the best
    /// infeasible one so far is returned with its violations.
    Timeout,
}

impl PlanStatus {
    /// The status's name in results and files.
    pub fn as_str(&self) -> &'static str {
        match self {
            PlanStatus::Exact => "exact",
            PlanStatus::Approximate => "approximate",
            PlanStatus::InvalidStart => "invalid_start",
            PlanStatus::InvalidGoal => "invalid_goal",
            PlanStatus::Timeout => "timeout",
        }
    }
}
