//! The path a driver keeps (docs/method.md §4.6): its line, from where it appears along
//! its heading, or its recording's path, by arc length. A reactive driver chooses only
//! its speed along it; the recording's timing gives the speed it wants.

use crate::geometry::Pose2;
use crate::scenario::{MovingObstacle, TrajectoryPoint};

/// A mover's path by arc length, and the speed it wants at each moment.
#[derive(Debug, Clone, PartialEq)]
pub enum MoverPath {
    /// From `(x, y)` along `theta`, without end, at the constant `speed` wanted.
    Line {
        /// Where it starts.
        start: Pose2,
        /// The speed it wants.
        speed: f64,
    },
    /// The recording's positions, joined by straight legs.
    Recorded {
        /// The recording's points.
        points: Vec<TrajectoryPoint>,
        /// The arc length at each point.
        arcs: Vec<f64>,
    },
}

impl MoverPath {
    /// The path of `mover`: its line, or its recording's.
    pub fn of(mover: &MovingObstacle) -> Self {
        let Some(recorded) = &mover.trajectory else {
            return MoverPath::Line {
                start: Pose2::new(mover.x, mover.y, mover.theta),
                speed: mover.speed,
            };
        };
        let mut arcs = vec![0.0];
        for leg in recorded.windows(2) {
            let d = (leg[1].x - leg[0].x).hypot(leg[1].y - leg[0].y);
            arcs.push(arcs[arcs.len() - 1] + d);
        }
        MoverPath::Recorded {
            points: recorded.clone(),
            arcs,
        }
    }

    /// Whether it never moves: a line at speed 0, or a recording that stays where it
    /// starts.
    pub fn never_moves(&self) -> bool {
        match self {
            MoverPath::Line { speed, .. } => *speed == 0.0,
            MoverPath::Recorded { .. } => self.length() == 0.0,
        }
    }

    /// Its length (infinite for a line).
    pub fn length(&self) -> f64 {
        match self {
            MoverPath::Line { .. } => f64::INFINITY,
            MoverPath::Recorded { arcs, .. } => arcs.last().copied().unwrap_or(0.0),
        }
    }

    /// The pose at arc `s` (clamped to the path): on a leg, its direction; where the
    /// recording stands still, its recorded heading.
    pub fn pose_at(&self, s: f64) -> Pose2 {
        match self {
            MoverPath::Line { start, .. } => {
                let s = s.max(0.0);
                Pose2::new(
                    start.x + s * start.theta.cos(),
                    start.y + s * start.theta.sin(),
                    start.theta,
                )
            }
            MoverPath::Recorded { points, arcs } => {
                let s = s.clamp(0.0, self.length());
                // the last leg that starts at or before s and has a length
                let i = arcs.partition_point(|&a| a <= s).saturating_sub(1);
                let j = (i + 1..points.len()).find(|&j| arcs[j] > arcs[i]);
                let Some(j) = j else {
                    let p = &points[points.len() - 1];
                    return Pose2::new(p.x, p.y, p.theta);
                };
                let (a, b) = (&points[i], &points[j]);
                let f = (s - arcs[i]) / (arcs[j] - arcs[i]);
                Pose2::new(
                    a.x + f * (b.x - a.x),
                    a.y + f * (b.y - a.y),
                    (b.y - a.y).atan2(b.x - a.x),
                )
            }
        }
    }

    /// The speed it wants at time `t`: its constant speed, or the recording's on the leg
    /// it is on at `t` (its last leg's after the recording ends, none before it starts).
    pub fn desired_speed(&self, t: f64) -> f64 {
        match self {
            MoverPath::Line { speed, .. } => *speed,
            MoverPath::Recorded { points, arcs } => {
                // the points up to t: none before the recording starts
                let i = points.partition_point(|p| p.t <= t);
                if i == 0 {
                    return 0.0;
                }
                let leg = i.min(points.len() - 1);
                (arcs[leg] - arcs[leg - 1]) / (points[leg].t - points[leg - 1].t)
            }
        }
    }

    /// The speed a driver at arc `s` at time `t` wants: the recording's at `t` while the
    /// driver keeps up with it (see [`MoverPath::desired_speed`]); where it lags behind
    /// (it was held up), the speed the recording had where the driver is (on the leg at
    /// `s` that moves, the first after a recorded stop there), so that a recorded stop
    /// or the recording's end does not leave it standing short of where the recording
    /// stood.
    pub fn wanted_speed(&self, s: f64, t: f64, t0: f64) -> f64 {
        let MoverPath::Recorded { points, arcs } = self else {
            return self.desired_speed(t);
        };
        if s >= self.replayed_arc(t, t0) - 1e-9 {
            return self.desired_speed(t);
        }
        // the first leg that moves and ends beyond s
        (1..points.len())
            .find(|&j| arcs[j] > s && arcs[j] > arcs[j - 1])
            .map_or(0.0, |j| {
                (arcs[j] - arcs[j - 1]) / (points[j].t - points[j - 1].t)
            })
    }

    /// The arc the recording is at at time `t` (a line's at its constant speed from its
    /// start time `t0`).
    pub fn replayed_arc(&self, t: f64, t0: f64) -> f64 {
        match self {
            MoverPath::Line { speed, .. } => speed * (t - t0).max(0.0),
            MoverPath::Recorded { points, arcs } => {
                let i = points.partition_point(|p| p.t <= t);
                if i == 0 {
                    return 0.0;
                }
                if i == points.len() {
                    return self.length();
                }
                let (a, b) = (&points[i - 1], &points[i]);
                arcs[i - 1] + (t - a.t) / (b.t - a.t) * (arcs[i] - arcs[i - 1])
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn point(t: f64, x: f64, y: f64) -> TrajectoryPoint {
        TrajectoryPoint {
            t,
            x,
            y,
            theta: 0.5,
            speed: None,
        }
    }

    #[test]
    fn a_recording_is_a_path_by_arc_with_its_legs_speeds() {
        // 3 along x in 1 s, standing 1 s, then 4 along y in 2 s
        let m = MovingObstacle::recorded(
            vec![
                point(0.0, 0.0, 0.0),
                point(1.0, 3.0, 0.0),
                point(2.0, 3.0, 0.0),
                point(4.0, 3.0, 4.0),
            ],
            (None, None, None),
        );
        let path = MoverPath::of(&m);
        assert_eq!(path.length(), 7.0);
        let mid = path.pose_at(1.5);
        assert_eq!((mid.x, mid.y, mid.theta), (1.5, 0.0, 0.0));
        let turned = path.pose_at(5.0);
        assert!((turned.x - 3.0).abs() < 1e-12 && (turned.y - 2.0).abs() < 1e-12);
        assert!((turned.theta - std::f64::consts::FRAC_PI_2).abs() < 1e-12);
        assert_eq!(
            path.pose_at(3.0).theta,
            std::f64::consts::FRAC_PI_2,
            "the next leg's way"
        );
        assert_eq!(path.desired_speed(0.5), 3.0);
        assert_eq!(path.desired_speed(1.5), 0.0);
        assert_eq!(path.desired_speed(3.0), 2.0);
        assert_eq!(path.desired_speed(9.0), 2.0);
        assert_eq!(path.replayed_arc(0.5, 0.0), 1.5);
        assert_eq!(path.replayed_arc(3.0, 0.0), 5.0);
        assert_eq!(path.replayed_arc(9.0, 0.0), 7.0);
        // keeping up, the recording's speed then; held up, the recording's where it is
        assert_eq!(path.wanted_speed(1.5, 0.5, 0.0), 3.0);
        assert_eq!(
            path.wanted_speed(2.0, 1.5, 0.0),
            3.0,
            "lagging: not its stop yet"
        );
        assert_eq!(path.wanted_speed(3.0, 1.5, 0.0), 0.0, "on time at the stop");
        assert_eq!(
            path.wanted_speed(3.0, 2.5, 0.0),
            2.0,
            "where it stopped, on again"
        );
        assert_eq!(
            path.wanted_speed(6.0, 9.0, 0.0),
            2.0,
            "after the end, to its end"
        );
    }

    #[test]
    fn a_line_runs_on_from_its_start() {
        let mut m = MovingObstacle::recorded(
            vec![point(0.0, 0.0, 0.0), point(1.0, 1.0, 0.0)],
            (None, None, None),
        );
        m.trajectory = None;
        m.x = 1.0;
        m.theta = std::f64::consts::FRAC_PI_2;
        m.speed = 2.0;
        let path = MoverPath::of(&m);
        let p = path.pose_at(3.0);
        assert!((p.x - 1.0).abs() < 1e-12 && (p.y - 3.0).abs() < 1e-12);
        assert_eq!(
            (path.desired_speed(7.0), path.replayed_arc(2.0, 0.5)),
            (2.0, 3.0)
        );
    }
}
