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

use super::grid::{self, end_headings, OccupancyGrid};
use super::{file_name, read_text};
use crate::scenario::{Pose, Robot, Scenario};
use crate::{Error, Result};

/// One problem of a `.scen` file.
#[derive(Debug, Clone, PartialEq)]
pub struct ScenProblem {
    /// The line of the `.scen` it was read from (from 1).
    pub line: usize,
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

impl ScenProblem {
    /// Where it is in its `.scen`, for errors: `line N`.
    pub fn at(&self) -> String {
        format!("line {}", self.line)
    }
}

/// Parses a `.map` into a grid of `cell`-sized cells with its lower-left corner at the
/// origin; `file` names it in errors. The size is checked ([`grid::check_size`]) and the
/// cell against it ([`grid::check_cell`]) before any cell is stored.
pub fn parse_map(text: &str, file: &str, cell: f64) -> Result<OccupancyGrid> {
    if !(cell.is_finite() && cell > 0.0) {
        return Err(Error::argument(
            "cell_size",
            format!("must be > 0, got {cell}"),
        ));
    }
    let mut lines = text.lines().enumerate();
    let mut header = |key: &str| -> Result<(usize, String)> {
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
        Ok((n + 1, words.collect::<Vec<_>>().join(" ")))
    };
    let (_, kind) = header("type")?;
    if kind != "octile" {
        return Err(Error::format(
            file,
            "line 1",
            format!("type must be octile, got {kind:?}"),
        ));
    }
    let number = |key: &str, (line, value): (usize, String)| -> Result<(usize, usize)> {
        value
            .parse::<usize>()
            .ok()
            .filter(|&v| (1..=grid::MAX_GRID_SIDE).contains(&v))
            .map(|v| (line, v))
            .ok_or_else(|| {
                Error::format(
                    file,
                    format!("line {line}"),
                    format!(
                        "{key} must be a whole number in 1..={}, got {value:?}",
                        grid::MAX_GRID_SIDE
                    ),
                )
            })
    };
    let (_, height) = number("height", header("height")?)?;
    let (width_line, width) = number("width", header("width")?)?;
    grid::check_size(width, height)
        .map_err(|message| Error::format(file, format!("line {width_line}"), message))?;
    grid::check_cell(cell, [0.0, 0.0], width, height)
        .map_err(|message| Error::argument("cell_size", message))?;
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
    // the map ends with its rows: more than blank lines after them is another map's
    if let Some((n, line)) = lines.find(|(_, l)| !l.trim().is_empty()) {
        return Err(Error::format(
            file,
            format!("line {}", n + 1),
            format!("the map has {height} rows, a line after them: {line:?}"),
        ));
    }
    Ok(OccupancyGrid::new(width, height, cell, [0.0, 0.0], blocked))
}

/// Parses a `.scen` (version 1); `file` names it in errors, each problem keeps its line
/// (blank lines are skipped, not counted as problems).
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
        let bucket = fields[0].trim().parse::<u32>().map_err(|_| {
            Error::format(
                file,
                at(),
                format!(
                    "bucket must be a whole number in 0..={}, got {:?}",
                    u32::MAX,
                    fields[0]
                ),
            )
        })?;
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
            line: n + 1,
            bucket,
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

/// The last part of a path as a `.scen` or a caller names a map (`maps/dao/arena.map` →
/// `arena.map`; either separator).
fn base_name(path: &str) -> &str {
    path.rsplit(['/', '\\']).next().unwrap_or(path)
}

/// Checks that every problem of a `.scen` is for the map it is read with: the map named
/// `map_name` (its file name), of `grid`'s size. A `.scen` for another map would have its
/// problems described as this map's; the first problem that names another map or size is
/// refused with its line.
pub fn check_problems_match(
    problems: &[ScenProblem],
    grid: &OccupancyGrid,
    map_name: &str,
    scen: &str,
) -> Result<()> {
    for p in problems {
        if base_name(&p.map) != base_name(map_name) {
            return Err(Error::format(
                scen,
                p.at(),
                format!(
                    "the problem is for the map {:?}, not {:?}",
                    p.map,
                    base_name(map_name)
                ),
            ));
        }
        if p.size != (grid.width, grid.height) {
            return Err(Error::format(
                scen,
                p.at(),
                format!(
                    "the problem is for a {}x{} map, the map is {}x{}",
                    p.size.0, p.size.1, grid.width, grid.height
                ),
            ));
        }
    }
    Ok(())
}

/// The scenario of one problem on `grid`: the robot's rectangle and limits from `robot`,
/// `name` for reports. `at` names the problem's line in errors, `map_file` the map.
pub fn problem_scenario(
    grid: &OccupancyGrid,
    problem: &ScenProblem,
    robot: &Robot,
    name: &str,
    (map_file, file): (&str, &str),
) -> Result<Scenario> {
    let at = problem.at();
    let at = at.as_str();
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
        map_file,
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
    )?;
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
    let files = (map.display().to_string(), scen.display().to_string());
    problem_scenario(&grid, p, robot, &name, (&files.0, &files.1))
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
    let files = (map.display().to_string(), scen.display().to_string());
    Ok(problems
        .into_iter()
        .enumerate()
        .map(|(i, p)| {
            let name = format!("{}_{i}", file_name(map));
            let s = problem_scenario(&grid, &p, robot, &name, (&files.0, &files.1));
            (p, s)
        })
        .collect())
}

/// The map and its problems, each problem checked to be for this map.
fn read_pair(map: &Path, scen: &Path, cell: f64) -> Result<(OccupancyGrid, Vec<ScenProblem>)> {
    let map_file = map.display().to_string();
    let scen_file = scen.display().to_string();
    let map_text = read_text(map)?;
    let scen_text = read_text(scen)?;
    let grid = parse_map(&map_text, &map_file, cell)?;
    grid.check_rectangles()
        .map_err(|message| Error::format(&map_file, "map", message))?;
    let problems = parse_scen(&scen_text, &scen_file)?;
    let map_name = map
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    check_problems_match(&problems, &grid, &map_name, &scen_file)?;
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
        let s = problem_scenario(&grid, &scen[0], &standard_robot(), "m", ("m.map", "s")).unwrap();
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

    #[test]
    fn the_declared_size_is_checked_before_any_cell_is_stored() {
        // 16384 x 16384 passes each side's cap; its cells do not pass the count's
        let huge = "type octile\nheight 16384\nwidth 16384\nmap\n";
        let e = parse_map(huge, "m.map", 1.0).unwrap_err().to_string();
        assert!(
            e.starts_with("m.map: line 3: a 16384 x 16384 map has 268435456 cells"),
            "{e}"
        );
        let e = parse_map(&MAP.replace("height 3", "height 0"), "m.map", 1.0).unwrap_err();
        assert!(
            e.to_string().starts_with("m.map: line 2: height must be"),
            "{e}"
        );
    }

    #[test]
    fn a_cell_size_beyond_floating_point_names_the_option() {
        for cell in [1e-300, 1e300, f64::MIN_POSITIVE] {
            let e = parse_map(MAP, "m.map", cell).unwrap_err().to_string();
            assert!(e.starts_with("cell_size: must "), "{cell}: {e}");
        }
        let grid = parse_map(MAP, "m.map", 1e-6).unwrap();
        assert_eq!(grid.obstacles().unwrap().len(), 1);
    }

    #[test]
    fn a_map_with_too_many_rectangles_is_refused_before_they_are_built() {
        // a checkerboard: every blocked cell its own rectangle
        let side = 512;
        let mut text = format!("type octile\nheight {side}\nwidth {side}\nmap\n");
        for r in 0..side {
            text.extend((0..side).map(|c| if (r + c) % 2 == 0 { '@' } else { '.' }));
            text.push('\n');
        }
        let grid = parse_map(&text, "m.map", 1.0).unwrap();
        let e = grid.obstacles().unwrap_err();
        assert!(e.contains("more than 62500 rectangles"), "{e}");
    }

    #[test]
    fn scen_fields_are_read_as_the_format_says() {
        let e = parse_scen(
            "version 1\n4294967296\tm.map\t4\t3\t0\t1\t3\t1\t5\n",
            "s.scen",
        );
        let e = e.unwrap_err().to_string();
        assert!(e.starts_with("s.scen: line 2: bucket must be a whole number in 0..=4294967295"));
        // blank lines do not shift the lines errors name
        let text = "version 1\n\n0\tm.map\t4\t3\t0\t1\t3\t1\t5\n\n0\tm.map\t4\t3\t0\t1\t3\t1\n";
        let e = parse_scen(text, "s.scen").unwrap_err().to_string();
        assert_eq!(e, "s.scen: line 5: expected 9 tab-separated fields, got 8");
        let problems = parse_scen(&text.replace("\t3\t1\n", "\t3\t1\t5\n"), "s").unwrap();
        assert_eq!(problems[1].line, 5);
        let grid = parse_map(MAP, "m.map", 1.0).unwrap();
        let e = problem_scenario(&grid, &problems[0], &standard_robot(), "m", ("m.map", "s"));
        assert!(e.is_ok());
    }

    #[test]
    fn a_scen_for_another_map_is_refused_naming_its_line() {
        let grid = parse_map(MAP, "m.map", 1.0).unwrap();
        let text =
            "version 1\n0\tmaps/m.map\t4\t3\t0\t1\t3\t1\t5\n0\tother.map\t4\t3\t0\t1\t3\t1\t5\n";
        let problems = parse_scen(text, "s.scen").unwrap();
        let e = check_problems_match(&problems, &grid, "m.map", "s.scen").unwrap_err();
        assert_eq!(
            e.to_string(),
            "s.scen: line 3: the problem is for the map \"other.map\", not \"m.map\""
        );
        let sized = text.replace("other.map\t4", "m.map\t5");
        let problems = parse_scen(&sized, "s.scen").unwrap();
        let e = check_problems_match(&problems, &grid, "dir/m.map", "s.scen").unwrap_err();
        assert!(e
            .to_string()
            .starts_with("s.scen: line 3: the problem is for a 5x3 map"));
    }
}
