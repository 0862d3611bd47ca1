//! Tensor-product clamped uniform B-spline surfaces: the Bump-Surface.

use nalgebra::{Point3, Vector3};

use super::basis::{
    basis_funs, clamped_uniform_knots, ders_basis_funs, find_span, greville_abscissae,
    span_power_basis, BasisValues, MAX_DEGREE,
};
use super::{
    check_count, check_degree, check_finite, clamp_parameter, locate_uniform, SplineError,
};

/// A tensor-product B-spline surface
/// `S(u, v) = Σ_i Σ_j N_{i,p}(u) N_{j,q}(v) P_ij`, `(u, v) ∈ [0, 1]²`, on clamped uniform
/// knot vectors in both directions.
///
/// The `nu × nv` control net is stored row-major, `P_ij` at index `i * nv + j` (`i` along
/// `u`, `j` along `v`). The Bump-Surface is bi-quadratic ([`Self::biquadratic`]) with the
/// net's `(x, y)` at the Greville abscissae, so that `S(u, v) = (u, v, z(u, v))`.
///
/// [`Self::evaluate`] and [`Self::derivative`] run Piegl & Tiller's A2.2 and A2.3;
/// [`Self::evaluate_z`], the hot path, uses the basis functions of each span in power form,
/// computed once at construction.
#[derive(Debug, Clone, PartialEq)]
pub struct BSplineSurface {
    net: Vec<Point3<f64>>,
    nu: usize,
    nv: usize,
    degree_u: usize,
    degree_v: usize,
    knots_u: Vec<f64>,
    knots_v: Vec<f64>,
    bases_u: SpanBases,
    bases_v: SpanBases,
}

impl BSplineSurface {
    /// A surface of degrees `(degree_u, degree_v)` over the `nu × nv` control net `net`
    /// (row-major, `P_ij` at `i * nv + j`).
    ///
    /// # Errors
    /// [`SplineError::InvalidDegree`] if a degree is 0 or above [`MAX_DEGREE`],
    /// [`SplineError::NetSizeMismatch`] if `net.len() != nu * nv`,
    /// [`SplineError::TooFewControlPoints`] if `nu <= degree_u` or `nv <= degree_v`,
    /// [`SplineError::NonFiniteCoordinate`] if a coordinate is NaN or infinite.
    pub fn new(
        net: Vec<Point3<f64>>,
        nu: usize,
        nv: usize,
        degree_u: usize,
        degree_v: usize,
    ) -> Result<Self, SplineError> {
        check_degree("degree_u", degree_u)?;
        check_degree("degree_v", degree_v)?;
        if nu.checked_mul(nv) != Some(net.len()) {
            return Err(SplineError::NetSizeMismatch {
                nu,
                nv,
                got: net.len(),
            });
        }
        check_count("nu", "degree_u", nu, degree_u)?;
        check_count("nv", "degree_v", nv, degree_v)?;
        check_finite("net", net.iter().map(|p| p.coords.as_slice()))?;
        let knots_u = clamped_uniform_knots(nu, degree_u);
        let knots_v = clamped_uniform_knots(nv, degree_v);
        Ok(Self {
            bases_u: SpanBases::new(&knots_u, nu, degree_u),
            bases_v: SpanBases::new(&knots_v, nv, degree_v),
            knots_u,
            knots_v,
            net,
            nu,
            nv,
            degree_u,
            degree_v,
        })
    }

    /// A bi-quadratic surface, the Bump-Surface's degrees (see [`Self::new`]).
    ///
    /// # Errors
    /// As [`Self::new`].
    pub fn biquadratic(net: Vec<Point3<f64>>, nu: usize, nv: usize) -> Result<Self, SplineError> {
        Self::new(net, nu, nv, 2, 2)
    }

    /// The control net, row-major (`P_ij` at `i * nv + j`).
    pub fn net(&self) -> &[Point3<f64>] {
        &self.net
    }

    /// Control points along `u`.
    pub fn nu(&self) -> usize {
        self.nu
    }

    /// Control points along `v`.
    pub fn nv(&self) -> usize {
        self.nv
    }

    /// The degree along `u`.
    pub fn degree_u(&self) -> usize {
        self.degree_u
    }

    /// The degree along `v`.
    pub fn degree_v(&self) -> usize {
        self.degree_v
    }

    /// The knot vector along `u` (`nu + degree_u + 1` values).
    pub fn knots_u(&self) -> &[f64] {
        &self.knots_u
    }

    /// The knot vector along `v` (`nv + degree_v + 1` values).
    pub fn knots_v(&self) -> &[f64] {
        &self.knots_v
    }

    /// The Greville abscissae along `u`: where to put the net's `x` so that `S` reproduces
    /// `u` (linear precision).
    pub fn greville_u(&self) -> Vec<f64> {
        greville_abscissae(&self.knots_u, self.degree_u)
    }

    /// The Greville abscissae along `v` (see [`Self::greville_u`]).
    pub fn greville_v(&self) -> Vec<f64> {
        greville_abscissae(&self.knots_v, self.degree_v)
    }

    /// The point `S(u, v)`; `u` and `v` are clamped to `[0, 1]`.
    pub fn evaluate(&self, u: f64, v: f64) -> Point3<f64> {
        let (u, v) = (clamp_parameter(u), clamp_parameter(v));
        let (span_u, span_v) = self.spans(u, v);
        let basis_u = basis_funs(&self.knots_u, span_u, self.degree_u, u);
        let basis_v = basis_funs(&self.knots_v, span_v, self.degree_v, v);
        Point3::from(self.combine(span_u, span_v, &basis_u, &basis_v))
    }

    /// The partial derivative `∂^(du+dv) S / ∂u^du ∂v^dv` at `(u, v)` (clamped to
    /// `[0, 1]²`): zero when `du > degree_u` or `dv > degree_v`. On a knot line, where
    /// derivatives of the full degree jump, this is the derivative from above.
    pub fn derivative(&self, u: f64, v: f64, du: usize, dv: usize) -> Vector3<f64> {
        if du > self.degree_u || dv > self.degree_v {
            return Vector3::zeros();
        }
        let (u, v) = (clamp_parameter(u), clamp_parameter(v));
        let (span_u, span_v) = self.spans(u, v);
        let ders_u = ders_basis_funs(&self.knots_u, span_u, self.degree_u, u, du);
        let ders_v = ders_basis_funs(&self.knots_v, span_v, self.degree_v, v, dv);
        self.combine(span_u, span_v, &ders_u[du], &ders_v[dv])
    }

    /// The height `S(u, v).z` alone (`u`, `v` clamped to `[0, 1]`), the Bump-Surface's hot
    /// path: precomputed power-form basis functions (no division, no allocation) and an
    /// unrolled copy for the bi-quadratic case. It agrees with `evaluate(u, v).z` to
    /// rounding.
    #[inline]
    pub fn evaluate_z(&self, u: f64, v: f64) -> f64 {
        if self.degree_u == 2 && self.degree_v == 2 {
            self.z_of_degrees(2, 2, u, v)
        } else {
            self.z_of_degrees(self.degree_u, self.degree_v, u, v)
        }
    }

    /// The knot spans of `(u, v)`.
    fn spans(&self, u: f64, v: f64) -> (usize, usize) {
        (
            find_span(&self.knots_u, self.nu, self.degree_u, u),
            find_span(&self.knots_v, self.nv, self.degree_v, v),
        )
    }

    /// `Σ_i Σ_j weights_u[i] weights_v[j] P_{span_u - p + i, span_v - q + j}`.
    fn combine(
        &self,
        span_u: usize,
        span_v: usize,
        weights_u: &[f64],
        weights_v: &[f64],
    ) -> Vector3<f64> {
        let weights_v = &weights_v[..=self.degree_v];
        let mut sum = Vector3::zeros();
        for (i, &weight_u) in weights_u[..=self.degree_u].iter().enumerate() {
            let row = self.net_row(
                span_u - self.degree_u + i,
                span_v - self.degree_v,
                weights_v,
            );
            let row_sum = row
                .iter()
                .zip(weights_v)
                .fold(Vector3::zeros(), |acc, (point, &weight_v)| {
                    acc + point.coords * weight_v
                });
            sum += row_sum * weight_u;
        }
        sum
    }

    /// The control points `P_{i, first_j..}`, as many as `weights`.
    #[inline(always)]
    fn net_row(&self, i: usize, first_j: usize, weights: &[f64]) -> &[Point3<f64>] {
        &self.net[i * self.nv + first_j..][..weights.len()]
    }

    /// [`Self::evaluate_z`] for given degrees, inlined so that constant degrees unroll it.
    #[inline(always)]
    fn z_of_degrees(&self, p: usize, q: usize, u: f64, v: f64) -> f64 {
        let (first_i, basis_u) = self.bases_u.evaluate(p, u);
        let (first_j, basis_v) = self.bases_v.evaluate(q, v);
        let weights_v = &basis_v[..=q];
        let mut z = 0.0;
        for (i, &weight_u) in basis_u[..=p].iter().enumerate() {
            let row_z: f64 = self
                .net_row(first_i + i, first_j, weights_v)
                .iter()
                .zip(weights_v)
                .map(|(point, &weight_v)| point.z * weight_v)
                .sum();
            z += weight_u * row_z;
        }
        z
    }
}

/// The basis functions of every span of a clamped uniform knot vector in power form
/// ([`span_power_basis`]), so that evaluating them takes Horner's rule and no division.
#[derive(Debug, Clone, PartialEq)]
struct SpanBases {
    degree: usize,
    spans: usize,
    /// Span `k`'s coefficient of `x^e` in basis function `j` at index
    /// `(k (degree + 1) + j) (degree + 1) + e`.
    coefficients: Vec<f64>,
}

impl SpanBases {
    fn new(knots: &[f64], n_control: usize, degree: usize) -> Self {
        let mut coefficients = Vec::with_capacity((n_control - degree) * (degree + 1).pow(2));
        for span in degree..n_control {
            let powers = span_power_basis(knots, degree, span);
            for j in 0..=degree {
                coefficients.extend(powers[..=degree].iter().map(|row| row[j]));
            }
        }
        Self {
            degree,
            spans: n_control - degree,
            coefficients,
        }
    }

    /// The index of the first control point that is non-zero at `s` (clamped to
    /// `[0, 1]`), and the `degree + 1` basis functions there. `degree` is the bases' own,
    /// passed in so that a constant unrolls the loops.
    #[inline(always)]
    fn evaluate(&self, degree: usize, s: f64) -> (usize, BasisValues) {
        debug_assert_eq!(degree, self.degree);
        let (span, x) = locate_uniform(s, self.spans);
        let order = degree + 1;
        let span_coefficients = &self.coefficients[span * order * order..][..order * order];
        let mut values = [0.0; MAX_DEGREE + 1];
        for (j, value) in values.iter_mut().enumerate().take(order) {
            let polynomial = &span_coefficients[j * order..][..order];
            *value = polynomial[degree];
            for &coefficient in polynomial[..degree].iter().rev() {
                *value = *value * x + coefficient;
            }
        }
        (span, values)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A net with `(x, y)` at the Greville abscissae and a bumpy height.
    fn surface(nu: usize, nv: usize, degree_u: usize, degree_v: usize) -> BSplineSurface {
        let greville_u = greville_abscissae(&clamped_uniform_knots(nu, degree_u), degree_u);
        let greville_v = greville_abscissae(&clamped_uniform_knots(nv, degree_v), degree_v);
        let net = greville_u
            .iter()
            .enumerate()
            .flat_map(|(i, &x)| {
                greville_v.iter().enumerate().map(move |(j, &y)| {
                    Point3::new(x, y, ((i * 7 + j * 3) % 5) as f64 / 5.0 + 0.1 * x * y)
                })
            })
            .collect();
        BSplineSurface::new(net, nu, nv, degree_u, degree_v).unwrap()
    }

    fn grid() -> impl Iterator<Item = (f64, f64)> {
        (0..=40).flat_map(|i| (0..=40).map(move |j| (i as f64 / 40.0, j as f64 / 40.0)))
    }

    #[test]
    fn rejects_bad_input_naming_the_argument() {
        let net = || vec![Point3::origin(); 12];
        let error = BSplineSurface::biquadratic(net(), 3, 5).unwrap_err();
        assert_eq!(
            error.to_string(),
            "net: expected nu*nv = 3*5 points, got 12"
        );
        let error = BSplineSurface::biquadratic(net(), 6, 2).unwrap_err();
        assert_eq!(
            error.to_string(),
            "nv: need at least degree_v+1 = 3 points, got 2"
        );
        let error = BSplineSurface::new(net(), 4, 3, 9, 2).unwrap_err();
        assert_eq!(
            error.to_string(),
            "degree_u: must be between 1 and 7, got 9"
        );
        let mut bad = net();
        bad[7].z = f64::INFINITY;
        let error = BSplineSurface::biquadratic(bad, 4, 3).unwrap_err();
        assert_eq!(error.to_string(), "net[7].z: must be finite, got inf");
    }

    #[test]
    fn greville_net_reproduces_the_plane() {
        for (nu, nv, p, q) in [(12, 9, 2, 2), (7, 10, 3, 2), (5, 6, 1, 3)] {
            let s = surface(nu, nv, p, q);
            assert_eq!(s.greville_u().len(), nu);
            for (u, v) in grid() {
                let point = s.evaluate(u, v);
                assert!((point.x - u).abs() < 1e-14 && (point.y - v).abs() < 1e-14);
            }
        }
    }

    #[test]
    fn interpolates_the_corners() {
        let s = surface(8, 6, 2, 2);
        for (u, v, i, j) in [
            (0.0, 0.0, 0, 0),
            (1.0, 0.0, 7, 0),
            (0.0, 1.0, 0, 5),
            (1.0, 1.0, 7, 5),
        ] {
            assert!((s.evaluate(u, v) - s.net()[i * s.nv() + j]).norm() < 1e-15);
        }
    }

    #[test]
    fn evaluate_z_agrees_with_evaluate() {
        for (nu, nv, p, q) in [(12, 9, 2, 2), (7, 10, 3, 2), (5, 6, 1, 3)] {
            let s = surface(nu, nv, p, q);
            for (u, v) in grid() {
                assert!((s.evaluate_z(u, v) - s.evaluate(u, v).z).abs() < 1e-14);
            }
            assert_eq!(s.evaluate_z(-1.0, 2.0), s.evaluate_z(0.0, 1.0));
        }
    }

    #[test]
    fn derivatives_match_finite_differences() {
        let h = 1e-6;
        let s = surface(9, 8, 2, 3);
        // Parameters inside spans, away from the knot lines.
        for (u, v) in [(0.23, 0.61), (0.5, 0.07), (0.93, 0.88)] {
            assert_eq!(s.derivative(u, v, 0, 0), s.evaluate(u, v).coords);
            for du in 0..=2 {
                for dv in 0..=3 {
                    if du + dv == 0 {
                        continue;
                    }
                    let exact = s.derivative(u, v, du, dv);
                    let fd = if du > 0 {
                        (s.derivative(u + h, v, du - 1, dv) - s.derivative(u - h, v, du - 1, dv))
                            / (2.0 * h)
                    } else {
                        (s.derivative(u, v + h, du, dv - 1) - s.derivative(u, v - h, du, dv - 1))
                            / (2.0 * h)
                    };
                    let scale = exact.norm().max(1.0);
                    assert!((exact - fd).norm() < 1e-5 * scale, "du={du} dv={dv}");
                }
            }
            assert_eq!(s.derivative(u, v, 3, 0), Vector3::zeros());
            assert_eq!(s.derivative(u, v, 0, 4), Vector3::zeros());
        }
    }

    #[test]
    fn a_flat_net_gives_a_flat_surface() {
        let net = surface(10, 10, 2, 2)
            .net()
            .iter()
            .map(|p| Point3::new(p.x, p.y, 0.25))
            .collect();
        let s = BSplineSurface::biquadratic(net, 10, 10).unwrap();
        for (u, v) in grid() {
            assert!((s.evaluate_z(u, v) - 0.25).abs() < 1e-15);
            assert!(s.derivative(u, v, 1, 0).z.abs() < 1e-13);
        }
    }
}
