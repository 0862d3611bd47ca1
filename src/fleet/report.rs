//! A fleet's plan as text and JSON: per robot its path's planning, its legs and its way
//! in time sampled every `dt`; for the fleet, solved or why not, makespan and flowtime.
//! A fleet's run, each robot deciding alone, as text and JSON: every robot's run as a
//! single robot's, then the fleet's outcome.

use serde_json::{json, Value};

use super::alone::{FleetRun, Party};
use super::timed::TimedPath;
use super::together::{FleetPlan, RobotPlan};
use crate::fleet::reversing::StagingMove;

impl TimedPath {
    /// Its pose and speed every `dt` from 0 to its arrival (the arrival last):
    /// `(t, x, y, theta, v)`.
    pub fn sampled(&self, dt: f64) -> Vec<[f64; 5]> {
        let end = self.arrival();
        let n = (end / dt).ceil() as usize;
        (0..=n)
            .map(|k| {
                let t = (k as f64 * dt).min(end);
                let p = self.pose_at(t);
                [t, p.x, p.y, p.theta, self.speed_at(t)]
            })
            .collect()
    }
}

fn moves_value(moves: &[StagingMove]) -> Value {
    (moves.iter())
        .map(|m| {
            json!({
                "from": [m.from.x, m.from.y, m.from.theta],
                "to": [m.to.x, m.to.y, m.to.theta],
                "reverse": m.reverse,
                "curvature": m.curvature,
                "length": m.length,
            })
        })
        .collect()
}

impl RobotPlan {
    /// This robot's part as JSON, its way sampled every `dt`.
    pub fn to_value(&self, dt: f64) -> Value {
        let timed = self.timed.as_ref().map(|t| {
            let samples = t.sampled(dt);
            let column = |c: usize| samples.iter().map(|s| s[c]).collect::<Vec<f64>>();
            json!({
                "depart": t.depart(),
                "arrival": t.arrival(),
                "point_speed": t.point_speed,
                "legs": t.legs.iter().map(|l| json!({
                    "reverse": l.reverse,
                    "length": l.route.length(),
                    "depart": l.profile.depart,
                    "arrival": l.profile.arrival(),
                    "peak": l.profile.peak,
                })).collect::<Vec<_>>(),
                "trajectory": {
                    "t": column(0), "x": column(1), "y": column(2),
                    "theta": column(3), "v": column(4),
                },
            })
        });
        json!({
            "name": self.name,
            "plan": self.plan.to_value(),
            "around_others": self.around_others,
            "leave": moves_value(&self.leave),
            "arrive": moves_value(&self.arrive),
            "timed": timed,
        })
    }
}

impl FleetPlan {
    /// The plan as JSON, every robot's way sampled every `dt`.
    pub fn to_value(&self, dt: f64) -> Value {
        json!({
            "solved": self.solved(),
            "reason": self.reason,
            "order": self.order,
            "makespan": self.makespan(),
            "flowtime": self.flowtime(),
            "elapsed_s": self.elapsed_s,
            "robots": self.robots.iter().map(|r| r.to_value(dt)).collect::<Vec<_>>(),
        })
    }

    /// The plan in a few lines: the fleet's outcome, then one line per robot.
    pub fn summary(&self) -> String {
        let mut text = match (&self.reason, self.makespan(), self.flowtime()) {
            (None, Some(makespan), Some(flowtime)) => format!(
                "solved: {} robots, makespan {makespan:.2} s, flowtime {flowtime:.2} s, planned in {:.2} s (priority order {:?})",
                self.robots.len(),
                self.elapsed_s,
                self.order
            ),
            (reason, ..) => format!(
                "unsolved: {} (planned in {:.2} s)",
                reason.as_deref().unwrap_or(""),
                self.elapsed_s
            ),
        };
        for r in &self.robots {
            let way = match &r.timed {
                Some(t) => format!(
                    "leaves at {:.2} s, arrives at {:.2} s",
                    t.depart(),
                    t.arrival()
                ),
                None => "not scheduled".to_string(),
            };
            let staging = |moves: &[StagingMove], way: &str| match moves {
                [] => None,
                [m] if m.is_straight_back() => Some(format!("reversing {way}")),
                [_] => Some(format!("turning in one move {way}")),
                _ => Some(format!("turning in {} moves {way}", moves.len())),
            };
            let staged: Vec<String> = [
                staging(&r.leave, "out of its start"),
                staging(&r.arrive, "into its goal"),
            ]
            .into_iter()
            .flatten()
            .collect();
            let reversing = if staged.is_empty() {
                String::new()
            } else {
                format!(", {}", staged.join(" and "))
            };
            let length = (r.plan.path.as_ref()).map_or(0.0, |p| p.evaluation.length);
            text.push_str(&format!(
                "\n  {}: {} path of length {length:.2}{}{reversing}; {way}",
                r.name,
                r.plan.status.as_str(),
                if r.around_others {
                    ""
                } else {
                    " (not around the others' starts and goals)"
                },
            ));
        }
        text
    }
}

impl Party {
    /// `robot <j>`, `mover <k>` or `static`, with the name of robot `j` from `names`.
    fn name(self, names: &[String]) -> String {
        match self {
            Party::Robot(j) => names[j].clone(),
            Party::Mover(k) => format!("mover {k}"),
            Party::Static => "a static obstacle".to_string(),
        }
    }
}

impl FleetRun {
    /// The fleet's outcome in one line.
    pub fn outcome_line(&self) -> String {
        let at_goal = self.robots.iter().filter(|r| r.reached_goal()).count();
        let time = |t: Option<f64>| t.map_or("-".to_string(), |t| format!("{t:.2} s"));
        let mut line = format!(
            "fleet: {at_goal} of {} robots at their goals, makespan {}, flowtime {}",
            self.robots.len(),
            time(self.makespan()),
            time(self.flowtime()),
        );
        if let Some(c) = self.first_contact() {
            let with = c.with.name(&self.names);
            line += &format!(
                ", first contact at {:.2} s: {} with {with}",
                c.t, self.names[c.robot]
            );
        }
        if let Some(d) = &self.deadlock {
            let names: Vec<&str> = d.robots.iter().map(|&i| self.names[i].as_str()).collect();
            line += &format!(
                ", deadlock at {:.2} s ({}): {}",
                d.t,
                names.join(", "),
                d.why
            );
        }
        line + &format!(", {:.2} s", self.elapsed_s)
    }

    /// Every robot's report (`bumpsurf simulate`'s text), then the fleet's line.
    pub fn report(&self) -> String {
        let mut parts: Vec<String> = Vec::new();
        if self.robots.len() > 1 {
            parts.push(match self.movers {
                0 => "(in each robot's events, obstacle j is robot j)".to_string(),
                m => format!(
                    "(in each robot's events, obstacles 0 to {} are the scenario's movers and \
                     obstacle {m} + j is robot j)",
                    m - 1
                ),
            });
        }
        parts.extend(
            (self.names.iter().zip(&self.robots))
                .map(|(name, run)| format!("== {name}\n{}", run.report())),
        );
        parts.push(self.outcome_line());
        parts.join("\n")
    }

    /// The run as JSON: `robots` (each robot's name and run, as `simulate`'s JSON of a
    /// single robot), and the fleet's outcome.
    pub fn to_value(&self) -> Value {
        let contact = self.first_contact().map(|c| {
            let (kind, index) = match c.with {
                Party::Robot(j) => ("robot", Some(j)),
                Party::Mover(k) => ("mover", Some(k)),
                Party::Static => ("static", None),
            };
            json!({"t": c.t, "robot": c.robot, "with": kind, "index": index})
        });
        json!({
            "all_at_goal": self.all_at_goal(),
            "makespan": self.makespan(),
            "flowtime": self.flowtime(),
            "first_contact": contact,
            "deadlock": (self.deadlock.as_ref())
                .map(|d| json!({"t": d.t, "robots": d.robots, "why": d.why})),
            "movers": self.movers,
            "elapsed_s": self.elapsed_s,
            "robots": (self.names.iter().zip(&self.robots))
                .map(|(name, run)| json!({"name": name, "run": run.to_value()}))
                .collect::<Vec<_>>(),
        })
    }
}
