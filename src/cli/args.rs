//! The command tree: what each subcommand takes, as clap parses it. The help texts here are
//! the ones both faces (`bumpsurf`, `python -m bumpsurf_rs`) print.

use std::path::PathBuf;

use clap::{Args, Parser, Subcommand};

/// The rules of the numeric options, stated in their errors. Each option that takes a
/// number also takes a negative one as its value (`allow_negative_numbers`), so that
/// `--cell-size -1` is refused by the option's rule, not as an unknown argument `-1`.
mod rule {
    /// A number > 0 (`--cell-size`, `--time-limit`).
    pub fn positive(text: &str) -> Result<f64, String> {
        match text.trim().parse::<f64>() {
            Ok(v) if v.is_finite() && v > 0.0 => Ok(v),
            _ => Err(format!("must be a number > 0, got {text:?}")),
        }
    }

    /// A number >= 0 (`--time-offset`).
    pub fn non_negative(text: &str) -> Result<f64, String> {
        match text.trim().parse::<f64>() {
            Ok(v) if v.is_finite() && v >= 0.0 => Ok(v),
            _ => Err(format!("must be a number >= 0, got {text:?}")),
        }
    }

    /// A whole number >= 0 (counts, indices).
    pub fn count(text: &str) -> Result<usize, String> {
        text.trim()
            .parse::<usize>()
            .map_err(|_| format!("must be a whole number >= 0, got {text:?}"))
    }

    /// A seed: a whole number in `0..=2^64 - 1`.
    pub fn seed(text: &str) -> Result<u64, String> {
        text.trim()
            .parse::<u64>()
            .map_err(|_| format!("must be a whole number in 0..={}, got {text:?}", u64::MAX))
    }
}

/// Motion planning for a car-like robot among static and moving obstacles (Xidias 2021).
#[derive(Parser)]
#[command(name = "bumpsurf", version, about)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

#[derive(Subcommand)]
pub enum Command {
    /// Check a scenario file; print a one-line summary when it is valid.
    Validate {
        /// The scenario file (JSON).
        file: PathBuf,
    },
    /// Print the JSON Schema of the scenario format (or, with --fleet, of a fleet file).
    Schema {
        /// The schema of a fleet file (several robots, `robots`).
        #[arg(long)]
        fleet: bool,
    },
    /// Print the static world as the planner sees it: obstacles, virtual obstacles,
    /// Bump-Surface, clearance of the start and goal.
    Info {
        /// The scenario file (JSON).
        file: PathBuf,
    },
    /// Plan the global path of a scenario with the Static/GA.
    Plan(PlanArgs),
    /// Drive the global path among the moving obstacles: decisions, detours, outcome.
    Simulate(SimulateArgs),
    /// The paper's experiment: plan, place two movers on the path (one crossing, one
    /// head-on), simulate; print a report and write scenario.json, plan.json, sim.json.
    Demo(DemoArgs),
    /// Generate scenarios.
    #[command(subcommand)]
    Scenario(ScenarioCommand),
    /// Turn public map and traffic data into scenarios (MovingAI, ROS grids, ETH/UCY, CL-CBS).
    #[command(subcommand)]
    Import(ImportCommand),
}

#[derive(Subcommand)]
pub enum ImportCommand {
    /// A MovingAI grid benchmark: the .map's blocked cells as rectangles, problem N of the
    /// .scen as start and goal (heading along the first and last move of its grid route).
    Movingai(MovingAiArgs),
    /// A ROS map_server occupancy grid (the YAML and its PGM image), with a start and goal.
    Grid(GridArgs),
    /// ETH/UCY pedestrian tracks (frame, id, x, y) as recorded movers, with a start and goal.
    Ethucy(EthUcyArgs),
    /// A CL-CBS fleet benchmark instance (YAML): its map, obstacle discs and agents as a
    /// fleet of the benchmark's car.
    Clcbs {
        /// The instance file (YAML).
        file: PathBuf,
        /// Write the fleet here (JSON).
        #[arg(short, long)]
        output: PathBuf,
    },
    /// A CommonRoad scenario (XML): read in Python, through commonroad-io, by the `bumpsurf`
    /// that pip installs and by `python -m bumpsurf_rs` (pip install "bumpsurf_rs[commonroad]").
    Commonroad {
        /// The CommonRoad file (XML).
        file: PathBuf,
        /// Write the scenario here (JSON).
        #[arg(short, long)]
        output: Option<PathBuf>,
    },
}

#[derive(Args)]
pub struct MovingAiArgs {
    /// The .map file.
    pub map: PathBuf,
    /// The .scen file of problems on it.
    #[arg(long)]
    pub scen: PathBuf,
    /// The problem (from 0, in file order); without it every problem is written, as
    /// OUTPUT/NAME_N.json.
    #[arg(long, allow_negative_numbers = true, value_parser = rule::count)]
    pub problem: Option<usize>,
    /// Side of a cell in world units.
    #[arg(long, default_value_t = 1.0, allow_negative_numbers = true, value_parser = rule::positive)]
    pub cell_size: f64,
    /// Write the scenario here (JSON); a folder when --problem is not given.
    #[arg(short, long)]
    pub output: PathBuf,
}

#[derive(Args)]
pub struct GridArgs {
    /// The map's YAML file (image, resolution, origin, negate, thresholds).
    pub map: PathBuf,
    /// The start pose, x,y,theta (world units, radians).
    #[arg(long, allow_hyphen_values = true)]
    pub start: String,
    /// The goal pose, x,y,theta.
    #[arg(long, allow_hyphen_values = true)]
    pub goal: String,
    /// Write the scenario here (JSON).
    #[arg(short, long)]
    pub output: PathBuf,
}

#[derive(Args)]
pub struct EthUcyArgs {
    /// The track file.
    pub file: PathBuf,
    /// The start pose, x,y,theta (metres, radians).
    #[arg(long, allow_hyphen_values = true)]
    pub start: String,
    /// The goal pose, x,y,theta.
    #[arg(long, allow_hyphen_values = true)]
    pub goal: String,
    /// Seconds into the recording at which the run starts.
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true, value_parser = rule::non_negative)]
    pub time_offset: f64,
    /// Write the scenario here (JSON).
    #[arg(short, long)]
    pub output: PathBuf,
}

#[derive(Subcommand)]
pub enum ScenarioCommand {
    /// A seeded random scenario: a static world of a kind, and moving obstacles placed
    /// to conflict with its planned path (crossing, head-on or overtaking).
    Random(RandomArgs),
}

#[derive(Args)]
pub struct RandomArgs {
    /// The seed: the same seed gives the same scenario.
    #[arg(long, allow_negative_numbers = true, value_parser = rule::seed)]
    pub seed: u64,
    /// The static world: sparse, cluttered, nonconvex, wall_gap, slalom or nonsquare.
    #[arg(long, default_value = "sparse")]
    pub kind: String,
    /// Number of static obstacles (walls for slalom; wall_gap is always 2 pieces); the kind's
    /// own by default.
    #[arg(long = "static", allow_negative_numbers = true, value_parser = rule::count)]
    pub statics: Option<usize>,
    /// Number of moving obstacles, placed on the planned path (which takes a plan).
    #[arg(long, default_value_t = 0, allow_negative_numbers = true, value_parser = rule::count)]
    pub moving: usize,
    /// Write the scenario here (JSON).
    #[arg(short, long)]
    pub output: PathBuf,
}

#[derive(Args)]
pub struct DemoArgs {
    /// Write scenario.json, plan.json and sim.json into this folder.
    #[arg(long, default_value = "demo")]
    pub out: PathBuf,
    /// The planner's seed (the movers are placed on the path it gives).
    #[arg(
        long,
        default_value_t = crate::experiment::DEMO_SEED,
        allow_negative_numbers = true,
        value_parser = rule::seed
    )]
    pub seed: u64,
}

#[derive(Args)]
pub struct SimulateArgs {
    /// The scenario file (JSON).
    pub file: PathBuf,
    /// Write the result here as JSON.
    #[arg(short, long)]
    pub output: Option<PathBuf>,
    /// Drive this saved plan (the JSON of `bumpsurf plan -o`) instead of planning.
    #[arg(long)]
    pub plan: Option<PathBuf>,
}

#[derive(Args)]
pub struct PlanArgs {
    /// The scenario file (JSON).
    pub file: PathBuf,
    /// Write the result here as JSON.
    #[arg(short, long)]
    pub output: Option<PathBuf>,
    /// Override planner.seed.
    #[arg(long, allow_negative_numbers = true, value_parser = rule::seed)]
    pub seed: Option<u64>,
    /// Override planner.threads (capped at 2).
    #[arg(long, allow_negative_numbers = true, value_parser = rule::count)]
    pub threads: Option<usize>,
    /// Override planner.population.
    #[arg(long, allow_negative_numbers = true, value_parser = rule::count)]
    pub population: Option<usize>,
    /// Override planner.generations.
    #[arg(long, allow_negative_numbers = true, value_parser = rule::count)]
    pub generations: Option<usize>,
    /// Override planner.control_points.
    #[arg(long, allow_negative_numbers = true, value_parser = rule::count)]
    pub control_points: Option<usize>,
    /// Override planner.islands.
    #[arg(long, allow_negative_numbers = true, value_parser = rule::count)]
    pub islands: Option<usize>,
    /// Override planner.time_limit (seconds).
    #[arg(long, allow_negative_numbers = true, value_parser = rule::positive)]
    pub time_limit: Option<f64>,
    /// No progress bar.
    #[arg(short, long)]
    pub quiet: bool,
}
