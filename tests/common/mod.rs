//! What the integration tests share: the example scenarios.

use bumpsurf::scenario::Scenario;

/// The example scenario `scenarios/NAME.json`.
pub fn example(name: &str) -> Scenario {
    Scenario::load(format!(
        "{}/scenarios/{name}.json",
        env!("CARGO_MANIFEST_DIR")
    ))
    .unwrap()
}
