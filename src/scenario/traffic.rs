//! How a mover behaves (docs/method.md §4.6): replayed blind to the robot, as the paper's
//! movers are, or reacting to the road users around it, as the benchmarks of the field
//! replay their logs (nuPlan's and Waymax's reactive agents drive by the Intelligent
//! Driver Model; pedestrian simulators use the social force model). Each parameter has a
//! default, may be set for all movers in `sim.traffic`, and for one mover in its own
//! `idm` or `social_force` field, which wins.

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

use super::types::{MovingObstacle, Robot};
use super::validate::{finite, non_negative, positive, probability, require};
use crate::traffic::{IdmParams, SocialForceParams};
use crate::Result;

/// How a mover moves.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum Behaviour {
    /// Its constant velocity or its recording, blind to the robot (the paper's
    /// Assumption 5).
    #[default]
    Replay,
    /// It keeps the geometry of its path (its line, or its recording's path) and chooses
    /// its speed by the Intelligent Driver Model against the nearest road user ahead in
    /// its lane, the robot included, with its recording's speed (or its constant speed)
    /// as the desired one.
    Idm,
    /// A pedestrian: drawn towards where its recording (or its line) goes next and
    /// pushed off the robot, the other movers and the obstacles by the social force model.
    SocialForce,
}

/// The Intelligent Driver Model's parameters (M. Treiber, A. Hennecke and D. Helbing,
/// Physical Review E 62, 2000, doi:10.1103/PhysRevE.62.1805), each optional: unset, it
/// falls back to `sim.traffic.idm`, then to its default.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct IdmFields {
    /// `a`, the most it accelerates (world units per s², > 0). Default: the robot's
    /// `max_accel` (Treiber and Kesting's city car: 1 m/s²).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(extend("exclusiveMinimum" = 0.0))]
    pub max_accel: Option<f64>,
    /// `b`, the deceleration it is comfortable with (world units per s², > 0). Default:
    /// 0.75 times the robot's `max_decel` (Treiber and Kesting's 1.5 m/s² against an `a`
    /// of 1).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(extend("exclusiveMinimum" = 0.0))]
    pub comfortable_decel: Option<f64>,
    /// The hardest it can brake (world units per s², > 0): the model's emergency
    /// braking is clipped there. Default: the robot's `max_decel`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(extend("exclusiveMinimum" = 0.0))]
    pub max_decel: Option<f64>,
    /// `T`, the time headway it keeps (s, > 0). Default 1 (Treiber and Kesting, Traffic
    /// Flow Dynamics, 2013, Table 11.2, city traffic).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(extend("exclusiveMinimum" = 0.0))]
    pub time_headway: Option<f64>,
    /// `s0`, the gap it keeps at a standstill, in its own lengths (> 0). Default 0.4
    /// (their 2 m behind a 5 m car).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(extend("exclusiveMinimum" = 0.0))]
    pub min_gap: Option<f64>,
    /// `δ`, the acceleration exponent (> 0). Default 4 (the model's paper).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(extend("exclusiveMinimum" = 0.0))]
    pub exponent: Option<f64>,
}

/// The social force model's parameters (D. Helbing and P. Molnár, Physical Review E 51,
/// 1995, doi:10.1103/PhysRevE.51.4282), each optional: unset, it falls back to
/// `sim.traffic.social_force`, then to its default, the paper's (in metres and seconds: a
/// scenario in other units sets them).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct SocialForceFields {
    /// `τ`, the relaxation time towards the desired velocity (s, > 0). Default 0.5.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(extend("exclusiveMinimum" = 0.0))]
    pub relaxation: Option<f64>,
    /// `V0`, the repulsion between road users (world units² per s², >= 0). Default 2.1.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(extend("minimum" = 0.0))]
    pub strength: Option<f64>,
    /// `σ`, its range (world units, > 0). Default 0.3.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(extend("exclusiveMinimum" = 0.0))]
    pub range: Option<f64>,
    /// `Δt`, how far ahead the other's step is looked at (s, >= 0). Default 2.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(extend("minimum" = 0.0))]
    pub step_time: Option<f64>,
    /// `U0`, an obstacle's repulsion (world units² per s², >= 0). Default 10.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(extend("minimum" = 0.0))]
    pub obstacle_strength: Option<f64>,
    /// `R`, its range (world units, > 0). Default 0.2.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(extend("exclusiveMinimum" = 0.0))]
    pub obstacle_range: Option<f64>,
    /// `φ`, the half-angle of the field of view (degrees, in [0, 180]). Default 100.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(range(min = 0.0, max = 180.0))]
    pub view_angle: Option<f64>,
    /// `c`, the weight of what lies outside it (in [0, 1]). Default 0.5.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(range(min = 0.0, max = 1.0))]
    pub behind_weight: Option<f64>,
    /// The fastest it walks, as a multiple of its desired speed (>= 1). Default 1.3.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(range(min = 1.0))]
    pub max_speed_factor: Option<f64>,
    /// How far ahead along its recording (or line) it aims (s, > 0): its desired velocity
    /// points to where the recording is that long from now. Default 1.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(extend("exclusiveMinimum" = 0.0))]
    pub lookahead: Option<f64>,
}

/// The reactive movers' parameters for all movers (`sim.traffic`); a mover's own `idm` or
/// `social_force` field wins field by field.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields, default)]
pub struct TrafficTunables {
    /// The Intelligent Driver Model's, for every `idm` mover.
    pub idm: IdmFields,
    /// The social force model's, for every `social_force` mover.
    pub social_force: SocialForceFields,
}

/// How fast a pedestrian's velocity may change (m/s²): a walker at 1.5 m/s stops or turns
/// aside within about a second. The ETH/UCY importer's `max_accel`, and a social force
/// pedestrian's bound where it has none.
pub const PEDESTRIAN_ACCEL: f64 = 1.5;

impl TrafficTunables {
    /// The IDM parameters of `mover` (its own fields, then these, then the defaults from
    /// the `robot`'s limits and the mover's length).
    pub fn idm(&self, mover: &MovingObstacle, robot: &Robot) -> IdmParams {
        let own = mover.idm.clone().unwrap_or_default();
        let pick =
            |own: Option<f64>, all: Option<f64>, default: f64| own.or(all).unwrap_or(default);
        let all = &self.idm;
        IdmParams {
            max_accel: pick(own.max_accel, all.max_accel, robot.max_accel),
            comfortable_decel: pick(
                own.comfortable_decel,
                all.comfortable_decel,
                0.75 * robot.max_decel,
            ),
            max_decel: pick(own.max_decel, all.max_decel, robot.max_decel),
            time_headway: pick(own.time_headway, all.time_headway, 1.0),
            min_gap: pick(own.min_gap, all.min_gap, 0.4) * mover.length_or(robot),
            exponent: pick(own.exponent, all.exponent, 4.0),
        }
    }

    /// The social force parameters of `mover` (its own fields, then these, then the
    /// paper's), with its acceleration bound (its `max_accel`, else
    /// [`PEDESTRIAN_ACCEL`]), and how far ahead it aims.
    pub fn social_force(&self, mover: &MovingObstacle) -> (SocialForceParams, f64) {
        let own = mover.social_force.clone().unwrap_or_default();
        let all = &self.social_force;
        let pick =
            |own: Option<f64>, all: Option<f64>, default: f64| own.or(all).unwrap_or(default);
        let params = SocialForceParams {
            relaxation: pick(own.relaxation, all.relaxation, 0.5),
            strength: pick(own.strength, all.strength, 2.1),
            range: pick(own.range, all.range, 0.3),
            step_time: pick(own.step_time, all.step_time, 2.0),
            obstacle_strength: pick(own.obstacle_strength, all.obstacle_strength, 10.0),
            obstacle_range: pick(own.obstacle_range, all.obstacle_range, 0.2),
            view_angle: pick(own.view_angle, all.view_angle, 100.0).to_radians(),
            behind_weight: pick(own.behind_weight, all.behind_weight, 0.5),
            max_speed_factor: pick(own.max_speed_factor, all.max_speed_factor, 1.3),
            max_accel: mover.max_accel.unwrap_or(PEDESTRIAN_ACCEL),
        };
        (params, pick(own.lookahead, all.lookahead, 1.0))
    }
}

/// A mover's behaviour and its own parameters: each model's fields only with its
/// behaviour, each within its range.
pub(super) fn check_reaction(at: &str, mover: &MovingObstacle) -> Result<()> {
    let given = |name: &str, behaviour: Behaviour| {
        require(
            mover.behaviour == behaviour,
            &format!("{at}.{name}"),
            format!("given only with behaviour `{name}`"),
            format!("it with behaviour `{}`", mover.behaviour.as_str()),
        )
    };
    if let Some(idm) = &mover.idm {
        given("idm", Behaviour::Idm)?;
        check_idm(&format!("{at}.idm"), idm)?;
    }
    if let Some(sf) = &mover.social_force {
        given("social_force", Behaviour::SocialForce)?;
        check_social_force(&format!("{at}.social_force"), sf)?;
    }
    Ok(())
}

/// Every IDM parameter given is positive.
pub(super) fn check_idm(at: &str, idm: &IdmFields) -> Result<()> {
    let fields = [
        ("max_accel", idm.max_accel),
        ("comfortable_decel", idm.comfortable_decel),
        ("max_decel", idm.max_decel),
        ("time_headway", idm.time_headway),
        ("min_gap", idm.min_gap),
        ("exponent", idm.exponent),
    ];
    for (name, value) in fields {
        if let Some(v) = value {
            positive(&format!("{at}.{name}"), v)?;
        }
    }
    Ok(())
}

/// Every social force parameter given is within its range.
pub(super) fn check_social_force(at: &str, sf: &SocialForceFields) -> Result<()> {
    let field = |name: &str| format!("{at}.{name}");
    for (name, value) in [
        ("relaxation", sf.relaxation),
        ("range", sf.range),
        ("obstacle_range", sf.obstacle_range),
        ("lookahead", sf.lookahead),
    ] {
        if let Some(v) = value {
            positive(&field(name), v)?;
        }
    }
    for (name, value) in [
        ("strength", sf.strength),
        ("step_time", sf.step_time),
        ("obstacle_strength", sf.obstacle_strength),
    ] {
        if let Some(v) = value {
            non_negative(&field(name), v)?;
        }
    }
    if let Some(angle) = sf.view_angle {
        finite(&field("view_angle"), angle)?;
        require(
            (0.0..=180.0).contains(&angle),
            &field("view_angle"),
            "between 0 and 180 (degrees)",
            angle,
        )?;
    }
    if let Some(c) = sf.behind_weight {
        probability(&field("behind_weight"), c)?;
    }
    if let Some(f) = sf.max_speed_factor {
        finite(&field("max_speed_factor"), f)?;
        require(f >= 1.0, &field("max_speed_factor"), ">= 1", f)?;
    }
    Ok(())
}

impl Behaviour {
    /// Its name in the scenario file.
    pub fn as_str(&self) -> &'static str {
        match self {
            Behaviour::Replay => "replay",
            Behaviour::Idm => "idm",
            Behaviour::SocialForce => "social_force",
        }
    }
}

#[cfg(test)]
mod tests {
    use crate::scenario::{Behaviour, Scenario};

    fn with_mover(mover: &str, sim: &str) -> crate::Result<Scenario> {
        Scenario::from_json(&format!(
            r#"{{
            "world": {{"xmin": 0, "ymin": 0, "xmax": 10, "ymax": 5}},
            "robot": {{"length": 0.5, "width": 0.25, "wheelbase": 0.35, "rear_overhang": 0.075,
                      "max_steer": 0.5}},
            "start": {{"x": 1, "y": 2.5, "theta": 0}}, "goal": {{"x": 9, "y": 2.5, "theta": 0}},
            "moving_obstacles": [{mover}], "sim": {sim}
        }}"#
        ))
    }

    #[test]
    fn a_behaviour_and_its_parameters_resolve_mover_first_then_the_scenarios_then_defaults() {
        let s = with_mover(
            r#"{"x": 0, "y": 2.5, "theta": 0, "speed": 1, "behaviour": "idm",
                "idm": {"time_headway": 1.5}}"#,
            r#"{"traffic": {"idm": {"time_headway": 2.0, "exponent": 2.0}}}"#,
        )
        .unwrap();
        let m = &s.moving_obstacles[0];
        assert_eq!(m.behaviour, Behaviour::Idm);
        let p = s.sim.traffic.idm(m, &s.robot);
        assert_eq!((p.time_headway, p.exponent), (1.5, 2.0));
        // the defaults: the robot's limits, 0.4 of its own length
        assert_eq!(
            (p.max_accel, p.max_decel),
            (s.robot.max_accel, s.robot.max_decel)
        );
        assert_eq!(p.comfortable_decel, 0.75 * s.robot.max_decel);
        assert!((p.min_gap - 0.2).abs() < 1e-15);
        // written out and read back
        assert_eq!(Scenario::from_json(&s.to_json()).unwrap(), s);
        let replay = with_mover(r#"{"x": 0, "y": 2.5, "theta": 0, "speed": 1}"#, "{}").unwrap();
        assert_eq!(replay.moving_obstacles[0].behaviour, Behaviour::Replay);
        assert!(
            !replay.to_json().contains("behaviour"),
            "replay is the default, left out"
        );
    }

    #[test]
    fn a_models_parameters_out_of_range_or_without_its_behaviour_are_refused_by_name() {
        let idm = r#"{"x": 0, "y": 2.5, "theta": 0, "speed": 1, "idm": {"time_headway": 1}}"#;
        let e = with_mover(idm, "{}").unwrap_err().to_string();
        assert_eq!(
            e,
            "moving_obstacles[0].idm: must be given only with behaviour `idm`, got it with \
             behaviour `replay`"
        );
        let bad = r#"{"x": 0, "y": 2.5, "theta": 0, "speed": 1, "behaviour": "idm",
                      "idm": {"min_gap": -1}}"#;
        let e = with_mover(bad, "{}").unwrap_err().to_string();
        assert_eq!(e, "moving_obstacles[0].idm.min_gap: must be > 0, got -1");
        let shared = r#"{"traffic": {"social_force": {"view_angle": 200}}}"#;
        let m = r#"{"x": 0, "y": 2.5, "theta": 0, "speed": 1}"#;
        let e = with_mover(m, shared).unwrap_err().to_string();
        assert_eq!(
            e,
            "sim.traffic.social_force.view_angle: must be between 0 and 180 (degrees), got 200"
        );
        let unknown = r#"{"x": 0, "y": 2.5, "theta": 0, "speed": 1, "behaviour": "idmm"}"#;
        let e = with_mover(unknown, "{}").unwrap_err().to_string();
        assert!(e.starts_with("moving_obstacles[0]"), "{e}");
        assert!(e.contains("idmm"), "{e}");
    }
}
