//! The detour (docs/method.md §4.2): around a head-on obstacle's lane, or around an
//! obstacle standing or creeping in the robot's way, made a virtual obstacle; a local GA
//! path from the robot to a rejoin point of the global path beyond it, retried with more
//! search and wider lanes before the robot gives up and keeps its speed command.

use super::contact::{first_contact_while_moving, keeps_clear, ContactOptions};
use super::event_data::{DetourFailure, Replanned};
use super::handoff::DetourTaken;
use super::result::LocalPath;
use super::sensing::Perception;
use super::state::View;
use crate::decision::Mover;
use crate::ga::{GaConfig, Islands};
use crate::geometry::Pose2;
use crate::local::detour::{
    passing, passing_pursuer, passing_still, plan_detour, towards_cruise, DetourConfig,
};
use crate::local::{is_passable, is_pursuer};
use crate::path::Route;
use crate::planner::PlanRequest;
use crate::Result;

impl View<'_, '_> {
    /// Plans and splices a detour around `obstacle`'s lane: the route it makes, where it
    /// ends and what it records; `Err(why)` when none is found.
    #[allow(clippy::too_many_arguments, clippy::type_complexity)]
    pub(super) fn detour(
        &self,
        t: f64,
        s: f64,
        pose: &Pose2,
        seen: &Perception,
        obstacle: usize,
        route: &Route,
        global: &Route,
    ) -> Result<std::result::Result<(Replanned, DetourTaken), DetourFailure>> {
        let Some(m) = seen.movers[obstacle] else {
            return Ok(Err(DetourFailure::Vanished));
        };
        let robot = Mover::new(*pose, self.env.limits.cruise, self.env.footprint);
        let margin = self.env.params.safety_margin;
        let clear_ahead = self.env.settings.detour.clear_ahead * self.env.footprint.length;
        let (here_s, _) = global.project(&pose.position());
        let p = &self.env.scenario.planner;
        let d = &self.env.scenario.decision;
        let request = PlanRequest::from_scenario(self.env.scenario);
        let config = DetourConfig {
            control_points: d.detour_control_points,
            limits: request.limits,
            grid: p.grid,
            ga: GaConfig {
                population: d.detour_population,
                generations: d.detour_generations,
                seed: p.seed.wrapping_add(obstacle as u64 + 1),
                stall_generations: None,
                time_limit: None,
                // a detour's small population stays one, as the paper's
                islands: Islands::ONE,
                ..request.ga
            },
        };
        let mut why = DetourFailure::TooClose;
        let sensed = &seen.known[..];
        // whether the route keeps a way out or an escape: asked once, if at all
        let mut route_is_better: Option<bool> = None;
        // more generations, a larger population, a wider passing buffer, before giving up
        // (each attempt with its own seed; the first usually succeeds)
        for (k, &(buffer, generations, population)) in
            self.env.settings.detour.attempts.iter().enumerate()
        {
            let cruise = self.env.limits.cruise;
            let pass = if is_passable(&robot, &m, &self.env.limits) {
                passing_still(&robot, &m, margin, cruise, buffer)
            } else if is_pursuer(&robot, &m, &self.env.limits, margin) {
                passing_pursuer(&robot, &m, margin, cruise, buffer)
            } else {
                passing(&robot, &m, margin, clear_ahead, buffer)
            };
            let Some(pass) = pass else {
                break;
            };
            let (rejoin_s, _) = global.project(&pass.rejoin);
            if rejoin_s <= here_s + clear_ahead {
                why = DetourFailure::NoRejoin;
                continue;
            }
            let mut attempt = config.clone();
            attempt.ga.generations *= generations;
            attempt.ga.population *= population;
            attempt.ga.seed = attempt.ga.seed.wrapping_add(k as u64);
            let rejoin = global.pose_at(rejoin_s);
            let planned = plan_detour(
                self.env.world,
                *pose,
                rejoin,
                pass.lane.clone(),
                &attempt,
                self.env.cancel,
            )?;
            let Some(path) = planned.path.as_ref().filter(|p| p.evaluation.feasible) else {
                why = DetourFailure::Infeasible {
                    reason: planned.reason.clone().unwrap_or_default(),
                };
                continue;
            };
            let detour =
                Route::from_control_points(&path.control_points, self.env.route_spacing())?;
            let candidate = route.spliced(s, &detour, global, rejoin_s);
            let horizon = (detour.length() + 2.0 * self.env.footprint.length)
                / self.env.limits.cruise.max(0.1);
            let l = &self.env.limits;
            let driven = towards_cruise(self.robot.last_speed, l.cruise, l.max_accel, l.max_decel);
            // every mover known, at the speed profile the detour will be driven with
            let meets = sensed.iter().find_map(|&(j, other)| {
                // the detour's obstacle at the safety margin, the others without contact
                let keep = if j == obstacle { margin } else { 0.0 };
                (!keeps_clear(
                    &candidate,
                    s,
                    &driven,
                    &self.env.footprint,
                    &other,
                    ContactOptions::within(horizon, keep),
                ))
                .then_some(j)
            });
            // and passive safety carries over: braking at once on the detour touches no
            // mover while moving (the fallback the next step relies on)
            let brake = self.profile(s, self.robot.last_speed, -l.max_decel);
            let meets = meets.or_else(|| {
                first_contact_while_moving(&candidate, &brake, &self.env.footprint, sensed)
                    .map(|(j, _)| j)
            });
            // nor may it take away the way out, or the escape, the robot has on its route
            let v = self.robot.last_speed;
            if meets.is_none() && !self.keeps_way_out(&candidate, s, v, sensed) {
                let better = *route_is_better.get_or_insert_with(|| {
                    self.keeps_way_out(route, s, v, sensed)
                        || self.has_escape(t, route, s, v, sensed, obstacle)
                });
                if better {
                    why = DetourFailure::NoWayOut;
                    continue;
                }
            }
            if let Some(j) = meets {
                why = DetourFailure::Meets {
                    obstacle: j,
                    own: j == obstacle,
                };
                continue;
            }
            let detail = Replanned::Detour {
                control_points: path.control_points.len(),
                length: path.evaluation.length,
                planning_ms: planned.elapsed_s * 1e3,
            };
            let taken = DetourTaken {
                route: candidate,
                detour_for: (obstacle, s + detour.length()),
                local_path: LocalPath {
                    t,
                    obstacle,
                    lane: pass.lane,
                    plan: planned,
                },
            };
            return Ok(Ok((detail, taken)));
        }
        Ok(Err(why))
    }
}
