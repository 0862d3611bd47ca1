//! A pedestrian's stop check (docs/method.md §4.6): whether, after a step, braking at its
//! bound stops it before it touches another road user, its body turning as it will. The
//! social force's accelerations are clipped to that bound; this is the passive-safety
//! rule of the robot (§4.3) for walkers.

use super::RoadUser;
use crate::geometry::{rect_distance, Footprint, Pose2};
use crate::na::{Point2, Vector2};

/// A gap between a pedestrian and another road user down to this fraction of its size
/// counts as touching in its stop check (what the search's last advance may skip).
pub const TOUCH: f64 = 1e-3;

/// How fast a pedestrian's body turns towards where it walks (rad/s): about round in a
/// second, so that its heading, like its position, never jumps.
pub const TURN_RATE: f64 = std::f64::consts::PI;

/// `from` turned towards `to` by at most `turn` (radians), the shorter way round.
pub fn turned(from: f64, to: f64, turn: f64) -> f64 {
    let d =
        (to - from + std::f64::consts::PI).rem_euclid(std::f64::consts::TAU) - std::f64::consts::PI;
    let turn = turn.max(0.0);
    from + d.clamp(-turn, turn)
}

/// Whether a pedestrian (`footprint`) at `p` moving at `vel`, after a step of `dt` at
/// `a` and then braking at `max_accel` to rest, touches none of `others`, each going on at
/// its velocity or standing where it is. Its body turns as it will: over the step from
/// `heading` towards `facing`, then towards the way it brakes while faster than
/// `turns_above`, at [`TURN_RATE`]. Searched by conservative advancement: a gap `d`
/// cannot close faster than the pedestrian's points move (its speed and the turn at its
/// corners) and the other's speed, so the next `d / rate` seconds are free of contact; a
/// gap down to [`TOUCH`] of its size counts as touching.
pub fn stops_clear(
    (p, vel, a): (Point2<f64>, Vector2<f64>, Vector2<f64>),
    (heading, facing): (f64, f64),
    dt: f64,
    (max_accel, turns_above): (f64, f64),
    footprint: &Footprint,
    others: &[RoadUser],
) -> bool {
    let (p1, v1) = (p + vel * dt + a * (0.5 * dt * dt), vel + a * dt);
    let stop = v1.norm() / max_accel.max(f64::MIN_POSITIVE);
    let reach =
        vel.norm().max(v1.norm()) * (dt + stop) + 2.0 * (footprint.length + footprint.width);
    let near: Vec<&RoadUser> = others
        .iter()
        .filter(|o| {
            let travel = o.velocity.norm() * (dt + stop);
            (o.pose.position() - p).norm()
                <= reach + travel + o.footprint.length + o.footprint.width
        })
        .collect();
    if near.is_empty() {
        return true;
    }
    let braking = if v1.norm() > 0.0 {
        -v1 / v1.norm() * max_accel
    } else {
        Vector2::zeros()
    };
    let heading1 = turned(heading, facing, TURN_RATE * dt);
    // the pedestrian's pose and speed `tau` seconds on
    let at = |tau: f64| {
        if tau <= dt {
            let q = p + vel * tau + a * (0.5 * tau * tau);
            (q, turned(heading, facing, TURN_RATE * tau))
        } else {
            let u = (tau - dt).min(stop);
            let q = p1 + v1 * u + braking * (0.5 * u * u);
            // it turns towards the way it brakes while faster than `turns_above`
            let turning = (v1.norm() - turns_above).max(0.0) / max_accel.max(f64::MIN_POSITIVE);
            (
                q,
                turned(heading1, v1.y.atan2(v1.x), TURN_RATE * u.min(turning)),
            )
        }
    };
    // the farthest its points lie from the pose it turns about
    let corner = (footprint.length - footprint.rear_overhang)
        .max(footprint.rear_overhang)
        .hypot(footprint.width / 2.0);
    let fastest = near.iter().map(|o| o.velocity.norm()).fold(0.0, f64::max);
    let rate = vel.norm().max(v1.norm()) + TURN_RATE * corner + fastest;
    let touch = TOUCH * footprint.length.min(footprint.width);
    let mut tau = 0.0;
    loop {
        let (q, facing) = at(tau);
        let me = Pose2::new(q.x, q.y, facing);
        let (iso, cuboid) = (footprint.isometry(&me), footprint.cuboid());
        // each other going on at its velocity, or standing where it is (it may stop: a
        // robot that brakes in front of the pedestrian does not get out of its way)
        let mut gap = f64::INFINITY;
        for o in &near {
            for moved in [o.velocity * tau, Vector2::zeros()] {
                let at = o.pose.position() + moved;
                let pose = Pose2::new(at.x, at.y, o.pose.theta);
                let other = (o.footprint.isometry(&pose), o.footprint.cuboid());
                let d = rect_distance(&iso, &cuboid, &other.0, &other.1);
                gap = gap.min(d);
            }
        }
        if gap <= touch {
            return false;
        }
        if tau >= dt + stop {
            return true;
        }
        tau = (tau + gap / rate).min(dt + stop);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::traffic::Role;

    #[test]
    fn a_pedestrian_does_not_turn_its_body_into_a_robot_beside_it() {
        // a 0.5 m square walking along a standing robot's side 1 cm off it: turned by
        // 45°, its corners reach 0.10 further out, into the robot; kept square, it passes
        let square = Footprint {
            length: 0.5,
            width: 0.5,
            rear_overhang: 0.25,
        };
        let robot = RoadUser {
            pose: Pose2::new(0.0, 0.0, 0.0),
            footprint: Footprint {
                length: 0.5,
                width: 0.25,
                rear_overhang: 0.075,
            },
            velocity: Vector2::zeros(),
            role: Role::Robot,
        };
        let (p, vel) = (
            Point2::new(-0.2, 0.125 + 0.25 + 0.01),
            Vector2::new(0.3, 0.0),
        );
        let motion = (p, vel, Vector2::zeros());
        let (dt, bounds) = (0.05, (1.5, 0.1));
        let turning = (0.0, -std::f64::consts::FRAC_PI_4);
        assert!(!stops_clear(motion, turning, dt, bounds, &square, &[robot]));
        assert!(stops_clear(
            motion,
            (0.0, 0.0),
            dt,
            bounds,
            &square,
            &[robot]
        ));
        // a turn of 0.02 rad brings its corner 7 mm nearer, and it stays clear
        let slight = (0.0, -0.02);
        assert!(stops_clear(motion, slight, dt, bounds, &square, &[robot]));
    }
}
