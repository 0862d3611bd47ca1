//! The simple motions the robot may escape by (docs/method.md §4.4): its route, or a
//! copy of it shifted sideways and back, driven at a speed policy (go on at a speed, stop
//! and go again later, pull over and stand).

use parry2d_f64::na::{Point2, Vector2};

use super::safety::SpeedProfile;
use crate::local::SpeedLimits;
use crate::path::Route;

/// How much longer than the least a shift's transitions are: the least is for a straight
/// route, and the route's own curvature adds to the shift's.
const TRANSITION_SLACK: f64 = 1.3;

/// A sideways shift of the route: out to `offset` (left positive) over `transition`,
/// held for `hold`, back over `transition`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Shift {
    /// Signed lateral offset (world units, left of the heading positive).
    pub offset: f64,
    /// Arc length of each of the two transitions.
    pub transition: f64,
    /// Arc length held at the full offset.
    pub hold: f64,
}

impl Shift {
    /// A shift by `offset` held for `hold`, with transitions just long enough for the
    /// curvature bound: the cosine ramp `o(u) = d (1 - cos(π u / T)) / 2` bends by at
    /// most `|d| π² / (2 T²)`, so `T = π √(|d| / (2 κ_max))`, with some slack.
    pub fn new(offset: f64, hold: f64, max_curvature: f64) -> Self {
        let least = std::f64::consts::PI * (offset.abs() / (2.0 * max_curvature)).sqrt();
        Shift {
            offset,
            transition: TRANSITION_SLACK * least,
            hold,
        }
    }

    /// The shift's whole arc length.
    pub fn length(&self) -> f64 {
        2.0 * self.transition + self.hold
    }

    /// The lateral offset `u` along the shift.
    fn offset_at(&self, u: f64) -> f64 {
        let ramp = |x: f64| 0.5 * (1.0 - (std::f64::consts::PI * x.clamp(0.0, 1.0)).cos());
        let (t, h) = (self.transition, self.hold);
        if u < t {
            self.offset * ramp(u / t)
        } else if u < t + h {
            self.offset
        } else {
            self.offset * ramp(1.0 - (u - t - h) / t)
        }
    }
}

/// `route` with the stretch from arc `s0` shifted by `shift` and back: the new route and
/// the arc at which it is back on `route`. `None` when the shift would not be back before
/// the route's end (the goal), or when it bends more than `max_curvature`.
pub fn shifted(
    route: &Route,
    s0: f64,
    shift: &Shift,
    spacing: f64,
    max_curvature: f64,
) -> Option<(Route, f64)> {
    let back = s0 + shift.length();
    if back >= route.length() - spacing {
        return None;
    }
    let n = (shift.length() / spacing).ceil().max(2.0) as usize;
    let points: Vec<Point2<f64>> = (0..=n)
        .map(|k| {
            let u = shift.length() * k as f64 / n as f64;
            let pose = route.pose_at(s0 + u);
            let h = pose.heading();
            pose.position() + Vector2::new(-h.y, h.x) * shift.offset_at(u)
        })
        .collect();
    let segment = Route::from_points(&points)?;
    if segment.max_curvature() > max_curvature {
        return None;
    }
    Some((
        route.spliced(s0, &segment, route, back),
        s0 + segment.length(),
    ))
}

/// What the robot does with its speed along an escape.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Policy {
    /// Reach `speed` and keep it.
    Go {
        /// The speed kept.
        speed: f64,
    },
    /// Brake to rest, stand until the time `resume_at`, then reach `speed`.
    StopThenGo {
        /// When the robot drives on (s, simulation time; infinite: it stands).
        resume_at: f64,
        /// The speed it drives on at.
        speed: f64,
    },
    /// Drive at `speed` and come to rest at arc `stop_at` (beside the lane, on a shift).
    PullOver {
        /// Where the robot stands (arc along the escape's route).
        stop_at: f64,
        /// The speed on the way.
        speed: f64,
    },
}

impl Policy {
    /// The policy's speed profile from arc `s` at speed `v` at time `t`.
    pub fn plan(&self, s: f64, v: f64, t: f64, limits: &SpeedLimits) -> SpeedPlan {
        let mut plan = SpeedPlan::new(s, v, limits.max_speed);
        match *self {
            Policy::Go { speed } => plan.reach(speed, limits),
            Policy::StopThenGo { resume_at, speed } => {
                plan.reach(0.0, limits);
                if resume_at.is_finite() {
                    plan.keep((resume_at - t - plan.duration()).max(0.0));
                    plan.reach(speed, limits);
                }
            }
            Policy::PullOver { stop_at, speed } => {
                let room = stop_at - s;
                let d = limits.max_decel;
                let accel = if speed >= v { limits.max_accel } else { d };
                let run_up = (speed * speed - v * v).abs() / (2.0 * accel);
                let braking = speed * speed / (2.0 * d);
                if room > run_up + braking {
                    plan.reach(speed, limits);
                    plan.keep((room - run_up - braking) / speed.max(1e-9));
                    plan.reach(0.0, limits);
                } else {
                    // no room to get to speed: brake now to stop at `stop_at` (or short)
                    let needed = if room > 0.0 {
                        (v * v / (2.0 * room)).min(d)
                    } else {
                        d
                    };
                    plan.phase(if needed > 0.0 { v / needed } else { 0.0 }, -needed);
                }
            }
        }
        plan
    }
}

/// A piecewise constant-acceleration speed profile along a route, the speed kept within
/// `0..=max_speed`; after its last phase the speed stays as it is.
#[derive(Debug, Clone, PartialEq)]
pub struct SpeedPlan {
    s0: f64,
    v0: f64,
    max_speed: f64,
    /// (duration, acceleration) of each phase.
    phases: Vec<(f64, f64)>,
}

impl SpeedPlan {
    /// A plan from arc `s0` at speed `v0`, no phase yet (it keeps `v0`).
    pub fn new(s0: f64, v0: f64, max_speed: f64) -> Self {
        SpeedPlan {
            s0,
            v0,
            max_speed,
            phases: Vec::new(),
        }
    }

    /// Adds a phase of `duration` at acceleration `a`.
    pub fn phase(&mut self, duration: f64, a: f64) {
        if duration > 0.0 {
            self.phases.push((duration, a));
        }
    }

    /// Adds the phase that reaches `speed` at the limits' acceleration or deceleration.
    pub fn reach(&mut self, speed: f64, limits: &SpeedLimits) {
        let v = self.final_state().1;
        let speed = speed.clamp(0.0, self.max_speed);
        if speed > v {
            self.phase((speed - v) / limits.max_accel, limits.max_accel);
        } else if speed < v {
            self.phase((v - speed) / limits.max_decel, -limits.max_decel);
        }
    }

    /// Adds `duration` at the present speed (standing when it is 0).
    pub fn keep(&mut self, duration: f64) {
        self.phase(duration, 0.0);
    }

    /// The plan's phases' total duration.
    pub fn duration(&self) -> f64 {
        self.phases.iter().map(|(d, _)| d).sum()
    }

    fn final_state(&self) -> (f64, f64) {
        self.at(self.duration())
    }

    /// The mean acceleration over the first `dt`: what one control step applies.
    pub fn first_step(&self, dt: f64) -> f64 {
        (self.at(dt).1 - self.v0) / dt
    }
}

/// Arc and speed after `tau` at acceleration `a` from `(s, v)`, the speed stopping at 0
/// and at `max_speed`.
fn advance(s: f64, v: f64, a: f64, tau: f64, max_speed: f64) -> (f64, f64) {
    let v1 = (v + a * tau).clamp(0.0, max_speed.max(v));
    let t_bound = if a.abs() > 0.0 {
        ((v1 - v) / a).clamp(0.0, tau)
    } else {
        tau
    };
    (s + 0.5 * (v + v1) * t_bound + v1 * (tau - t_bound), v1)
}

impl SpeedProfile for SpeedPlan {
    fn at(&self, tau: f64) -> (f64, f64) {
        let (mut s, mut v, mut left) = (self.s0, self.v0, tau.max(0.0));
        for &(d, a) in &self.phases {
            let span = d.min(left);
            (s, v) = advance(s, v, a, span, self.max_speed);
            left -= span;
            if left <= 0.0 {
                return (s, v);
            }
        }
        (s + v * left, v)
    }

    fn top_speed(&self) -> f64 {
        let (mut top, mut v) = (self.v0, self.v0);
        for &(d, a) in &self.phases {
            v = advance(0.0, v, a, d, self.max_speed).1;
            top = top.max(v);
        }
        top
    }

    fn rest_from(&self) -> Option<f64> {
        let (_, v) = self.final_state();
        (v <= 0.0).then(|| {
            // the last moment it moves: the end of the last phase that ends in motion
            let (mut t, mut end, mut speed) = (0.0, 0.0, self.v0);
            for &(d, a) in &self.phases {
                let v1 = advance(0.0, speed, a, d, self.max_speed).1;
                if speed > 0.0 || v1 > 0.0 {
                    // it comes to rest within this phase at `speed / |a|`
                    end = if v1 <= 0.0 && a < 0.0 {
                        t + speed / -a
                    } else {
                        t + d
                    };
                }
                speed = v1;
                t += d;
            }
            end
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const LIMITS: SpeedLimits = SpeedLimits {
        cruise: 1.0,
        max_speed: 2.0,
        max_accel: 1.0,
        max_decel: 2.0,
    };

    fn straight(length: f64) -> Route {
        let points: Vec<Point2<f64>> = (0..=8)
            .map(|k| Point2::new(k as f64 * length / 8.0, 0.0))
            .collect();
        Route::from_control_points(&points, 0.02).unwrap()
    }

    #[test]
    fn a_shift_goes_out_holds_and_comes_back_within_the_curvature_bound() {
        let route = straight(20.0);
        let shift = Shift::new(1.0, 2.0, 2.0);
        let (r, back) = shifted(&route, 3.0, &shift, 0.02, 2.0).unwrap();
        assert!(r.max_curvature() <= 2.0, "{}", r.max_curvature());
        // held at the full offset in the middle, on the route again after it
        let mid = r.pose_at(3.0 + shift.transition + 1.0);
        assert!((mid.y - 1.0).abs() < 1e-3, "{mid:?}");
        let after = r.pose_at(back + 1.0);
        assert!(after.y.abs() < 1e-9 && (after.x - (3.0 + shift.length() + 1.0)).abs() < 0.05);
        // a shift that would not be back before the end is refused
        assert!(shifted(&route, 15.0, &Shift::new(1.0, 4.0, 2.0), 0.02, 2.0).is_none());
    }

    #[test]
    fn policies_reach_their_speeds_and_stand_where_they_say() {
        let go = Policy::Go { speed: 2.0 }.plan(0.0, 1.0, 0.0, &LIMITS);
        assert!((go.at(1.0).1 - 2.0).abs() < 1e-12 && go.rest_from().is_none());
        assert!((go.first_step(0.1) - 1.0).abs() < 1e-12);
        let wait = Policy::StopThenGo {
            resume_at: 3.0,
            speed: 1.0,
        }
        .plan(0.0, 1.0, 0.0, &LIMITS);
        // brakes for 0.5 s (0.25 travelled), stands until t = 3, then accelerates
        assert!((wait.at(2.0).0 - 0.25).abs() < 1e-12 && wait.at(2.0).1 == 0.0);
        assert!((wait.at(3.5).1 - 0.5).abs() < 1e-12);
        let stop = Policy::StopThenGo {
            resume_at: f64::INFINITY,
            speed: 1.0,
        }
        .plan(0.0, 1.0, 0.0, &LIMITS);
        assert!((stop.rest_from().unwrap() - 0.5).abs() < 1e-12);
        let pull = Policy::PullOver {
            stop_at: 5.0,
            speed: 1.0,
        }
        .plan(0.0, 1.0, 0.0, &LIMITS);
        let rest = pull.rest_from().unwrap();
        assert!((pull.at(rest).0 - 5.0).abs() < 1e-9, "{:?}", pull.at(rest));
        assert!((pull.at(rest + 10.0).0 - 5.0).abs() < 1e-9);
    }
}
