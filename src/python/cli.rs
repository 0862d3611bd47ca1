//! `bumpsurf_rs._bumpsurf_rs.cli_main`: the Rust command line ([`bumpsurf::cli`]) run from
//! Python, so that the `bumpsurf` console script and `python -m bumpsurf_rs` print exactly
//! what the standalone binary prints.
//!
//! The command runs on a worker thread with the GIL released. Ctrl-C stops it within a
//! scored piece of a plan or a simulation step, as `bumpsurf_rs.plan` and `simulate` do,
//! and is re-raised as `KeyboardInterrupt`; the demo's picture callback is called with the
//! GIL held, and an exception it raises propagates.

use std::path::Path;

use pyo3::prelude::*;

use crate::interrupt::interruptible;
use crate::planner::plan_result;
use crate::scenario::PyScenario;
use crate::sim::PySimResult;
use bumpsurf::cli::{run_with, Face};
use bumpsurf::scenario::Scenario;
use bumpsurf::sim::SimResult;
use bumpsurf::Error;

/// Calls `draw(scenario, plan, sim, out)` and returns the names it gives back.
fn draw(
    py: Python<'_>,
    callback: &Py<PyAny>,
    scenario: &Scenario,
    sim: &SimResult,
    out: &Path,
) -> PyResult<Vec<String>> {
    let scenario = PyScenario {
        inner: scenario.clone(),
    };
    let plan = plan_result(py, sim.global_plan.clone())?;
    let sim = PySimResult::new(sim.clone());
    callback
        .call1(py, (scenario, plan, sim, out.to_path_buf()))?
        .extract::<Vec<String>>(py)
}

/// Runs the command line `argv` (without the program name) and returns its exit code:
/// 0 success, 1 a run that did not succeed, 2 bad input (one line on stderr).
///
/// `prog` names the program in usage and errors; `extra_commands`, `(name, help)` pairs,
/// are listed in `--help` (the caller runs them itself); `demo_pictures(scenario, plan,
/// sim, out)` draws the demo's pictures into `out` and returns the file names written.
#[pyfunction]
#[pyo3(signature = (argv, *, prog = "bumpsurf".to_string(), extra_commands = Vec::new(), demo_pictures = None))]
pub fn cli_main(
    py: Python<'_>,
    argv: Vec<String>,
    prog: String,
    extra_commands: Vec<(String, String)>,
    demo_pictures: Option<Py<PyAny>>,
) -> PyResult<i32> {
    let mut raised: Option<PyErr> = None;
    let code = {
        let raised = &mut raised;
        interruptible(py, move |cancel| {
            let extra: Vec<(&str, &str)> = extra_commands
                .iter()
                .map(|(n, a)| (n.as_str(), a.as_str()))
                .collect();
            let pictures = demo_pictures.as_ref().map(|callback| {
                Box::new(move |s: &Scenario, r: &SimResult, out: &Path| {
                    Python::attach(|py| draw(py, callback, s, r, out)).map_err(|e| {
                        *raised = Some(e);
                        Error::Interrupted
                    })
                }) as Box<bumpsurf::cli::Pictures<'_>>
            });
            let face = Face {
                prog: &prog,
                extra_commands: &extra,
                cancel: cancel.clone(),
                pictures,
            };
            let args = std::iter::once(prog.clone()).chain(argv);
            Ok(run_with(args, face))
        })?
    };
    match raised {
        Some(e) => Err(e),
        None => Ok(code),
    }
}
