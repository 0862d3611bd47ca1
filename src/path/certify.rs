//! Clearance certified along the whole curve, not only at its samples.
//!
//! Between two samples the robot's rectangle moves, and an obstacle corner could slip
//! in between. The bound that closes the gap: when the reference point drives an arc of
//! length `σ` along a path of curvature at most `κ`, no point of the rectangle moves
//! more than `σ (1 + κ r)`, `r` the rectangle's reach (its farthest point from the
//! reference point, [`Footprint::reach`](crate::geometry::Footprint::reach)). Indeed a
//! point at body offset `q` moves at `|T + θ' J q| ≤ 1 + κ |q|` per unit of arc.
//! Clearance is a distance to a fixed set, so it changes no faster than the points of the
//! rectangle move: with clearances `c_a`, `c_b` at the ends of a stretch whose arc length
//! is at most `L`, every pose in between keeps at least
//!
//! ```text
//! (c_a + c_b - L (1 + κ r)) / 2
//! ```
//!
//! (the two cones from the ends meet there). `L` is the length of the stretch's Bézier
//! control polygon, which bounds its arc length ([`QuadraticPiece::arc_bound`]), and `κ`
//! the piece's exact maximum curvature. Where that bound is below the target, the stretch
//! is halved and each half bounded again, down to a depth; a stretch still below the
//! target at the last depth is not certified.
//!
//! Clearances come from a [`Clearance`] query in two grades: a cheap sound lower bound from
//! the distance field, used first (halving a stretch between bounded ends costs one more
//! bound), and the exact (parry) distance, asked only where nothing else can decide: at an
//! end that may be closer than `d_safe`, or at the last depth. Both are capped at a cutoff,
//! which keeps them lower bounds.

use parry2d_f64::na::{Point2, Vector2};

use crate::geometry::Clearance;
use crate::spline::QuadraticPiece;

/// A pose on the curve with what is known of its clearance.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Station {
    /// Local parameter on its piece, in `[0, 1]`.
    pub x: f64,
    /// The reference point.
    pub point: Point2<f64>,
    /// Unit heading, along the tangent.
    pub heading: Vector2<f64>,
    /// A lower bound of the clearance (capped at the probe's cutoff); the clearance
    /// itself once `exact`.
    pub clearance: f64,
    /// Whether `clearance` is the exact (capped) clearance.
    pub exact: bool,
}

/// How clearances are measured: the query, the cutoff, and the grade.
#[derive(Debug, Clone, Copy)]
pub struct Probe<'a> {
    /// The clearance query of the world.
    pub clearance: Clearance<'a>,
    /// Clearances of this much or more are reported as this much.
    pub cutoff: f64,
    /// How exactly.
    pub grade: Grade,
}

/// How exactly a [`Probe`] measures.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Grade {
    /// Every station exactly, at once (for reports).
    Exact,
    /// Bounded from the distance field first, measured exactly where the bound cannot
    /// decide.
    Refined,
}

impl Probe<'_> {
    /// The station at local parameter `x` of `piece`; `previous` is the heading to keep
    /// where the tangent vanishes.
    #[inline]
    pub fn station(&self, piece: &QuadraticPiece, x: f64, previous: &Vector2<f64>) -> Station {
        let point = piece.point(x);
        let tangent = piece.tangent(x);
        let norm = tangent.norm();
        let heading = if norm > 0.0 {
            tangent / norm
        } else {
            *previous
        };
        let (clearance, exact) = if self.grade == Grade::Exact {
            (self.measure(&point, &heading), true)
        } else {
            (
                self.clearance.lower_bound(&point, &heading, self.cutoff),
                false,
            )
        };
        Station {
            x,
            point,
            heading,
            clearance,
            exact,
        }
    }

    /// Makes a station's clearance exact.
    #[inline]
    pub fn refine(&self, station: &mut Station) {
        if !station.exact {
            station.clearance = self.measure(&station.point, &station.heading);
            station.exact = true;
        }
    }

    fn measure(&self, point: &Point2<f64>, heading: &Vector2<f64>) -> f64 {
        self.clearance.at_heading(point, heading, self.cutoff)
    }
}

/// What the certification of a stretch is asked for.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Target {
    /// Halve stretches whose bound is below this clearance...
    pub clearance: f64,
    /// The clearance bound of the path.
    pub d_safe: f64,
    /// ...down to this many halvings...
    pub depth: u32,
    /// ...and not at all where a station is closer than `d_safe` (the path is infeasible
    /// there anyway): the search's economy. A report halves on, to bound its minimum
    /// tightly.
    pub stop_at_violation: bool,
}

/// The certified lower bound (never negative) of the clearance over the stretch from `a` to `b` on
/// `piece` (`a.x < b.x`), whose points move at most `lipschitz` times the arc length;
/// `checks` counts the stations added by halving. `a` and `b` may be refined to exact.
pub fn certify(
    probe: &Probe,
    piece: &QuadraticPiece,
    a: &mut Station,
    b: &mut Station,
    lipschitz: f64,
    target: &Target,
    checks: &mut usize,
) -> f64 {
    // A clearance is never negative.
    certify_at_depth(probe, piece, a, b, lipschitz, target, target.depth, checks).max(0.0)
}

#[allow(clippy::too_many_arguments)]
fn certify_at_depth(
    probe: &Probe,
    piece: &QuadraticPiece,
    a: &mut Station,
    b: &mut Station,
    lipschitz: f64,
    target: &Target,
    depth: u32,
    checks: &mut usize,
) -> f64 {
    let length = piece.arc_bound(a.x, b.x);
    let bound = |a: &Station, b: &Station| {
        if length > 0.0 {
            0.5 * (a.clearance + b.clearance - length * lipschitz)
        } else {
            a.clearance.min(b.clearance)
        }
    };
    let mut lower = bound(a, b);
    if lower >= target.clearance {
        return lower;
    }
    // Halving with bounded ends is cheap; exact measures are asked only where nothing
    // else can decide: at an end that may violate d_safe, or at the last depth.
    let below = |a: &Station, b: &Station| {
        target.stop_at_violation && (a.clearance < target.d_safe || b.clearance < target.d_safe)
    };
    if depth == 0 || below(a, b) {
        if !(a.exact && b.exact) {
            probe.refine(a);
            probe.refine(b);
            lower = bound(a, b);
            if lower >= target.clearance {
                return lower;
            }
        }
        if depth == 0 || below(a, b) || !lower.is_finite() {
            return lower.min(a.clearance).min(b.clearance);
        }
    }
    let mut middle = probe.station(piece, 0.5 * (a.x + b.x), &a.heading);
    *checks += 1;
    let left = certify_at_depth(
        probe,
        piece,
        a,
        &mut middle,
        lipschitz,
        target,
        depth - 1,
        checks,
    );
    let right = certify_at_depth(
        probe,
        piece,
        &mut middle,
        b,
        lipschitz,
        target,
        depth - 1,
        checks,
    );
    left.min(right)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::{Bounds, Footprint, ObstacleSet};

    /// A straight piece along y = 0 from x = 0 to x = 4, a square obstacle whose corner
    /// pokes down to y = 0.3 between samples at x = 1 and x = 3.
    #[test]
    fn a_corner_between_two_samples_is_caught() {
        let obstacles = ObstacleSet::new(vec![vec![
            Point2::new(2.0, 0.3),
            Point2::new(2.5, 0.8),
            Point2::new(2.0, 1.3),
            Point2::new(1.5, 0.8),
        ]])
        .unwrap();
        let bounds = Bounds::new(-10.0, -10.0, 10.0, 10.0);
        let footprint = Footprint::new(0.5, 0.25, 0.0);
        let clearance = Clearance {
            obstacles: &obstacles,
            field: None,
            bounds: &bounds,
            footprint: &footprint,
        };
        let probe = Probe {
            clearance,
            cutoff: f64::INFINITY,
            grade: Grade::Exact,
        };
        let piece = QuadraticPiece {
            c0: Vector2::new(0.0, 0.0),
            c1: Vector2::new(4.0, 0.0),
            c2: Vector2::zeros(),
        };
        let x = Vector2::x();
        let mut a = probe.station(&piece, 0.0, &x);
        let mut b = probe.station(&piece, 1.0, &x);
        // The samples alone keep well over 0.2 ...
        assert!(a.clearance > 1.0 && b.clearance > 1.0);
        // ... but the rectangle passes 0.3 - 0.125 = 0.175 below the corner.
        let target = Target {
            clearance: 0.2,
            d_safe: 0.2,
            depth: 20,
            stop_at_violation: false,
        };
        let mut checks = 0;
        let lower = certify(&probe, &piece, &mut a, &mut b, 1.0, &target, &mut checks);
        assert!(lower <= 0.175 + 1e-12, "{lower}");
        assert!(lower > 0.17, "{lower}");
        // With a lower target it certifies.
        let target = Target {
            clearance: 0.1,
            d_safe: 0.1,
            depth: 20,
            stop_at_violation: true,
        };
        let lower = certify(&probe, &piece, &mut a, &mut b, 1.0, &target, &mut checks);
        assert!((0.1..=0.175 + 1e-12).contains(&lower), "{lower}");
    }
}
