//! The run's settings, resolved once from the scenario (docs/method.md §4, "settings"):
//! the tunables of the scenario's `sim` section (how the routes are sampled, how often a
//! failed search is tried again, what counts as standing, and the motions the escape,
//! detour and replan searches try: `crate::scenario::tunables`, each documented with its
//! default), and the one rule for standing. Each is relative to the robot's size or its
//! cruise speed where it is a length or a speed, so that a scenario in millimetres runs
//! as the same one in metres.

use crate::decision::Mover;
use crate::local::SpeedLimits;
use crate::scenario::{DetourTunables, EscapeTunables, ReplanTunables, Scenario, Standing};

/// How long a shifted route holds its offset, in robot lengths; the last stands for "as
/// long as the route allows" (back just before the goal). Not a scenario field: the last
/// has no number a scenario file could write.
pub(super) const HOLDS_IN_LENGTHS: [f64; 3] = [4.0, 12.0, f64::INFINITY];

/// The settings of one run, read from the scenario before its first step.
#[derive(Debug, Clone)]
pub(super) struct RunSettings {
    /// Arc spacing of the routes, in units of the robot's smaller side.
    pub(super) route_spacing: f64,
    pub(super) standing: Standing,
    pub(super) escape: EscapeTunables,
    pub(super) detour: DetourTunables,
    pub(super) replan: ReplanTunables,
    /// The robot's cruise speed, which the standing rule is relative to.
    cruise: f64,
}

impl RunSettings {
    /// The settings of `scenario`'s runs.
    pub(super) fn of_scenario(scenario: &Scenario) -> Self {
        let sim = &scenario.sim;
        RunSettings {
            route_spacing: sim.route_spacing,
            standing: sim.standing.clone(),
            escape: sim.escape.clone(),
            detour: sim.detour.clone(),
            replan: sim.replan.clone(),
            cruise: SpeedLimits::of_robot(&scenario.robot).cruise,
        }
    }

    /// The rule for standing, the robot's side: it stands at speed `v` up to
    /// `sim.standing.robot` of cruise speed (the guards count since when it stands).
    pub(super) fn robot_stands(&self, v: f64) -> bool {
        v <= self.standing.robot * self.cruise
    }

    /// The rule for standing, a mover's side: it stands below `sim.standing.mover` of
    /// the robot's cruise speed (at least 0.001 world units per second for a robot whose
    /// cruise speed is 0), whatever its heading (the replan plans around it, the robot
    /// held back by it looks for a way past). Strictly below, where the robot's own
    /// rule counts its threshold as standing: both as they were first written, so that the
    /// runs stay the same bit for bit.
    pub(super) fn mover_stands(&self, m: &Mover) -> bool {
        m.speed.abs() < self.standing.mover * self.cruise.max(1e-3)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::{Footprint, Pose2};

    #[test]
    fn the_robot_stands_up_to_its_threshold_a_mover_strictly_below_its_own() {
        let file = concat!(env!("CARGO_MANIFEST_DIR"), "/scenarios/crossing.json");
        let mut scenario = Scenario::load(file).unwrap();
        scenario.robot.speed = 2.0;
        let settings = RunSettings::of_scenario(&scenario);
        assert!(settings.robot_stands(0.0) && settings.robot_stands(0.1));
        assert!(!settings.robot_stands(0.1 + 1e-12));
        let at = |speed: f64| {
            Mover::new(
                Pose2::new(0.0, 0.0, 0.0),
                speed,
                Footprint::new(1.0, 0.5, 0.1),
            )
        };
        assert!(settings.mover_stands(&at(0.0)) && settings.mover_stands(&at(0.039)));
        assert!(!settings.mover_stands(&at(0.04)));
        // swept from the scenario
        scenario.sim.standing.mover = 0.5;
        assert!(RunSettings::of_scenario(&scenario).mover_stands(&at(0.9)));
    }
}
