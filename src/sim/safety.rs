//! Passive motion safety, the last line of defence under the paper's decision rules.
//!
//! A state is passively safe when the robot, braking at `max_decel` along its route from
//! there, comes to rest before it could touch anything it knows of (Fraichard & Asama
//! 2004, inevitable collision states; Bouraine, Fraichard & Salhi 2012, passive motion
//! safety). Every step, before a command is applied, the simulation checks the motion
//! "this command for one step, then braking to rest" against every sensed mover,
//! predicted at its sensed velocity; when that motion could touch one while the robot
//! still moves, the robot brakes now instead.
//!
//! Why this is a guarantee: the braking now is the tail of the motion checked one step
//! earlier (that step's command, then braking), which was free of contact while moving.
//! So by induction the robot is never moving when it touches a mover, as long as (1) each
//! mover keeps its sensed velocity (the paper's Assumption 5) and (2) it was sensed while
//! the robot could still stop before it (the sensor range covers the stopping distance
//! plus the mover's approach over the stopping time). Static obstacles need no check: the
//! robot drives a route certified clear of them (docs/method.md §3), and braking keeps it
//! on that route. When (2) fails, braking is still the best the robot can do, and the
//! encounter is flagged `unavoidable` before the contact.

use parry2d_f64::na::Vector2;
use parry2d_f64::query;

use crate::decision::Mover;
use crate::geometry::Footprint;
use crate::path::Route;

/// Conservative-advancement iterations along one profile at most.
const MAX_ADVANCES: usize = 10_000;
/// The gap that counts as contact, in units of the robot's smaller side.
const CONTACT_SLIVER: f64 = 1e-3;

/// A speed profile along the route: one control step of `dt` at acceleration `a` (the
/// speed kept within `0..=max_speed`), then braking at `decel` to rest.
#[derive(Debug, Clone, Copy)]
pub struct BrakingProfile {
    s0: f64,
    v0: f64,
    a: f64,
    dt: f64,
    /// Speed and arc at the end of the control step.
    v1: f64,
    s1: f64,
    decel: f64,
}

impl BrakingProfile {
    /// The profile from arc `s0` at speed `v0`.
    pub fn new(s0: f64, v0: f64, a: f64, dt: f64, max_speed: f64, decel: f64) -> Self {
        let v1 = (v0 + a * dt).clamp(0.0, max_speed);
        // the time the speed takes to reach its bound within the step
        let t_bound = if a.abs() > 0.0 {
            ((v1 - v0) / a).clamp(0.0, dt)
        } else {
            dt
        };
        let s1 = s0 + 0.5 * (v0 + v1) * t_bound + v1 * (dt - t_bound);
        BrakingProfile {
            s0,
            v0,
            a,
            dt,
            v1,
            s1,
            decel,
        }
    }

    /// Time from the start to rest.
    pub fn duration(&self) -> f64 {
        self.dt + self.v1 / self.decel
    }

    /// The highest speed of the profile.
    pub fn top_speed(&self) -> f64 {
        self.v0.max(self.v1)
    }

    /// Arc and speed at `tau` from the start.
    pub fn at(&self, tau: f64) -> (f64, f64) {
        if tau <= self.dt {
            let v = (self.v0 + self.a * tau).clamp(0.0, self.v1.max(self.v0));
            let t_bound = if self.a.abs() > 0.0 {
                ((v - self.v0) / self.a).clamp(0.0, tau)
            } else {
                tau
            };
            let s = self.s0 + 0.5 * (self.v0 + v) * t_bound + v * (tau - t_bound);
            return (s, v);
        }
        let u = (tau - self.dt).min(self.v1 / self.decel);
        let v = self.v1 - self.decel * u;
        (self.s1 + 0.5 * (self.v1 + v) * u, v)
    }
}

/// How the robot's speed evolves along its route from now: the arc and speed after
/// `tau`, its highest speed, and when it comes to rest for good.
pub trait SpeedProfile {
    /// Arc and speed at `tau` from the start.
    fn at(&self, tau: f64) -> (f64, f64);
    /// The highest speed of the profile.
    fn top_speed(&self) -> f64;
    /// The time from which the robot stands still for good; `None` when it keeps moving.
    fn rest_from(&self) -> Option<f64>;
}

impl SpeedProfile for BrakingProfile {
    fn at(&self, tau: f64) -> (f64, f64) {
        BrakingProfile::at(self, tau)
    }
    fn top_speed(&self) -> f64 {
        BrakingProfile::top_speed(self)
    }
    fn rest_from(&self) -> Option<f64> {
        Some(self.duration())
    }
}

/// A possible contact of the robot with a sensed mover.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Hit {
    /// The mover's index in the scenario.
    pub obstacle: usize,
    /// Time from now of the first possible contact.
    pub t: f64,
    /// Whether the robot still moves then (a robot at rest is hit, it does not hit).
    pub moving: bool,
}

/// The first sensed mover the robot could touch while still moving along `profile` on
/// `route`, with the time from now of that first possible contact; `None` when the
/// profile comes to rest touching nothing.
pub fn first_contact_while_moving(
    route: &Route,
    profile: &BrakingProfile,
    footprint: &Footprint,
    sensed: &[(usize, Mover)],
) -> Option<(usize, f64)> {
    let sliver = footprint.width.min(footprint.length) * CONTACT_SLIVER;
    let reach = Reach {
        horizon: profile.duration(),
        standing: false,
        gap: sliver,
        uncertain: true,
    };
    contact_within(route, profile, footprint, sensed, reach).map(|h| (h.obstacle, h.t))
}

/// What a contact search covers: how far ahead, whether a robot at rest counts, the
/// separation that counts as contact, and whether a mover's prediction widens with its
/// `accel_bound` (by `½ a τ²` at `τ` from now: the farthest a velocity that departs
/// from the sensed one at `a` can take it).
#[derive(Debug, Clone, Copy)]
struct Reach {
    horizon: f64,
    standing: bool,
    gap: f64,
    uncertain: bool,
}

/// The first contact the robot could have with a sensed mover within `horizon` seconds,
/// driving `route` at `profile`: while it moves and, when `standing` is asked, while it
/// stands too (a mover that runs into the robot at rest); any separation of `gap` or
/// less counts as contact (at least a sliver of the robot's size, which the floored
/// advance may skip). `None` when there is none, or when the robot reaches the route's
/// end (the goal) first.
///
/// Each mover is predicted at constant velocity from its sensed pose. While the robot may
/// move the search is conservative advancement: a separation `d` cannot close faster than
/// the robot's points move (at most `v (1 + κ r)`, `κ` the route's largest curvature,
/// `r` the footprint's reach) plus the mover's speed, so the next `d / rate` seconds are
/// free of contact. Once the robot is at rest for good, each mover's straight sweep
/// towards it is a shape cast (parry's time of impact).
pub fn first_contact<P: SpeedProfile>(
    route: &Route,
    profile: &P,
    footprint: &Footprint,
    sensed: &[(usize, Mover)],
    horizon: f64,
    standing: bool,
    gap: f64,
) -> Option<Hit> {
    let reach = Reach {
        horizon,
        standing,
        gap,
        uncertain: false,
    };
    contact_within(route, profile, footprint, sensed, reach)
}

/// [`first_contact`] over `reach`.
fn contact_within<P: SpeedProfile>(
    route: &Route,
    profile: &P,
    footprint: &Footprint,
    sensed: &[(usize, Mover)],
    reach: Reach,
) -> Option<Hit> {
    let Reach {
        horizon,
        standing,
        gap,
        uncertain,
    } = reach;
    let top = profile.top_speed();
    if sensed.is_empty() || (top <= 0.0 && !standing) {
        return None;
    }
    let rest = profile.rest_from().unwrap_or(f64::INFINITY);
    let moving_until = rest.min(horizon);
    let robot_rate = top * (1.0 + route.max_curvature() * footprint.reach());
    let smallest = footprint.width.min(footprint.length);
    let scale = if moving_until.is_finite() {
        moving_until
    } else {
        horizon
    };
    let floor = (scale * 1e-4).max(smallest * 1e-4 / (robot_rate + 1.0));
    let cuboid = footprint.cuboid();
    // a robot coming to rest just as a mover arrives counts as moving
    let sliver = gap.max(smallest * CONTACT_SLIVER);
    let predicted = |m: &Mover, tau: f64| {
        let (d, heading) = (m.speed * tau, m.pose.heading());
        let mut pose = m.pose;
        pose.x += d * heading.x;
        pose.y += d * heading.y;
        pose
    };
    let mut tau = 0.0_f64;
    let mut settled = false;
    for _ in 0..MAX_ADVANCES {
        if tau >= moving_until {
            settled = true;
            break;
        }
        let (s, v) = profile.at(tau);
        if s >= route.length() - 1e-9 && tau > 0.0 {
            return None; // the goal: the run ends there
        }
        if !standing && v <= 0.0 && tau > 0.0 && rest <= tau + 1e-12 {
            return None; // at rest: what touches it now touches a robot that stands
        }
        let iso = footprint.isometry(&route.pose_at(s.min(route.length())));
        let mut step = f64::INFINITY;
        for (i, m) in sensed {
            let gap = query::distance(
                &iso,
                &cuboid,
                &m.footprint.isometry(&predicted(m, tau)),
                &m.footprint.cuboid(),
            )
            .unwrap_or(f64::INFINITY);
            // the prediction's widening, and the fastest it widens before `moving_until`
            let a = if uncertain { m.accel_bound } else { 0.0 };
            let (widening, widening_rate) = (0.5 * a * tau * tau, a * moving_until);
            // a mover that stands cannot touch a robot at rest: neither moves
            let both_stand = v <= 0.0 && m.speed <= 0.0 && widening <= 0.0;
            if gap <= sliver + widening && (standing || v > 0.0) && !both_stand {
                return Some(Hit {
                    obstacle: *i,
                    t: tau,
                    moving: v > 0.0,
                });
            }
            step = step
                .min((gap - sliver - widening).max(0.0) / (robot_rate + m.speed + widening_rate));
        }
        tau += step.max(floor);
    }
    if !settled {
        // undecided within the budget: not shown safe
        return sensed.first().map(|(i, _)| Hit {
            obstacle: *i,
            t: tau,
            moving: true,
        });
    }
    if !standing || rest >= horizon {
        return None;
    }
    // at rest for good from `rest`: each mover sweeps straight at the standing robot
    let (s, _) = profile.at(rest);
    if s >= route.length() - 1e-9 {
        return None;
    }
    let iso = footprint.isometry(&route.pose_at(s));
    let still = Vector2::zeros();
    let options = query::ShapeCastOptions {
        max_time_of_impact: horizon - rest,
        target_distance: sliver,
        stop_at_penetration: true,
        compute_impact_geometry_on_penetration: false,
    };
    sensed
        .iter()
        .filter(|(_, m)| m.speed > 0.0)
        .filter_map(|(i, m)| {
            let velocity = m.pose.heading() * m.speed;
            let hit = query::cast_shapes(
                &iso,
                &still,
                &cuboid,
                &m.footprint.isometry(&predicted(m, rest)),
                &velocity,
                &m.footprint.cuboid(),
                options,
            )
            .ok()
            .flatten()?;
            Some(Hit {
                obstacle: *i,
                t: rest + hit.time_of_impact,
                moving: false,
            })
        })
        .min_by(|a, b| a.t.total_cmp(&b.t))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::Pose2;
    use parry2d_f64::na::Point2;
    use std::f64::consts::PI;

    const FP: Footprint = Footprint::new(0.5, 0.25, 0.075);

    fn straight() -> Route {
        let points: Vec<Point2<f64>> = (0..8).map(|k| Point2::new(k as f64 * 3.0, 0.0)).collect();
        Route::from_control_points(&points, 0.02).unwrap()
    }

    #[test]
    fn the_profile_brakes_to_rest_at_the_stopping_distance() {
        let p = BrakingProfile::new(1.0, 2.0, 0.0, 0.1, 3.0, 2.0);
        assert!((p.duration() - 1.1).abs() < 1e-12);
        let (s, v) = p.at(p.duration());
        assert!(v.abs() < 1e-12);
        // 0.2 in the step, then v² / 2d = 1
        assert!((s - 2.2).abs() < 1e-12, "{s}");
        // a step that would go past max_speed stops at it
        let q = BrakingProfile::new(0.0, 2.9, 2.0, 0.1, 3.0, 2.0);
        assert!((q.at(0.1).1 - 3.0).abs() < 1e-12);
    }

    #[test]
    fn an_oncoming_mover_within_the_braking_reach_is_found_and_a_far_one_is_not() {
        let route = straight();
        let oncoming = |x: f64| (0, Mover::new(Pose2::new(x, 0.0, PI), 1.0, FP));
        // at 1 m/s for a step of 0.05 s, then braking at 2 m/s², the robot moves 0.3 in
        // 0.55 s and the mover 0.55: bodies 0.15 apart meet, bodies 2.65 apart do not
        // (the robot's front is at 1.425, an oncoming body's at its x - 0.425)
        let profile = BrakingProfile::new(1.0, 1.0, 0.0, 0.05, 2.0, 2.0);
        let near = first_contact_while_moving(&route, &profile, &FP, &[oncoming(2.0)]);
        assert!(near.is_some_and(|(i, t)| i == 0 && t < 0.55), "{near:?}");
        let far = first_contact_while_moving(&route, &profile, &FP, &[oncoming(4.5)]);
        assert_eq!(far, None);
        // a robot at rest touches nothing while moving
        let rest = BrakingProfile::new(1.0, 0.0, 0.0, 0.05, 2.0, 2.0);
        assert_eq!(
            first_contact_while_moving(&route, &rest, &FP, &[oncoming(1.6)]),
            None
        );
    }

    #[test]
    fn a_mover_ahead_that_may_brake_is_kept_further_off_than_one_that_keeps_its_speed() {
        let route = straight();
        // the robot at 1 m/s brakes at 2 m/s² after a step of 0.05 s; a mover of its size
        // drives ahead at the same speed. Kept at constant velocity it pulls away; if it
        // may brake as hard (½ a τ² off its prediction), a gap of d closes where d < 0.1 τ
        // - 0.0025 for some τ of the 0.55 s: d < 0.0525
        let profile = BrakingProfile::new(1.0, 1.0, 0.0, 0.05, 2.0, 2.0);
        let ahead = |gap: f64, a: f64| {
            let pose = Pose2::new(1.5 + gap, 0.0, 0.0);
            (0, Mover::new(pose, 1.0, FP).with_accel_bound(a))
        };
        assert_eq!(
            first_contact_while_moving(&route, &profile, &FP, &[ahead(0.04, 0.0)]),
            None
        );
        let braking = first_contact_while_moving(&route, &profile, &FP, &[ahead(0.04, 2.0)]);
        assert!(
            braking.is_some_and(|(i, t)| i == 0 && t > 0.05 && t <= 0.55),
            "{braking:?}"
        );
        assert_eq!(
            first_contact_while_moving(&route, &profile, &FP, &[ahead(0.08, 2.0)]),
            None
        );
    }
}
