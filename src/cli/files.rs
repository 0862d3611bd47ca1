//! The files the CLI reads and writes besides scenarios: results as JSON, and a saved plan
//! read back to be driven again.

use std::path::Path;

use crate::na::Point2;
use crate::planner::{adopt_path, PlanResult};
use crate::scenario::Scenario;
use crate::Error;

/// Writes `value` as pretty-printed JSON; a file that cannot be written is [`Error::Io`].
pub fn write_json(out: &Path, value: &serde_json::Value) -> Result<(), Error> {
    let text = serde_json::to_string_pretty(value).expect("results are JSON");
    std::fs::write(out, text).map_err(|source| Error::Io {
        path: out.display().to_string(),
        source,
    })
}

/// Writes a scenario as [`Scenario::to_json`] does: its sections in the documented order,
/// every default written out.
pub fn write_scenario(out: &Path, scenario: &Scenario) -> Result<(), Error> {
    std::fs::write(out, scenario.to_json()).map_err(|source| Error::Io {
        path: out.display().to_string(),
        source,
    })
}

/// The plan saved by `bumpsurf plan -o` (only its `control_points` are read), evaluated
/// again in `scenario`'s world, so that a plan from another scenario is scored honestly.
pub fn read_plan(scenario: &Scenario, file: &Path) -> Result<PlanResult, Error> {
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
