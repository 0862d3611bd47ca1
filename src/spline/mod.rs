//! Clamped uniform B-spline curves and surfaces, `f64` throughout, on the parameter
//! domain `[0, 1]`.
//!
//! The planner needs two kinds of spline (see docs/method.md §2B and §3):
//!
//! * a quadratic [`BSplineCurve`] in the plane, the global path, whose interior control
//!   points are the genes of the genetic algorithm. It is evaluated once per candidate,
//!   so the operations a candidate costs ([`BSplineCurve::max_curvature`],
//!   [`BSplineCurve::resample_into`]) are allocation-free.
//! * a bi-quadratic [`BSplineSurface`], the Bump-Surface, whose control net is the grid
//!   of obstacle heights. [`BSplineSurface::evaluate_z`] is its hot path.
//!
//! Both use clamped uniform knot vectors (the curve interpolates its first and last
//! control points, so the path starts at the start and ends at the goal). The basis
//! functions follow Piegl & Tiller, *The NURBS Book* (2nd ed., Springer 1997):
//! [`basis::find_span`] is algorithm A2.1, [`basis::basis_funs`] A2.2 and
//! [`basis::ders_basis_funs`] A2.3. Basis values live in fixed-size stack arrays, which is
//! why the degree is capped at [`MAX_DEGREE`].

pub mod basis;
mod curve;
mod piece;
mod resample;
mod surface;

pub use basis::MAX_DEGREE;
pub use curve::BSplineCurve;
pub use piece::{QuadraticBasis, QuadraticPiece};
pub use resample::Resampled;
pub use surface::BSplineSurface;

/// Why a spline could not be built. Each message names the offending argument and value.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SplineError {
    /// A degree is 0 or above [`MAX_DEGREE`].
    #[error("{argument}: must be between 1 and {max}, got {got}", max = MAX_DEGREE)]
    InvalidDegree {
        /// The argument's name (`degree`, `degree_u`, `degree_v`).
        argument: &'static str,
        /// The degree that was asked for.
        got: usize,
    },
    /// Fewer control points than a spline of that degree needs (`degree + 1`).
    #[error("{argument}: need at least {degree_name}+1 = {needed} points, got {got}")]
    TooFewControlPoints {
        /// The argument holding the count (`control_points`, `nu`, `nv`).
        argument: &'static str,
        /// The degree argument the minimum comes from.
        degree_name: &'static str,
        /// `degree + 1`.
        needed: usize,
        /// The number of control points given.
        got: usize,
    },
    /// The control net's length is not `nu * nv`.
    #[error("net: expected nu*nv = {nu}*{nv} points, got {got}")]
    NetSizeMismatch {
        /// Control points along `u`.
        nu: usize,
        /// Control points along `v`.
        nv: usize,
        /// The net's actual length.
        got: usize,
    },
    /// A control point has a NaN or infinite coordinate.
    #[error("{argument}[{index}].{axis}: must be finite, got {value}")]
    NonFiniteCoordinate {
        /// The argument holding the points (`control_points`, `net`).
        argument: &'static str,
        /// The point's index in it.
        index: usize,
        /// The coordinate's name (`x`, `y` or `z`).
        axis: char,
        /// The offending value.
        value: f64,
    },
}

/// Checks that `degree` is in `1..=MAX_DEGREE`: degree 0 has no Greville abscissae and no
/// curvature, and the stack arrays of [`basis`] hold at most `MAX_DEGREE + 1` values.
fn check_degree(argument: &'static str, degree: usize) -> Result<(), SplineError> {
    if (1..=MAX_DEGREE).contains(&degree) {
        Ok(())
    } else {
        Err(SplineError::InvalidDegree {
            argument,
            got: degree,
        })
    }
}

/// Checks that there are at least `degree + 1` control points (`count`).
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

/// Checks that every coordinate of every point is finite; `points` yields each point's
/// coordinates in `x, y, z` order.
fn check_finite<'a>(
    argument: &'static str,
    points: impl IntoIterator<Item = &'a [f64]>,
) -> Result<(), SplineError> {
    for (index, coordinates) in points.into_iter().enumerate() {
        if let Some((axis, &value)) = "xyz"
            .chars()
            .zip(coordinates)
            .find(|(_, value)| !value.is_finite())
        {
            return Err(SplineError::NonFiniteCoordinate {
                argument,
                index,
                axis,
                value,
            });
        }
    }
    Ok(())
}

/// Clamps a parameter into the domain `[0, 1]` (NaN stays NaN).
#[inline(always)]
fn clamp_parameter(s: f64) -> f64 {
    s.clamp(0.0, 1.0)
}

/// The span index `k` (among `spans` equal spans of `[0, 1]`) and local parameter
/// `x = s spans - k ∈ [0, 1]` of a parameter `s`, clamped to `[0, 1]`.
///
/// This is the power-form evaluations' O(1) span lookup. Near a knot it may pick the
/// neighbouring span (the knots `i / spans` and `s spans` round independently), which is
/// harmless: the two spans' polynomials agree there up to rounding, and so do their
/// derivatives below the degree.
#[inline(always)]
fn locate_uniform(s: f64, spans: usize) -> (usize, f64) {
    let scaled = clamp_parameter(s) * spans as f64;
    let span = (scaled as usize).min(spans - 1);
    (span, scaled - span as f64)
}
