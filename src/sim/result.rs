//! What a simulation reports: the run's outcome, its event log, the recorded motions and
//! assessments, the detours, and their text and JSON forms.

use parry2d_f64::na::Point2;
use serde_json::{json, Value};

use super::event::Event;

use super::event_data::Unavoidable;
use crate::geometry::Pose2;
use crate::planner::PlanResult;

/// How a run ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Outcome {
    /// The robot reached the goal without touching anything.
    ReachedGoal,
    /// The robot's rectangle touched an obstacle; the run stopped there.
    Collision,
    /// `t_max` passed first.
    Timeout,
    /// There was no feasible global path to drive.
    NoPath,
}

impl Outcome {
    /// The name used in JSON, Python and the CLI.
    pub fn as_str(self) -> &'static str {
        match self {
            Outcome::ReachedGoal => "reached_goal",
            Outcome::Collision => "collision",
            Outcome::Timeout => "timeout",
            Outcome::NoPath => "no_path",
        }
    }
}

/// A recorded motion: one row per step.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Track {
    /// Time (s).
    pub t: Vec<f64>,
    /// Reference point x.
    pub x: Vec<f64>,
    /// Reference point y.
    pub y: Vec<f64>,
    /// Heading.
    pub theta: Vec<f64>,
}

impl Track {
    pub(super) fn push(&mut self, t: f64, pose: &Pose2) {
        self.t.push(t);
        self.x.push(pose.x);
        self.y.push(pose.y);
        self.theta.push(pose.theta);
    }
}

/// What the decision algorithm said about one obstacle, step by step while in view.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct AssessmentTrack {
    /// Time (s).
    pub t: Vec<f64>,
    /// TTC (INFINITY when no risk).
    pub ttc: Vec<f64>,
    /// Probability of collision.
    pub probability: Vec<f64>,
    /// Action for this obstacle alone.
    pub action: Vec<&'static str>,
    /// The collision area (four corners) when there is one.
    pub collision_area: Vec<Option<[Point2<f64>; 4]>>,
}

/// A detour the robot planned and drove.
#[derive(Debug, Clone)]
pub struct LocalPath {
    /// When it was planned.
    pub t: f64,
    /// For which obstacle.
    pub obstacle: usize,
    /// The obstacle's lane, the virtual obstacle it avoided.
    pub lane: Vec<Point2<f64>>,
    /// The detour as planned.
    pub plan: PlanResult,
}

/// The outcome of a simulation.
#[derive(Debug, Clone)]
pub struct SimResult {
    /// How the run ended (stored once: [`SimResult::reached_goal`] and
    /// [`SimResult::collided`] derive from it).
    pub outcome: Outcome,
    /// Why the encounter could not be avoided by the method, when that was found out and
    /// still held at the end (braking at once is hit while moving, and no escape exists).
    pub unavoidable: Option<Unavoidable>,
    /// Time of arrival at the goal.
    pub time_to_goal: Option<f64>,
    /// Smallest distance between the robot's rectangle and a moving obstacle's.
    pub min_separation: f64,
    /// Largest distance of the robot's reference point from the global path (its
    /// reversing legs, off the path by design, not counted).
    pub max_path_deviation: f64,
    /// The robot's poses, one per step.
    pub trajectory: Track,
    /// Speed per step: negative where a fleet robot backs along a reversing leg.
    pub speed: Vec<f64>,
    /// Steering angle per step, `atan(wheelbase · κ)`.
    pub steer: Vec<f64>,
    /// Each moving obstacle's poses while present.
    pub obstacles: Vec<Track>,
    /// Each moving obstacle's assessments while in view.
    pub assessments: Vec<AssessmentTrack>,
    /// What happened, in order.
    pub events: Vec<Event>,
    /// The global path.
    pub global_plan: PlanResult,
    /// The detours.
    pub local_paths: Vec<LocalPath>,
    /// Wall-clock time of the whole run (planning included), seconds.
    pub elapsed_s: f64,
}

impl SimResult {
    /// The result of a run of `n` movers along `global` that has not started yet.
    pub(super) fn before_start(global: PlanResult, n: usize) -> Self {
        SimResult {
            outcome: Outcome::Timeout,
            unavoidable: None,
            time_to_goal: None,
            min_separation: f64::INFINITY,
            max_path_deviation: 0.0,
            trajectory: Track::default(),
            speed: Vec::new(),
            steer: Vec::new(),
            obstacles: vec![Track::default(); n],
            assessments: vec![AssessmentTrack::default(); n],
            events: Vec::new(),
            global_plan: global,
            local_paths: Vec::new(),
            elapsed_s: 0.0,
        }
    }

    /// Whether the robot reached the goal.
    pub fn reached_goal(&self) -> bool {
        self.outcome == Outcome::ReachedGoal
    }

    /// Whether the robot's rectangle touched an obstacle.
    pub fn collided(&self) -> bool {
        self.outcome == Outcome::Collision
    }

    /// The outcome in one line.
    pub fn outcome_line(&self) -> String {
        let mut line = format!(
            "{}: reached goal {}, collided {}, time to goal {}, min separation {:.3}, max path deviation {:.3}, {} detour(s), {:.2} s",
            self.outcome.as_str(),
            self.reached_goal(),
            self.collided(),
            self.time_to_goal
                .map_or("-".to_string(), |t| format!("{t:.2} s")),
            self.min_separation,
            self.max_path_deviation,
            self.local_paths.len(),
            self.elapsed_s
        );
        if let Some(why) = &self.unavoidable {
            line.push_str("\nunavoidable: ");
            line.push_str(&why.text());
        }
        line
    }

    /// A short report of the run: the global plan, every event, the outcome.
    pub fn report(&self) -> String {
        let mut lines = vec![format!("plan      {}", self.global_plan.summary())];
        lines.extend(self.events.iter().map(Event::line));
        lines.push(self.outcome_line());
        lines.join("\n")
    }

    /// The result as JSON: the trajectory and tracks as columns.
    pub fn to_value(&self) -> Value {
        let finite = |x: f64| if x.is_finite() { Some(x) } else { None };
        json!({
            "reached_goal": self.reached_goal(),
            "collided": self.collided(),
            "outcome": self.outcome.as_str(),
            "unavoidable": self.unavoidable.as_ref().map(Unavoidable::to_value),
            "time_to_goal": self.time_to_goal,
            "min_separation": finite(self.min_separation),
            "max_path_deviation": self.max_path_deviation,
            "trajectory": {
                "t": self.trajectory.t, "x": self.trajectory.x, "y": self.trajectory.y,
                "theta": self.trajectory.theta, "v": self.speed, "steer": self.steer,
            },
            "obstacles": self.obstacles.iter().map(|o| json!({
                "t": o.t, "x": o.x, "y": o.y, "theta": o.theta,
            })).collect::<Vec<_>>(),
            "assessments": self.assessments.iter().map(|a| json!({
                "t": a.t,
                "ttc": a.ttc.iter().map(|&x| finite(x)).collect::<Vec<_>>(),
                "probability": a.probability, "action": a.action,
                "collision_area": a.collision_area.iter().map(|c| c.map(|c| c.map(|p| [p.x, p.y]))).collect::<Vec<_>>(),
            })).collect::<Vec<_>>(),
            "events": self.events.iter().map(Event::to_value).collect::<Vec<_>>(),
            "global_path": self.global_plan.to_value(),
            "local_paths": self.local_paths.iter().map(|l| {
                let mut v = l.plan.to_value();
                v["t"] = json!(l.t);
                v["obstacle"] = json!(l.obstacle);
                v["lane"] = json!(l.lane.iter().map(|p| [p.x, p.y]).collect::<Vec<_>>());
                v
            }).collect::<Vec<_>>(),
            "elapsed_s": self.elapsed_s,
        })
    }
}
