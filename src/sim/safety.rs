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

pub use super::contact::{first_contact, first_contact_while_moving, ContactOptions, Hit};
pub use super::profile::{BrakingProfile, SpeedProfile};

#[cfg(test)]
mod tests {
    use super::*;
    use crate::decision::Mover;
    use crate::geometry::{Footprint, Pose2};
    use crate::path::Route;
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
