//! Planar clamped uniform B-spline curves: the global path.

use nalgebra::{Point2, Vector2};

use super::basis::{
    basis_funs, clamped_uniform_knots, ders_basis_funs, find_span, span_power_basis, MAX_DEGREE,
};
use super::piece::{cross, curvature_ratio};
use super::{
    check_count, check_degree, check_finite, clamp_parameter, locate_uniform, SplineError,
};

/// A planar B-spline curve `C(s) = Σ_i N_{i,p}(s) P_i`, `s ∈ [0, 1]`, on the clamped uniform
/// knot vector ([`clamped_uniform_knots`]), so that `C(0)` is the first control point and
/// `C(1)` the last.
///
/// The public evaluations ([`Self::evaluate`], [`Self::derivative`]) run Piegl & Tiller's
/// A2.2 and A2.3. The hot paths ([`Self::max_curvature`], [`Self::resample_into`],
/// [`Self::length`]) use each span's polynomial in power form instead, computed once at
/// construction.
#[derive(Debug, Clone, PartialEq)]
pub struct BSplineCurve {
    control_points: Vec<Point2<f64>>,
    degree: usize,
    knots: Vec<f64>,
    /// Span `k`'s polynomial `Σ_e c_e x^e` in its local parameter `x = s m - k`
    /// (`m` spans): `c_e` at index `k (degree + 1) + e`.
    power_form: Vec<Vector2<f64>>,
}

/// Nodes and weights of a Gauss-Legendre rule on `[-1, 1]`, positive half only (the rule
/// is symmetric): `N` nodes here make a `2N`-point rule.
struct GaussLegendre<const N: usize> {
    nodes: [f64; N],
    weights: [f64; N],
}

/// The 8-point rule, exact for polynomials of degree 15.
const GAUSS_LEGENDRE_8: GaussLegendre<4> = GaussLegendre {
    nodes: [
        0.183_434_642_495_649_8,
        0.525_532_409_916_329,
        0.796_666_477_413_626_7,
        0.960_289_856_497_536_3,
    ],
    weights: [
        0.362_683_783_378_362,
        0.313_706_645_877_887_3,
        0.222_381_034_453_374_5,
        0.101_228_536_290_376_3,
    ],
};

/// Relative agreement between two quadrature levels at which [`BSplineCurve::length`]
/// stops bisecting.
const LENGTH_TOLERANCE: f64 = 1e-13;
/// Bisection depth at which [`BSplineCurve::length`] stops even if not converged (near a
/// cusp the speed is not smooth).
const LENGTH_MAX_DEPTH: u32 = 30;
/// Samples per knot span before the golden-section refinement of
/// [`BSplineCurve::max_curvature`] for degrees other than 2.
const CURVATURE_SAMPLES_PER_SPAN: usize = 64;
/// Parameter interval at which the golden-section search stops.
const GOLDEN_SECTION_TOLERANCE: f64 = 1e-13;

impl BSplineCurve {
    /// A degree-`degree` curve with the given control points (at least `degree + 1`).
    ///
    /// # Errors
    /// [`SplineError::InvalidDegree`] if `degree` is 0 or above [`MAX_DEGREE`],
    /// [`SplineError::TooFewControlPoints`] if there are fewer than `degree + 1` points,
    /// [`SplineError::NonFiniteCoordinate`] if a coordinate is NaN or infinite.
    pub fn new(control_points: Vec<Point2<f64>>, degree: usize) -> Result<Self, SplineError> {
        check_degree("degree", degree)?;
        check_count("control_points", "degree", control_points.len(), degree)?;
        check_finite(
            "control_points",
            control_points.iter().map(|p| p.coords.as_slice()),
        )?;
        let knots = clamped_uniform_knots(control_points.len(), degree);
        let power_form = power_form(&knots, degree, &control_points);
        Ok(Self {
            control_points,
            degree,
            knots,
            power_form,
        })
    }

    /// The degree `p`.
    pub fn degree(&self) -> usize {
        self.degree
    }

    /// The control points `P_0 … P_{n-1}`.
    pub fn control_points(&self) -> &[Point2<f64>] {
        &self.control_points
    }

    /// The clamped uniform knot vector, `n + p + 1` values.
    pub fn knots(&self) -> &[f64] {
        &self.knots
    }

    /// The point `C(s)`; `s` is clamped to `[0, 1]`.
    pub fn evaluate(&self, s: f64) -> Point2<f64> {
        let s = clamp_parameter(s);
        let span = self.span(s);
        let basis = basis_funs(&self.knots, span, self.degree, s);
        Point2::from(self.combine(span, &basis))
    }

    /// The `order`-th derivative `C^(order)(s)` with respect to `s` (`s` clamped to
    /// `[0, 1]`): order 0 is the position as a vector, orders above the degree are zero.
    /// On a knot, where the derivative of order `p` jumps, this is the right-hand one.
    pub fn derivative(&self, s: f64, order: usize) -> Vector2<f64> {
        if order > self.degree {
            return Vector2::zeros();
        }
        self.derivatives(s, order)[order]
    }

    /// The signed curvature `(x'y'' - y'x'') / |C'|³` at `s`, positive where the curve
    /// turns left. Where `|C'|` vanishes it is 0 if the cross product vanishes too (the
    /// curve pauses without turning) and ±infinity otherwise.
    pub fn signed_curvature(&self, s: f64) -> f64 {
        let ders = self.derivatives(s, 2);
        curvature_ratio(cross(&ders[1], &ders[2]), ders[1].norm().powi(3))
    }

    /// The curvature `|x'y'' - y'x''| / |C'|³` at `s` (see [`Self::signed_curvature`]).
    pub fn curvature(&self, s: f64) -> f64 {
        self.signed_curvature(s).abs()
    }

    /// The largest curvature over the whole curve and the parameter where it is reached:
    /// the planner's exact curvature constraint.
    ///
    /// Spans count as closed, so where the curvature jumps at a knot (as it does for
    /// degree 2) the larger one-sided limit counts. For degree 2 the maximum is exact, in
    /// closed form and without allocation: on a span in power form
    /// `C = c0 + c1 x + c2 x²` (`x` the local parameter), the cross product
    /// `C_x × C_xx = 2 c1 × c2` is constant, so the curvature `|C_x × C_xx| / |C_x|³` is
    /// largest where the speed `|c1 + 2 c2 x|` is smallest, at
    /// `x = -c1·c2 / (2 |c2|²)` clamped to `[0, 1]`. For other degrees the curvature is
    /// sampled at 64 points per span and refined by golden-section search around the best
    /// sample.
    pub fn max_curvature(&self) -> (f64, f64) {
        if self.degree == 2 {
            self.max_curvature_quadratic()
        } else {
            self.max_curvature_sampled()
        }
    }

    /// The arc length `∫ |C'(s)| ds`: Gauss-Legendre quadrature (8 points) on each span,
    /// bisected until two levels agree to 1e-13, so about 1e-13 relative for smooth spans.
    pub fn length(&self) -> f64 {
        let spans = self.span_count();
        (0..spans)
            .map(|k| {
                let (a, b) = (k as f64 / spans as f64, (k + 1) as f64 / spans as f64);
                let whole = self.quadrature_length(&GAUSS_LEGENDRE_8, a, b);
                self.adaptive_length(a, b, whole, LENGTH_MAX_DEPTH)
            })
            .sum()
    }

    /// The number of knot spans, `n - p`.
    pub fn span_count(&self) -> usize {
        self.control_points.len() - self.degree
    }

    /// `(C(s), C'(s))` from the power form, `s` clamped to `[0, 1]`: the hot evaluation.
    #[inline]
    pub(super) fn point_and_tangent(&self, s: f64) -> (Point2<f64>, Vector2<f64>) {
        if self.degree == 2 {
            self.horner(2, s)
        } else {
            self.horner(self.degree, s)
        }
    }

    /// Every span's polynomial in power form (see the `power_form` field).
    pub(super) fn power_coefficients(&self) -> &[Vector2<f64>] {
        &self.power_form
    }

    /// `∫_a^b |C'|` by one Gauss-Legendre rule.
    fn quadrature_length<const N: usize>(&self, rule: &GaussLegendre<N>, a: f64, b: f64) -> f64 {
        let (mid, half) = (0.5 * (a + b), 0.5 * (b - a));
        let speed = |s: f64| self.point_and_tangent(s).1.norm();
        let sum: f64 = rule
            .nodes
            .iter()
            .zip(&rule.weights)
            .map(|(&x, &w)| w * (speed(mid - half * x) + speed(mid + half * x)))
            .sum();
        half * sum
    }

    /// The largest absolute control-point coordinate, the scale of rounding errors in
    /// evaluated points.
    pub(super) fn coordinate_scale(&self) -> f64 {
        self.control_points
            .iter()
            .map(|p| p.coords.amax())
            .fold(0.0, f64::max)
    }

    /// The knot span of a parameter in `[0, 1]`.
    fn span(&self, s: f64) -> usize {
        find_span(&self.knots, self.control_points.len(), self.degree, s)
    }

    /// `Σ_j weights[j] P_{span - p + j}`.
    fn combine(&self, span: usize, weights: &[f64]) -> Vector2<f64> {
        self.control_points[span - self.degree..=span]
            .iter()
            .zip(weights)
            .fold(Vector2::zeros(), |sum, (point, &weight)| {
                sum + point.coords * weight
            })
    }

    /// `C^(k)(s)` for `k = 0..=n_ders` (zero beyond), `s` clamped to `[0, 1]`.
    fn derivatives(&self, s: f64, n_ders: usize) -> [Vector2<f64>; MAX_DEGREE + 1] {
        let s = clamp_parameter(s);
        let span = self.span(s);
        let basis = ders_basis_funs(&self.knots, span, self.degree, s, n_ders);
        let mut ders = [Vector2::zeros(); MAX_DEGREE + 1];
        for (der, weights) in ders.iter_mut().zip(&basis).take(n_ders + 1) {
            *der = self.combine(span, weights);
        }
        ders
    }

    /// [`Self::point_and_tangent`] by Horner's rule on the power form, inlined so that a
    /// constant `degree` unrolls it.
    #[inline(always)]
    fn horner(&self, degree: usize, s: f64) -> (Point2<f64>, Vector2<f64>) {
        let spans = self.span_count();
        let (span, x) = locate_uniform(s, spans);
        let coefficients = &self.power_form[span * (degree + 1)..][..=degree];
        let mut value = coefficients[degree];
        let mut slope = Vector2::zeros();
        for coefficient in coefficients[..degree].iter().rev() {
            slope = slope * x + value;
            value = value * x + coefficient;
        }
        (Point2::from(value), slope * spans as f64)
    }

    /// The closed form of [`Self::max_curvature`] for degree 2, span by span.
    fn max_curvature_quadratic(&self) -> (f64, f64) {
        let spans = self.span_count();
        let mut best = (f64::NEG_INFINITY, 0.0);
        for k in 0..spans {
            let (curvature, x) = self.quadratic_piece(k).max_curvature();
            if curvature > best.0 {
                best = (curvature, (k as f64 + x) / spans as f64);
            }
        }
        best
    }

    /// [`Self::max_curvature`] by dense sampling and golden-section refinement.
    fn max_curvature_sampled(&self) -> (f64, f64) {
        let samples = CURVATURE_SAMPLES_PER_SPAN * self.span_count();
        let step = 1.0 / samples as f64;
        let (mut best_curvature, mut best_s) = (f64::NEG_INFINITY, 0.0);
        for k in 0..=samples {
            let s = k as f64 * step;
            let curvature = self.curvature(s);
            if curvature > best_curvature {
                (best_curvature, best_s) = (curvature, s);
            }
        }
        let (s, curvature) = golden_section_max(
            |s| self.curvature(s),
            (best_s - step).max(0.0),
            (best_s + step).min(1.0),
        );
        if curvature > best_curvature {
            (curvature, s)
        } else {
            (best_curvature, best_s)
        }
    }

    /// `∫_a^b |C'|`, given the one-rule estimate `whole`, bisecting until the halves agree.
    fn adaptive_length(&self, a: f64, b: f64, whole: f64, depth: u32) -> f64 {
        let mid = 0.5 * (a + b);
        let left = self.quadrature_length(&GAUSS_LEGENDRE_8, a, mid);
        let right = self.quadrature_length(&GAUSS_LEGENDRE_8, mid, b);
        let halves = left + right;
        if depth == 0 || (halves - whole).abs() <= LENGTH_TOLERANCE * halves {
            halves
        } else {
            self.adaptive_length(a, mid, left, depth - 1)
                + self.adaptive_length(mid, b, right, depth - 1)
        }
    }
}

/// Each span's polynomial in power form (see [`BSplineCurve::power_form`]):
/// `c_e = Σ_j coefficients[e][j] P_{span - p + j}` from [`span_power_basis`].
fn power_form(knots: &[f64], degree: usize, control_points: &[Point2<f64>]) -> Vec<Vector2<f64>> {
    let spans = control_points.len() - degree;
    let mut power_form = Vec::with_capacity(spans * (degree + 1));
    for span in degree..control_points.len() {
        let basis = span_power_basis(knots, degree, span);
        let points = &control_points[span - degree..=span];
        power_form.extend(basis[..=degree].iter().map(|row| {
            points
                .iter()
                .zip(row)
                .fold(Vector2::zeros(), |sum, (point, &weight)| {
                    sum + point.coords * weight
                })
        }));
    }
    power_form
}

/// Maximises `f` on `[a, b]` by golden-section search; returns `(argmax, max)`.
fn golden_section_max(f: impl Fn(f64) -> f64, mut a: f64, mut b: f64) -> (f64, f64) {
    let inverse_phi = (5.0_f64.sqrt() - 1.0) / 2.0;
    let mut c = b - inverse_phi * (b - a);
    let mut d = a + inverse_phi * (b - a);
    let (mut fc, mut fd) = (f(c), f(d));
    while b - a > GOLDEN_SECTION_TOLERANCE {
        if fc > fd {
            (b, d, fd) = (d, c, fc);
            c = b - inverse_phi * (b - a);
            fc = f(c);
        } else {
            (a, c, fc) = (c, d, fd);
            d = a + inverse_phi * (b - a);
            fd = f(d);
        }
    }
    if fc > fd {
        (c, fc)
    } else {
        (d, fd)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn curve(points: &[(f64, f64)], degree: usize) -> BSplineCurve {
        let points = points.iter().map(|&(x, y)| Point2::new(x, y)).collect();
        BSplineCurve::new(points, degree).unwrap()
    }

    /// A path like the planner's: 8 control points from (0.1, 0.1) to (0.9, 0.9).
    fn path() -> BSplineCurve {
        curve(
            &[
                (0.1, 0.1),
                (0.2, 0.12),
                (0.35, 0.3),
                (0.3, 0.5),
                (0.55, 0.6),
                (0.7, 0.55),
                (0.85, 0.75),
                (0.9, 0.9),
            ],
            2,
        )
    }

    /// Control points on a circle of radius 2 (a circular-ish arc of 3/4 turn).
    fn arc(degree: usize) -> BSplineCurve {
        let points: Vec<_> = (0..7)
            .map(|k| {
                let angle = 0.75 * std::f64::consts::TAU * k as f64 / 6.0;
                (2.0 * angle.cos(), 2.0 * angle.sin())
            })
            .collect();
        curve(&points, degree)
    }

    /// Parameters in the middle of spans, away from the knots.
    fn mid_span_params(curve: &BSplineCurve) -> Vec<f64> {
        let spans = curve.span_count();
        (0..spans)
            .flat_map(|k| [0.2, 0.5, 0.8].map(|x| (k as f64 + x) / spans as f64))
            .collect()
    }

    #[test]
    fn rejects_bad_input_naming_the_argument() {
        let points = || vec![Point2::new(0.0, 0.0), Point2::new(1.0, 0.0)];
        let error = BSplineCurve::new(points(), 2).unwrap_err();
        assert_eq!(
            error.to_string(),
            "control_points: need at least degree+1 = 3 points, got 2"
        );
        let error = BSplineCurve::new(points(), 0).unwrap_err();
        assert_eq!(error.to_string(), "degree: must be between 1 and 7, got 0");
        assert!(matches!(
            BSplineCurve::new(vec![Point2::origin(); 9], 8),
            Err(SplineError::InvalidDegree { got: 8, .. })
        ));
        let mut bad = points();
        bad[1].y = f64::NAN;
        let error = BSplineCurve::new(bad, 1).unwrap_err();
        assert_eq!(
            error.to_string(),
            "control_points[1].y: must be finite, got NaN"
        );
    }

    #[test]
    fn interpolates_the_end_points_and_clamps_parameters() {
        let c = path();
        assert_eq!(c.evaluate(0.0), c.control_points()[0]);
        assert_eq!(c.evaluate(1.0), c.control_points()[7]);
        assert_eq!(c.evaluate(-3.0), c.evaluate(0.0));
        assert_eq!(c.evaluate(7.0), c.evaluate(1.0));
        assert_eq!(c.knots().len(), 8 + 2 + 1);
        assert_eq!(c.degree(), 2);
    }

    #[test]
    fn power_form_matches_the_basis_functions() {
        for degree in 1..=MAX_DEGREE {
            let c = arc(degree.min(6));
            for k in 0..=100 {
                let s = k as f64 / 100.0;
                let (point, tangent) = c.point_and_tangent(s);
                assert!((point - c.evaluate(s)).norm() < 1e-13);
                let expected = c.derivative(s, 1);
                assert!((tangent - expected).norm() < 1e-12 * expected.norm().max(1.0));
            }
        }
    }

    #[test]
    fn derivatives_match_finite_differences() {
        let h = 1e-6;
        for degree in 1..=5 {
            let c = arc(degree);
            for s in mid_span_params(&c) {
                assert_eq!(c.derivative(s, 0), c.evaluate(s).coords);
                for order in 1..=degree {
                    let fd = (c.derivative(s + h, order - 1) - c.derivative(s - h, order - 1))
                        / (2.0 * h);
                    let exact = c.derivative(s, order);
                    let scale = exact.norm().max(1.0);
                    assert!(
                        (exact - fd).norm() < 1e-5 * scale,
                        "degree {degree} order {order}"
                    );
                }
                assert_eq!(c.derivative(s, degree + 1), Vector2::zeros());
            }
        }
    }

    #[test]
    fn curvature_of_an_arc_matches_finite_differences() {
        let c = arc(2);
        let h = 1e-4;
        for s in mid_span_params(&c) {
            let (before, at, after) = (c.evaluate(s - h), c.evaluate(s), c.evaluate(s + h));
            let first = (after - before) / (2.0 * h);
            let second = (after - 2.0 * at.coords + before.coords).coords / (h * h);
            let expected = cross(&first, &second) / first.norm().powi(3);
            let curvature = c.signed_curvature(s);
            assert!(
                (curvature - expected).abs() < 1e-6 * expected.abs(),
                "s = {s}"
            );
            // The arc turns counter-clockwise.
            assert!(curvature > 0.0);
            assert_eq!(c.curvature(s), curvature);
        }
    }

    #[test]
    fn curvature_where_the_curve_pauses() {
        // P0 = P1: C'(0) = 0 and C'(0) × C''(0) = 0, so the curvature is 0 there.
        let c = curve(&[(0.0, 0.0), (0.0, 0.0), (1.0, 0.0), (1.0, 1.0)], 2);
        assert_eq!(c.derivative(0.0, 1), Vector2::zeros());
        assert_eq!(c.curvature(0.0), 0.0);
        assert_eq!(curvature_ratio(1.0, 0.0), f64::INFINITY);
        assert_eq!(curvature_ratio(-1.0, 0.0), f64::NEG_INFINITY);
        assert_eq!(curvature_ratio(0.0, 0.0), 0.0);
    }

    /// The largest curvature among `samples_per_span + 1` samples on each closed span
    /// (each span's own polynomial, so that both one-sided limits at a knot count).
    fn sampled_max_curvature(c: &BSplineCurve, samples_per_span: usize) -> f64 {
        let scale = c.span_count() as f64;
        let mut best = 0.0_f64;
        for coefficients in c.power_form.chunks_exact(c.degree + 1) {
            for i in 0..=samples_per_span {
                let x = i as f64 / samples_per_span as f64;
                let (mut first, mut second) = (Vector2::zeros(), Vector2::zeros());
                for (e, coefficient) in coefficients.iter().enumerate().skip(1) {
                    first += coefficient * (e as f64 * x.powi(e as i32 - 1) * scale);
                    if e >= 2 {
                        let factor = (e * (e - 1)) as f64 * x.powi(e as i32 - 2);
                        second += coefficient * (factor * scale * scale);
                    }
                }
                let curvature = curvature_ratio(cross(&first, &second), first.norm().powi(3));
                best = best.max(curvature.abs());
            }
        }
        best
    }

    #[test]
    fn quadratic_max_curvature_is_exact() {
        for c in [
            path(),
            arc(2),
            curve(&[(0.0, 0.0), (1.0, 0.0), (1.0, 1.0)], 2),
        ] {
            let (exact, s) = c.max_curvature();
            assert!((0.0..=1.0).contains(&s));
            let (refined, _) = c.max_curvature_sampled();
            assert!(
                (exact - refined).abs() <= 1e-9 * exact,
                "{exact} vs {refined}"
            );
            let dense = sampled_max_curvature(&c, 100_000);
            assert!(dense <= exact * (1.0 + 1e-12) && dense >= exact * (1.0 - 1e-9));
        }
    }

    #[test]
    fn quadratic_max_curvature_of_a_parabola() {
        // y = x² on [-1, 1], whose curvature 2 / (1 + 4x²)^1.5 peaks at 2 at x = 0.
        let c = curve(&[(-1.0, 1.0), (0.0, -1.0), (1.0, 1.0)], 2);
        let (curvature, s) = c.max_curvature();
        assert!((curvature - 2.0).abs() < 1e-14 && (s - 0.5).abs() < 1e-15);
        // A straight line does not bend anywhere.
        let line = curve(&[(0.0, 0.0), (1.0, 1.0), (2.0, 2.0), (4.0, 4.0)], 2);
        assert_eq!(line.max_curvature().0, 0.0);
    }

    #[test]
    fn a_straight_curve_that_turns_back_has_infinite_curvature() {
        // the polygon overshoots along the line and comes back: the curve reverses
        let c = curve(&[(0.0, 0.0), (1.0, 1.0), (3.0, 3.0), (2.0, 2.0)], 2);
        assert_eq!(c.max_curvature().0, f64::INFINITY);
        // a pause at an end (P0 = P1) is no reversal
        let paused = curve(&[(0.0, 0.0), (0.0, 0.0), (1.0, 1.0), (2.0, 2.0)], 2);
        assert_eq!(paused.max_curvature().0, 0.0);
    }

    #[test]
    fn quadratic_max_curvature_near_a_cusp() {
        // a = P1 - P0, d = P2 - 2 P1 + P0: the maximum is |d|³ / (2 (a × d)²).
        let epsilon = 1e-6;
        let c = curve(&[(0.0, 0.0), (1.0, 0.0), (0.0, epsilon)], 2);
        let expected = (4.0 + epsilon * epsilon).powf(1.5) / (2.0 * epsilon * epsilon);
        let (curvature, s) = c.max_curvature();
        assert!((curvature - expected).abs() < 1e-14 * expected);
        assert!((c.curvature(s) - expected).abs() < 1e-6 * expected);
    }

    #[test]
    fn sampled_max_curvature_of_a_cubic() {
        let c = curve(
            &[
                (0.0, 0.0),
                (1.0, 0.2),
                (1.2, 1.0),
                (2.0, 1.1),
                (2.1, 0.0),
                (3.0, 0.3),
            ],
            3,
        );
        let (maximum, s) = c.max_curvature();
        assert!((c.curvature(s) - maximum).abs() <= 1e-15 * maximum);
        let dense = sampled_max_curvature(&c, 300_000);
        assert!(
            (maximum - dense).abs() <= 1e-9 * maximum,
            "{maximum} vs {dense}"
        );
    }

    #[test]
    fn length_of_a_line_and_of_a_quadratic_bezier() {
        let line = curve(
            &[(0.0, 0.0), (1.0, 0.5), (2.0, 1.0), (3.0, 1.5), (4.0, 2.0)],
            2,
        );
        assert!((line.length() - 20.0_f64.sqrt()).abs() < 1e-13);

        // A single quadratic span: ∫ 2|a + t d| dt in closed form.
        let (p0, p1, p2) = (
            Vector2::new(0.0, 0.0),
            Vector2::new(1.0, 2.0),
            Vector2::new(3.0, 0.5),
        );
        let c = curve(&[(p0.x, p0.y), (p1.x, p1.y), (p2.x, p2.y)], 2);
        let (a, d) = (p1 - p0, p2 - 2.0 * p1 + p0);
        let (qa, qb, qc) = (d.dot(&d), 2.0 * a.dot(&d), a.dot(&a));
        let antiderivative = |t: f64| {
            let root = (qa * t * t + qb * t + qc).sqrt();
            (2.0 * qa * t + qb) * root / (4.0 * qa)
                + (4.0 * qa * qc - qb * qb) / (8.0 * qa.powf(1.5))
                    * (2.0 * qa.sqrt() * root + 2.0 * qa * t + qb).ln()
        };
        let expected = 2.0 * (antiderivative(1.0) - antiderivative(0.0));
        assert!((c.length() - expected).abs() < 1e-12 * expected);
    }
}
