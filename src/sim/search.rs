//! The escape search (docs/method.md §4.4): the motions tried, in order (on the route,
//! racing and standing, on shifted lanes, on sharp lanes, turning out), each checked
//! against every known mover and the static world; the first that keeps clear is taken.

use super::contact::{first_contact, statically_clear};
use super::escape::starts_where_it_stands;
use super::event_data::Manoeuvre;
use super::manoeuvre::{shifted, turned_out, Policy, Ramp, Shift, SpeedPlan};
use super::profile::SpeedProfile;
use super::settings::HOLDS_IN_LENGTHS;
use super::state::{Escape, Lane, Purpose, View};
use crate::decision::Mover;
use crate::path::Route;

/// A speed policy on a shifted route, its arcs not yet known.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) enum ShiftPolicy {
    /// Drive on at this speed.
    Go(f64),
    /// Drive at this speed and stand beside the lane, just past the way out.
    PullOver(f64),
}

/// The motions an escape search tries (see [`View::find_escape`]): speed policies on
/// the route and on its shifts, and the speeds at which to turn out and stand.
pub(super) struct Motions {
    pub(super) on_route: Vec<Policy>,
    /// Speeds to drive on at along the route, then to stand short of what that drive
    /// would run into.
    pub(super) race: Vec<f64>,
    pub(super) on_shift: Vec<ShiftPolicy>,
    pub(super) turn_out: Vec<f64>,
}

impl View<'_, '_> {
    /// The escapes from a threat, in order: on the route, driving on and standing
    /// first (one of the two was a way out a step ago), then faster, slower, standing a
    /// while, and keeping pace with each sensed mover going the robot's way (a little
    /// faster and a little slower than its speed along the robot's heading: what keeps
    /// a gap to one behind and one ahead in a lane); on a shift, driving on, pulling
    /// over beside the lane, slower.
    pub(super) fn threat_policies(
        &self,
        t: f64,
        v: f64,
        heading: f64,
        sensed: &[(usize, Mover)],
    ) -> Motions {
        let l = self.env.limits;
        let go = |speed: f64| Policy::Go { speed };
        let mut on_route = vec![
            go(l.cruise),
            Policy::StopThenGo {
                resume_at: f64::INFINITY,
                speed: l.cruise,
            },
            go(l.max_speed),
            go(0.5 * l.cruise),
            go(0.25 * l.cruise),
        ];
        on_route.extend(
            self.env
                .settings
                .escape
                .waits
                .iter()
                .map(|w| Policy::StopThenGo {
                    resume_at: t + w,
                    speed: l.cruise,
                }),
        );
        for (_, m) in sensed {
            let along = m.speed * (m.pose.theta - heading).cos();
            if along > self.env.settings.escape.pace_min * l.cruise {
                on_route.extend(
                    self.env
                        .settings
                        .escape
                        .pace_factors
                        .iter()
                        .map(|f| go((f * along).min(l.max_speed))),
                );
            }
        }
        let on_shift = vec![
            ShiftPolicy::Go(l.cruise),
            ShiftPolicy::Go(l.max_speed),
            ShiftPolicy::PullOver(v.max(0.5 * l.cruise)),
            ShiftPolicy::Go(0.5 * l.cruise),
            ShiftPolicy::Go(0.25 * l.cruise),
        ];
        Motions {
            on_route,
            race: vec![l.max_speed, v.max(l.cruise)],
            on_shift,
            turn_out: vec![v.max(0.5 * l.cruise), l.cruise.max(v)],
        }
    }

    /// The motions that get a robot standing in its way going again: driving on at
    /// cruise speed or at half of it, on its route or around what blocks it.
    pub(super) fn unblock_policies(&self) -> Motions {
        let c = self.env.limits.cruise;
        Motions {
            on_route: vec![Policy::Go { speed: c }, Policy::Go { speed: 0.5 * c }],
            race: Vec::new(),
            on_shift: vec![ShiftPolicy::Go(c), ShiftPolicy::Go(0.5 * c)],
            turn_out: Vec::new(),
        }
    }

    /// The first escape that keeps clear, in order: the route itself at every policy of
    /// `on_route`, then shifts nearest first, away from `threat` first, at every policy
    /// of `on_shift`, then turn-outs, shortest first, away from `threat` first, standing
    /// where the arc ends after driving at each speed of `turn_out`. With it, its plan
    /// now, the new route if it left its own, and a line for the event log.
    #[allow(clippy::too_many_arguments, clippy::type_complexity)]
    pub(super) fn find_escape(
        &self,
        t: f64,
        route: &Route,
        s: f64,
        v: f64,
        sensed: &[(usize, Mover)],
        threat: usize,
        motions: Motions,
    ) -> Option<(Escape, SpeedPlan, Option<Route>, Manoeuvre)> {
        let l = self.env.limits;
        let fp_curv = (&self.env.footprint, self.env.max_curvature);
        let join = self.env.settings.escape.join_tolerance * self.env.footprint.width;
        let escape = |policy, back| Escape {
            policy,
            obstacle: threat,
            back,
            purpose: Purpose::Threat,
            lane: None,
        };
        let try_policy = |route: &Route, policy: Policy| {
            let plan = policy.plan(s, v, t, &l);
            self.takes(route, s, v, &plan, sensed).then_some(plan)
        };
        for &policy in &motions.on_route {
            if let Some(plan) = try_policy(route, policy) {
                return Some((escape(policy, s), plan, None, Manoeuvre::OnRoute));
            }
        }
        // on past the threat, then standing short of what the drive would run into (a
        // stopped car come into view ahead of a robot racing past a mover)
        let fp = &self.env.footprint;
        let gap = self.env.settings.escape.way_out_gap * fp.width;
        for &speed in &motions.race {
            let go = Policy::Go { speed }.plan(s, v, t, &l);
            let Some(hit) = first_contact(route, &go, fp, sensed, self.escape_horizon(), true, gap)
            else {
                continue;
            };
            let reached = go.at(hit.t).0;
            for k in 1..=self.env.settings.escape.race_back_offs {
                let stop_at = reached - k as f64 * fp.length;
                if stop_at <= s {
                    break;
                }
                let policy = Policy::PullOver { stop_at, speed };
                if let Some(plan) = try_policy(route, policy) {
                    return Some((escape(policy, s), plan, None, Manoeuvre::Race));
                }
            }
        }
        if motions.on_shift.is_empty() && motions.turn_out.is_empty() {
            return None;
        }
        let pose = route.pose_at(s);
        let side = sensed
            .iter()
            .find(|(i, _)| *i == threat)
            .map(|(_, m)| pose.heading().perp(&(m.pose.position() - pose.position())))
            .unwrap_or(0.0);
        let spacing = self.env.route_spacing();
        // shifts: the gentle lanes at the policies of `on_shift`, then the sharp ones
        // standing where turned furthest out or at the full offset, or swerving on
        // without slowing down (past what stands in the way while a mover follows close
        // behind)
        let gentle = if motions.on_shift.is_empty() {
            Vec::new()
        } else {
            self.lanes(route, s, side)
        };
        let gentle = gentle.into_iter().map(|lane| {
            let policies: Vec<Policy> = motions
                .on_shift
                .iter()
                .map(|p| match *p {
                    ShiftPolicy::Go(speed) => Policy::Go { speed },
                    ShiftPolicy::PullOver(speed) => Policy::PullOver {
                        stop_at: s.max(lane.s0 + lane.shift.transition) + self.env.footprint.length,
                        speed,
                    },
                })
                .collect();
            (lane, policies)
        });
        let sharp = if motions.turn_out.is_empty() {
            Vec::new()
        } else {
            self.sharp_lanes(route, s, side)
        };
        let sharp = sharp.into_iter().map(|lane| {
            let stops = [
                lane.s0 + lane.shift.furthest_out(),
                lane.s0 + lane.shift.transition + self.env.footprint.length,
            ];
            let standing = stops.into_iter().flat_map(|stop_at| {
                motions
                    .turn_out
                    .iter()
                    .map(move |&speed| Policy::PullOver { stop_at, speed })
            });
            let going = [v.max(l.cruise), l.max_speed].map(|speed| Policy::Go { speed });
            let policies: Vec<Policy> = standing.chain(going).collect();
            (lane, policies)
        });
        for (lane, policies) in gentle.chain(sharp) {
            let Some((candidate, back)) = shifted(
                &lane.base,
                lane.s0,
                &lane.shift,
                spacing,
                self.env.max_curvature,
            ) else {
                continue;
            };
            // to where it is back on its route, in the new route's own arc length (a shift
            // is longer than the stretch of route it replaces)
            if !starts_where_it_stands(&candidate, s, &pose, join)
                || !statically_clear(self.env.world, fp_curv, &candidate, (s, back), spacing)
            {
                continue;
            }
            for policy in policies {
                if let Some(plan) = try_policy(&candidate, policy) {
                    let what = Manoeuvre::Shift {
                        offset: lane.shift.offset,
                        hold: lane.shift.hold,
                        sharp: matches!(lane.shift.ramp, Ramp::Arcs { .. }),
                    };
                    let mut e = escape(policy, back);
                    e.lane = Some(lane);
                    return Some((e, plan, Some(candidate), what));
                }
            }
        }
        if motions.turn_out.is_empty() {
            return None;
        }
        let away = if side > 0.0 { -1.0 } else { 1.0 };
        let curvature = self.env.settings.escape.turn_out_curvature * self.env.max_curvature;
        for out in self
            .env
            .settings
            .escape
            .turn_out_arcs
            .iter()
            .map(|k| k * fp.length)
        {
            for sign in [away, -away] {
                let Some((candidate, stop_at, back)) =
                    self.env.settings.escape.turn_out_back.iter().find_map(|k| {
                        let (r, stop_at, back) = turned_out(
                            route,
                            s,
                            sign * curvature,
                            out,
                            k * fp.length,
                            spacing,
                            self.env.max_curvature,
                        )?;
                        (starts_where_it_stands(&r, s, &pose, join)
                            && statically_clear(self.env.world, fp_curv, &r, (s, back), spacing))
                        .then_some((r, stop_at, back))
                    })
                else {
                    continue;
                };
                for &speed in &motions.turn_out {
                    let policy = Policy::PullOver { stop_at, speed };
                    if let Some(plan) = try_policy(&candidate, policy) {
                        let what = Manoeuvre::TurnOut {
                            left: sign > 0.0,
                            over: out,
                        };
                        return Some((escape(policy, back), plan, Some(candidate), what));
                    }
                }
            }
        }
        None
    }

    /// The shifted lanes to try from arc `s` of `route`: first the lane the robot is in
    /// held longer (it need not leave it to pass what stands beside it), then new shifts
    /// nearest first, away from the side `side` (of the threat: positive left) first,
    /// each held a few robot lengths or as long as the route allows.
    pub(super) fn lanes(&self, route: &Route, s: f64, side: f64) -> Vec<Lane> {
        let fp = &self.env.footprint;
        let mut out = Vec::new();
        let hold_for = |shift: &Shift, s0: f64, base: &Route, lengths: f64| {
            if lengths.is_finite() {
                lengths * fp.length
            } else {
                base.length() - s0 - 2.0 * shift.transition - fp.length
            }
        };
        if let Some(lane) = self
            .robot
            .lane
            .as_ref()
            .filter(|l| s < l.s0 + l.shift.length())
        {
            // still before the way back: the same lane, its hold reaching further
            let held = (s - lane.s0 - lane.shift.transition).max(0.0);
            for lengths in HOLDS_IN_LENGTHS {
                let mut shift = lane.shift;
                shift.hold = held + hold_for(&shift, lane.s0 + held, &lane.base, lengths);
                if shift.hold > lane.shift.hold {
                    out.push(Lane {
                        shift,
                        ..lane.clone()
                    });
                }
            }
        }
        // away from the threat first
        let away = if side > 0.0 { -1.0 } else { 1.0 };
        for &k in &self.env.settings.escape.offsets {
            for sign in [away, -away] {
                for lengths in HOLDS_IN_LENGTHS {
                    let mut shift = Shift::new(sign * k * fp.width, 0.0, self.env.max_curvature);
                    shift.hold = hold_for(&shift, s, route, lengths);
                    if shift.hold >= 0.0 {
                        out.push(Lane {
                            base: route.clone(),
                            s0: s,
                            shift,
                        });
                    }
                }
            }
        }
        out
    }

    /// The sharp shifts to try from arc `s` of `route`: nearest first, away from the
    /// side `side` first, each held briefly, the sharpest arcs first.
    pub(super) fn sharp_lanes(&self, route: &Route, s: f64, side: f64) -> Vec<Lane> {
        let fp = &self.env.footprint;
        let away = if side > 0.0 { -1.0 } else { 1.0 };
        let mut out = Vec::new();
        for &k in &self.env.settings.escape.sharp_offsets {
            for sign in [away, -away] {
                for &lengths in &self.env.settings.escape.sharp_holds {
                    for &f in &self.env.settings.escape.sharp_curvatures {
                        let offset = sign * k * fp.width;
                        let hold = lengths * fp.length;
                        if let Some(shift) = Shift::sharp(offset, hold, f * self.env.max_curvature)
                        {
                            out.push(Lane {
                                base: route.clone(),
                                s0: s,
                                shift,
                            });
                        }
                    }
                }
            }
        }
        out
    }
}
