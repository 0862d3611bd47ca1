//! Tensor-product clamped uniform B-spline surfaces: the Bump-Surface.

use nalgebra::{Point3, Vector3};

use super::basis::{
    basis_funs, clamped_uniform_knots, ders_basis_funs, find_span, greville_abscissae,
};
use super::{check_degree, check_finite, clamp_parameter, SplineError};

/// A tensor-product B-spline surface
/// `S(u, v) = Σ_i Σ_j N_{i,p}(u) N_{j,q}(v) P_ij`, `(u, v) ∈ [0, 1]²`, on clamped uniform
/// knot vectors in both directions.
///
/// The `nu × nv` control net is stored row-major, `P_ij` at index `i * nv + j` (`i` along
/// `u`, `j` along `v`). The Bump-Surface is bi-quadratic ([`Self::biquadratic`]) with the
/// net's `(x, y)` at the Greville abscissae, so that `S(u, v) = (u, v, z(u, v))`.
#[derive(Debug, Clone, PartialEq)]
pub struct BSplineSurface {
    net: Vec<Point3<f64>>,
    nu: usize,
    nv: usize,
    degree_u: usize,
    degree_v: usize,
    knots_u: Vec<f64>,
    knots_v: Vec<f64>,
}

impl BSplineSurface {
    /// A surface of degrees `(degree_u, degree_v)` over the `nu × nv` control net `net`
    /// (row-major, `P_ij` at `i * nv + j`).
    ///
    /// # Errors
    /// [`SplineError::InvalidDegree`] if a degree is 0 or above
    /// [`MAX_DEGREE`](super::MAX_DEGREE), [`SplineError::NetSizeMismatch`] if
    /// `net.len() != nu * nv`, [`SplineError::TooFewControlPoints`] if `nu <= degree_u` or
    /// `nv <= degree_v`, [`SplineError::NonFiniteCoordinate`] if a coordinate is NaN or
    /// infinite.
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
        Ok(Self {
            knots_u: clamped_uniform_knots(nu, degree_u),
            knots_v: clamped_uniform_knots(nv, degree_v),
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

    /// The height `S(u, v).z` alone, the Bump-Surface's hot path: no allocation, and an
    /// unrolled copy for the bi-quadratic case.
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
        let mut sum = Vector3::zeros();
        for (i, &weight_u) in weights_u[..=self.degree_u].iter().enumerate() {
            let row = self.net_row(span_u - self.degree_u + i, span_v, self.degree_v);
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

    /// The `degree_v + 1` control points `P_{i, span_v - degree_v ..= span_v}`.
    #[inline(always)]
    fn net_row(&self, i: usize, span_v: usize, degree_v: usize) -> &[Point3<f64>] {
        let start = i * self.nv + span_v - degree_v;
        &self.net[start..=start + degree_v]
    }

    /// [`Self::evaluate_z`] for given degrees, inlined so that constant degrees unroll it.
    #[inline(always)]
    fn z_of_degrees(&self, p: usize, q: usize, u: f64, v: f64) -> f64 {
        let (u, v) = (clamp_parameter(u), clamp_parameter(v));
        let span_u = find_span(&self.knots_u, self.nu, p, u);
        let span_v = find_span(&self.knots_v, self.nv, q, v);
        let basis_u = basis_funs(&self.knots_u, span_u, p, u);
        let basis_v = basis_funs(&self.knots_v, span_v, q, v);
        let mut z = 0.0;
        for (i, &weight_u) in basis_u[..=p].iter().enumerate() {
            let row = self.net_row(span_u - p + i, span_v, q);
            let row_z: f64 = row
                .iter()
                .zip(&basis_v[..=q])
                .map(|(point, &weight_v)| point.z * weight_v)
                .sum();
            z += weight_u * row_z;
        }
        z
    }
}

/// Checks that a direction has at least `degree + 1` control points.
fn check_count(
    argument: &'static str,
    degree_name: &'static str,
    count: usize,
    degree: usize,
) -> Result<(), SplineError> {
    if count > degree {
        Ok(())
    } else {
        Err(SplineError::TooFewControlPoints {
            argument,
            degree_name,
            needed: degree + 1,
            got: count,
        })
    }
}
