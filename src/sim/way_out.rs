//! The way out (docs/method.md §4.4): whether, after one step of a command, braking to
//! rest and standing or driving on towards cruise speed keeps clear of every known mover
//! within the horizon; and whether a plan may be taken (it keeps clear, and passive
//! safety holds after its first step where a mover's velocity is an estimate).

use super::contact::{first_contact, first_contact_while_moving, Hit};
use super::manoeuvre::{Policy, SpeedPlan};
use super::state::View;
use crate::decision::Mover;
use crate::path::Route;

impl View<'_, '_> {
    /// Whether the robot, driving `route` from arc `s` at speed `v` towards cruise speed,
    /// keeps a way out (see [`View::active_guard`]): what a new route must not take
    /// away where the present one has it.
    pub(super) fn keeps_way_out(
        &self,
        route: &Route,
        s: f64,
        v: f64,
        sensed: &[(usize, Mover)],
    ) -> bool {
        let l = &self.env.limits;
        let a = ((l.cruise - v) / self.env.scenario.sim.dt).clamp(-l.max_decel, l.max_accel);
        self.way_out_after(a, route, s, v, sensed)
    }

    /// Whether, after one step at `a` from arc `s` at speed `v`, the robot keeps a way
    /// out on `route` (braking to rest and standing, or driving on towards cruise speed,
    /// clear of every sensed mover within the horizon).
    pub(super) fn way_out_after(
        &self,
        a: f64,
        route: &Route,
        s: f64,
        v: f64,
        sensed: &[(usize, Mover)],
    ) -> bool {
        let gap = self.env.settings.escape.way_out_gap * self.env.footprint.width;
        self.no_way_out(a, route, s, v, sensed, gap).is_none()
    }

    /// Whether an escape from `threat` exists on `route` (see [`View::find_escape`]).
    pub(super) fn has_escape(
        &self,
        t: f64,
        route: &Route,
        s: f64,
        v: f64,
        sensed: &[(usize, Mover)],
        threat: usize,
    ) -> bool {
        let policies = self.threat_policies(t, v, route.pose_at(s).theta, sensed);
        self.find_escape(t, route, s, v, sensed, threat, policies)
            .is_some()
    }

    /// `None` when, after one step at `a`, braking to rest and standing or driving on
    /// towards cruise speed keeps `gap` from every sensed mover within the horizon; else
    /// the first contact of braking to rest (the way out the robot would otherwise take).
    pub(super) fn no_way_out(
        &self,
        a: f64,
        route: &Route,
        s: f64,
        v: f64,
        sensed: &[(usize, Mover)],
        gap: f64,
    ) -> Option<Hit> {
        if sensed.is_empty() {
            return None;
        }
        let horizon = self.escape_horizon();
        let fp = &self.env.footprint;
        let brake = self.profile(s, v, a);
        let stop = first_contact(route, &brake, fp, sensed, horizon, true, gap)?;
        let mut on = SpeedPlan::new(s, v, self.env.limits.max_speed);
        on.phase(self.env.scenario.sim.dt, a);
        on.reach(self.env.limits.cruise, &self.env.limits);
        first_contact(route, &on, fp, sensed, horizon, true, gap).map(|_| stop)
    }

    /// Whether the robot may take `plan` from arc `s` at speed `v`: it keeps clear (see
    /// [`View::clear`]); and where a sensed mover is a recorded one, whose velocity is
    /// an estimate (not the paper's Assumption 5), passive safety also holds after its
    /// first step (braking to rest from there touches no mover while moving) unless
    /// braking now already cannot keep it. A prediction that may be wrong does not
    /// outrank the brake; one that holds by assumption does (it touches nothing at all).
    pub(super) fn takes(
        &self,
        route: &Route,
        s: f64,
        v: f64,
        plan: &SpeedPlan,
        sensed: &[(usize, Mover)],
    ) -> bool {
        let fp = &self.env.footprint;
        let first = self.profile(s, v, plan.first_step(self.env.scenario.sim.dt));
        let passive = self.predicted_exactly(sensed)
            || first_contact_while_moving(route, &first, fp, sensed).is_none()
            || first_contact_while_moving(
                route,
                &self.profile(s, v, -self.env.limits.max_decel),
                fp,
                sensed,
            )
            .is_some();
        passive && self.clear(route, plan, sensed)
    }

    /// Where the decision algorithm asks for a detour: the speed, cruise speed or else
    /// `max_speed`, at which driving on along the route keeps the decision's safety
    /// margin from every sensed mover, standing included, within the horizon; `None`
    /// when neither does. Decided together, the least change of course that keeps clear
    /// of them all comes first: a meeting the paper's rule calls head-on may be passed
    /// on the route (a mover on a lane beside it), and a detour leaves the route the
    /// robot's way out was kept on. Only on predictions that hold by assumption: with a
    /// recorded mover in view, whose velocity is an estimate, the paper's rules decide.
    pub(super) fn route_suffices(
        &self,
        t: f64,
        (route, s): (&Route, f64),
        v: f64,
        sensed: &[(usize, Mover)],
    ) -> Option<f64> {
        if !self.predicted_exactly(sensed) {
            return None;
        }
        let margin = self.env.params.safety_margin;
        let horizon = self.escape_horizon();
        [self.env.limits.cruise, self.env.limits.max_speed]
            .into_iter()
            .find(|&speed| {
                let plan = Policy::Go { speed }.plan(s, v, t, &self.env.limits);
                first_contact(
                    route,
                    &plan,
                    &self.env.footprint,
                    sensed,
                    horizon,
                    true,
                    margin,
                )
                .is_none()
            })
    }

    /// Whether `plan` along `route` keeps clear of every sensed mover within the horizon,
    /// standing included. Such a plan supersedes the passive-safety brake: it touches
    /// nothing at all, where braking might be hit.
    pub(super) fn clear(&self, route: &Route, plan: &SpeedPlan, sensed: &[(usize, Mover)]) -> bool {
        let gap = self.env.settings.escape.way_out_gap * self.env.footprint.width;
        let horizon = self.escape_horizon();
        first_contact(route, plan, &self.env.footprint, sensed, horizon, true, gap).is_none()
    }
}
