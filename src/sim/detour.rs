//! The detour (docs/method.md §4.2): around a head-on obstacle's lane, or around an
//! obstacle standing or creeping in the robot's way, made a virtual obstacle; a local GA
//! path from the robot to a rejoin point of the global path beyond it, retried with more
//! search and wider lanes before the robot gives up and keeps its speed command.

use super::event_data::{DetourFailure, Replanned};
use super::result::LocalPath;
use super::safety::first_contact_while_moving;
use super::sensing::Perception;
use super::settings::{CLEAR_AHEAD_LENGTHS, DETOUR_ATTEMPTS};
use super::state::Stepper;
use crate::decision::Mover;
use crate::ga::GaConfig;
use crate::geometry::Pose2;
use crate::local::detour::{
    keeps_clear, passing, passing_pursuer, passing_still, plan_detour, towards_cruise, DetourConfig,
};
use crate::local::{is_passable, is_pursuer};
use crate::path::Route;
use crate::planner::PlanRequest;
use crate::Result;

impl Stepper<'_> {
    /// Plans and splices a detour around `obstacle`'s lane; `Err(why)` when none is found.
    #[allow(clippy::too_many_arguments)]
    pub(super) fn detour(
        &mut self,
        t: f64,
        s: f64,
        pose: &Pose2,
        seen: &Perception,
        obstacle: usize,
        route: &mut Route,
        global: &Route,
    ) -> Result<std::result::Result<Replanned, DetourFailure>> {
        let Some(m) = seen.movers[obstacle] else {
            return Ok(Err(DetourFailure::Vanished));
        };
        let robot = Mover::new(*pose, self.limits.cruise, self.footprint);
        let margin = self.params.safety_margin;
        let clear_ahead = CLEAR_AHEAD_LENGTHS * self.footprint.length;
        let (here_s, _) = global.project(&pose.position());
        let p = &self.scenario.planner;
        let d = &self.scenario.decision;
        let request = PlanRequest::from_scenario(self.scenario);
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
                ..request.ga
            },
        };
        let mut why = DetourFailure::TooClose;
        let sensed = &seen.known[..];
        // whether the route keeps a way out or an escape: asked once, if at all
        let mut route_is_better: Option<bool> = None;
        // more generations, a larger population, a wider passing buffer, before giving up
        // (each attempt with its own seed; the first usually succeeds)
        for (k, &(buffer, generations, population)) in DETOUR_ATTEMPTS.iter().enumerate() {
            let cruise = self.limits.cruise;
            let pass = if is_passable(&robot, &m, &self.limits) {
                passing_still(&robot, &m, margin, cruise, buffer)
            } else if is_pursuer(&robot, &m, &self.limits, margin) {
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
                self.world,
                *pose,
                rejoin,
                pass.lane.clone(),
                &attempt,
                self.cancel,
            )?;
            let Some(path) = planned.path.as_ref().filter(|p| p.evaluation.feasible) else {
                why = DetourFailure::Infeasible {
                    reason: planned.reason.clone().unwrap_or_default(),
                };
                continue;
            };
            let detour = Route::from_control_points(&path.control_points, self.route_spacing())?;
            let candidate = route.spliced(s, &detour, global, rejoin_s);
            let horizon =
                (detour.length() + 2.0 * self.footprint.length) / self.limits.cruise.max(0.1);
            let l = &self.limits;
            let driven = towards_cruise(self.last_speed, l.cruise, l.max_accel, l.max_decel);
            // every mover known, at the speed profile the detour will be driven with
            let meets = sensed.iter().find_map(|&(j, other)| {
                // the detour's obstacle at the safety margin, the others without contact
                let keep = if j == obstacle { margin } else { 0.0 };
                (!keeps_clear(
                    &candidate,
                    s,
                    &driven,
                    &self.footprint,
                    &other,
                    keep,
                    horizon,
                ))
                .then_some(j)
            });
            // and passive safety carries over: braking at once on the detour touches no
            // mover while moving (the fallback the next step relies on)
            let brake = self.profile(s, self.last_speed, -l.max_decel);
            let meets = meets.or_else(|| {
                first_contact_while_moving(&candidate, &brake, &self.footprint, sensed)
                    .map(|(j, _)| j)
            });
            // nor may it take away the way out, or the escape, the robot has on its route
            let v = self.last_speed;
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
            *route = candidate;
            self.detour_for = Some((obstacle, s + detour.length()));
            self.result.local_paths.push(LocalPath {
                t,
                obstacle,
                lane: pass.lane,
                plan: planned,
            });
            return Ok(Ok(detail));
        }
        Ok(Err(why))
    }
}
