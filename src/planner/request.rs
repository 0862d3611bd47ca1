//! A planning query: the poses, the path's bounds and the GA's settings.

use std::time::Duration;

use parry2d_f64::na::Point2;

use crate::ga::{GaConfig, Islands};
use crate::geometry::Pose2;
use crate::path::PathLimits;
use crate::scenario::{InitKind, Scenario};

/// One planning query in a world: between two poses, with the GA's settings.
#[derive(Debug, Clone)]
pub struct PlanRequest {
    /// Start pose (world units).
    pub start: Pose2,
    /// Goal pose (world units).
    pub goal: Pose2,
    /// Control points `K` of the path (≥ 3).
    pub control_points: usize,
    /// Curvature and clearance bounds.
    pub limits: PathLimits,
    /// Fixed sample count, or automatic.
    pub samples: Option<usize>,
    /// How the first population is made.
    pub init: InitKind,
    /// Control polygons (world units, `control_points` points from the start to the goal)
    /// to start the search from as well: each enters the first population with a few
    /// jittered copies. Only where the search begins, never what counts as feasible.
    pub guesses: Vec<Vec<Point2<f64>>>,
    /// The genetic algorithm's settings.
    pub ga: GaConfig,
}

impl PlanRequest {
    /// The global planning query of a scenario.
    pub fn from_scenario(scenario: &Scenario) -> Self {
        let p = &scenario.planner;
        let r = &scenario.robot;
        PlanRequest {
            start: Pose2::new(scenario.start.x, scenario.start.y, scenario.start.theta),
            goal: Pose2::new(scenario.goal.x, scenario.goal.y, scenario.goal.theta),
            control_points: p.control_points,
            limits: PathLimits {
                max_curvature: r.max_steer.tan() / r.wheelbase,
                d_safe: p.d_safe,
            },
            samples: p.samples,
            init: p.init,
            guesses: Vec::new(),
            ga: GaConfig {
                population: p.population,
                generations: p.generations,
                crossover_rate: p.crossover_rate,
                mutation_rate: p.mutation_rate,
                elitism: p.elitism,
                seed: p.seed,
                threads: p.threads,
                stall_generations: p.stall_generations,
                time_limit: p.time_limit.map(Duration::from_secs_f64),
                islands: Islands {
                    count: p.islands,
                    interval: p.migration_interval,
                    migrants: p.migrants,
                },
            },
        }
    }
}
