//! The outcome of a planning query and its JSON.

use serde::Serialize;
use serde_json::Value;

use super::PlanStatus;
use crate::ga::GenerationStats;
use crate::path::{EvaluatedPath, PathLimits, PathRecord};
use crate::scenario::PlannerMode;

/// One GA run of a query.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Attempt {
    /// Control points `K` of its paths.
    pub control_points: usize,
    /// Its seed.
    pub seed: u64,
    /// Generations run after the initial population.
    pub generations: usize,
    /// Chromosomes scored.
    pub evaluations: usize,
    /// What its best path was worth.
    pub status: PlanStatus,
}

/// The outcome of a planning query.
#[derive(Debug, Clone)]
pub struct PlanResult {
    /// What the path is worth.
    pub status: PlanStatus,
    /// Why, in words, when the status is not `Exact`.
    pub reason: Option<String>,
    /// The best path found, evaluated in full; `None` for an invalid start or goal.
    pub path: Option<EvaluatedPath>,
    /// The planner that found it (`Paper` also for a path adopted from elsewhere, which
    /// no GA searched: its `attempts` are empty).
    pub mode: PlannerMode,
    /// The GA runs, in order (one in the paper's mode; none for an invalid start or goal
    /// or an adopted path).
    pub attempts: Vec<Attempt>,
    /// Per generation, the initial population first; the runs one after another.
    pub history: Vec<GenerationStats>,
    /// Chromosomes scored.
    pub evaluations: usize,
    /// Wall-clock time of the query.
    pub elapsed_s: f64,
    /// The seed used.
    pub seed: u64,
    /// Worker threads used.
    pub threads: usize,
    /// The bounds the path was held to.
    pub limits: PathLimits,
    /// Things the caller should know (a capped thread count, say).
    pub warnings: Vec<String>,
}

impl PlanResult {
    /// Whether the path meets every constraint.
    pub fn feasible(&self) -> bool {
        self.path.as_ref().is_some_and(|p| p.evaluation.feasible)
    }

    /// The result in one line: status, path figures against their bounds, search effort.
    pub fn summary(&self) -> String {
        let Some(path) = &self.path else {
            return format!(
                "{}: {}",
                self.status.as_str(),
                self.reason.as_deref().unwrap_or("")
            );
        };
        let e = &path.evaluation;
        let mut text = format!(
            "{}: path of {} control points, length {:.3} ({:.3} on the Bump-Surface), max curvature {:.3} of {:.3} allowed, min clearance {:.3} (d_safe {}); {} generations, {} evaluations in {:.2} s with {} thread(s), seed {}; the {} planner{}.",
            self.status.as_str(),
            path.control_points.len(),
            e.length,
            e.surface_length,
            e.max_curvature,
            self.limits.max_curvature,
            e.min_clearance,
            self.limits.d_safe,
            self.generations(),
            self.evaluations,
            self.elapsed_s,
            self.threads,
            self.seed,
            self.mode.planner_name(),
            match self.attempts.len() {
                0 | 1 => String::new(),
                n => format!(", {n} GA runs"),
            },
        );
        if let Some(reason) = &self.reason {
            text.push(' ');
            text.push_str(reason);
        }
        text
    }

    /// Generations run after the initial populations, over every run.
    pub fn generations(&self) -> usize {
        self.history
            .len()
            .saturating_sub(self.attempts.len().max(1))
    }

    /// The result as JSON: its [`Serialize`] record.
    pub fn to_value(&self) -> Value {
        serde_json::to_value(self).expect("a plan result is JSON")
    }

    /// What the result's JSON holds.
    fn record(&self) -> ResultRecord<'_> {
        ResultRecord {
            path: self
                .path
                .as_ref()
                .map_or_else(|| PathRecord::none(&self.limits), PathRecord::of),
            status: self.status,
            reason: self.reason.as_deref(),
            mode: self.mode,
            attempts: &self.attempts,
            history: self.history.iter().map(|h| h.best_fitness).collect(),
            mean_fitness: self.history.iter().map(|h| h.mean_fitness).collect(),
            feasible_count: self.history.iter().map(|h| h.feasible).collect(),
            best_feasible: self.history.iter().map(|h| h.best_feasible).collect(),
            generations: self.generations(),
            evaluations: self.evaluations,
            elapsed_s: self.elapsed_s,
            seed: self.seed,
            threads: self.threads,
            warnings: &self.warnings,
        }
    }
}

impl Serialize for PlanResult {
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        self.record().serialize(serializer)
    }
}

/// A result's JSON: the path's record (nulls and empty lists without a path), then the
/// search's figures, the history as one list per figure.
#[derive(Serialize)]
struct ResultRecord<'a> {
    #[serde(flatten)]
    path: PathRecord<'a>,
    status: PlanStatus,
    reason: Option<&'a str>,
    mode: PlannerMode,
    attempts: &'a [Attempt],
    history: Vec<f64>,
    mean_fitness: Vec<f64>,
    feasible_count: Vec<usize>,
    best_feasible: Vec<bool>,
    generations: usize,
    evaluations: usize,
    elapsed_s: f64,
    seed: u64,
    threads: usize,
    warnings: &'a [String],
}
