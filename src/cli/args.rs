//! The command tree: what each subcommand takes, as clap parses it. The help texts here are
//! the ones both faces (`bumpsurf`, `python -m bumpsurf_rs`) print.

use std::path::PathBuf;

use clap::{Args, Parser, Subcommand};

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
    /// Print the JSON Schema of the scenario format.
    Schema,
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
    /// Turn public map and traffic data into scenarios (MovingAI, ROS grids, ETH/UCY).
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
    #[arg(long)]
    pub problem: Option<usize>,
    /// Side of a cell in world units.
    #[arg(long, default_value_t = 1.0)]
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
    #[arg(long, default_value_t = 0.0)]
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
    #[arg(long)]
    pub seed: u64,
    /// The static world: sparse, cluttered, nonconvex, wall_gap, slalom or nonsquare.
    #[arg(long, default_value = "sparse")]
    pub kind: String,
    /// Number of static obstacles (walls for slalom; wall_gap is always 2 pieces); the kind's
    /// own by default.
    #[arg(long = "static")]
    pub statics: Option<usize>,
    /// Number of moving obstacles, placed on the planned path (which takes a plan).
    #[arg(long, default_value_t = 0)]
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
    #[arg(long, default_value_t = crate::experiment::DEMO_SEED)]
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
    #[arg(long)]
    pub seed: Option<u64>,
    /// Override planner.threads (capped at 2).
    #[arg(long)]
    pub threads: Option<usize>,
    /// Override planner.population.
    #[arg(long)]
    pub population: Option<usize>,
    /// Override planner.generations.
    #[arg(long)]
    pub generations: Option<usize>,
    /// Override planner.control_points.
    #[arg(long)]
    pub control_points: Option<usize>,
    /// Override planner.time_limit (seconds).
    #[arg(long)]
    pub time_limit: Option<f64>,
    /// No progress bar.
    #[arg(short, long)]
    pub quiet: bool,
}
