//! The Intelligent Driver Model (M. Treiber, A. Hennecke and D. Helbing, "Congested
//! traffic states in empirical observations and microscopic simulations", *Physical
//! Review E* 62 (2000), doi:10.1103/PhysRevE.62.1805): a driver's acceleration from its
//! speed, its desired speed, and the gap to the road user ahead and how fast it closes.
//!
//! ```text
//! a_IDM = a [1 - (v / v0)^δ - (s*(v, Δv) / s)²],   s*(v, Δv) = s0 + max(0, v T + v Δv / (2 √(a b)))
//! ```
//! with `v` the speed, `v0` the desired speed, `s` the gap (front bumper to the rear of the
//! one ahead), `Δv` the approach rate (own speed minus the leader's), `a` the maximum
//! acceleration, `b` the comfortable deceleration, `T` the time headway, `s0` the gap at
//! a standstill and `δ` the acceleration exponent. The model itself may ask for any
//! deceleration in an emergency; a vehicle cannot brake harder than its `max_decel`,
//! where the result is clipped.

/// The parameters of the Intelligent Driver Model, resolved for one mover (see
/// [`crate::scenario::IdmFields`] for their defaults).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IdmParams {
    /// `a`: the most it accelerates (world units per second²).
    pub max_accel: f64,
    /// `b`: the deceleration it is comfortable with (world units per second²).
    pub comfortable_decel: f64,
    /// The hardest it can brake (world units per second²): where the model asks for
    /// more, this is what it gets.
    pub max_decel: f64,
    /// `T`: the time headway it keeps to the one ahead (s).
    pub time_headway: f64,
    /// `s0`: the gap it keeps at a standstill (world units).
    pub min_gap: f64,
    /// `δ`: how the acceleration falls off towards the desired speed.
    pub exponent: f64,
}

/// What is ahead of an IDM driver in its lane: the gap to it and the approach rate.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Leader {
    /// Front bumper to the leader's nearest point along the lane (world units).
    pub gap: f64,
    /// The driver's speed minus the leader's along the lane (positive: closing).
    pub approach: f64,
}

impl IdmParams {
    /// The desired gap `s*` at speed `v` approaching at `approach`.
    pub fn desired_gap(&self, v: f64, approach: f64) -> f64 {
        let dynamic = v * self.time_headway
            + v * approach / (2.0 * (self.max_accel * self.comfortable_decel).sqrt());
        self.min_gap + dynamic.max(0.0)
    }

    /// The free-road term: the acceleration with nothing ahead, at speed `v` towards
    /// `desired` (a desired speed of 0 asks to stand: full braking term).
    pub fn free_road(&self, v: f64, desired: f64) -> f64 {
        let ratio = if desired > 0.0 {
            (v / desired).powf(self.exponent)
        } else if v > 0.0 {
            f64::INFINITY
        } else {
            1.0
        };
        self.max_accel * (1.0 - ratio)
    }

    /// The model's acceleration at speed `v` towards `desired`, with `leader` ahead if
    /// any, clipped to `[-max_decel, max_accel]`. A gap at or below zero asks for the
    /// hardest braking.
    pub fn acceleration(&self, v: f64, desired: f64, leader: Option<Leader>) -> f64 {
        let mut a = self.free_road(v, desired);
        if let Some(l) = leader {
            if l.gap <= 0.0 {
                return -self.max_decel;
            }
            let ratio = self.desired_gap(v, l.approach) / l.gap;
            a -= self.max_accel * ratio * ratio;
        }
        a.clamp(-self.max_decel, self.max_accel)
    }

    /// The gap at which a driver at speed `v` behind a leader at the same speed keeps
    /// that speed (the model's steady state): `s*(v, 0) / √(1 - (v / v0)^δ)`; `None` at
    /// or above the desired speed, where no gap is close enough to hold it back.
    pub fn equilibrium_gap(&self, v: f64, desired: f64) -> Option<f64> {
        let free = 1.0 - (v / desired).powf(self.exponent);
        (free > 0.0).then(|| self.desired_gap(v, 0.0) / free.sqrt())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Treiber and Kesting's city parameters (Traffic Flow Dynamics, 2013, Table 11.2).
    const CITY: IdmParams = IdmParams {
        max_accel: 1.0,
        comfortable_decel: 1.5,
        max_decel: 9.0,
        time_headway: 1.0,
        min_gap: 2.0,
        exponent: 4.0,
    };

    #[test]
    fn on_a_free_road_it_accelerates_by_the_closed_form() {
        // a (1 - (v/v0)^4): at rest the full a, at half the desired speed 15/16 of it
        assert_eq!(CITY.acceleration(0.0, 15.0, None), 1.0);
        assert!((CITY.acceleration(7.5, 15.0, None) - 15.0 / 16.0).abs() < 1e-15);
        assert_eq!(CITY.acceleration(15.0, 15.0, None), 0.0);
        // above the desired speed it slows down
        assert!(CITY.acceleration(20.0, 15.0, None) < 0.0);
    }

    #[test]
    fn at_the_equilibrium_gap_it_keeps_its_speed() {
        // s_e(v) = (s0 + v T) / sqrt(1 - (v/v0)^4), by hand at v = 10, v0 = 15
        let v = 10.0;
        let by_hand = (2.0 + 10.0) / (1.0_f64 - (10.0_f64 / 15.0).powi(4)).sqrt();
        let gap = CITY.equilibrium_gap(v, 15.0).unwrap();
        assert!((gap - by_hand).abs() < 1e-12, "{gap} vs {by_hand}");
        let leader = Leader { gap, approach: 0.0 };
        assert!(CITY.acceleration(v, 15.0, Some(leader)).abs() < 1e-12);
        // closer it brakes, further off it accelerates
        let closer = Leader {
            gap: 0.9 * gap,
            ..leader
        };
        let further = Leader {
            gap: 1.1 * gap,
            ..leader
        };
        assert!(CITY.acceleration(v, 15.0, Some(closer)) < 0.0);
        assert!(CITY.acceleration(v, 15.0, Some(further)) > 0.0);
        assert_eq!(CITY.equilibrium_gap(15.0, 15.0), None);
    }

    #[test]
    fn closing_on_a_standing_leader_it_brakes_within_its_limit() {
        // 10 m/s, 20 m behind a car at rest: s* = 2 + 10 + 10·10/(2√1.5) = 52.82..
        let leader = Leader {
            gap: 20.0,
            approach: 10.0,
        };
        let s_star = 2.0 + 10.0 + 100.0 / (2.0 * 1.5_f64.sqrt());
        assert!((CITY.desired_gap(10.0, 10.0) - s_star).abs() < 1e-12);
        let by_hand = 1.0 * (1.0 - (10.0_f64 / 15.0).powi(4) - (s_star / 20.0).powi(2));
        assert!((CITY.acceleration(10.0, 15.0, Some(leader)) - by_hand).abs() < 1e-12);
        // much closer the model asks for more than the car can give: clipped
        let near = Leader {
            gap: 3.0,
            approach: 10.0,
        };
        assert_eq!(CITY.acceleration(10.0, 15.0, Some(near)), -9.0);
        assert_eq!(
            CITY.acceleration(
                10.0,
                15.0,
                Some(Leader {
                    gap: 0.0,
                    approach: 0.0
                })
            ),
            -9.0
        );
    }

    #[test]
    fn a_desired_speed_of_zero_means_standing() {
        assert_eq!(CITY.acceleration(0.0, 0.0, None), 0.0);
        assert_eq!(CITY.acceleration(1.0, 0.0, None), -9.0);
    }
}
