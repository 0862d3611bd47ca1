//! The legs of a fleet robot's way (docs/fleet.md, "reversing" and "turning in several
//! moves"): the staging moves out of a start it cannot leave driving forward (a straight
//! reversing leg, or a turn in several moves), its path, and the staging moves into a
//! goal it cannot arrive at driving forward, each begun at rest where the one before it
//! ends. A staging move is driven under the passive-safety guard at the reversing speed,
//! with no decision, detour or replan: it is certified clear.
//!
//! A backing leg is driven as the forward drive that sweeps the same rectangles: a
//! rectangle of length `L` whose reference point lies `r` from its back, facing `θ` at
//! `p`, is the same rectangle as one facing `θ + π` with its reference point at
//! `p + (L − 2r) h` (`h` the unit vector of `θ`). So the robot backing from `A` to `B` is
//! the robot driving forward along the straight from `A + (L − 2r) h` to
//! `B + (L − 2r) h`, and every stage that reads the route (the contact checks, the
//! passive-safety guard, the others' prediction of it along the route it shares, the
//! movers that see its velocity) reads the true motion, its velocity pointing the way
//! it backs. Only the record turns it back into the body's pose, its speed negative. On a
//! backing arc the driven point runs on a wider circle than the reference point and its
//! heading lies off its way by `atan((L − 2r) κ)` at most: the route holds the true
//! rectangles, and a stage that reads the velocity as the heading times the speed reads
//! it turned by that much (18° for the CL-CBS car at full lock).

use super::contact::first_contact;
use super::event_data::{Unavoidable, UnavoidableCause};
use super::state::{Stepper, View};
use crate::decision::Mover;
use crate::geometry::{Footprint, Pose2};
use crate::path::{Route, StagingMove};
use crate::scenario::MAX_SIM_STEPS;
use crate::{Error, Result};

/// The arc within which a leg that ends at rest has reached its end.
const AT_END: f64 = 1e-6;

/// The fraction of the cruise speed a robot reverses at: slowly, as a driver parks.
pub const REVERSE_SPEED: f64 = 0.5;

/// One leg of a robot's way: the route it drives, whether it backs along it (then the
/// route is the forward drive that sweeps the same rectangles, see the module's note),
/// and whether it is a staging move (driven under the guard at the reversing speed, no
/// decision, detour or replan: it is certified clear) or the path.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Leg {
    pub(crate) route: Route,
    pub(crate) reversing: bool,
    pub(crate) staging: bool,
}

impl Leg {
    /// The leg driven forward along `route`.
    pub(crate) fn forward(route: Route) -> Self {
        Leg {
            route,
            reversing: false,
            staging: false,
        }
    }

    /// The leg backing straight from `from` to `to` (the same heading), for a robot of
    /// `footprint`, its route sampled every `spacing`.
    pub(crate) fn reversing(
        from: &Pose2,
        to: &Pose2,
        footprint: &Footprint,
        spacing: f64,
    ) -> Result<Self> {
        let (a, b) = (as_driven(from, footprint), as_driven(to, footprint));
        let (a, b) = (a.position(), b.position());
        let route = Route::from_control_points(&[a, a + (b - a) * 0.5, b], spacing)?;
        Ok(Leg {
            route,
            reversing: true,
            staging: true,
        })
    }

    /// The leg of staging move `m` for a robot of `footprint`, its route sampled every
    /// `spacing`: a straight backing move as [`Leg::reversing`]; a backing arc as the
    /// forward drive that sweeps the same rectangles, through the driven poses of its
    /// body's poses a quarter of `spacing` apart (the point it drives is not the one that
    /// runs along the arc, so its heading lies off its way, and the route says so:
    /// `Route::from_poses`); a forward move along its own route.
    pub(crate) fn staging(m: &StagingMove, footprint: &Footprint, spacing: f64) -> Result<Self> {
        if m.is_straight_back() {
            return Leg::reversing(&m.from, &m.to, footprint, spacing);
        }
        if !m.reverse {
            return Ok(Leg {
                route: m.route(spacing)?,
                reversing: false,
                staging: true,
            });
        }
        let n = ((m.length / (0.25 * spacing)).ceil() as usize).max(2);
        let driven: Vec<Pose2> = (0..=n)
            .map(|k| as_driven(&m.pose_at(m.length * k as f64 / n as f64), footprint))
            .collect();
        let route = Route::from_poses(&driven).ok_or_else(|| {
            Error::argument(
                "move",
                format!("a move of length {} is too short", m.length),
            )
        })?;
        Ok(Leg {
            route,
            reversing: true,
            staging: true,
        })
    }
}

/// The pose of the forward drive that sweeps the rectangle of a robot of `footprint`
/// backing at `body` (see the module's note).
fn as_driven(body: &Pose2, footprint: &Footprint) -> Pose2 {
    let shift = footprint.length - 2.0 * footprint.rear_overhang;
    let p = body.position() + body.heading() * shift;
    Pose2::new(p.x, p.y, body.theta + std::f64::consts::PI)
}

/// The body's pose of a robot of `footprint` whose reversing leg's route is at
/// `driven` (the inverse of [`as_driven`]).
pub(crate) fn body_pose(driven: &Pose2, footprint: &Footprint) -> Pose2 {
    let shift = footprint.length - 2.0 * footprint.rear_overhang;
    let p = driven.position() + driven.heading() * shift;
    Pose2::new(p.x, p.y, driven.theta - std::f64::consts::PI)
}

/// Whether a leg that ends at rest has: at its end (`AT_END`) and standing.
pub(crate) fn rests_at_end(route: &Route, s: f64, v: f64) -> bool {
    s >= route.length() - AT_END && v <= 0.0
}

impl View<'_, '_> {
    /// Where a mover of `known` (not a fleet robot: each of those guards itself) would
    /// touch the robot standing once it brakes at its hardest from arc `s` at speed `v` of
    /// a reversing leg (or a schedule's), within the escape horizon: the encounter,
    /// unavoidable for `cause`, as the active guard would flag it; such a leg has no
    /// escape but itself.
    pub(super) fn standing_threat(
        &self,
        t: f64,
        (route, s): (&Route, f64),
        v: f64,
        known: &[(usize, Mover)],
        cause: UnavoidableCause,
    ) -> Option<Unavoidable> {
        let movers: Vec<(usize, Mover)> = (known.iter())
            .filter(|(i, _)| *i < self.env.robots_from)
            .copied()
            .collect();
        let braking = self.profile(s, v, -self.env.limits.max_decel);
        let horizon = self.escape_horizon();
        let hit = first_contact(
            route,
            &braking,
            &self.env.footprint,
            &movers,
            horizon,
            true,
            0.0,
        )?;
        Some(Unavoidable {
            t,
            obstacle: hit.obstacle,
            within: hit.t,
            cause,
        })
    }
}

impl Stepper<'_> {
    /// A way's legs: the staging moves `out`, `path`, the staging moves `into`.
    pub(crate) fn legs_of(
        &self,
        path: Route,
        out: &[StagingMove],
        into: &[StagingMove],
    ) -> Result<Vec<Leg>> {
        let (footprint, spacing) = (&self.env.footprint, self.env.route_spacing());
        let staging = |m: &StagingMove| Leg::staging(m, footprint, spacing);
        let mut legs: Vec<Leg> = out.iter().map(staging).collect::<Result<_>>()?;
        legs.push(Leg::forward(path));
        for m in into {
            legs.push(staging(m)?);
        }
        Ok(legs)
    }

    /// The largest acceleration up to `a` from arc `s` at speed `v` after which the
    /// robot can still stop at or before `line` (one step of it, then its hardest
    /// braking); the hardest braking where none can; `None` where `a` itself can.
    pub(super) fn stopping_before(&self, s: f64, v: f64, a: f64, line: f64) -> Option<f64> {
        let stops_before = |a: f64| {
            let p = self.view().profile(s, v, a);
            p.at(p.duration()).0 <= line + 1e-9
        };
        if stops_before(a) {
            return None;
        }
        let brake = -self.env.limits.max_decel;
        if !stops_before(brake) {
            return Some(brake);
        }
        // the largest acceleration that stops before the line, by bisection
        let (mut lo, mut hi) = (brake, a);
        for _ in 0..40 {
            let mid = 0.5 * (lo + hi);
            if stops_before(mid) {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        Some(lo)
    }

    /// The time limit of a run along `global` and reversing legs `reversed` long: the
    /// scenario's, or three times the time to drive them (at cruise speed, and at the
    /// reversing speed) and half a minute; refused where the trajectory, a
    /// pose a step, could not hold it.
    pub(super) fn t_max(&self, global: &Route, reversed: f64) -> Result<f64> {
        let dt = self.env.scenario.sim.dt;
        let cruise = self.env.limits.cruise.max(1e-3);
        let driven = global.length() + reversed / REVERSE_SPEED;
        let t_max = self
            .env
            .scenario
            .sim
            .t_max
            .unwrap_or(3.0 * driven / cruise + 30.0);
        let steps = t_max / dt;
        if steps > MAX_SIM_STEPS as f64 {
            return Err(Error::argument(
                "sim.dt",
                format!(
                    "a run of {t_max:.1} s at dt = {dt} takes {steps:.0} steps, over the cap of \
                     {MAX_SIM_STEPS}: sim.dt must be at least {}",
                    t_max / MAX_SIM_STEPS as f64
                ),
            ));
        }
        Ok(t_max)
    }

    /// The speed a robot reverses at.
    pub(super) fn reverse_speed(&self) -> f64 {
        REVERSE_SPEED * self.env.limits.cruise
    }

    /// The acceleration towards the reversing speed from `v`, within the robot's limits.
    pub(super) fn reversing_acceleration(&self, v: f64) -> f64 {
        let (l, dt) = (&self.env.limits, self.env.scenario.sim.dt);
        ((self.reverse_speed() - v) / dt).clamp(-l.max_decel, l.max_accel)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_driven_pose_covers_the_body_rectangle_and_turns_back_into_it() {
        let footprint = Footprint::new(3.0, 2.0, 1.0);
        let body = Pose2::new(4.0, 5.0, 0.7);
        let driven = as_driven(&body, &footprint);
        let back = body_pose(&driven, &footprint);
        assert!((back.position() - body.position()).norm() < 1e-12);
        assert!((back.theta - body.theta).abs() < 1e-12);
        // the same four corners, in another order
        let corners = |p: &Pose2| {
            let iso = footprint.isometry(p);
            let c = footprint.cuboid();
            let h = c.half_extents;
            let mut v: Vec<(i64, i64)> = [(-1.0, -1.0), (-1.0, 1.0), (1.0, -1.0), (1.0, 1.0)]
                .iter()
                .map(|(x, y)| {
                    let q = iso * parry2d_f64::na::Point2::new(x * h.x, y * h.y);
                    ((q.x * 1e9).round() as i64, (q.y * 1e9).round() as i64)
                })
                .collect();
            v.sort();
            v
        };
        assert_eq!(corners(&body), corners(&driven));
    }

    #[test]
    fn a_reversing_leg_moves_the_way_the_robot_backs() {
        let footprint = Footprint::new(3.0, 2.0, 1.0);
        let from = Pose2::new(10.0, 10.0, 0.0);
        let to = Pose2::new(7.0, 10.0, 0.0);
        let leg = Leg::reversing(&from, &to, &footprint, 0.1).unwrap();
        assert!((leg.route.length() - 3.0).abs() < 1e-9);
        let start = body_pose(&leg.route.pose_at(0.0), &footprint);
        let end = body_pose(&leg.route.pose_at(leg.route.length()), &footprint);
        assert!((start.position() - from.position()).norm() < 1e-9);
        assert!((end.position() - to.position()).norm() < 1e-9);
        assert!(leg.route.pose_at(1.0).heading().x < -0.999);
    }

    #[test]
    fn a_backing_arc_sweeps_the_rectangles_the_body_backs_through() {
        let footprint = Footprint::new(3.0, 2.0, 1.0);
        let from = Pose2::new(10.0, 10.0, 0.3);
        // backing a quarter of a radius-3 circle, the heading turning left
        let m = StagingMove::driven(
            from,
            true,
            1.0 / 3.0,
            0.5 * std::f64::consts::PI * 3.0 / 2.0,
        );
        let leg = Leg::staging(&m, &footprint, 0.16).unwrap();
        assert!(leg.reversing && leg.staging);
        // every pose of the route is the driven pose of the body's pose on the move:
        // the body backs along the arc
        let n = 50;
        for k in 0..=n {
            let s = leg.route.length() * k as f64 / n as f64;
            let body = body_pose(&leg.route.pose_at(s), &footprint);
            let on = (0..=2000)
                .map(|j| m.pose_at(m.length * j as f64 / 2000.0))
                .map(|p| (p.position() - body.position()).norm() + p.turn_to(&body).abs())
                .fold(f64::INFINITY, f64::min);
            assert!(on < 5e-3, "{k}: {on}");
        }
        let end = body_pose(&leg.route.pose_at(leg.route.length()), &footprint);
        assert!((end.position() - m.to.position()).norm() < 1e-9);
        // the body backs: it moves against its heading
        let a = body_pose(&leg.route.pose_at(0.0), &footprint);
        let b = body_pose(&leg.route.pose_at(0.1), &footprint);
        assert!((b.position() - a.position()).dot(&a.heading()) < 0.0);
        // the route's curvature bounds the turn of the rectangle per unit of its arc
        let turn = a.turn_to(&end).abs();
        assert!(leg.route.max_curvature() * leg.route.length() >= turn - 1e-9);
        // a forward move is driven along its own route, a staging leg too
        let ahead = StagingMove::driven(from, false, -1.0 / 3.0, 1.0);
        let leg = Leg::staging(&ahead, &footprint, 0.16).unwrap();
        assert!(!leg.reversing && leg.staging);
        let p = leg.route.pose_at(leg.route.length());
        assert!((p.position() - ahead.to.position()).norm() < 1e-9);
    }
}
