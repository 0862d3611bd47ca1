//! No deadlock (docs/method.md §4.4): a robot that stands, or slows down, behind what
//! blocks its way looks for a motion that drives on clear of every known mover, on its
//! route or around what blocks it, then for a new global path, then for a point short of
//! it from where it can still steer around it.

use super::contact::{first_contact, Hit};
use super::handoff::{Guarded, Override, ReplanRecord};
use super::manoeuvre::{Policy, Shift, SpeedPlan};
use super::profile::SpeedProfile;
use super::search::Motions;
use super::state::{Escape, Purpose, View};
use crate::decision::Mover;
use crate::local::is_passable;
use crate::path::Route;
use crate::Result;

impl View<'_, '_> {
    /// The unblock guard: `a` ([`Override::Keep`]), unless the robot has stood for
    /// `sim.standing.stuck_time` with no threat and `a` would not get it going (it brakes, or it
    /// would drive into a mover that stands, which the safety brake does not allow): then
    /// the first motion that drives on clear of every sensed mover, on its route or
    /// around what blocks it ([`Override::Unblock`]: no deadlock behind a stopped car),
    /// else a new global path ([`Override::NewRoute`]), else a look again later
    /// ([`Override::Delay`]).
    pub(super) fn unblock_guard(
        &self,
        a: f64,
        t: f64,
        route: &Route,
        s: f64,
        v: f64,
        sensed: &[(usize, Mover)],
    ) -> Result<Guarded> {
        let keep = Guarded::of(a, Override::Keep);
        if t < self.robot.escape_retry || sensed.is_empty() {
            return Ok(keep);
        }
        let held_back = || {
            self.driving_on_hits(route, s, v, sensed)
                .is_some_and(|(hit, _)| {
                    hit.moving
                        && sensed
                            .iter()
                            .any(|(i, m)| *i == hit.obstacle && self.stands(m))
                })
        };
        if a > 0.0 && !held_back() {
            return Ok(keep);
        }
        let stuck = self
            .robot
            .standing_since
            .is_some_and(|since| t - since >= self.env.settings.standing.stuck_time);
        let pose = route.pose_at(s);
        let blocker = if stuck {
            sensed
                .iter()
                .min_by(|(_, m), (_, n)| {
                    let d = |x: &Mover| (x.pose.position() - pose.position()).norm();
                    d(m).total_cmp(&d(n))
                })
                .map(|(i, _)| *i)
        } else {
            self.blocked_by(route, s, v, sensed)
        };
        let Some(blocker) = blocker else {
            return Ok(keep);
        };
        self.env.cancel.check()?;
        let policies = self.unblock_policies();
        let mut found = self.find_escape(t, route, s, v, sensed, blocker, policies);
        let mut replan = None;
        if found.is_none() {
            // no way past nearby: another way round, if the world has one
            let (record, new_route) =
                self.drive_replanned(a, t, (route, s), v, blocker, stuck, sensed)?;
            replan = record;
            if let Some(mut guarded) = new_route {
                guarded.replan = replan;
                return Ok(guarded);
            }
        }
        if found.is_none() {
            if let Some(stop_at) = self.short_of(route, s, v, sensed) {
                // no way past yet: closer, with room left to steer around it from there
                let policy = Policy::PullOver {
                    stop_at,
                    speed: self.env.limits.cruise,
                };
                let motions = Motions {
                    on_route: vec![policy],
                    race: Vec::new(),
                    on_shift: Vec::new(),
                    turn_out: Vec::new(),
                };
                found = self
                    .find_escape(t, route, s, v, sensed, blocker, motions)
                    .map(|(mut e, plan, r, what)| {
                        e.back = stop_at;
                        (e, plan, r, what)
                    });
            }
        }
        let mut guarded = match found {
            None => {
                let until = t + if stuck {
                    self.env.settings.standing.stuck_time
                } else {
                    self.env.settings.escape.retry
                };
                Guarded::of(a, Override::Delay { until })
            }
            Some((mut escape, plan, route, manoeuvre)) => {
                escape.purpose = Purpose::Unblock;
                if route.is_none() && escape.back <= s {
                    // driving on along the route: for as far as the sensor reaches
                    escape.back = s + self.env.scenario.robot.sensor_range;
                }
                let stood = self.robot.standing_since.map(|since| t - since);
                let a = plan.first_step(self.env.scenario.sim.dt);
                let over = Override::Unblock {
                    escape,
                    route,
                    manoeuvre,
                    blocker,
                    stood,
                };
                Guarded::of(a, over)
            }
        };
        guarded.replan = replan;
        Ok(guarded)
    }

    /// Where a new global path around the standing `blocker` is found (see
    /// [`View::replanned`]): [`Override::NewRoute`], the acceleration to drive it at
    /// cruise speed where that keeps clear (else `a`: the robot stands on the new route
    /// until it does). No override without a new path; what the replan tried, either way.
    #[allow(clippy::too_many_arguments)]
    pub(super) fn drive_replanned(
        &self,
        a: f64,
        t: f64,
        (route, s): (&Route, f64),
        v: f64,
        blocker: usize,
        stuck: bool,
        sensed: &[(usize, Mover)],
    ) -> Result<(Option<ReplanRecord>, Option<Guarded>)> {
        let pose = route.pose_at(s);
        let (record, new) = self.replanned(t, (route, s), &pose, blocker, stuck, sensed)?;
        let Some(route) = new else {
            return Ok((record, None));
        };
        let policy = Policy::Go {
            speed: self.env.limits.cruise,
        };
        let plan = policy.plan(s, v, t, &self.env.limits);
        let guarded = if !self.takes(&route, s, v, &plan, sensed) {
            let over = Override::NewRoute {
                route,
                escape: None,
                retry: Some(t + self.env.settings.escape.retry),
            };
            Guarded::of(a, over)
        } else {
            let escape = Escape {
                policy,
                obstacle: blocker,
                back: s + self.env.scenario.robot.sensor_range,
                purpose: Purpose::Unblock,
                lane: None,
            };
            let over = Override::NewRoute {
                route,
                escape: Some(escape),
                retry: None,
            };
            Guarded::of(plan.first_step(self.env.scenario.sim.dt), over)
        };
        Ok((record, Some(guarded)))
    }

    /// The first contact driving on from arc `s` at speed `v` towards cruise speed along
    /// `route` would have with a sensed mover while moving, within the horizon.
    pub(super) fn driving_on_hits(
        &self,
        route: &Route,
        s: f64,
        v: f64,
        sensed: &[(usize, Mover)],
    ) -> Option<(Hit, SpeedPlan)> {
        let mut on = SpeedPlan::new(s, v, self.env.limits.max_speed);
        on.reach(self.env.limits.cruise, &self.env.limits);
        let gap = self.env.settings.escape.way_out_gap * self.env.footprint.width;
        let horizon = self.escape_horizon();
        first_contact(route, &on, &self.env.footprint, sensed, horizon, false, gap).map(|h| (h, on))
    }

    /// Where to stop when driving on would run into something standing in the way: far
    /// enough short of it to shift around it from there (two transitions of the
    /// smallest shift); `None` when nothing stands in the way, or when that is behind.
    pub(super) fn short_of(
        &self,
        route: &Route,
        s: f64,
        v: f64,
        sensed: &[(usize, Mover)],
    ) -> Option<f64> {
        let (hit, on) = self.driving_on_hits(route, s, v, sensed)?;
        let (_, m) = sensed.iter().find(|(i, _)| *i == hit.obstacle)?;
        let smallest = Shift::new(
            self.env.settings.escape.offsets[0] * self.env.footprint.width,
            0.0,
            self.env.max_curvature,
        );
        let stop_at = on.at(hit.t).0 - 2.0 * smallest.transition;
        (m.speed <= 0.0 && stop_at > s + self.env.footprint.length).then_some(stop_at)
    }

    /// The obstacle standing or creeping in the robot's way (see
    /// [`crate::local::is_passable`]) that driving on towards cruise speed would run
    /// into, if any: the robot slowing down behind it looks for a way past before it
    /// stands too close to steer around it.
    pub(super) fn blocked_by(
        &self,
        route: &Route,
        s: f64,
        v: f64,
        sensed: &[(usize, Mover)],
    ) -> Option<usize> {
        let robot = Mover::new(route.pose_at(s), v, self.env.footprint);
        let (hit, _) = self.driving_on_hits(route, s, v, sensed)?;
        let (_, m) = sensed.iter().find(|(i, _)| *i == hit.obstacle)?;
        is_passable(&robot, m, &self.env.limits).then_some(hit.obstacle)
    }
}
