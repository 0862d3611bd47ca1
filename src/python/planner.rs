//! `bumpsurf_rs.plan`, `bumpsurf_rs.evaluate_path` and their results.

use std::ops::ControlFlow;

use bumpsurf::na::Point2;
use numpy::{PyArray1, PyArray2};
use pyo3::prelude::*;

use crate::convert::{array1, array2, from_json, matrix, rows};
use crate::errors::detached;
use crate::interrupt::interruptible;
use crate::scenario::PyScenario;
use bumpsurf::ga::GenerationStats;
use bumpsurf::path::EvaluatedPath;
use bumpsurf::planner::{self, PlanResult};
use bumpsurf::Error;

/// A control polygon and everything its evaluation found. Figures are in world units;
/// without a path (an invalid start or goal) they are NaN and the arrays are empty.
#[pyclass(name = "PathEvaluation", module = "bumpsurf_rs", subclass, frozen)]
pub struct PyPathEvaluation {
    path: Option<EvaluatedPath>,
    limits: bumpsurf::path::PathLimits,
}

impl PyPathEvaluation {
    fn figure(&self, f: impl Fn(&bumpsurf::path::Evaluation) -> f64) -> f64 {
        self.path.as_ref().map_or(f64::NAN, |p| f(&p.evaluation))
    }

    fn value(&self) -> serde_json::Value {
        self.path
            .as_ref()
            .map_or(serde_json::Value::Null, EvaluatedPath::to_value)
    }
}

#[pymethods]
impl PyPathEvaluation {
    /// Whether the curvature and clearance bounds hold.
    #[getter]
    fn feasible(&self) -> bool {
        self.path.as_ref().is_some_and(|p| p.evaluation.feasible)
    }

    /// Planar arc length.
    #[getter]
    fn length(&self) -> f64 {
        self.figure(|e| e.length)
    }

    /// Length on the Bump-Surface (the objective).
    #[getter]
    fn surface_length(&self) -> f64 {
        self.figure(|e| e.surface_length)
    }

    /// Exact maximum curvature over the whole curve.
    #[getter]
    fn max_curvature(&self) -> f64 {
        self.figure(|e| e.max_curvature)
    }

    /// The paper's second-difference estimate of the maximum curvature.
    #[getter]
    fn max_curvature_discrete(&self) -> f64 {
        self.figure(|e| e.max_curvature_discrete)
    }

    /// Smallest clearance over the samples.
    #[getter]
    fn min_clearance(&self) -> f64 {
        self.figure(|e| e.min_clearance)
    }

    /// The curvature bound `tan(max_steer) / wheelbase`.
    #[getter]
    fn curvature_limit(&self) -> f64 {
        self.limits.max_curvature
    }

    /// The clearance bound.
    #[getter]
    fn d_safe(&self) -> f64 {
        self.limits.d_safe
    }

    /// How much each constraint is violated: `curvature_excess` (relative),
    /// `clearance_shortfall` (largest, world units), `clearance_samples` (count).
    #[getter]
    fn violations(&self) -> (f64, f64, usize) {
        self.path.as_ref().map_or((f64::NAN, f64::NAN, 0), |p| {
            let e = &p.evaluation;
            (
                e.curvature_excess,
                e.clearance_shortfall,
                e.clearance_violations,
            )
        })
    }

    /// The equal chord between consecutive samples.
    #[getter]
    fn sample_spacing(&self) -> f64 {
        self.figure(|e| e.sample_spacing)
    }

    /// The control polygon, `(K, 2)`.
    #[getter]
    fn control_points<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        let flat = self
            .path
            .iter()
            .flat_map(|p| p.control_points.iter().flat_map(|q| [q.x, q.y]))
            .collect();
        array2(py, flat, 2)
    }

    /// The samples as poses `[x, y, theta]`, `(Np, 3)`, heading along the tangent.
    #[getter]
    fn poses<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        let flat = self
            .path
            .iter()
            .flat_map(|p| p.samples.poses.iter().flat_map(|q| [q.x, q.y, q.theta]))
            .collect();
        array2(py, flat, 3)
    }

    /// Exact curvature at each sample, `(Np,)`.
    #[getter]
    fn curvature<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        array1(
            py,
            self.path
                .as_ref()
                .map_or(Vec::new(), |p| p.samples.curvature.clone()),
        )
    }

    /// Clearance at each sample, `(Np,)`.
    #[getter]
    fn clearance<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        array1(
            py,
            self.path
                .as_ref()
                .map_or(Vec::new(), |p| p.samples.clearance.clone()),
        )
    }

    /// Everything as a dict of plain values (arrays as lists).
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        from_json(py, &self.value())
    }

    /// Everything as JSON text.
    fn to_json(&self) -> String {
        serde_json::to_string_pretty(&self.value()).expect("results are JSON")
    }
}

/// The outcome of `plan`: a status after OMPL's, the path (see `PathEvaluation`) and the
/// search's record.
#[pyclass(name = "PlanResult", module = "bumpsurf_rs", extends = PyPathEvaluation, frozen)]
pub struct PyPlanResult {
    inner: PlanResult,
}

impl PyPlanResult {
    /// The Rust result.
    pub fn result(&self) -> &PlanResult {
        &self.inner
    }
}

#[pymethods]
impl PyPlanResult {
    /// The result in one line (the CLI's text).
    fn summary(&self) -> String {
        self.inner.summary()
    }

    /// `"exact"`, `"approximate"`, `"invalid_start"`, `"invalid_goal"` or `"timeout"`.
    #[getter]
    fn status(&self) -> &'static str {
        self.inner.status.as_str()
    }

    /// Why, when the status is not `"exact"`.
    #[getter]
    fn reason(&self) -> Option<String> {
        self.inner.reason.clone()
    }

    /// `"extended"` or `"paper"`: the planner that ran (`planner.mode`).
    #[getter]
    fn mode(&self) -> &'static str {
        self.inner.mode.as_str()
    }

    /// The GA runs in order, each a dict: `control_points`, `seed`, `generations`,
    /// `evaluations`, `status`.
    #[getter]
    fn attempts<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let value = serde_json::to_value(&self.inner.attempts).expect("attempts are JSON");
        from_json(py, &value)
    }

    /// Best fitness per generation, the initial population first (the runs one after
    /// another).
    #[getter]
    fn history<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        array1(
            py,
            self.inner.history.iter().map(|h| h.best_fitness).collect(),
        )
    }

    /// Mean fitness per generation.
    #[getter]
    fn mean_fitness<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        array1(
            py,
            self.inner.history.iter().map(|h| h.mean_fitness).collect(),
        )
    }

    /// Feasible chromosomes per generation.
    #[getter]
    fn feasible_count(&self) -> Vec<usize> {
        self.inner.history.iter().map(|h| h.feasible).collect()
    }

    /// Generations run after the initial populations, over every run.
    #[getter]
    fn generations(&self) -> usize {
        self.inner.generations()
    }

    /// Chromosomes scored.
    #[getter]
    fn evaluations(&self) -> usize {
        self.inner.evaluations
    }

    /// Wall-clock time of the query, seconds.
    #[getter]
    fn elapsed_s(&self) -> f64 {
        self.inner.elapsed_s
    }

    /// The seed used.
    #[getter]
    fn seed(&self) -> u64 {
        self.inner.seed
    }

    /// Worker threads used (at most 2).
    #[getter]
    fn threads(&self) -> usize {
        self.inner.threads
    }

    /// Things worth knowing (a capped thread count, say).
    #[getter]
    fn warnings(&self) -> Vec<String> {
        self.inner.warnings.clone()
    }

    /// Everything as a dict of plain values (arrays as lists).
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        from_json(py, &self.inner.to_value())
    }

    /// Everything as JSON text: the same keys as `bumpsurf plan -o`.
    fn to_json(&self) -> String {
        serde_json::to_string_pretty(&self.inner.to_value()).expect("results are JSON")
    }

    fn __repr__(&self) -> String {
        format!(
            "PlanResult(status={:?}, length={:.4}, generations={}, elapsed_s={:.3})",
            self.inner.status.as_str(),
            self.inner
                .path
                .as_ref()
                .map_or(f64::NAN, |p| p.evaluation.length),
            self.inner.generations(),
            self.inner.elapsed_s
        )
    }
}

pub fn plan_result(py: Python<'_>, result: PlanResult) -> PyResult<Bound<'_, PyPlanResult>> {
    let base = PyPathEvaluation {
        path: result.path.clone(),
        limits: result.limits,
    };
    Bound::new(
        py,
        PyClassInitializer::from(base).add_subclass(PyPlanResult { inner: result }),
    )
}

/// Plans the global path of a scenario (Static/GA on the Bump-Surface), the GIL released.
///
/// `progress(generation, best_fitness, feasible_count)` is called once per generation;
/// an exception it raises stops the plan and propagates. Ctrl-C stops it too.
#[pyfunction]
#[pyo3(signature = (scenario, progress = None))]
pub fn plan<'py>(
    py: Python<'py>,
    scenario: &PyScenario,
    progress: Option<Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyPlanResult>> {
    let scenario = scenario.inner.clone();
    let progress = progress.map(Bound::unbind);
    let mut raised: Option<PyErr> = None;
    let outcome = {
        let raised = &mut raised;
        interruptible(py, move |cancel| {
            let mut observer = |g: &GenerationStats| match &progress {
                None => ControlFlow::Continue(()),
                Some(callback) => Python::attach(|py| {
                    match callback.call1(py, (g.generation, g.best_fitness, g.feasible)) {
                        Ok(_) => ControlFlow::Continue(()),
                        Err(e) => {
                            *raised = Some(e);
                            ControlFlow::Break(())
                        }
                    }
                }),
            };
            planner::plan_with_observer(&scenario, &mut observer, cancel)
        })
    };
    match (outcome, raised) {
        (_, Some(e)) => Err(e),
        (Ok(result), None) => plan_result(py, result),
        (Err(e), None) => Err(e),
    }
}

/// Evaluates any control polygon (world units, `(K, 2)`) as the planner would: lengths,
/// curvature (exact and the paper's estimate), clearance at every sample, feasibility.
#[pyfunction]
pub fn evaluate_path(
    py: Python<'_>,
    scenario: &PyScenario,
    control_points: &Bound<'_, PyAny>,
) -> PyResult<PyPathEvaluation> {
    let control_points = matrix("control_points", control_points)?;
    let points: Vec<Point2<f64>> = rows("control_points", &control_points, 2)?
        .into_iter()
        .map(|r| Point2::new(r[0], r[1]))
        .collect();
    let scenario = scenario.inner.clone();
    let path = detached(py, move || {
        if points.len() < 3 {
            return Err(Error::argument(
                "control_points",
                format!("need at least 3 points, got {}", points.len()),
            ));
        }
        planner::evaluate_path(&scenario, &points)
    })?;
    Ok(PyPathEvaluation {
        limits: path.limits,
        path: Some(path),
    })
}
