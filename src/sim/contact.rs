//! One home for the contact queries of the dynamic phase (docs/method.md §4, "contact
//! queries"): the robot's motion along a route at a speed profile against the movers'
//! motions (and the static world, where it counts) over an interval, each query with the
//! same [`ContactOptions`] (how far ahead, the separation that counts as contact, whether
//! a robot at rest counts, whether a prediction widens). What differs is what the robot
//! is checked against, and how the interval is covered:
//!
//! - [`first_contact_with`]: the known movers, each predicted at its sensed velocity, by
//!   conservative advancement (then a shape cast once the robot stands for good); the
//!   guards' query, with [`first_contact`] and [`first_contact_while_moving`] (the
//!   passive-safety check) its two usual option sets;
//! - [`contact_in_step`]: the movers as they truly move and the static world, between
//!   two steps, by conservative advancement with the step's own floor;
//! - [`keeps_clear`]: one mover at constant velocity, sampled every [`CLEARANCE_STEP`]
//!   along any travel (the detour's check);
//! - [`statically_clear`]: the static world along an arc range, sampled by arc;
//! - [`touches`]: every obstacle at one instant (the step's contact check).
//!
//! Each keeps the numerics it had where it was first written, so that the runs stay the
//! same bit for bit.

use parry2d_f64::na::Vector2;
use parry2d_f64::query;

use super::profile::{BrakingProfile, SpeedProfile};
use super::traffic::TruthInStep;
use crate::decision::Mover;
use crate::geometry::{rect_distance, Footprint, Pose2};
use crate::path::Route;
use crate::world::World;

/// Conservative-advancement iterations along one profile at most.
pub(super) const MAX_ADVANCES: usize = 10_000;
/// The gap that counts as contact, in units of the robot's smaller side.
pub(super) const CONTACT_SLIVER: f64 = 1e-3;

/// What a contact query covers.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactOptions {
    /// How far ahead from now (s).
    pub horizon: f64,
    /// The separation that counts as contact (world units; at least a sliver of the
    /// robot's size for the movers' queries, which the floored advance may skip).
    pub margin: f64,
    /// Whether a robot at rest counts (a mover that runs into it), or only one that moves.
    pub standing: bool,
    /// Whether a mover's prediction widens with its `accel_bound` (by `½ a τ²` at `τ`
    /// from now: the farthest a velocity that departs from the sensed one at `a` can take
    /// it).
    pub uncertain: bool,
}

impl ContactOptions {
    /// Over `horizon` seconds at `margin`, only while the robot moves, predictions exact.
    pub fn within(horizon: f64, margin: f64) -> Self {
        ContactOptions {
            horizon,
            margin,
            standing: false,
            uncertain: false,
        }
    }
}

/// Where and when a contact may happen within a step.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Contact {
    pub(crate) t: f64,
    pub(crate) s: f64,
    pub(crate) v: f64,
}

/// What an instant's contact check found (see [`touches`]): the least separation from a
/// mover, and the contact, if any (`Some(None)` with a static obstacle).
pub(crate) struct Touch {
    pub(crate) separation: f64,
    pub(crate) contact: Option<Option<usize>>,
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
    let options = ContactOptions {
        horizon: profile.duration(),
        margin: sliver,
        standing: false,
        uncertain: true,
    };
    first_contact_with(route, profile, footprint, sensed, options).map(|h| (h.obstacle, h.t))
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
    let options = ContactOptions {
        horizon,
        margin: gap,
        standing,
        uncertain: false,
    };
    first_contact_with(route, profile, footprint, sensed, options)
}

/// The query of the known movers: the first contact of the robot driving `route` at
/// `profile` with a mover of `sensed`, each predicted at its sensed velocity, within
/// `options` (see [`first_contact`]).
pub fn first_contact_with<P: SpeedProfile>(
    route: &Route,
    profile: &P,
    footprint: &Footprint,
    sensed: &[(usize, Mover)],
    options: ContactOptions,
) -> Option<Hit> {
    let ContactOptions {
        horizon,
        margin: gap,
        standing,
        uncertain,
    } = options;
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
            let gap = rect_distance(
                &iso,
                &cuboid,
                &m.footprint.isometry(&predicted(m, tau)),
                &m.footprint.cuboid(),
            );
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

/// The query of the truth, between two steps: the first moment within a step from
/// time `t0`, along `profile` (its first `options.horizon` seconds: `dt`, or less when
/// the goal comes first), at which the robot may come within `options.margin` of a
/// static obstacle or of a mover as it truly moves (`truth`: replayed or reacting), found by conservative advancement: a separation `d` cannot close faster
/// than the robot's points move (at most `v (1 + κ r)`, `r` its reach) plus the mover's
/// speed, so the next `d / rate` is free of contact. `None` when the whole step is.
/// The robot moves as the profile says, the same kinematics as the step's.
#[allow(clippy::too_many_arguments)]
pub(crate) fn contact_in_step(
    world: &World,
    truth: TruthInStep<'_>,
    route: &Route,
    footprint: &Footprint,
    t0: f64,
    profile: &BrakingProfile,
    options: ContactOptions,
) -> Option<Contact> {
    let (dt, margin) = (options.horizon, options.margin);
    let top_speed = profile.top_speed();
    let kappa = route.max_curvature();
    let robot_rate = top_speed * (1.0 + kappa * footprint.reach());
    let contact_at = |tau: f64| {
        let (s, v) = profile.at(tau);
        Contact { t: t0 + tau, s, v }
    };
    // The step's start was checked; so is its end at the next step.
    let fp = footprint;
    let smallest = fp.width.min(fp.length);
    let floor = dt * 1e-4;
    let mut tau = 0.0_f64;
    for _ in 0..MAX_ADVANCES {
        let pose = route.pose_at(profile.at(tau).0);
        let mut step = f64::INFINITY;
        let d = world.clearance(&pose, false) - margin;
        if d <= 0.0 {
            return Some(contact_at(tau));
        }
        if robot_rate > 0.0 {
            step = step.min(d / robot_rate);
        }
        let (iso, cuboid) = (fp.isometry(&pose), fp.cuboid());
        for (i, m) in truth.specs.iter().enumerate() {
            let Some(mp) = truth.pose(i, t0 + tau) else {
                // Not there yet: free until it appears.
                if m.t0 > t0 + tau {
                    step = step.min(m.t0 - (t0 + tau));
                }
                continue;
            };
            let shape = &truth.shapes[i];
            let d = rect_distance(&iso, &cuboid, &shape.isometry(&mp), &shape.cuboid()) - margin;
            if d <= 0.0 {
                return Some(contact_at(tau));
            }
            let rate = robot_rate + truth.speed_bound(i, t0, dt);
            if rate > 0.0 {
                step = step.min(d / rate);
            }
        }
        // Near contact the advance is floored: what it may skip is a sliver far below
        // the robot's size.
        tau += step.max(floor.min(smallest * 1e-3 / (robot_rate + 1.0)));
        if tau >= dt {
            return None;
        }
    }
    None
}

/// The query of one instant: whether the robot (`footprint`) at `pose` touches a static
/// obstacle of `world` or one of `movers`, and its least separation from them (until a
/// contact).
pub(crate) fn touches(
    world: &World,
    footprint: &Footprint,
    pose: &Pose2,
    movers: &[Option<Mover>],
) -> Touch {
    let mut touch = Touch {
        separation: f64::INFINITY,
        contact: None,
    };
    if world.clearance(pose, false) <= 0.0 {
        touch.contact = Some(None);
        return touch;
    }
    let fp = footprint;
    let (iso, cuboid) = (fp.isometry(pose), fp.cuboid());
    for (i, m) in movers.iter().enumerate() {
        let Some(m) = m else { continue };
        let other = (m.footprint.isometry(&m.pose), m.footprint.cuboid());
        let d = rect_distance(&iso, &cuboid, &other.0, &other.1);
        touch.separation = touch.separation.min(d);
        if d <= 0.0 {
            touch.contact = Some(Some(i));
            return touch;
        }
    }
    touch
}

/// Time step of [`keeps_clear`] (s).
const CLEARANCE_STEP: f64 = 0.05;

/// The query of one mover at constant velocity, sampled: whether a robot driving `route`
/// from arc `s`, `travelled(t)` along it after `t` seconds, keeps `options.margin` from
/// `obstacle`, which keeps its heading and speed, over `options.horizon` seconds, checked
/// every [`CLEARANCE_STEP`]. The travel is the speed profile the robot will really drive (a
/// detour checked at cruise speed is not safe for a robot that starts it from rest).
pub(crate) fn keeps_clear(
    route: &Route,
    s: f64,
    travelled: &dyn Fn(f64) -> f64,
    footprint: &Footprint,
    obstacle: &Mover,
    options: ContactOptions,
) -> bool {
    let (margin, horizon) = (options.margin, options.horizon);
    let dt = CLEARANCE_STEP;
    let (cuboid, other) = (footprint.cuboid(), obstacle.footprint.cuboid());
    let steps = (horizon / dt).ceil() as usize;
    (0..=steps).all(|k| {
        let t = k as f64 * dt;
        let pose = route.pose_at(s + travelled(t));
        let d = obstacle.speed * t;
        let o = &obstacle.pose;
        let o_pose = Pose2::new(o.x + d * o.theta.cos(), o.y + d * o.theta.sin(), o.theta);
        let distance = rect_distance(
            &footprint.isometry(&pose),
            &cuboid,
            &obstacle.footprint.isometry(&o_pose),
            &other,
        );
        distance >= margin
    })
}

/// The query of the static world, sampled by arc: whether the robot's rectangle
/// (`footprint`) keeps off every static obstacle of `world` along `route` from arc
/// `from` to `to`, every `spacing`: at every sample by more than the most any of its
/// points can move between two samples (its curvature at most `max_curvature`), so
/// nothing touches in between either.
pub(crate) fn statically_clear(
    world: &World,
    (footprint, max_curvature): (&Footprint, f64),
    route: &Route,
    (from, to): (f64, f64),
    spacing: f64,
) -> bool {
    let reach = footprint.reach();
    let need = spacing * (1.0 + max_curvature * reach);
    let n = ((to - from) / spacing).ceil() as usize;
    (0..=n).all(|k| {
        let pose = route.pose_at(from + (to - from) * k as f64 / n.max(1) as f64);
        world.clearance_below(&pose, false, 2.0 * need) > need
    })
}
