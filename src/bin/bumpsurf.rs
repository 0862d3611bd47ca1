//! `bumpsurf`: the command-line face of the library, a thin shell over it.
//!
//! Exit codes: 0 success, 1 a plan or simulation that did not succeed (infeasible,
//! collision), 2 bad input (one line on stderr naming the field and the value).

use std::io::IsTerminal;
use std::ops::ControlFlow;
use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Args, Parser, Subcommand};

use bumpsurf::experiment::{paper_experiment, random_scenario};
use bumpsurf::ga::GenerationStats;
use bumpsurf::na::Point2;
use bumpsurf::planner::{adopt_path, plan_with_observer, PlanResult};
use bumpsurf::scenario::random::StaticKind;
use bumpsurf::scenario::{json_schema, Scenario};
use bumpsurf::sim::simulate_with_plan;
use bumpsurf::world::World;
use bumpsurf::Error;

/// Motion planning for a car-like robot among static and moving obstacles (Xidias 2021).
#[derive(Parser)]
#[command(name = "bumpsurf", version, about)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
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
}

#[derive(Subcommand)]
enum ScenarioCommand {
    /// A seeded random scenario: a static world of a kind, and moving obstacles placed
    /// to conflict with its planned path (crossing, head-on or overtaking).
    Random(RandomArgs),
}

#[derive(Args)]
struct RandomArgs {
    /// The seed: the same seed gives the same scenario.
    #[arg(long)]
    seed: u64,
    /// The static world: sparse, cluttered, nonconvex, wall_gap, slalom or nonsquare.
    #[arg(long, default_value = "sparse")]
    kind: String,
    /// Number of static obstacles (walls for slalom; wall_gap is always 2 pieces); the kind's
    /// own by default.
    #[arg(long = "static")]
    statics: Option<usize>,
    /// Number of moving obstacles, placed on the planned path (which takes a plan).
    #[arg(long, default_value_t = 0)]
    moving: usize,
    /// Write the scenario here (JSON).
    #[arg(short, long)]
    output: PathBuf,
}

#[derive(Args)]
struct DemoArgs {
    /// Write scenario.json, plan.json and sim.json into this folder.
    #[arg(long, default_value = "demo")]
    out: PathBuf,
    /// The planner's seed (the movers are placed on the path it gives).
    #[arg(long, default_value_t = bumpsurf::experiment::DEMO_SEED)]
    seed: u64,
}

#[derive(Args)]
struct SimulateArgs {
    /// The scenario file (JSON).
    file: PathBuf,
    /// Write the result here as JSON.
    #[arg(short, long)]
    output: Option<PathBuf>,
    /// Drive this saved plan (the JSON of `bumpsurf plan -o`) instead of planning.
    #[arg(long)]
    plan: Option<PathBuf>,
}

#[derive(Args)]
struct PlanArgs {
    /// The scenario file (JSON).
    file: PathBuf,
    /// Write the result here as JSON.
    #[arg(short, long)]
    output: Option<PathBuf>,
    /// Override planner.seed.
    #[arg(long)]
    seed: Option<u64>,
    /// Override planner.threads (capped at 2).
    #[arg(long)]
    threads: Option<usize>,
    /// Override planner.population.
    #[arg(long)]
    population: Option<usize>,
    /// Override planner.generations.
    #[arg(long)]
    generations: Option<usize>,
    /// Override planner.control_points.
    #[arg(long)]
    control_points: Option<usize>,
    /// Override planner.time_limit (seconds).
    #[arg(long)]
    time_limit: Option<f64>,
    /// No progress bar.
    #[arg(short, long)]
    quiet: bool,
}

/// Bad input: exit 2 with one line; a run that did not succeed: exit 1.
enum Failure {
    Input(Error),
    Unsuccessful,
}

impl From<Error> for Failure {
    fn from(e: Error) -> Self {
        Failure::Input(e)
    }
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    match run(cli.command) {
        Ok(()) => ExitCode::SUCCESS,
        Err(Failure::Unsuccessful) => ExitCode::from(1),
        Err(Failure::Input(e)) => {
            eprintln!("bumpsurf: {e}");
            ExitCode::from(2)
        }
    }
}

fn run(command: Command) -> Result<(), Failure> {
    match command {
        Command::Validate { file } => {
            let s = Scenario::load(&file)?;
            println!(
                "{}: valid scenario {:?}: {} static and {} moving obstacles",
                file.display(),
                s.name.as_deref().unwrap_or(""),
                s.static_obstacles.len(),
                s.moving_obstacles.len()
            );
        }
        Command::Schema => {
            println!(
                "{}",
                serde_json::to_string_pretty(&json_schema()).expect("a schema is JSON")
            );
        }
        Command::Info { file } => info(&Scenario::load(&file)?)?,
        Command::Plan(args) => plan(args)?,
        Command::Simulate(args) => simulate(args)?,
        Command::Demo(args) => demo(args)?,
        Command::Scenario(ScenarioCommand::Random(args)) => random(args)?,
    }
    Ok(())
}

fn info(s: &Scenario) -> Result<(), Failure> {
    let world = World::new(s)?;
    let b = world.bounds();
    let bump = world.bump_surface();
    let raised = bump.net().iter().filter(|p| p.z > 0.0).count();
    println!("scenario    {}", s.name.as_deref().unwrap_or("(unnamed)"));
    println!(
        "world       [{}, {}] x [{}, {}], scale {}",
        b.xmin,
        b.xmax,
        b.ymin,
        b.ymax,
        world.normalization().scale
    );
    println!(
        "obstacles   {} static ({} convex pieces), {} virtual (narrow passages < 2w = {})",
        world.obstacles().len(),
        world.obstacles().pieces().count(),
        world.virtual_obstacles().len(),
        2.0 * s.robot.width
    );
    println!(
        "surface     {0} x {0} net, {1} points raised ({2:.1}%)",
        bump.ng(),
        raised,
        100.0 * raised as f64 / bump.net().len() as f64
    );
    for (name, p) in [("start", &s.start), ("goal", &s.goal)] {
        let pose = bumpsurf::geometry::Pose2::new(p.x, p.y, p.theta);
        println!(
            "{name:<11} ({}, {}, {:.3}) clearance {:.4} (d_safe {})",
            p.x,
            p.y,
            p.theta,
            world.clearance(&pose, true),
            s.planner.d_safe
        );
    }
    Ok(())
}

fn plan(args: PlanArgs) -> Result<(), Failure> {
    let mut scenario = Scenario::load(&args.file)?;
    let p = &mut scenario.planner;
    p.seed = args.seed.unwrap_or(p.seed);
    p.threads = args.threads.unwrap_or(p.threads);
    p.population = args.population.unwrap_or(p.population);
    p.generations = args.generations.unwrap_or(p.generations);
    p.control_points = args.control_points.unwrap_or(p.control_points);
    p.time_limit = args.time_limit.or(p.time_limit);
    scenario.validate()?;

    let generations = scenario.planner.generations;
    let show = !args.quiet && std::io::stderr().is_terminal();
    let mut progress = |g: &GenerationStats| {
        if show {
            progress_bar(g, generations);
        }
        ControlFlow::Continue(())
    };
    let result = plan_with_observer(&scenario, &mut progress)?;
    if show {
        eprintln!();
    }
    for w in &result.warnings {
        eprintln!("bumpsurf: warning: {w}");
    }
    if let Some(out) = &args.output {
        write_json(out, &result.to_value())?;
    }
    println!("{}", result.summary());
    if result.feasible() {
        Ok(())
    } else {
        Err(Failure::Unsuccessful)
    }
}

fn write_json(out: &std::path::Path, value: &serde_json::Value) -> Result<(), Error> {
    let text = serde_json::to_string_pretty(value).expect("results are JSON");
    std::fs::write(out, text).map_err(|source| Error::Io {
        path: out.display().to_string(),
        source,
    })
}

fn read_plan(scenario: &Scenario, file: &PathBuf) -> Result<PlanResult, Error> {
    let path = file.display().to_string();
    let text = std::fs::read_to_string(file).map_err(|source| Error::Io {
        path: path.clone(),
        source,
    })?;
    let value: serde_json::Value = serde_json::from_str(&text)
        .map_err(|e| Error::argument("--plan", format!("{path}: {e}")))?;
    let points = value["control_points"]
        .as_array()
        .map(|rows| {
            rows.iter()
                .filter_map(|r| Some(Point2::new(r.get(0)?.as_f64()?, r.get(1)?.as_f64()?)))
                .collect::<Vec<_>>()
        })
        .filter(|p| p.len() >= 3)
        .ok_or_else(|| {
            Error::argument(
                "--plan",
                format!("{path}: no control_points list of [x, y] rows"),
            )
        })?;
    adopt_path(scenario, &points)
}

fn simulate(args: SimulateArgs) -> Result<(), Failure> {
    let scenario = Scenario::load(&args.file)?;
    let result = match &args.plan {
        Some(file) => simulate_with_plan(&scenario, read_plan(&scenario, file)?)?,
        None => bumpsurf::sim::simulate(&scenario)?,
    };
    if let Some(out) = &args.output {
        write_json(out, &result.to_value())?;
    }
    for e in &result.events {
        println!("{}", e.line());
    }
    println!("{}", result.outcome_line());
    if result.reached_goal && !result.collided {
        Ok(())
    } else {
        Err(Failure::Unsuccessful)
    }
}

fn demo(args: DemoArgs) -> Result<(), Failure> {
    let (scenario, global) = paper_experiment(args.seed)?;
    let result = simulate_with_plan(&scenario, global)?;
    std::fs::create_dir_all(&args.out).map_err(|source| Error::Io {
        path: args.out.display().to_string(),
        source,
    })?;
    write_json(&args.out.join("scenario.json"), &scenario.to_value())?;
    write_json(&args.out.join("plan.json"), &result.global_plan.to_value())?;
    write_json(&args.out.join("sim.json"), &result.to_value())?;
    println!("{}", result.report());
    println!(
        "wrote scenario.json, plan.json and sim.json to {}",
        args.out.display()
    );
    if result.reached_goal && !result.collided {
        Ok(())
    } else {
        Err(Failure::Unsuccessful)
    }
}

fn random(args: RandomArgs) -> Result<(), Failure> {
    let kind = StaticKind::from_name(&args.kind)?;
    let (scenario, _) = random_scenario(kind, args.seed, args.statics, args.moving)?;
    write_json(&args.output, &scenario.to_value())?;
    println!(
        "{}: {} static and {} moving obstacles",
        args.output.display(),
        scenario.static_obstacles.len(),
        scenario.moving_obstacles.len()
    );
    Ok(())
}

fn progress_bar(g: &GenerationStats, total: usize) {
    let width = 30;
    let done = (g.generation * width).checked_div(total).unwrap_or(width);
    eprint!(
        "\r[{}{}] generation {}/{}  best {:.4}  feasible {}   ",
        "#".repeat(done),
        " ".repeat(width - done),
        g.generation,
        total,
        g.best_cost,
        g.feasible
    );
}
