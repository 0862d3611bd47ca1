//! No deadlock (docs/method.md §4.4): a robot that stands, or slows down, behind what
//! blocks its way looks for a motion that drives on clear of every known mover, on its
//! route or around what blocks it, then for a new global path, then for a point short of
//! it from where it can still steer around it.

use super::event_data::EscapeWhy;
use super::manoeuvre::{Policy, Shift, SpeedPlan};
use super::safety::{first_contact, Hit, SpeedProfile};
use super::search::Motions;
use super::settings::{ESCAPE_RETRY, OFFSETS_IN_WIDTHS, STUCK_TIME, WAY_OUT_GAP_IN_WIDTHS};
use super::state::{Escape, Stepper};
use crate::decision::Mover;
use crate::local::is_passable;
use crate::path::Route;
use crate::Result;

impl Stepper<'_> {
    /// `a`, unless the robot has stood for [`STUCK_TIME`] with no threat and `a` would
    /// not get it going (it brakes, or it would drive into a mover that stands, which
    /// the safety brake does not allow): then the first motion that drives on clear of
    /// every sensed mover, on its route or around what blocks it (no deadlock behind a
    /// stopped car).
    pub(super) fn unblock(
        &mut self,
        a: f64,
        t: f64,
        route: &mut Route,
        s: f64,
        v: f64,
        sensed: &[(usize, Mover)],
    ) -> Result<f64> {
        if t < self.escape_retry || sensed.is_empty() {
            return Ok(a);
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
            return Ok(a);
        }
        let stuck = self
            .standing_since
            .is_some_and(|since| t - since >= STUCK_TIME);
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
            return Ok(a);
        };
        self.cancel.check()?;
        let policies = self.unblock_policies();
        let mut found = self.find_escape(t, route, s, v, sensed, blocker, policies);
        if found.is_none() {
            // no way past nearby: another way round, if the world has one
            if let Some(a) = self.drive_replanned(a, t, (route, s), v, blocker, stuck, sensed)? {
                return Ok(a);
            }
        }
        if found.is_none() {
            if let Some(stop_at) = self.short_of(route, s, v, sensed) {
                // no way past yet: closer, with room left to steer around it from there
                let policy = Policy::PullOver {
                    stop_at,
                    speed: self.limits.cruise,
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
        let Some((mut escape, plan, candidate, what)) = found else {
            self.escape_retry = t + if stuck { STUCK_TIME } else { ESCAPE_RETRY };
            return Ok(a);
        };
        let on_route = candidate.is_none();
        if let Some(r) = candidate {
            *route = r;
            self.lane = escape.lane.clone();
        }
        escape.unblocks = true;
        if on_route && escape.back <= s {
            // driving on along the route: for as far as the sensor reaches
            escape.back = s + self.scenario.robot.sensor_range;
        }
        let stood = self.standing_since.map(|since| t - since);
        let what = escape.what(what, EscapeWhy::Unblock { stood });
        self.event(t, Some(blocker), None, what);
        // standing is counted again from here: an escape that leaves the robot standing
        // (pulled over short of what blocks it) is let go after a while
        self.standing_since = None;
        self.escape = Some(escape);
        Ok(plan.first_step(self.scenario.sim.dt))
    }

    /// Where a new global path around the standing `blocker` is found (see
    /// [`Stepper::replanned`]): `route` becomes it, the path detours rejoin from then on,
    /// and the acceleration to drive it at cruise speed where that keeps clear (else `a`:
    /// the robot stands on the new route until it does). `None` without a new path.
    #[allow(clippy::too_many_arguments)]
    pub(super) fn drive_replanned(
        &mut self,
        a: f64,
        t: f64,
        (route, s): (&mut Route, f64),
        v: f64,
        blocker: usize,
        stuck: bool,
        sensed: &[(usize, Mover)],
    ) -> Result<Option<f64>> {
        let pose = route.pose_at(s);
        let Some(replanned) = self.replanned(t, (route, s), &pose, blocker, stuck, sensed)? else {
            return Ok(None);
        };
        *route = replanned;
        self.lane = None;
        self.detour_for = None;
        self.new_global = Some(route.clone());
        let policy = Policy::Go {
            speed: self.limits.cruise,
        };
        let plan = policy.plan(s, v, t, &self.limits);
        if !self.takes(route, s, v, &plan, sensed) {
            self.escape_retry = t + ESCAPE_RETRY;
            return Ok(Some(a));
        }
        self.escape = Some(Escape {
            policy,
            obstacle: blocker,
            back: s + self.scenario.robot.sensor_range,
            unblocks: true,
            lane: None,
        });
        Ok(Some(plan.first_step(self.scenario.sim.dt)))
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
        let mut on = SpeedPlan::new(s, v, self.limits.max_speed);
        on.reach(self.limits.cruise, &self.limits);
        let gap = WAY_OUT_GAP_IN_WIDTHS * self.footprint.width;
        let horizon = self.escape_horizon();
        first_contact(route, &on, &self.footprint, sensed, horizon, false, gap).map(|h| (h, on))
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
            OFFSETS_IN_WIDTHS[0] * self.footprint.width,
            0.0,
            self.max_curvature,
        );
        let stop_at = on.at(hit.t).0 - 2.0 * smallest.transition;
        (m.speed <= 0.0 && stop_at > s + self.footprint.length).then_some(stop_at)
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
        let robot = Mover::new(route.pose_at(s), v, self.footprint);
        let (hit, _) = self.driving_on_hits(route, s, v, sensed)?;
        let (_, m) = sensed.iter().find(|(i, _)| *i == hit.obstacle)?;
        is_passable(&robot, m, &self.limits).then_some(hit.obstacle)
    }
}
