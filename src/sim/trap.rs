//! The trap rule's motion (docs/method.md §4.4). Where no escape keeps clear, the robot
//! stands, so that a contact it cannot avoid finds it at rest. That fails where braking
//! now can itself be touched while the robot still moves: a robot that raced a mover from
//! behind is past the point at which braking ends before the mover arrives, and a mover
//! come into view closes the escape it drove. There the motion taken is the first, on its
//! route, on which every contact with a known mover finds the robot at rest: the escape
//! it drove, then racing on and standing further on, nearest first.

use super::contact::{first_contact_while_moving, first_contact_with, ContactOptions};
use super::manoeuvre::{Policy, SpeedPlan};
use super::state::{Escape, Purpose, View};
use crate::decision::Mover;
use crate::path::Route;

impl View<'_, '_> {
    /// The trap rule's motion from arc `s` of `route` at speed `v` at `t`, for the
    /// mover `threat`: `None` where braking now is touched by no mover while the robot
    /// moves (standing is the rule's motion), or where no motion on the route keeps every
    /// contact at rest; else the first that does, `driven` (the trap rule's motion of the
    /// step before) first, with its plan.
    pub(super) fn trap_motion(
        &self,
        t: f64,
        (route, s): (&Route, f64),
        v: f64,
        sensed: &[(usize, Mover)],
        threat: usize,
        driven: Option<Escape>,
    ) -> Option<(Escape, SpeedPlan)> {
        let (fp, l) = (&self.env.footprint, &self.env.limits);
        let braking = self.profile(s, v, -l.max_decel);
        first_contact_while_moving(route, &braking, fp, sensed)?;
        let reach = l.max_speed * self.escape_horizon();
        let stops = (1..)
            .map(|k| s + k as f64 * fp.length)
            .take_while(|&stop_at| stop_at <= (s + reach).min(route.length()));
        let speeds = [l.max_speed, v.max(l.cruise)];
        let raced = stops.flat_map(|stop_at| {
            speeds.map(|speed| Escape {
                policy: Policy::PullOver { stop_at, speed },
                obstacle: threat,
                back: s,
                purpose: Purpose::Trap,
                lane: None,
            })
        });
        driven.into_iter().chain(raced).find_map(|escape| {
            let plan = escape.policy.plan(s, v, t, l);
            self.rests_when_touched(route, &plan, sensed)
                .then_some((escape, plan))
        })
    }

    /// Whether every contact with a known mover within the escape horizon finds the
    /// robot at rest, driving `route` at `plan` (each mover's prediction widened by its
    /// acceleration bound, as passive safety widens it).
    pub(super) fn rests_when_touched(
        &self,
        route: &Route,
        plan: &SpeedPlan,
        sensed: &[(usize, Mover)],
    ) -> bool {
        let while_moving = ContactOptions {
            horizon: self.escape_horizon(),
            margin: 0.0,
            standing: false,
            uncertain: true,
        };
        first_contact_with(route, plan, &self.env.footprint, sensed, while_moving).is_none()
    }
}
