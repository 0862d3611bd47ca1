//! A new global path around what stands in the way (docs/method.md §4.4): a robot
//! slowing down or standing behind a stationary obstacle with no way past it nearby (no
//! shift of its route, no turn-out) plans again, from its pose to the goal, with the
//! global planner and its settings, the stationary obstacles it senses made static ones.
//! A passage they close is then left for another way round, where the world has one;
//! where it has none the robot waits, and plans again when what stands in the way
//! changes or it has moved on.

use std::ops::ControlFlow;

use super::stepper::Stepper;
use super::{EventKind, LocalPath};
use crate::decision::Mover;
use crate::geometry::Pose2;
use crate::path::Route;
use crate::planner::plan_with_observer;
use crate::scenario::{Pose, StaticObstacle};
use crate::world::World;
use crate::Result;

/// Movers slower than this fraction of cruise speed count as standing for the replan.
const STATIONARY: f64 = 0.02;
/// How much longer than the rest of its route a new path may be while the robot is
/// still slowing down behind what blocks it (once it has stood a while, any length).
const LONGER_BEFORE_STUCK: f64 = 1.25;
/// The search of a replan, in multiples of the planner's generations and population:
/// the scenario's first, then a larger one (a standing robot's start is a hard one: its
/// heading is fixed, often towards what blocks it).
const REPLAN_EFFORT: [(usize, usize); 2] = [(1, 1), (3, 2)];
/// How much the seed of a replan's GA differs from the global plan's, per replan (each
/// replan its own stream of random numbers, the same in every run of the scenario).
const SEED_STRIDE: u64 = 7_919;
/// A robot standing closer than `d_safe` to an obstacle plans with this fraction of the
/// room it has as the margin,
const ROOM_KEPT: f64 = 0.9;
/// unless the room is below this fraction of `d_safe`: no path starts that close.
const LEAST_ROOM: f64 = 0.2;

/// A replan once tried: around which standing movers, from which arc of which route
/// (known by its length: a detour since changes it), and whether the robot stood by then.
#[derive(Debug, Clone, PartialEq)]
pub(super) struct Replan {
    around: Vec<usize>,
    from: f64,
    route_length: f64,
    stuck: bool,
}

impl Stepper<'_> {
    /// Whether mover `m` stands, for the replan (see [`STATIONARY`]).
    pub(super) fn stands(&self, m: &Mover) -> bool {
        m.speed.abs() < STATIONARY * self.limits.cruise.max(1e-3)
    }

    /// A route from arc `s` of `route` (the robot at `pose`, `blocker` standing in its
    /// way) to the goal around every standing mover in `sensed` that keeps a constant
    /// velocity (Assumption 5; not a recorded one): the global planner, with its
    /// settings, on the scenario with those movers made static obstacles (the planner
    /// keeps `d_safe` from them, as from every obstacle) and the robot's pose as the
    /// start, with a larger search where the first fails, and with the room it has as
    /// the margin where the robot stands closer than `d_safe` to something. Tried once
    /// for every set of standing movers, again after the robot has moved a length or its
    /// route has changed (a detour), and again once it has stood a while. `None` where
    /// the blocker moves or is a recorded one, it was tried already, the robot stands
    /// too close to start a path, or no path is found; and, before the robot is `stuck`
    /// (has stood a while), where the new path is much longer than the rest of its route. The robot
    /// keeps a way out on the new route (checked as every route is), or it is not taken.
    pub(super) fn replanned(
        &mut self,
        t: f64,
        (route, s): (&Route, f64),
        pose: &Pose2,
        blocker: usize,
        stuck: bool,
        sensed: &[(usize, Mover)],
    ) -> Result<Option<Route>> {
        // a recorded mover's speed is an estimate: one that stands now may walk on, and is
        // waited for rather than planned around
        let movers = &self.scenario.moving_obstacles;
        let still: Vec<&(usize, Mover)> = sensed
            .iter()
            .filter(|(i, m)| movers[*i].trajectory.is_none() && self.stands(m))
            .collect();
        let around: Vec<usize> = still.iter().map(|(i, _)| *i).collect();
        let length = self.footprint.length;
        let tried = self.replans.iter().any(|r| {
            r.around == around
                && (r.from - s).abs() < length
                && r.route_length == route.length()
                && r.stuck == stuck
        });
        if !around.contains(&blocker) || tried {
            return Ok(None);
        }
        self.replans.push(Replan {
            around: around.clone(),
            from: s,
            route_length: route.length(),
            stuck,
        });
        self.cancel.check()?;
        let mut scenario = self.scenario.clone();
        scenario.moving_obstacles.clear();
        scenario.start = Pose {
            x: pose.x,
            y: pose.y,
            theta: pose.theta,
        };
        scenario.static_obstacles.extend(still.iter().map(|(_, m)| {
            StaticObstacle {
                polygon: m
                    .footprint
                    .corners(&m.pose)
                    .iter()
                    .map(|c| [c.x, c.y])
                    .collect(),
            }
        }));
        // a robot that stopped closer than d_safe to something plans its way out with the
        // room it has (a path must keep its margin from its first pose on)
        let room = World::new(&scenario)?.clearance(pose, true);
        let d_safe = scenario.planner.d_safe;
        let names = around
            .iter()
            .map(|i| i.to_string())
            .collect::<Vec<_>>()
            .join(", ");
        if room < d_safe {
            if room < LEAST_ROOM * d_safe {
                self.event(
                    t,
                    Some(around[0]),
                    EventKind::Replan,
                    None,
                    format!(
                        "no new global path around the standing obstacle(s) {names}: the robot \
                         stands {room:.3} from an obstacle or a filled passage, too close to \
                         start a path"
                    ),
                );
                return Ok(None);
            }
            scenario.planner.d_safe = ROOM_KEPT * room;
        }
        let planner = scenario.planner.clone();
        let mut planned = None;
        for (k, &(generations, population)) in REPLAN_EFFORT.iter().enumerate() {
            scenario.planner.generations = planner.generations * generations;
            scenario.planner.population = planner.population * population;
            scenario.planner.seed = planner
                .seed
                .wrapping_add(SEED_STRIDE * (REPLAN_EFFORT.len() * self.replans.len() + k) as u64);
            let result =
                plan_with_observer(&scenario, &mut |_| ControlFlow::Continue(()), self.cancel)?;
            let feasible = result.path.as_ref().is_some_and(|p| p.evaluation.feasible);
            planned = Some(result);
            if feasible {
                break;
            }
        }
        let planned = planned.expect("at least one replan attempt");
        let margin = if scenario.planner.d_safe < d_safe {
            format!(
                ", keeping {:.3} from obstacles (the robot stands that close; d_safe {d_safe})",
                scenario.planner.d_safe
            )
        } else {
            String::new()
        };
        let Some(path) = planned.path.as_ref().filter(|p| p.evaluation.feasible) else {
            let why = planned.reason.clone().unwrap_or_default();
            self.event(
                t,
                Some(around[0]),
                EventKind::Replan,
                None,
                format!(
                    "no new global path around the standing obstacle(s) {names}{margin}: {why}"
                ),
            );
            return Ok(None);
        };
        let new = Route::from_control_points(&path.control_points, self.route_spacing())?;
        if !stuck && new.length() > LONGER_BEFORE_STUCK * (route.length() - s) {
            // a long way round only once the robot stands: what blocks it may clear
            return Ok(None);
        }
        let candidate = route.spliced(s, &new, &new, new.length());
        if !self.keeps_way_out(&candidate, s, 0.0, sensed) {
            // planned, but not drivable now: planned again when the movers allow
            self.replans.pop();
            return Ok(None);
        }
        self.event(
            t,
            Some(around[0]),
            EventKind::Replan,
            None,
            format!(
                "a new global path around the standing obstacle(s) {names}: {} control points, \
                 length {:.2}, planned in {:.1} ms{margin}",
                path.control_points.len(),
                path.evaluation.length,
                planned.elapsed_s * 1e3
            ),
        );
        // the first standing mover's rectangle stands for what the path avoids
        let (_, first) = still[0];
        let lane = first.footprint.corners(&first.pose).to_vec();
        self.result.local_paths.push(LocalPath {
            t,
            obstacle: around[0],
            lane,
            plan: planned,
        });
        for &i in &around {
            self.planned_around[i] = true;
        }
        Ok(Some(candidate))
    }
}
