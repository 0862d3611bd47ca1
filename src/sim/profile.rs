//! The robot's speed along its route from now (docs/method.md §4.3): one control step
//! then braking to rest ([`BrakingProfile`], the passive-safety check's motion and the
//! step's own kinematics), and what every speed plan tells a contact query
//! ([`SpeedProfile`]).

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
