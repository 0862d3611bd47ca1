//! B-spline basis functions (Piegl & Tiller, *The NURBS Book*, chapter 2) on clamped
//! knot vectors.
//!
//! Everything here works on any non-decreasing knot vector `t_0..t_{n+p}` of a degree-`p`
//! spline with `n` control points, whose valid spans are `[t_p, t_n]`; the splines of this
//! module always use [`clamped_uniform_knots`]. Results are returned in fixed-size arrays
//! of `MAX_DEGREE + 1` entries so that no evaluation allocates, and the quadratic case
//! (the planner's) is compiled as its own unrolled copy.

/// The highest supported degree. The basis arrays below have `MAX_DEGREE + 1` entries, so
/// that evaluation needs no heap; 7 is far above anything a path or a surface needs (the
/// planner uses 2).
pub const MAX_DEGREE: usize = 7;

/// The `degree + 1` basis functions that can be non-zero on a span: entry `j` is
/// `N_{span - degree + j}`. Entries past `degree` are zero.
pub type BasisValues = [f64; MAX_DEGREE + 1];

/// Derivatives of the basis functions of a span: `ders[k][j]` is the `k`-th derivative of
/// `N_{span - degree + j}`. Rows past the requested order (or past the degree, where every
/// derivative vanishes) are zero.
pub type BasisDerivatives = [[f64; MAX_DEGREE + 1]; MAX_DEGREE + 1];

/// Coefficients of the basis functions of one span as polynomials in the span's local
/// parameter: `coefficients[e][j]` is the coefficient of `x^e` in
/// `N_{span - degree + j}(t_span + x (t_{span+1} - t_span))`, `x ∈ [0, 1]`.
pub type PowerBasis = [[f64; MAX_DEGREE + 1]; MAX_DEGREE + 1];

/// The clamped uniform knot vector of a spline with `n_control` control points:
/// `degree + 1` zeros, the interior knots `i / (n_control - degree)` for
/// `i = 1..n_control - degree`, and `degree + 1` ones (`n_control + degree + 1` knots).
///
/// Clamping (end knots of multiplicity `degree + 1`) makes the spline interpolate its first
/// and last control points; uniform interior knots make every span cover the same
/// parameter length. This is the knot vector scipy builds with
/// `np.r_[[0]*p, np.linspace(0, 1, n-p+1), [1]*p]` (interior knots may differ by one ulp,
/// as `linspace` multiplies by a rounded step where this divides).
///
/// # Panics
/// If `n_control <= degree`: such a spline has no span.
pub fn clamped_uniform_knots(n_control: usize, degree: usize) -> Vec<f64> {
    assert!(
        n_control > degree,
        "n_control: need at least degree+1 = {} points, got {n_control}",
        degree + 1
    );
    let spans = n_control - degree;
    let mut knots = Vec::with_capacity(n_control + degree + 1);
    knots.extend(std::iter::repeat_n(0.0, degree + 1));
    knots.extend((1..spans).map(|i| i as f64 / spans as f64));
    knots.extend(std::iter::repeat_n(1.0, degree + 1));
    knots
}

/// The knot span containing `s`: the index `i` in `degree..n_control` with
/// `t_i <= s < t_{i+1}` (Piegl & Tiller, algorithm A2.1 FindSpan).
///
/// As in A2.1, the end of the domain `s = t_{n_control}` maps to the last span, so that the
/// spline can be evaluated at `s = 1`; parameters beyond the domain map to the first or
/// last span (and NaN to the first). Instead of starting A2.1's bisection blindly, the span
/// is first guessed as if the interior knots were uniform, which is exact (so O(1)) for
/// [`clamped_uniform_knots`]; the bisection only runs when the guess is wrong.
///
/// # Panics
/// If `knots` is shorter than `n_control + degree + 1`.
#[inline]
pub fn find_span(knots: &[f64], n_control: usize, degree: usize, s: f64) -> usize {
    let last = n_control - 1;
    let (start, end) = (knots[degree], knots[n_control]);
    if s >= end {
        return last;
    }
    if s <= start || s.is_nan() {
        return degree;
    }
    let spans = (n_control - degree) as f64;
    let guess = (degree + ((s - start) / (end - start) * spans) as usize).min(last);
    if knots[guess] <= s && s < knots[guess + 1] {
        return guess;
    }
    degree + knots[degree + 1..=last].partition_point(|&knot| knot <= s)
}

/// The non-zero basis functions of degree `degree` at `s` on span `span` (Piegl & Tiller,
/// algorithm A2.2 BasisFuns). `span` must come from [`find_span`].
///
/// # Panics
/// If `degree > MAX_DEGREE` or `span` is out of range for `knots`.
#[inline]
pub fn basis_funs(knots: &[f64], span: usize, degree: usize, s: f64) -> BasisValues {
    assert_supported(degree);
    if degree == 2 {
        basis_funs_of_degree(knots, span, 2, s)
    } else {
        basis_funs_of_degree(knots, span, degree, s)
    }
}

/// The non-zero basis functions and their derivatives up to order `n_ders` at `s` on span
/// `span` (Piegl & Tiller, algorithm A2.3 DersBasisFuns). Orders above `degree` are zero.
///
/// # Panics
/// If `degree > MAX_DEGREE` or `span` is out of range for `knots`.
#[inline]
pub fn ders_basis_funs(
    knots: &[f64],
    span: usize,
    degree: usize,
    s: f64,
    n_ders: usize,
) -> BasisDerivatives {
    assert_supported(degree);
    if degree == 2 {
        ders_basis_funs_of_degree(knots, span, 2, s, n_ders)
    } else {
        ders_basis_funs_of_degree(knots, span, degree, s, n_ders)
    }
}

/// The basis functions of span `span` (from [`find_span`]) as polynomials in the local
/// parameter `x = (s - t_span) / (t_{span+1} - t_span)`.
///
/// Evaluating a spline through these (Horner's rule, no division) is several times faster
/// than A2.2/A2.3 at every call, so the hot paths precompute them once per span.
///
/// For degree 2 they come in closed form from the span's Bezier points (the decomposition
/// that Piegl & Tiller's A5.6 DecomposeCurve does by knot insertion). By blossoming, the
/// control points are `P_j = b(t_{j+1}, t_{j+2})` and the Bezier points of span `i` are
/// `b(t_i, t_i)`, `b(t_i, t_{i+1}) = P_{i-1}` and `b(t_{i+1}, t_{i+1})`; the blossom `b` is
/// affine in each argument, so with `λ = (t_i - t_{i-1}) / (t_{i+1} - t_{i-1})` and
/// `μ = (t_{i+2} - t_{i+1}) / (t_{i+2} - t_i)` the end points are
/// `(1-λ) P_{i-2} + λ P_{i-1}` and `μ P_{i-1} + (1-μ) P_i`. Hence `N_{i-2} = (1-λ)(1-x)²`,
/// `N_i = (1-μ) x²` and `N_{i-1} = 1 - N_{i-2} - N_i`. (On uniform knots `λ = μ = 1/2`:
/// the Bezier end points are the midpoints of the control polygon's legs, except at the
/// clamped ends, where `λ = 0` or `μ = 0`.) Other degrees use the Taylor expansion at the span's start,
/// `N^(e)(t_span) w^e / e!` with `w` the span's width, from A2.3.
///
/// # Panics
/// If `degree > MAX_DEGREE` or `span` is out of range for `knots`.
pub fn span_power_basis(knots: &[f64], degree: usize, span: usize) -> PowerBasis {
    if degree == 2 {
        return quadratic_power_basis(knots, span);
    }
    let mut coefficients = ders_basis_funs(knots, span, degree, knots[span], degree);
    let width = knots[span + 1] - knots[span];
    let mut factor = 1.0;
    for (e, row) in coefficients.iter_mut().enumerate().skip(1) {
        factor *= width / e as f64;
        for value in row.iter_mut() {
            *value *= factor;
        }
    }
    coefficients
}

/// The Greville abscissae `g_i = (t_{i+1} + ... + t_{i+degree}) / degree` of a knot vector,
/// one per control point.
///
/// Placing control points at `(g_i, ...)` makes a spline reproduce that coordinate exactly
/// (linear precision), which is how the Bump-Surface keeps its flat parts an isometric
/// copy of the plane.
///
/// # Panics
/// If `degree == 0` or `knots.len() <= degree`.
pub fn greville_abscissae(knots: &[f64], degree: usize) -> Vec<f64> {
    assert!(degree > 0, "degree: must be at least 1, got 0");
    let n_control = knots.len() - degree - 1;
    (0..n_control)
        .map(|i| knots[i + 1..=i + degree].iter().sum::<f64>() / degree as f64)
        .collect()
}

/// Panics if the stack arrays cannot hold a basis of this degree.
fn assert_supported(degree: usize) {
    assert!(
        degree <= MAX_DEGREE,
        "degree: must be at most {MAX_DEGREE}, got {degree}"
    );
}

/// The closed form of [`span_power_basis`] for degree 2.
fn quadratic_power_basis(knots: &[f64], span: usize) -> PowerBasis {
    let [before, start, end, after] = [span - 1, span, span + 1, span + 2].map(|i| knots[i]);
    let lambda = (start - before) / (end - before);
    let mu = (after - end) / (after - start);
    let mut coefficients = [[0.0; MAX_DEGREE + 1]; MAX_DEGREE + 1];
    coefficients[0][..3].copy_from_slice(&[1.0 - lambda, lambda, 0.0]);
    coefficients[1][..3].copy_from_slice(&[-2.0 * (1.0 - lambda), 2.0 * (1.0 - lambda), 0.0]);
    coefficients[2][..3].copy_from_slice(&[1.0 - lambda, lambda + mu - 2.0, 1.0 - mu]);
    coefficients
}

/// A2.2, inlined so that a constant `degree` unrolls it.
#[inline(always)]
fn basis_funs_of_degree(knots: &[f64], span: usize, degree: usize, s: f64) -> BasisValues {
    let mut n = [0.0; MAX_DEGREE + 1];
    let mut left = [0.0; MAX_DEGREE + 1];
    let mut right = [0.0; MAX_DEGREE + 1];
    n[0] = 1.0;
    for j in 1..=degree {
        left[j] = s - knots[span + 1 - j];
        right[j] = knots[span + j] - s;
        let mut saved = 0.0;
        for r in 0..j {
            let temp = n[r] / (right[r + 1] + left[j - r]);
            n[r] = saved + right[r + 1] * temp;
            saved = left[j - r] * temp;
        }
        n[j] = saved;
    }
    n
}

/// A2.3, inlined so that a constant `degree` unrolls it. `ndu` holds the basis functions
/// of every degree up to `degree` (upper triangle) and the knot differences (lower
/// triangle); `a` holds two rows of the coefficients of the derivative recurrence.
#[inline(always)]
fn ders_basis_funs_of_degree(
    knots: &[f64],
    span: usize,
    degree: usize,
    s: f64,
    n_ders: usize,
) -> BasisDerivatives {
    let p = degree;
    let n_ders = n_ders.min(p);
    let mut ndu = [[0.0; MAX_DEGREE + 1]; MAX_DEGREE + 1];
    let mut left = [0.0; MAX_DEGREE + 1];
    let mut right = [0.0; MAX_DEGREE + 1];
    ndu[0][0] = 1.0;
    for j in 1..=p {
        left[j] = s - knots[span + 1 - j];
        right[j] = knots[span + j] - s;
        let mut saved = 0.0;
        for r in 0..j {
            ndu[j][r] = right[r + 1] + left[j - r];
            let temp = ndu[r][j - 1] / ndu[j][r];
            ndu[r][j] = saved + right[r + 1] * temp;
            saved = left[j - r] * temp;
        }
        ndu[j][j] = saved;
    }

    let mut ders = [[0.0; MAX_DEGREE + 1]; MAX_DEGREE + 1];
    for (j, row) in ndu.iter().enumerate().take(p + 1) {
        ders[0][j] = row[p];
    }
    let mut a = [[0.0; MAX_DEGREE + 1]; 2];
    for r in 0..=p {
        let (mut s1, mut s2) = (0, 1);
        a[0][0] = 1.0;
        for k in 1..=n_ders {
            let pk = p - k;
            let mut d = 0.0;
            if r >= k {
                a[s2][0] = a[s1][0] / ndu[pk + 1][r - k];
                d = a[s2][0] * ndu[r - k][pk];
            }
            // A2.3's j1 = (r - k >= -1 ? 1 : k - r) and j2 = (r - 1 <= pk ? k - 1 : p - r).
            let j1 = if r + 1 >= k { 1 } else { k - r };
            let j2 = if r <= pk + 1 { k - 1 } else { p - r };
            for j in j1..=j2 {
                let rkj = r + j - k;
                a[s2][j] = (a[s1][j] - a[s1][j - 1]) / ndu[pk + 1][rkj];
                d += a[s2][j] * ndu[rkj][pk];
            }
            if r <= pk {
                a[s2][k] = -a[s1][k - 1] / ndu[pk + 1][r];
                d += a[s2][k] * ndu[r][pk];
            }
            ders[k][r] = d;
            std::mem::swap(&mut s1, &mut s2);
        }
    }

    // Scale row k by p! / (p - k)!.
    let mut factor = 1.0;
    for (k, row) in ders.iter_mut().enumerate().take(n_ders + 1).skip(1) {
        factor *= (p + 1 - k) as f64;
        for value in &mut row[..=p] {
            *value *= factor;
        }
    }
    ders
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Cox-de Boor recursion, straight from the definition, as an independent reference.
    fn cox_de_boor(knots: &[f64], i: usize, degree: usize, s: f64, n_control: usize) -> f64 {
        if degree == 0 {
            let in_span = knots[i] <= s && s < knots[i + 1];
            // The closed end of the domain belongs to the last non-empty span.
            let at_end = s == knots[n_control] && i == n_control - 1;
            return if in_span || at_end { 1.0 } else { 0.0 };
        }
        let ratio = |num: f64, den: f64| if den == 0.0 { 0.0 } else { num / den };
        ratio(s - knots[i], knots[i + degree] - knots[i])
            * cox_de_boor(knots, i, degree - 1, s, n_control)
            + ratio(
                knots[i + degree + 1] - s,
                knots[i + degree + 1] - knots[i + 1],
            ) * cox_de_boor(knots, i + 1, degree - 1, s, n_control)
    }

    fn samples() -> impl Iterator<Item = f64> {
        (0..=200).map(|k| k as f64 / 200.0)
    }

    #[test]
    fn knots_are_clamped_and_uniform() {
        assert_eq!(
            clamped_uniform_knots(5, 2),
            vec![0.0, 0.0, 0.0, 1.0 / 3.0, 2.0 / 3.0, 1.0, 1.0, 1.0]
        );
        assert_eq!(clamped_uniform_knots(3, 2), vec![0., 0., 0., 1., 1., 1.]);
        assert_eq!(
            clamped_uniform_knots(4, 1),
            vec![0., 0., 1. / 3., 2. / 3., 1., 1.]
        );
    }

    #[test]
    fn find_span_brackets_the_parameter() {
        for (n, p) in [(8, 2), (3, 2), (10, 3), (9, 7), (4, 1)] {
            let knots = clamped_uniform_knots(n, p);
            for s in samples() {
                let span = find_span(&knots, n, p, s);
                assert!((p..n).contains(&span));
                assert!(knots[span] <= s);
                assert!(s < knots[span + 1] || (s == 1.0 && span == n - 1));
            }
            assert_eq!(find_span(&knots, n, p, -0.5), p);
            assert_eq!(find_span(&knots, n, p, 1.5), n - 1);
            // On an interior knot, the span is the one that starts there.
            if n > p + 1 {
                assert_eq!(find_span(&knots, n, p, knots[p + 1]), p + 1);
            }
        }
    }

    #[test]
    fn find_span_works_on_non_uniform_knots() {
        let knots = [0., 0., 0., 0.1, 0.15, 0.9, 1., 1., 1.];
        for s in samples() {
            let span = find_span(&knots, 6, 2, s);
            assert!(knots[span] <= s && (s < knots[span + 1] || span == 5));
        }
    }

    #[test]
    fn basis_matches_cox_de_boor_and_sums_to_one() {
        for p in 1..=MAX_DEGREE {
            let n = p + 4;
            let knots = clamped_uniform_knots(n, p);
            for s in samples() {
                let span = find_span(&knots, n, p, s);
                let values = basis_funs(&knots, span, p, s);
                assert!((values.iter().sum::<f64>() - 1.0).abs() < 1e-14);
                assert!(values[p + 1..].iter().all(|&v| v == 0.0));
                for (j, &value) in values[..=p].iter().enumerate() {
                    let reference = cox_de_boor(&knots, span - p + j, p, s, n);
                    assert!((value - reference).abs() < 1e-13, "p={p} s={s} j={j}");
                }
            }
        }
    }

    #[test]
    fn derivatives_match_finite_differences_and_sum_to_zero() {
        let h = 1e-6;
        for p in 1..=MAX_DEGREE {
            let n = p + 3;
            let knots = clamped_uniform_knots(n, p);
            // Mid-span parameters, where every derivative is smooth.
            for s in (0..n - p).map(|k| (k as f64 + 0.37) / (n - p) as f64) {
                let span = find_span(&knots, n, p, s);
                let ders = ders_basis_funs(&knots, span, p, s, MAX_DEGREE);
                let plus = ders_basis_funs(&knots, span, p, s + h, MAX_DEGREE);
                let minus = ders_basis_funs(&knots, span, p, s - h, MAX_DEGREE);
                assert_eq!(ders[0], basis_funs(&knots, span, p, s));
                for k in 1..=MAX_DEGREE {
                    let scale = ders[k].iter().map(|d| d.abs()).fold(1.0, f64::max);
                    assert!(ders[k].iter().sum::<f64>().abs() < 1e-10 * scale);
                    for j in 0..=p {
                        let fd = (plus[k - 1][j] - minus[k - 1][j]) / (2.0 * h);
                        let expected = if k > p { 0.0 } else { fd };
                        assert!(
                            (ders[k][j] - expected).abs() < 1e-5 * scale,
                            "p={p} k={k} j={j}: {} vs {expected}",
                            ders[k][j]
                        );
                    }
                }
            }
        }
    }

    #[test]
    fn requested_orders_only_are_filled() {
        let knots = clamped_uniform_knots(6, 3);
        let span = find_span(&knots, 6, 3, 0.4);
        let ders = ders_basis_funs(&knots, span, 3, 0.4, 1);
        assert!(ders[1].iter().any(|&d| d != 0.0));
        assert!(ders[2..].iter().flatten().all(|&d| d == 0.0));
    }

    #[test]
    fn power_basis_reproduces_the_basis_functions() {
        let non_uniform = [0., 0., 0., 0.1, 0.15, 0.9, 1., 1., 1.];
        let cases = (1..=MAX_DEGREE)
            .map(|p| (clamped_uniform_knots(p + 3, p), p + 3, p))
            .chain([(non_uniform.to_vec(), 6, 2)]);
        for (knots, n, p) in cases {
            for span in p..n {
                let powers = span_power_basis(&knots, p, span);
                let (start, end) = (knots[span], knots[span + 1]);
                for x in [0.0, 0.3, 0.7, 1.0] {
                    let s = start + x * (end - start);
                    let expected = basis_funs(&knots, span, p, s);
                    for j in 0..=p {
                        let value: f64 = (0..=p).map(|e| powers[e][j] * x.powi(e as i32)).sum();
                        assert!((value - expected[j]).abs() < 1e-13, "p={p} span={span}");
                    }
                }
            }
        }
    }

    #[test]
    fn greville_abscissae_average_the_knots() {
        let knots = clamped_uniform_knots(5, 2);
        let g = greville_abscissae(&knots, 2);
        let expected = [0.0, 1.0 / 6.0, 0.5, 5.0 / 6.0, 1.0];
        assert_eq!(g.len(), 5);
        for (a, b) in g.iter().zip(expected) {
            assert!((a - b).abs() < 1e-15);
        }
    }
}
