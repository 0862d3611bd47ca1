//! How the movers move: a constant-velocity mover from `t0` on (the paper's Assumption
//! 5), or a recorded trajectory replayed (docs/method.md §4.5). The truth the contact
//! checks read; the robot senses it through [`super::sensing`].

use crate::geometry::Pose2;
use crate::scenario::{MovingObstacle, TrajectoryPoint};

/// The obstacle's pose at time `t`, `None` before it appears (and, for a recorded one,
/// after its last point).
pub fn mover_pose(m: &MovingObstacle, t: f64) -> Option<Pose2> {
    if let Some(points) = &m.trajectory {
        return trajectory_pose(points, t);
    }
    (t >= m.t0).then(|| {
        let d = m.speed * (t - m.t0);
        Pose2::new(m.x + d * m.theta.cos(), m.y + d * m.theta.sin(), m.theta)
    })
}

/// A recorded trajectory's pose at `t`: linear in position between its points, the
/// heading along the shorter arc; `None` outside its first and last times.
fn trajectory_pose(points: &[TrajectoryPoint], t: f64) -> Option<Pose2> {
    let (first, last) = (points.first()?, points.last()?);
    if !(t >= first.t && t <= last.t) {
        return None;
    }
    // the last point with p.t <= t
    let i = points.partition_point(|p| p.t <= t).saturating_sub(1);
    let a = &points[i];
    let Some(b) = points.get(i + 1) else {
        return Some(Pose2::new(a.x, a.y, a.theta));
    };
    let f = (t - a.t) / (b.t - a.t);
    let turn = (b.theta - a.theta + std::f64::consts::PI).rem_euclid(std::f64::consts::TAU)
        - std::f64::consts::PI;
    Some(Pose2::new(
        a.x + f * (b.x - a.x),
        a.y + f * (b.y - a.y),
        a.theta + f * turn,
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_recorded_mover_is_interpolated_and_absent_outside_its_times() {
        let point = |t: f64, x: f64, theta: f64| TrajectoryPoint {
            t,
            x,
            y: 0.0,
            theta,
            speed: None,
        };
        // the heading crosses ±π: the shorter way round, not through 0
        let m = MovingObstacle::recorded(
            vec![point(1.0, 0.0, 3.0), point(3.0, 4.0, -3.0)],
            (None, None, None),
        );
        assert_eq!(m.speed, 2.0);
        assert!(mover_pose(&m, 0.99).is_none() && mover_pose(&m, 3.01).is_none());
        let mid = mover_pose(&m, 2.0).unwrap();
        assert!((mid.x - 2.0).abs() < 1e-12);
        let turned = mid.theta.rem_euclid(std::f64::consts::TAU);
        assert!(
            (turned - std::f64::consts::PI).abs() < 1e-12,
            "{}",
            mid.theta
        );
        assert_eq!(mover_pose(&m, 3.0).unwrap().x, 4.0);
    }
}
