//! A fleet robot as another robot's passive-safety guard predicts it (docs/fleet.md, "what
//! a robot knows of another"): on the route it shares, anywhere between braking at its
//! hardest from its speed now and speeding up at its limit to its top speed. That is
//! every motion it may make while it keeps its route, whether it brakes or goes on; a
//! robot that leaves its route (a detour, an escape, a replan) checks its new one against
//! the others' before it drives it, so between two robots the one that changes its route
//! answers for it.

use super::contact::{CONTACT_SLIVER, MAX_ADVANCES};
use super::driven::RouteIntent;
use super::profile::BrakingProfile;
use crate::geometry::Footprint;
use crate::path::Route;

/// A sensed fleet robot as the guard reads it: its entry, its intent, its rectangle.
pub(super) type Shared<'a> = (usize, &'a RouteIntent, Footprint);

/// The first moment the robot, driving `route` at `profile` with its rectangle
/// `footprint`, may touch a fleet robot of `intents` (entry, intent, rectangle) while it
/// moves, each anywhere its intent allows; `None` where it comes to rest (or reaches its
/// goal) first. Conservative advancement: a gap `d` closes no faster than the robot's
/// points move plus the other's, so the next `d / rate` seconds are free of contact.
pub(crate) fn first_contact_with_intents(
    route: &Route,
    profile: &BrakingProfile,
    footprint: &Footprint,
    intents: &[Shared<'_>],
) -> Option<(usize, f64)> {
    let top = profile.top_speed();
    if intents.is_empty() || top <= 0.0 {
        return None;
    }
    let moving_until = profile.duration();
    let robot_rate = top * (1.0 + route.max_curvature() * footprint.reach());
    let smallest = footprint.width.min(footprint.length);
    let sliver = smallest * CONTACT_SLIVER;
    let floor = (moving_until * 1e-4).max(smallest * 1e-4 / (robot_rate + 1.0));
    let cuboid = footprint.cuboid();
    let mut tau = 0.0_f64;
    for _ in 0..MAX_ADVANCES {
        if tau >= moving_until {
            return None;
        }
        let (s, v) = profile.at(tau);
        if tau > 0.0 && (s >= route.length() - 1e-9 || v <= 0.0) {
            return None; // at the goal, or at rest: what touches it then touches a robot that stands
        }
        let iso = footprint.isometry(&route.pose_at(s.min(route.length())));
        let mut step = f64::INFINITY;
        for (i, intent, shape) in intents {
            let gap = intent.gap((&iso, &cuboid), shape, tau);
            if gap <= sliver {
                return Some((*i, tau));
            }
            step = step.min((gap - sliver) / (robot_rate + intent.speed_bound()));
        }
        tau += step.max(floor);
    }
    // undecided within the budget: not shown safe
    intents.first().map(|(i, _, _)| (*i, tau))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::local::SpeedLimits;
    use parry2d_f64::na::Point2;
    use std::sync::Arc;

    fn straight(from: (f64, f64), to: (f64, f64)) -> Arc<Route> {
        let (a, b) = (Point2::new(from.0, from.1), Point2::new(to.0, to.1));
        Arc::new(Route::from_control_points(&[a, a + (b - a) * 0.5, b], 0.05).unwrap())
    }

    fn limits() -> SpeedLimits {
        SpeedLimits {
            cruise: 1.0,
            max_speed: 2.0,
            max_accel: 1.0,
            max_decel: 2.0,
        }
    }

    #[test]
    fn a_robot_standing_beside_another_route_does_not_stop_a_robot_driving_past() {
        let shape = Footprint::new(1.0, 0.5, 0.15);
        // it stands at x = 5 facing north, its route going north: never onto y = 0
        let standing = RouteIntent {
            route: straight((5.0, 1.0), (5.0, 10.0)),
            s: 0.0,
            v: 0.0,
            limits: limits(),
            sweep: 1.0,
            stop_at: None,
            due: None,
        };
        let mine = straight((0.0, 0.0), (10.0, 0.0));
        let profile = BrakingProfile::new(0.0, 1.0, 1.0, 0.05, 2.0, 2.0);
        let seen = [(0, &standing, shape)];
        assert_eq!(
            first_contact_with_intents(&mine, &profile, &shape, &seen),
            None
        );
        // one clear of my lane now, but driving into it on its route ahead of me
        let crossing = RouteIntent {
            route: straight((1.0, -3.0), (1.0, 10.0)),
            s: 1.75,
            v: 1.0,
            ..standing
        };
        let seen = [(1, &crossing, shape)];
        let hit = first_contact_with_intents(&mine, &profile, &shape, &seen);
        assert_eq!(hit.map(|h| h.0), Some(1));
    }

    #[test]
    fn the_arcs_run_from_braking_to_speeding_up_and_stop_at_the_route_end() {
        let intent = RouteIntent {
            route: straight((0.0, 0.0), (10.0, 0.0)),
            s: 1.0,
            v: 1.0,
            limits: limits(),
            sweep: 1.0,
            stop_at: None,
            due: None,
        };
        let (lo, hi) = intent.arcs(1.0);
        assert!((lo - 1.25).abs() < 1e-12); // stops after 0.5 s, 0.25 on
        assert!((hi - 2.5).abs() < 1e-12); // 1 + 1 + 0.5
        assert_eq!(intent.arcs(100.0).1, intent.route.length());
    }
}
