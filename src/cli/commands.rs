//! What each subcommand does: load, call the library, print its text, write its files.
//! Every figure comes from the library; this file only chooses what to print.

use std::io::IsTerminal;
use std::ops::ControlFlow;

use super::args::{DemoArgs, PlanArgs, RandomArgs, SimulateArgs};
use super::files::{check_writable, is_fleet_file, read_plan, write_json, write_scenario};
use super::{say, Face, Failure};
use crate::experiment::{paper_experiment, random_scenario, StaticKind};
use crate::fleet::{plan_together, simulate_alone_cancellable};
use crate::ga::GenerationStats;
use crate::geometry::Pose2;
use crate::planner::plan_with_observer;
use crate::scenario::{fleet_json_schema, json_schema, Fleet, PlannerConfig, Scenario};
use crate::sim::{simulate_cancellable, SimResult};
use crate::world::{Side, World};
use crate::Error;

/// `validate FILE`: one line when the file is a valid scenario.
pub fn validate(file: &std::path::Path) -> Result<(), Failure> {
    let s = Scenario::load(file)?;
    say!(
        "{}: valid scenario {:?}: {} static and {} moving obstacles",
        file.display(),
        s.name.as_deref().unwrap_or(""),
        s.static_obstacles.len(),
        s.moving_obstacles.len()
    );
    Ok(())
}

/// `schema [--fleet]`: the JSON Schema of the scenario format, or of a fleet file.
pub fn schema(fleet: bool) -> Result<(), Failure> {
    let schema = if fleet {
        fleet_json_schema()
    } else {
        json_schema()
    };
    say!(
        "{}",
        serde_json::to_string_pretty(&schema).expect("a schema is JSON")
    );
    Ok(())
}

/// The most virtual obstacles `info` lists one by one (a fine polygon beside another can
/// leave thousands).
const LISTED_VIRTUALS: usize = 20;

/// A virtual obstacle's side as the `info` text names it (`obstacle 2`, `border top`).
pub fn side_name(side: &Side) -> String {
    match side {
        Side::Obstacle(i) => format!("obstacle {i}"),
        Side::Border(b) => format!("border {}", format!("{b:?}").to_lowercase()),
        Side::Extra => "extra".to_string(),
    }
}

/// `info FILE`: the static world as the planner sees it.
pub fn info(s: &Scenario) -> Result<(), Failure> {
    let world = World::new(s)?;
    let b = world.bounds();
    let bump = world.bump_surface();
    let raised = bump.net().iter().filter(|p| p.z > 0.0).count();
    say!("scenario    {}", s.name.as_deref().unwrap_or("(unnamed)"));
    say!(
        "world       [{}, {}] x [{}, {}], scale {}",
        b.xmin,
        b.xmax,
        b.ymin,
        b.ymax,
        world.normalization().scale
    );
    say!(
        "obstacles   {} static ({} convex pieces), {} moving",
        world.obstacles().len(),
        world.obstacles().pieces().count(),
        s.moving_obstacles.len()
    );
    say!(
        "virtual     {} (narrow passages < 2w = {})",
        world.virtual_obstacles().len(),
        2.0 * s.robot.width
    );
    let virtuals = world.virtual_obstacles();
    for v in virtuals.iter().take(LISTED_VIRTUALS) {
        say!(
            "              between {} and {}, gap {:.3}",
            side_name(&v.between.0),
            side_name(&v.between.1),
            v.gap
        );
    }
    if virtuals.len() > LISTED_VIRTUALS {
        say!(
            "              ... and {} more",
            virtuals.len() - LISTED_VIRTUALS
        );
    }
    say!(
        "surface     {0} x {0} net, {1} points raised ({2:.1}%)",
        bump.ng(),
        raised,
        100.0 * raised as f64 / bump.net().len() as f64
    );
    for (name, p) in [("start", &s.start), ("goal", &s.goal)] {
        let pose = Pose2::new(p.x, p.y, p.theta);
        say!(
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

/// The planner settings the command line overrides.
fn override_planner(p: &mut PlannerConfig, args: &PlanArgs) {
    p.seed = args.seed.unwrap_or(p.seed);
    p.threads = args.threads.unwrap_or(p.threads);
    p.population = args.population.unwrap_or(p.population);
    p.generations = args.generations.unwrap_or(p.generations);
    p.control_points = args.control_points.unwrap_or(p.control_points);
    p.islands = args.islands.unwrap_or(p.islands);
    p.time_limit = args.time_limit.or(p.time_limit);
}

/// `plan FILE` for a fleet file (one with `robots`): the fleet planned together, its
/// summary, `-o` its JSON; exit 1 when unsolved.
fn plan_fleet(args: PlanArgs) -> Result<(), Failure> {
    let mut fleet = Fleet::load(&args.file)?;
    override_planner(&mut fleet.planner, &args);
    fleet.validate()?;
    if let Some(out) = &args.output {
        check_writable(out)?;
    }
    let result = plan_together(&fleet)?;
    if let Some(out) = &args.output {
        write_json(out, &result.to_value(fleet.sim.dt))?;
    }
    say!("{}", result.summary());
    if result.solved() {
        Ok(())
    } else {
        Err(Failure::Unsuccessful)
    }
}

/// `plan FILE`: the global path, its summary, `-o` its JSON; exit 1 when infeasible. A
/// fleet file is planned together ([`plan_together`]).
pub fn plan(args: PlanArgs, face: &mut Face<'_>) -> Result<(), Failure> {
    if is_fleet_file(&args.file)? {
        return plan_fleet(args);
    }
    let mut scenario = Scenario::load(&args.file)?;
    override_planner(&mut scenario.planner, &args);
    scenario.validate()?;
    if let Some(out) = &args.output {
        check_writable(out)?;
    }

    let generations = scenario.planner.generations;
    let show = !args.quiet && std::io::stderr().is_terminal();
    let mut observer = |g: &GenerationStats| {
        if show {
            progress_bar(g, generations);
        }
        ControlFlow::Continue(())
    };
    let result = plan_with_observer(&scenario, &mut observer, &face.cancel);
    if show {
        eprintln!();
    }
    let result = result?;
    for w in &result.warnings {
        eprintln!("{}: warning: {w}", face.prog);
    }
    if let Some(out) = &args.output {
        write_json(out, &result.to_value())?;
    }
    say!("{}", result.summary());
    if result.feasible() {
        Ok(())
    } else {
        Err(Failure::Unsuccessful)
    }
}

/// Success of a run: the goal reached without a collision.
fn succeeded(result: &SimResult) -> Result<(), Failure> {
    if result.reached_goal() && !result.collided() {
        Ok(())
    } else {
        Err(Failure::Unsuccessful)
    }
}

/// `simulate FILE` for a fleet file: every robot deciding alone, each robot's events and
/// outcome, then the fleet's; exit 1 unless every robot reached its goal without a contact.
fn simulate_fleet(args: SimulateArgs, face: &Face<'_>) -> Result<(), Failure> {
    let fleet = Fleet::load(&args.file)?;
    if args.plan.is_some() {
        return Err(Error::argument(
            "--plan",
            "drives one robot's saved plan: a fleet file plans every robot's path itself",
        )
        .into());
    }
    if let Some(out) = &args.output {
        check_writable(out)?;
    }
    let run = simulate_alone_cancellable(&fleet, None, &face.cancel)?;
    if let Some(out) = &args.output {
        write_json(out, &run.to_value())?;
    }
    say!("{}", run.report());
    if run.all_at_goal() && run.first_contact().is_none() {
        Ok(())
    } else {
        Err(Failure::Unsuccessful)
    }
}

/// `simulate FILE`: every event and the outcome; exit 1 unless the goal was reached
/// safely. A fleet file runs every robot deciding alone ([`simulate_alone_cancellable`]).
pub fn simulate(args: SimulateArgs, face: &Face<'_>) -> Result<(), Failure> {
    if is_fleet_file(&args.file)? {
        return simulate_fleet(args, face);
    }
    let scenario = Scenario::load(&args.file)?;
    if let Some(out) = &args.output {
        check_writable(out)?;
    }
    let plan = match &args.plan {
        Some(file) => Some(read_plan(&scenario, file)?),
        None => None,
    };
    let result = simulate_cancellable(&scenario, plan, &face.cancel)?;
    if let Some(out) = &args.output {
        write_json(out, &result.to_value())?;
    }
    for e in &result.events {
        say!("{}", e.line());
    }
    say!("{}", result.outcome_line());
    succeeded(&result)
}

/// `demo`: the paper's experiment, its report and files, and the caller's pictures.
pub fn demo(args: DemoArgs, face: &mut Face<'_>) -> Result<(), Failure> {
    say!(
        "bumpsurf demo: the paper's experiment (Xidias 2021, Figures 10-14), seed {}",
        args.seed
    );
    std::fs::create_dir_all(&args.out).map_err(|source| Error::Io {
        path: args.out.display().to_string(),
        source,
    })?;
    check_writable(&args.out.join("scenario.json"))?;
    let (scenario, global) = paper_experiment(args.seed, &face.cancel)?;
    let result = simulate_cancellable(&scenario, Some(global), &face.cancel)?;
    write_scenario(&args.out.join("scenario.json"), &scenario)?;
    write_json(&args.out.join("plan.json"), &result.global_plan.to_value())?;
    write_json(&args.out.join("sim.json"), &result.to_value())?;
    let p = &scenario.planner;
    say!(
        "global path: the {} planner (planner.mode = \"{}\", {} control points, init = \"{}\"), {}",
        p.mode.planner_name(),
        p.mode.as_str(),
        p.control_points,
        p.init.as_str(),
        result.global_plan.status.as_str()
    );
    say!("{}", result.report());
    say!(
        "wrote scenario.json, plan.json and sim.json to {}",
        args.out.display()
    );
    if let Some(pictures) = face.pictures.as_mut() {
        let written = pictures(&scenario, &result, &args.out)?;
        if !written.is_empty() {
            say!("wrote {} to {}", written.join(", "), args.out.display());
        }
    }
    succeeded(&result)
}

/// `scenario random`: a seeded random scenario written to a file.
pub fn random(args: RandomArgs) -> Result<(), Failure> {
    let kind = StaticKind::from_name(&args.kind)?;
    check_writable(&args.output)?;
    let (scenario, _) = random_scenario(kind, args.seed, args.statics, args.moving)?;
    write_scenario(&args.output, &scenario)?;
    say!(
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
