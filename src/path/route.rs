//! The path the robot drives, sampled densely by arc length: where the robot is after
//! driving a distance `s`, which way it faces, how it steers.

use parry2d_f64::na::{Point2, Vector2};

use crate::geometry::Pose2;
use crate::spline::BSplineCurve;
use crate::Result;

/// A drivable path: poses at increasing arc length, heading along the tangent.
#[derive(Debug, Clone, PartialEq)]
pub struct Route {
    /// Arc length of each sample, from 0.
    s: Vec<f64>,
    points: Vec<Point2<f64>>,
    headings: Vec<Vector2<f64>>,
    curvature: Vec<f64>,
}

impl Route {
    /// The quadratic B-spline of a control polygon, sampled every `spacing` (at most).
    pub fn from_control_points(control_points: &[Point2<f64>], spacing: f64) -> Result<Self> {
        let curve = BSplineCurve::new(control_points.to_vec(), 2)?;
        let n = ((curve.length() / spacing).ceil() as usize + 1).max(2);
        let resampled = curve.resample(n);
        let mut s = Vec::with_capacity(n);
        let mut arc = 0.0;
        for (i, p) in resampled.points.iter().enumerate() {
            if i > 0 {
                arc += (p - resampled.points[i - 1]).norm();
            }
            s.push(arc);
        }
        let headings = resampled
            .tangents
            .iter()
            .map(|t| {
                if t.norm() > 0.0 {
                    t / t.norm()
                } else {
                    Vector2::x()
                }
            })
            .collect();
        let curvature = resampled
            .params
            .iter()
            .map(|&u| curve.signed_curvature(u))
            .collect();
        Ok(Route {
            s,
            points: resampled.points.clone(),
            headings,
            curvature,
        })
    }

    /// The arc of a circle (a straight at 0) driven forward from `start` at signed
    /// `curvature` for `length`, sampled every `spacing` at most: exact points, headings
    /// and curvature at every sample (a manoeuvre's move).
    pub fn arc(start: &Pose2, curvature: f64, length: f64, spacing: f64) -> Self {
        let n = ((length / spacing).ceil() as usize).max(1);
        let s: Vec<f64> = (0..=n).map(|k| length * k as f64 / n as f64).collect();
        let poses: Vec<Pose2> = s.iter().map(|&d| start.driven(curvature, d)).collect();
        Route {
            points: poses.iter().map(Pose2::position).collect(),
            headings: poses.iter().map(Pose2::heading).collect(),
            curvature: vec![curvature; s.len()],
            s,
        }
    }

    /// A route through dense `poses` in order whose headings need not lie along it (the
    /// forward drive that sweeps a backing robot's rectangles, `sim/legs.rs`): arc
    /// lengths from the chords, the headings as given, the curvature as the turn of the
    /// heading per unit of arc (what bounds how fast the rectangle's points move).
    /// `None` with fewer than two distinct points.
    pub fn from_poses(poses: &[Pose2]) -> Option<Self> {
        let kept = distinct(poses, Pose2::position);
        let n = kept.len();
        if n < 2 {
            return None;
        }
        let s = chord_lengths(kept.iter().map(Pose2::position));
        // the turn over each chord, per unit of it; each sample the larger of its two
        let turn: Vec<f64> = (kept.windows(2).zip(s.windows(2)))
            .map(|(p, d)| p[0].turn_to(&p[1]) / (d[1] - d[0]))
            .collect();
        let curvature = (0..n)
            .map(|i| {
                let (a, b) = (turn[i.saturating_sub(1)], turn[i.min(n - 2)]);
                if a.abs() >= b.abs() {
                    a
                } else {
                    b
                }
            })
            .collect();
        Some(Route {
            s,
            points: kept.iter().map(Pose2::position).collect(),
            headings: kept.iter().map(Pose2::heading).collect(),
            curvature,
        })
    }

    /// A route through dense `points` in order (a manoeuvre built point by point):
    /// arc lengths from the chords, headings from central differences, the signed
    /// curvature from the turn between neighbouring chords over their mean length.
    /// `None` with fewer than two distinct points.
    pub fn from_points(points: &[Point2<f64>]) -> Option<Self> {
        let kept = distinct(points, |p| *p);
        let n = kept.len();
        if n < 2 {
            return None;
        }
        let s = chord_lengths(kept.iter().copied());
        let unit = |v: Vector2<f64>| v / v.norm();
        let headings: Vec<Vector2<f64>> = (0..n)
            .map(|i| unit(kept[(i + 1).min(n - 1)] - kept[i.saturating_sub(1)]))
            .collect();
        let curvature = (0..n)
            .map(|i| {
                if i == 0 || i == n - 1 {
                    return 0.0;
                }
                let (a, b) = (kept[i] - kept[i - 1], kept[i + 1] - kept[i]);
                let turn = a.perp(&b).atan2(a.dot(&b));
                turn / (0.5 * (a.norm() + b.norm()))
            })
            .collect::<Vec<f64>>();
        // the ends take their neighbours' curvature
        let mut curvature = curvature;
        if n > 2 {
            curvature[0] = curvature[1];
            curvature[n - 1] = curvature[n - 2];
        }
        Some(Route {
            s,
            points: kept,
            headings,
            curvature,
        })
    }

    /// The largest absolute curvature over the samples.
    pub fn max_curvature(&self) -> f64 {
        self.curvature.iter().fold(0.0, |m, k| m.max(k.abs()))
    }

    /// Total length.
    pub fn length(&self) -> f64 {
        *self.s.last().expect("a route has two samples at least")
    }

    /// The sample index at or before `s` and the fraction towards the next one.
    fn locate(&self, s: f64) -> (usize, f64) {
        let s = s.clamp(0.0, self.length());
        let i = self
            .s
            .partition_point(|&x| x <= s)
            .saturating_sub(1)
            .min(self.s.len() - 2);
        let span = self.s[i + 1] - self.s[i];
        let f = if span > 0.0 {
            (s - self.s[i]) / span
        } else {
            0.0
        };
        (i, f)
    }

    /// The pose after driving `s` from the start (clamped to the route).
    pub fn pose_at(&self, s: f64) -> Pose2 {
        let (i, f) = self.locate(s);
        let p = self.points[i] + (self.points[i + 1] - self.points[i]) * f;
        let h = self.headings[i] * (1.0 - f) + self.headings[i + 1] * f;
        Pose2::new(p.x, p.y, h.y.atan2(h.x))
    }

    /// Signed curvature after driving `s`.
    pub fn curvature_at(&self, s: f64) -> f64 {
        let (i, f) = self.locate(s);
        self.curvature[i] * (1.0 - f) + self.curvature[i + 1] * f
    }

    /// The arc length of the sample nearest to `p`, and its distance.
    pub fn project(&self, p: &Point2<f64>) -> (f64, f64) {
        let mut best = (0.0, f64::INFINITY);
        for w in 0..self.points.len() - 1 {
            let (a, b) = (self.points[w], self.points[w + 1]);
            let ab = b - a;
            let t = if ab.norm_squared() > 0.0 {
                ((p - a).dot(&ab) / ab.norm_squared()).clamp(0.0, 1.0)
            } else {
                0.0
            };
            let d = (a + ab * t - p).norm();
            if d < best.1 {
                best = (self.s[w] + t * (self.s[w + 1] - self.s[w]), d);
            }
        }
        best
    }

    /// This route up to `leave_s`, then all of `detour`, then `rest` from `rejoin_s` on:
    /// the robot leaves its route, drives the detour and rejoins.
    pub fn spliced(&self, leave_s: f64, detour: &Route, rest: &Route, rejoin_s: f64) -> Route {
        let (i, _) = self.locate(leave_s);
        let mut out = Route {
            s: self.s[..=i].to_vec(),
            points: self.points[..=i].to_vec(),
            headings: self.headings[..=i].to_vec(),
            curvature: self.curvature[..=i].to_vec(),
        };
        out.extend_with(detour, 0.0);
        out.extend_with(rest, rejoin_s);
        out
    }

    /// Appends the samples of `route` from arc length `from` on, arc lengths continued.
    fn extend_with(&mut self, route: &Route, from: f64) {
        let start = route.s.partition_point(|&x| x < from);
        for k in start..route.s.len() {
            let last = *self.points.last().expect("a route is never empty");
            let step = (route.points[k] - last).norm();
            if step <= 1e-12 {
                continue;
            }
            let arc = self.length() + step;
            self.s.push(arc);
            self.points.push(route.points[k]);
            self.headings.push(route.headings[k]);
            self.curvature.push(route.curvature[k]);
        }
    }

    /// The sampled points (for results and plots).
    pub fn points(&self) -> &[Point2<f64>] {
        &self.points
    }
}

/// `items` less every one at the same point as the one kept before it.
fn distinct<T: Copy>(items: &[T], at: impl Fn(&T) -> Point2<f64>) -> Vec<T> {
    let mut kept: Vec<T> = Vec::with_capacity(items.len());
    for p in items {
        if kept.last().is_none_or(|q| (at(p) - at(q)).norm() > 1e-12) {
            kept.push(*p);
        }
    }
    kept
}

/// The arc length at each of `points` along the chords between them, from 0.
fn chord_lengths(points: impl Iterator<Item = Point2<f64>>) -> Vec<f64> {
    let mut s: Vec<f64> = Vec::new();
    let mut last: Option<Point2<f64>> = None;
    for p in points {
        let arc = match (last, s.last()) {
            (Some(q), Some(&before)) => before + (p - q).norm(),
            _ => 0.0,
        };
        s.push(arc);
        last = Some(p);
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_straight_route_is_driven_at_unit_speed() {
        let cps = [
            Point2::new(0.0, 0.0),
            Point2::new(5.0, 0.0),
            Point2::new(10.0, 0.0),
        ];
        let r = Route::from_control_points(&cps, 0.1).unwrap();
        assert!((r.length() - 10.0).abs() < 1e-9);
        let p = r.pose_at(3.3);
        assert!((p.x - 3.3).abs() < 1e-9 && p.y.abs() < 1e-12 && p.theta.abs() < 1e-12);
        let (s, d) = r.project(&Point2::new(4.0, 1.0));
        assert!((s - 4.0).abs() < 1e-9 && (d - 1.0).abs() < 1e-12);
    }
}
