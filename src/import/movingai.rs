//! MovingAI grid benchmarks (Sturtevant 2012, movingai.com/benchmarks): a `.map` (the
//! grid) and a `.scen` (problems on it, each with its optimal 8-connected length).
//!
//! `.map`: the lines `type octile`, `height H`, `width W`, `map`, then `H` rows of `W`
//! characters; `.`, `G` and `S` are passable, `@`, `O`, `T` and `W` blocked (water counts
//! as blocked: a car does not drive through it). `.scen`: `version 1`, then one problem a
//! line, tab-separated `bucket map W H start_x start_y goal_x goal_y optimal_length`,
//! coordinates `(column, row)` from the top-left. Problem `N` is the `N`-th of those lines
//! (from 0).
//!
//! A problem becomes a scenario: the grid's blocked cells merged into rectangles
//! ([`OccupancyGrid::rectangles`]), start and goal at their cells' centres, each heading
//! along the first (last) move of the shortest grid route between them
//! ([`OccupancyGrid::route`], the MovingAI movement rules), so the robot sets off along
//! the street it stands in and arrives along the one it reaches the goal by.

use std::path::Path;

use super::grid::{end_headings, OccupancyGrid};
use super::{file_name, read_text};
use crate::scenario::{Pose, Robot, Scenario};
use crate::{Error, Result};

/// One problem of a `.scen` file.
#[derive(Debug, Clone, PartialEq)]
pub struct ScenProblem {
    /// The difficulty bucket (optimal length / 4, rounded down, by the benchmark's rule).
    pub bucket: u32,
    /// The map's file name as the `.scen` gives it.
    pub map: String,
    /// The map's width and height as the `.scen` gives them.
    pub size: (usize, usize),
    /// The start cell `(column, row)`.
    pub start: (usize, usize),
    /// The goal cell `(column, row)`.
    pub goal: (usize, usize),
    /// The optimal 8-connected length in cells (diagonal √2, no corner cutting).
    pub optimal_length: f64,
}

/// Parses a `.map` into a grid of `cell`-sized cells with its lower-left corner at the
/// origin; `file` names it in errors.
pub fn parse_map(text: &str, file: &str, cell: f64) -> Result<OccupancyGrid> {
    if !(cell.is_finite() && cell > 0.0) {
        return Err(Error::argument(
            "cell_size",
            format!("must be > 0, got {cell}"),
        ));
    }
    let mut lines = text.lines().enumerate();
    let mut header = |key: &str| -> Result<String> {
        let (n, line) = lines
            .next()
            .ok_or_else(|| Error::format(file, "end of file", format!("expected `{key}`")))?;
        let line = line.trim_end_matches('\r');
        let mut words = line.split_whitespace();
        if words.next() != Some(key) {
            return Err(Error::format(
                file,
                format!("line {}", n + 1),
                format!("expected `{key} ...`, got {line:?}"),
            ));
        }
        Ok(words.collect::<Vec<_>>().join(" "))
    };
    let kind = header("type")?;
    let number = |key: &str, value: String, line: usize| -> Result<usize> {
        value
            .parse::<usize>()
            .ok()
            .filter(|&v| v > 0 && v <= 1 << 14)
            .ok_or_else(|| {
                Error::format(
                    file,
                    format!("line {line}"),
                    format!("{key} must be a whole number in 1..=16384, got {value:?}"),
                )
            })
    };
    if kind != "octile" {
        return Err(Error::format(
            file,
            "line 1",
            format!("type must be octile, got {kind:?}"),
        ));
    }
    let height = number("height", header("height")?, 2)?;
    let width = number("width", header("width")?, 3)?;
    header("map")?;
    let mut blocked = Vec::with_capacity(width * height);
    for row in 0..height {
        let (n, line) = lines.next().ok_or_else(|| {
            Error::format(
                file,
                "end of file",
                format!("expected {height} rows of the map, got {row}"),
            )
        })?;
        let line = line.trim_end_matches('\r');
        if line.chars().count() != width {
            return Err(Error::format(
                file,
                format!("line {}", n + 1),
                format!(
                    "row {row} must have {width} cells, got {}",
                    line.chars().count()
                ),
            ));
        }
        for (col, c) in line.chars().enumerate() {
            blocked.push(match c {
                '.' | 'G' | 'S' => false,
                '@' | 'O' | 'T' | 'W' => true,
                other => {
                    return Err(Error::format(
                        file,
                        format!("line {}", n + 1),
                        format!("column {col}: unknown terrain {other:?} (one of . G S @ O T W)"),
                    ))
                }
            });
        }
    }
    Ok(OccupancyGrid::new(width, height, cell, [0.0, 0.0], blocked))
}

/// Parses a `.scen` (version 1); `file` names it in errors.
pub fn parse_scen(text: &str, file: &str) -> Result<Vec<ScenProblem>> {
    let mut out = Vec::new();
    for (n, line) in text.lines().enumerate() {
        let at = || format!("line {}", n + 1);
        let line = line.trim_end_matches('\r');
        if n == 0 {
            let version = line.strip_prefix("version").map(str::trim);
            if !matches!(version, Some("1" | "1.0")) {
                return Err(Error::format(
                    file,
                    at(),
                    format!("expected `version 1`, got {line:?}"),
                ));
            }
            continue;
        }
        if line.trim().is_empty() {
            continue;
        }
        let fields: Vec<&str> = line.split('\t').collect();
        if fields.len() != 9 {
            return Err(Error::format(
                file,
                at(),
                format!("expected 9 tab-separated fields, got {}", fields.len()),
            ));
        }
        let whole = |i: usize, name: &str| -> Result<usize> {
            fields[i].trim().parse::<usize>().map_err(|_| {
                Error::format(
                    file,
                    at(),
                    format!("{name} must be a whole number, got {:?}", fields[i]),
                )
            })
        };
        let optimal_length = fields[8]
            .trim()
            .parse::<f64>()
            .ok()
            .filter(|v| v.is_finite() && *v >= 0.0)
            .ok_or_else(|| {
                Error::format(
                    file,
                    at(),
                    format!("optimal_length must be a number >= 0, got {:?}", fields[8]),
                )
            })?;
        out.push(ScenProblem {
            bucket: whole(0, "bucket")? as u32,
            map: fields[1].to_string(),
            size: (whole(2, "width")?, whole(3, "height")?),
            start: (whole(4, "start_x")?, whole(5, "start_y")?),
            goal: (whole(6, "goal_x")?, whole(7, "goal_y")?),
            optimal_length,
        });
    }
    if out.is_empty() {
        return Err(Error::format(file, "end of file", "no problems"));
    }
    Ok(out)
}

/// The scenario of one problem on `grid`: the robot's rectangle and limits from `robot`,
/// `name` for reports. `at` names the problem's line in errors.
pub fn problem_scenario(
    grid: &OccupancyGrid,
    problem: &ScenProblem,
    robot: &Robot,
    name: &str,
    (file, at): (&str, &str),
) -> Result<Scenario> {
    if problem.size != (grid.width, grid.height) {
        return Err(Error::format(
            file,
            at,
            format!(
                "the problem is for a {}x{} map, the map is {}x{}",
                problem.size.0, problem.size.1, grid.width, grid.height
            ),
        ));
    }
    for (what, (c, r)) in [("start", problem.start), ("goal", problem.goal)] {
        if grid.is_blocked(c as i64, r as i64) {
            return Err(Error::format(
                file,
                at,
                format!("the {what} cell ({c}, {r}) is blocked or outside the map"),
            ));
        }
    }
    let route = grid
        .route(problem.start, problem.goal)
        .ok_or_else(|| Error::format(file, at, "no grid route joins the start and the goal"))?;
    let (theta_start, theta_goal) = end_headings(&route);
    let pose = |(c, r): (usize, usize), theta: f64| {
        let [x, y] = grid.cell_center(c, r);
        Pose { x, y, theta }
    };
    let scenario = super::grid_scenario(
        grid,
        robot,
        pose(problem.start, theta_start),
        pose(problem.goal, theta_goal),
        name.to_string(),
        format!(
            "MovingAI problem on {} (bucket {}), cells {:?} -> {:?} (column, row), optimal grid \
             length {} cells = {} world units",
            problem.map,
            problem.bucket,
            problem.start,
            problem.goal,
            problem.optimal_length,
            problem.optimal_length * grid.cell
        ),
    );
    scenario.validate()?;
    Ok(scenario)
}

/// Problem `problem` (from 0) of the `.scen` at `scen` on the `.map` at `map`, with cells of
/// `cell` world units.
pub fn from_movingai(
    map: &Path,
    scen: &Path,
    problem: usize,
    cell: f64,
    robot: &Robot,
) -> Result<Scenario> {
    let (grid, problems) = read_pair(map, scen, cell)?;
    let p = problems.get(problem).ok_or_else(|| {
        Error::argument(
            "problem",
            format!(
                "must be < {} (the problems in {}), got {problem}",
                problems.len(),
                scen.display()
            ),
        )
    })?;
    let name = format!("{}_{problem}", file_name(map));
    let at = format!("line {}", problem + 2);
    problem_scenario(&grid, p, robot, &name, (&scen.display().to_string(), &at))
}

/// Every problem of the `.scen`, in file order, with its problem record and its scenario,
/// or the error that refused it (a start or goal where the robot's rectangle does not fit
/// between the blocked cells, say): one such problem does not refuse the whole batch.
pub fn from_movingai_batch(
    map: &Path,
    scen: &Path,
    cell: f64,
    robot: &Robot,
) -> Result<Vec<(ScenProblem, Result<Scenario>)>> {
    let (grid, problems) = read_pair(map, scen, cell)?;
    let file = scen.display().to_string();
    Ok(problems
        .into_iter()
        .enumerate()
        .map(|(i, p)| {
            let name = format!("{}_{i}", file_name(map));
            let s = problem_scenario(&grid, &p, robot, &name, (&file, &format!("line {}", i + 2)));
            (p, s)
        })
        .collect())
}

fn read_pair(map: &Path, scen: &Path, cell: f64) -> Result<(OccupancyGrid, Vec<ScenProblem>)> {
    let grid = parse_map(&read_text(map)?, &map.display().to_string(), cell)?;
    let problems = parse_scen(&read_text(scen)?, &scen.display().to_string())?;
    Ok((grid, problems))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::experiment::standard_robot;

    const MAP: &str = "type octile\nheight 3\nwidth 4\nmap\n....\n.@@.\n....\n";

    #[test]
    fn a_problem_lands_on_its_cells_heading_along_its_route() {
        let grid = parse_map(MAP, "m.map", 2.0).unwrap();
        assert_eq!(grid.blocked_count(), 2);
        let scen = parse_scen("version 1\n0\tm.map\t4\t3\t0\t1\t3\t1\t5\n", "s").unwrap();
        let s = problem_scenario(&grid, &scen[0], &standard_robot(), "m", ("s", "line 2")).unwrap();
        assert_eq!((s.start.x, s.start.y), (1.0, 3.0));
        assert_eq!((s.goal.x, s.goal.y), (7.0, 3.0));
        // around the block (no corner cutting): leaves straight up or down, arrives so too
        let half_pi = std::f64::consts::FRAC_PI_2;
        assert!((s.start.theta.abs() - half_pi).abs() < 1e-12);
        assert!((s.goal.theta.abs() - half_pi).abs() < 1e-12);
        assert_eq!(s.static_obstacles.len(), 1);
    }

    #[test]
    fn bad_files_name_the_line() {
        let bad = MAP.replace(".@@.", ".@x.");
        let e = parse_map(&bad, "m.map", 1.0).unwrap_err().to_string();
        assert_eq!(
            e,
            "m.map: line 6: column 2: unknown terrain 'x' (one of . G S @ O T W)"
        );
        let e = parse_map(&MAP.replace("width 4", "width 5"), "m.map", 1.0).unwrap_err();
        assert_eq!(
            e.to_string(),
            "m.map: line 5: row 0 must have 5 cells, got 4"
        );
        let e = parse_scen("version 1\n0\tm\t4\t3\t0\t1\t3\n", "s.scen").unwrap_err();
        assert_eq!(
            e.to_string(),
            "s.scen: line 2: expected 9 tab-separated fields, got 7"
        );
    }
}
