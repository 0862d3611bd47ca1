//! The detour for a head-on obstacle (docs/method.md §4): its lane made a virtual
//! obstacle, a local GA path from the robot to a rejoin point of the global path beyond
//! it, retried with more search and wider lanes before the robot gives up and brakes.

use super::stepper::Stepper;
use super::LocalPath;
use crate::decision::Mover;
use crate::ga::GaConfig;
use crate::geometry::Pose2;
use crate::local::detour::{keeps_clear, passing, plan_detour, DetourConfig};
use crate::path::Route;
use crate::planner::PlanRequest;
use crate::Result;

/// How far ahead of the robot's front the obstacle's lane stops, in robot lengths, so the
/// detour has room to leave the lane.
const CLEAR_AHEAD_LENGTHS: f64 = 5.0;

/// The detour attempts, in order: (passing buffer in robot lengths, multiples of the
/// configured generations, multiples of the configured population).
const DETOUR_ATTEMPTS: [(f64, usize, usize); 6] = [
    (2.0, 1, 1),
    (2.0, 3, 1),
    (2.0, 2, 2),
    (4.0, 2, 2),
    (2.0, 4, 2),
    (6.0, 3, 1),
];

impl Stepper<'_> {
    /// Plans and splices a detour around `obstacle`'s lane; `Err(why)` when none is found.
    #[allow(clippy::too_many_arguments)]
    pub(super) fn detour(
        &mut self,
        t: f64,
        s: f64,
        pose: &Pose2,
        movers: &[Option<Mover>],
        obstacle: usize,
        route: &mut Route,
        global: &Route,
    ) -> Result<std::result::Result<String, String>> {
        let Some(m) = movers[obstacle] else {
            return Ok(Err("obstacle vanished".into()));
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
        let mut why = String::from("too close to leave the obstacle's line");
        // more generations, a larger population, a wider passing buffer, before giving up
        // (each attempt with its own seed; the first usually succeeds)
        for (k, &(buffer, generations, population)) in DETOUR_ATTEMPTS.iter().enumerate() {
            let Some(pass) = passing(&robot, &m, margin, clear_ahead, buffer) else {
                break;
            };
            let (rejoin_s, _) = global.project(&pass.rejoin);
            if rejoin_s <= here_s + clear_ahead {
                why = "no point of the global path to rejoin beyond the obstacle".into();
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
                why = format!(
                    "no feasible detour: {}",
                    planned.reason.clone().unwrap_or_default()
                );
                continue;
            };
            let detour = Route::from_control_points(&path.control_points, self.route_spacing())?;
            let candidate = route.spliced(s, &detour, global, rejoin_s);
            let horizon =
                (detour.length() + 2.0 * self.footprint.length) / self.limits.cruise.max(0.1);
            if !keeps_clear(
                &candidate,
                s,
                self.limits.cruise,
                &self.footprint,
                &m,
                margin,
                horizon,
            ) {
                why = "the detour would meet the obstacle on its way".into();
                continue;
            }
            let detail = format!(
                "detour of {} control points, length {:.2}, planned in {:.1} ms",
                path.control_points.len(),
                path.evaluation.length,
                planned.elapsed_s * 1e3
            );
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
