//! The social force model of pedestrian motion (D. Helbing and P. Molnár, "Social force
//! model for pedestrian dynamics", *Physical Review E* 51 (1995),
//! doi:10.1103/PhysRevE.51.4282): a pedestrian accelerates towards its desired velocity
//! within a relaxation time and is pushed off by the others and by obstacles.
//!
//! ```text
//! dv/dt = (v0 e - v) / τ + Σ_β w f_αβ + Σ_B f_αB
//! f_αβ = -∇ V0 exp(-b / σ),  2b = √((|r| + |r - v_β Δt e_β|)² - (v_β Δt)²),  r = r_α - r_β
//! f_αB = -∇ U0 exp(-|r_αB| / R),  r_αB from the nearest point of B to the pedestrian
//! ```
//! `b` is the semi-minor axis of the ellipse, with foci at the other's position and where
//! it will be a step `Δt` on, through the pedestrian: the repulsion reaches further along
//! the other's way. `w` is 1 for what lies within the angle `φ` of the direction the
//! pedestrian wants to go, `c` behind it. The paper's values: `τ` 0.5 s, `V0` 2.1 m²/s²,
//! `σ` 0.3 m, `Δt` 2 s, `U0` 10 m²/s², `R` 0.2 m, `φ` 100°, `c` 0.5, and a speed of at
//! most 1.3 times the desired one. A pedestrian cannot accelerate beyond its bound: the
//! sum is clipped to `max_accel` in length.

use crate::na::{Point2, Vector2};

/// The parameters of the social force model, resolved for one pedestrian (see
/// [`crate::scenario::SocialForceFields`] for their defaults).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SocialForceParams {
    /// `τ`: the relaxation time towards the desired velocity (s).
    pub relaxation: f64,
    /// `V0`: the strength of the repulsion between road users (world units² per s²).
    pub strength: f64,
    /// `σ`: its range (world units).
    pub range: f64,
    /// `Δt`: how far ahead the other's step is looked at (s).
    pub step_time: f64,
    /// `U0`: the strength of an obstacle's repulsion (world units² per s²).
    pub obstacle_strength: f64,
    /// `R`: its range (world units).
    pub obstacle_range: f64,
    /// `φ`: the half-angle of the field of view (radians).
    pub view_angle: f64,
    /// `c`: the weight of what lies outside it.
    pub behind_weight: f64,
    /// The fastest it walks, as a multiple of its desired speed.
    pub max_speed_factor: f64,
    /// The most it accelerates, in any direction (world units per s²).
    pub max_accel: f64,
}

/// Another road user as a pedestrian sees it: where it is and how it moves.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Other {
    /// Its position.
    pub position: Point2<f64>,
    /// Its velocity.
    pub velocity: Vector2<f64>,
}

impl SocialForceParams {
    /// The driving term: towards `desired` (the desired velocity) from `velocity`.
    pub fn driving(&self, velocity: Vector2<f64>, desired: Vector2<f64>) -> Vector2<f64> {
        (desired - velocity) / self.relaxation
    }

    /// The semi-minor axis `b` of the repulsive potential between a pedestrian at offset
    /// `r` from the other and the other's velocity.
    fn semi_minor(&self, r: Vector2<f64>, other: Vector2<f64>) -> f64 {
        let step = other * self.step_time;
        let sum = r.norm() + (r - step).norm();
        0.5 * (sum * sum - step.norm_squared()).max(0.0).sqrt()
    }

    /// The repulsion `-∇_r V0 exp(-b(r) / σ)` of the other on a pedestrian at offset `r`
    /// from it: the gradient by central differences (b's own gradient has a closed form,
    /// but the differences keep the formula and the code one).
    pub fn repulsion(&self, r: Vector2<f64>, other: Vector2<f64>) -> Vector2<f64> {
        let potential =
            |r: Vector2<f64>| self.strength * (-self.semi_minor(r, other) / self.range).exp();
        let h = 1e-6 * self.range;
        let dx = Vector2::new(h, 0.0);
        let dy = Vector2::new(0.0, h);
        -Vector2::new(
            (potential(r + dx) - potential(r - dx)) / (2.0 * h),
            (potential(r + dy) - potential(r - dy)) / (2.0 * h),
        )
    }

    /// An obstacle's push on a pedestrian at `r` from its nearest point:
    /// `U0 / R exp(-|r| / R)` along `r`.
    pub fn obstacle_push(&self, r: Vector2<f64>) -> Vector2<f64> {
        let d = r.norm();
        if d <= 0.0 {
            return Vector2::zeros();
        }
        r / d * (self.obstacle_strength / self.obstacle_range * (-d / self.obstacle_range).exp())
    }

    /// The weight of an influence from `towards` (the direction from the pedestrian to its
    /// source) for a pedestrian that wants to go along `wanted`.
    pub fn weight(&self, wanted: Vector2<f64>, towards: Vector2<f64>) -> f64 {
        let (w, t) = (wanted.norm(), towards.norm());
        if w == 0.0 || t == 0.0 || wanted.dot(&towards) >= w * t * self.view_angle.cos() {
            1.0
        } else {
            self.behind_weight
        }
    }

    /// The acceleration of a pedestrian at `position` moving at `velocity`, wanting
    /// `desired`, among `others`, with `obstacles` given by their nearest points to it:
    /// the sum of the terms, clipped to `max_accel` in length.
    pub fn acceleration(
        &self,
        (position, velocity): (Point2<f64>, Vector2<f64>),
        desired: Vector2<f64>,
        others: &[Other],
        obstacles: &[Point2<f64>],
    ) -> Vector2<f64> {
        let mut a = self.driving(velocity, desired);
        for o in others {
            let r = position - o.position;
            a += self.weight(desired, -r) * self.repulsion(r, o.velocity);
        }
        for &nearest in obstacles {
            let r = position - nearest;
            a += self.weight(desired, -r) * self.obstacle_push(r);
        }
        let n = a.norm();
        if n > self.max_accel {
            a *= self.max_accel / n;
        }
        a
    }

    /// `velocity` after `dt` at acceleration `a`, its speed capped at
    /// `max_speed_factor` times `desired_speed`.
    pub fn next_velocity(
        &self,
        velocity: Vector2<f64>,
        a: Vector2<f64>,
        dt: f64,
        desired_speed: f64,
    ) -> Vector2<f64> {
        let v = velocity + a * dt;
        let cap = self.max_speed_factor * desired_speed;
        let n = v.norm();
        if n > cap && n > 0.0 {
            v * (cap / n)
        } else {
            v
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Helbing and Molnár's values, the acceleration bound far off.
    const PAPER: SocialForceParams = SocialForceParams {
        relaxation: 0.5,
        strength: 2.1,
        range: 0.3,
        step_time: 2.0,
        obstacle_strength: 10.0,
        obstacle_range: 0.2,
        view_angle: 100.0 * std::f64::consts::PI / 180.0,
        behind_weight: 0.5,
        max_speed_factor: 1.3,
        max_accel: 100.0,
    };

    #[test]
    fn a_pedestrian_relaxes_towards_its_desired_velocity() {
        // (v0 e - v) / τ: at rest wanting 1.3 along x, 2.6 along x
        let a = PAPER.driving(Vector2::zeros(), Vector2::new(1.3, 0.0));
        assert!((a - Vector2::new(2.6, 0.0)).norm() < 1e-12);
    }

    #[test]
    fn a_standing_other_pushes_by_the_hand_computed_exponential() {
        // a standing other: b = |r|, so the push is V0 / σ exp(-|r| / σ) along r;
        // at 0.6 ahead of it along y: 7 e^-2 = 0.947346..
        let push = PAPER.repulsion(Vector2::new(0.0, 0.6), Vector2::zeros());
        let by_hand = 2.1 / 0.3 * (-2.0_f64).exp();
        assert!(push.x.abs() < 1e-6, "{push:?}");
        assert!((push.y - by_hand).abs() < 1e-6, "{} vs {by_hand}", push.y);
    }

    #[test]
    fn the_ellipse_reaches_further_along_the_others_way() {
        // the other walks at 1 along +x: its step is 2 ahead. In front of it the
        // semi-minor axis is smaller than behind it at the same distance, so the push is
        // stronger: 2b = √((1 + 1)² - 4) = 0 at r = (1, 0); √((1 + 3)² - 4) at r = (-1, 0)
        let walking = Vector2::new(1.0, 0.0);
        assert!(PAPER.semi_minor(Vector2::new(1.0, 0.0), walking).abs() < 1e-12);
        let behind = PAPER.semi_minor(Vector2::new(-1.0, 0.0), walking);
        assert!((behind - 0.5 * 12.0_f64.sqrt()).abs() < 1e-12);
        let ahead = PAPER.repulsion(Vector2::new(1.0, 0.3), walking).norm();
        let back = PAPER.repulsion(Vector2::new(-1.0, 0.3), walking).norm();
        assert!(ahead > back, "{ahead} vs {back}");
    }

    #[test]
    fn an_obstacle_pushes_by_the_hand_computed_exponential() {
        let push = PAPER.obstacle_push(Vector2::new(0.4, 0.0));
        let by_hand = 10.0 / 0.2 * (-2.0_f64).exp();
        assert!((push.x - by_hand).abs() < 1e-12 && push.y == 0.0);
    }

    #[test]
    fn what_lies_behind_weighs_half_and_the_sum_is_clipped() {
        let wanted = Vector2::new(1.0, 0.0);
        assert_eq!(PAPER.weight(wanted, Vector2::new(1.0, 0.5)), 1.0);
        assert_eq!(PAPER.weight(wanted, Vector2::new(-1.0, 0.0)), 0.5);
        // a pedestrian wanting +x, a standing other 0.6 behind it: the push (half
        // weighted) and the driving term add along +x
        let me = (Point2::new(0.0, 0.0), Vector2::zeros());
        let behind = Other {
            position: Point2::new(-0.6, 0.0),
            velocity: Vector2::zeros(),
        };
        let a = PAPER.acceleration(me, Vector2::new(1.3, 0.0), &[behind], &[]);
        let by_hand = 2.6 + 0.5 * 2.1 / 0.3 * (-2.0_f64).exp();
        assert!((a.x - by_hand).abs() < 1e-6 && a.y.abs() < 1e-9, "{a:?}");
        let bounded = SocialForceParams {
            max_accel: 1.5,
            ..PAPER
        };
        let a = bounded.acceleration(me, Vector2::new(1.3, 0.0), &[behind], &[]);
        assert!((a.norm() - 1.5).abs() < 1e-12);
        // and the speed stops at 1.3 times the desired one
        let v = PAPER.next_velocity(Vector2::new(1.6, 0.0), Vector2::new(2.0, 0.0), 0.1, 1.3);
        assert!((v.norm() - 1.69).abs() < 1e-12);
    }
}
