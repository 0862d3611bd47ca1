//! `bumpsurf_rs._bumpsurf_rs.import_*`: the importers of [`bumpsurf::import`], which
//! `bumpsurf_rs.io` wraps with the CommonRoad reader beside them.

use std::path::PathBuf;

use pyo3::prelude::*;

use crate::convert::to_json;
use crate::errors::{argument_error, detached, guarded};
use crate::scenario::PyScenario;
use bumpsurf::experiment::standard_robot;
use bumpsurf::import;
use bumpsurf::scenario::{Pose, Robot};

/// The robot a dict describes (the scenario file's `robot` section), or the standard one.
fn robot_of(robot: Option<&Bound<'_, PyAny>>) -> PyResult<Robot> {
    let Some(robot) = robot else {
        return Ok(standard_robot());
    };
    let value = to_json(robot, "robot")?;
    serde_json::from_value::<Robot>(value).map_err(|e| argument_error("robot", e))
}

fn pose(name: &str, (x, y, theta): (f64, f64, f64)) -> PyResult<Pose> {
    if ![x, y, theta].iter().all(|v| v.is_finite()) {
        return Err(argument_error(
            name,
            format!("must be finite, got {:?}", (x, y, theta)),
        ));
    }
    Ok(Pose { x, y, theta })
}

fn problem_index(problem: i128) -> PyResult<usize> {
    Ok(crate::errors::int_in("problem", problem, 0, u32::MAX as u64)? as usize)
}

/// Problem `problem` of a MovingAI `.scen` on its `.map`.
#[pyfunction]
#[pyo3(signature = (map, scen, problem, *, cell_size = 1.0, robot = None))]
pub fn import_movingai(
    py: Python<'_>,
    map: PathBuf,
    scen: PathBuf,
    problem: i128,
    cell_size: f64,
    robot: Option<&Bound<'_, PyAny>>,
) -> PyResult<PyScenario> {
    let robot = guarded(|| robot_of(robot))?;
    let problem = problem_index(problem)?;
    let inner = detached(py, move || {
        import::from_movingai(&map, &scen, problem, cell_size, &robot)
    })?;
    Ok(PyScenario { inner })
}

/// One problem of a batch: its bucket, its optimal grid length, its scenario or the reason
/// it was refused.
type BatchEntry = (u32, f64, Option<PyScenario>, Option<String>);

/// Every problem of a MovingAI `.scen`: `(bucket, optimal_length, scenario)` each, the
/// scenario `None` and the reason given instead where the problem was refused.
#[pyfunction]
#[pyo3(signature = (map, scen, *, cell_size = 1.0, robot = None))]
pub fn import_movingai_batch(
    py: Python<'_>,
    map: PathBuf,
    scen: PathBuf,
    cell_size: f64,
    robot: Option<&Bound<'_, PyAny>>,
) -> PyResult<Vec<BatchEntry>> {
    let robot = guarded(|| robot_of(robot))?;
    let all = detached(py, move || {
        import::from_movingai_batch(&map, &scen, cell_size, &robot)
    })?;
    Ok(all
        .into_iter()
        .map(|(p, s)| match s {
            Ok(inner) => (p.bucket, p.optimal_length, Some(PyScenario { inner }), None),
            Err(e) => (p.bucket, p.optimal_length, None, Some(e.to_string())),
        })
        .collect())
}

/// A ROS map_server occupancy grid (its YAML file) with a start and goal.
#[pyfunction]
#[pyo3(signature = (yaml, start, goal, *, robot = None))]
pub fn import_grid(
    py: Python<'_>,
    yaml: PathBuf,
    start: (f64, f64, f64),
    goal: (f64, f64, f64),
    robot: Option<&Bound<'_, PyAny>>,
) -> PyResult<PyScenario> {
    let robot = guarded(|| robot_of(robot))?;
    let (start, goal) = (pose("start", start)?, pose("goal", goal)?);
    let inner = detached(py, move || import::from_grid(&yaml, start, goal, &robot))?;
    Ok(PyScenario { inner })
}

/// ETH/UCY pedestrian tracks as recorded movers, with a start and goal.
#[pyfunction]
#[pyo3(signature = (path, start, goal, *, robot = None, time_offset = 0.0))]
pub fn import_ethucy(
    py: Python<'_>,
    path: PathBuf,
    start: (f64, f64, f64),
    goal: (f64, f64, f64),
    robot: Option<&Bound<'_, PyAny>>,
    time_offset: f64,
) -> PyResult<PyScenario> {
    let robot = guarded(|| robot_of(robot))?;
    let (start, goal) = (pose("start", start)?, pose("goal", goal)?);
    let inner = detached(py, move || {
        import::from_ethucy(&path, start, goal, &robot, time_offset)
    })?;
    Ok(PyScenario { inner })
}
