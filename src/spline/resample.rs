//! Resampling a curve into points joined by equal chords: the planner's `C_1 … C_Np`
//! (docs/method.md §3), whose second differences over the squared chord estimate the
//! curvature.

use nalgebra::{Point2, Vector2};

use super::curve::BSplineCurve;

/// Points on a curve joined by equal chords, as [`BSplineCurve::resample`] returns them.
///
/// Start from [`Resampled::default`] and pass the same value to
/// [`BSplineCurve::resample_into`] again and again: its buffers are reused.
#[derive(Debug, Clone, Default)]
pub struct Resampled {
    /// Curve parameters of the points, increasing from 0 to 1.
    pub params: Vec<f64>,
    /// The points `C(params[j])`, from `C(0)` to `C(1)`.
    pub points: Vec<Point2<f64>>,
    /// The derivatives `C'(params[j])`, whose directions are the headings along the curve
    /// (they come with the points at no extra cost).
    pub tangents: Vec<Vector2<f64>>,
    /// The common straight-line distance between consecutive points (their mean).
    pub chord: f64,
    /// Working memory of the solvers, kept so that it is not reallocated.
    scratch: Scratch,
}

#[derive(Debug, Clone, Default)]
struct Scratch {
    /// The arc-length table that places the initial points.
    arc_table: Vec<ArcNode>,
    /// Newton's forward-elimination coefficients `(a_j, b_j)` of `δs_j = a_j + b_j Δ²`.
    elimination: Vec<(f64, f64)>,
    /// The dense grid of the marching fallback.
    grid: Vec<Sample>,
}

/// Pieces per knot span of the arc-length table that places the initial points.
const ARC_TABLE_PIECES_PER_SPAN: usize = 4;
/// Relative spread of the chords (longest minus shortest, over the chord) accepted as
/// equal...
const CHORD_TOLERANCE: f64 = 1e-10;
/// ...plus this many machine epsilons of the largest coordinate, the rounding error of an
/// evaluated point (which dominates for curves far from the origin).
const ROUNDING_EPSILONS: f64 = 32.0;
/// Newton passes before the marching fallback takes over.
const NEWTON_MAX_PASSES: usize = 12;
/// Grid nodes of the marching fallback: at least this many per knot span...
const GRID_NODES_PER_SPAN: usize = 32;
/// ...and per chord.
const GRID_NODES_PER_CHORD: usize = 8;
/// Trial chords the marching fallback may try.
const MARCH_MAX_TRIALS: usize = 200;
/// The marching fallback decides that its trial chords straddle a jump of the march's end
/// point, not a root, when both their residuals still exceed this although the chords are
/// so close that the residuals around a root would be ten times smaller.
const JUMP_RESIDUAL: f64 = 0.05;
/// Iterations of the safeguarded Newton method that locates one crossing.
const CROSSING_MAX_ITERATIONS: usize = 100;

impl BSplineCurve {
    /// `n` points on the curve, from `C(0)` to `C(1)`, joined by equal chords (straight
    /// segments), with increasing parameters. See [`Self::resample_into`].
    ///
    /// # Panics
    /// If `n < 2`.
    pub fn resample(&self, n: usize) -> Resampled {
        let mut resampled = Resampled::default();
        self.resample_into(n, &mut resampled);
        resampled
    }

    /// Like [`Self::resample`], but into `out`, whose buffers are reused: no allocation
    /// once they have grown to `n`.
    ///
    /// The points start at uniform arc length, from a Gauss-Lobatto arc-length table.
    /// Newton's method then solves the `n - 1` equations `|C(s_{j+1}) - C(s_j)|² = Δ²` for
    /// the `n - 2` interior parameters and `Δ²` together: the Jacobian is bidiagonal plus
    /// one column, so a step costs one pass over the points, and steps are shortened where
    /// needed to keep the parameters increasing. It stops when the chords agree to 1e-10
    /// relative (or to the rounding error of the coordinates, if larger: points far from
    /// the origin); from uniform arc length that takes 3 or 4 passes for a drivable path.
    ///
    /// Where the curve turns sharply within a chord (near a cusp, where a chord can be
    /// perpendicular to the curve at its end), the equations degenerate and Newton's method
    /// can fail. A slower march takes over then: for a trial chord, each point is the first
    /// one past the previous at that distance, and the chord is adjusted until the last
    /// point lands on `C(1)`. It is exact too, unless the curve folds back within a chord,
    /// where an exact solution may not exist; then every chord but the last is equal.
    /// A curve of zero length gives uniform parameters and chord 0.
    ///
    /// # Panics
    /// If `n < 2`.
    pub fn resample_into(&self, n: usize, out: &mut Resampled) {
        assert!(n >= 2, "n: need at least 2 points, got {n}");
        let Resampled {
            params,
            points,
            tangents,
            chord,
            scratch,
        } = out;
        self.fill_arc_table(&mut scratch.arc_table);
        let length = scratch.arc_table[scratch.arc_table.len() - 1].length;
        params.clear();
        if length > 0.0 {
            params_at_uniform_arc_length(&scratch.arc_table, n, params);
        } else {
            params.extend((0..n).map(|j| j as f64 / (n - 1) as f64));
        }
        points.resize(n, Point2::origin());
        tangents.resize(n, Vector2::zeros());
        let mut samples = Samples {
            params,
            points,
            tangents,
        };
        if length == 0.0 {
            for j in 0..n {
                samples.set(j, self.sample(samples.params[j]));
            }
            *chord = 0.0;
            return;
        }
        let rounding = ROUNDING_EPSILONS * f64::EPSILON * self.coordinate_scale();
        scratch.elimination.resize(n, (0.0, 0.0));
        *chord = self
            .newton_equal_chords(&mut samples, &mut scratch.elimination, rounding)
            .unwrap_or_else(|| self.march_equal_chords(&mut samples, &mut scratch.grid));
    }

    /// Fills `table` with the arc length and speed at `ARC_TABLE_PIECES_PER_SPAN` pieces
    /// per span, integrating each piece by the 5-point Gauss-Lobatto rule (exact for
    /// degree 7), whose end nodes are shared between pieces and give the speeds.
    fn fill_arc_table(&self, table: &mut Vec<ArcNode>) {
        let speed = |s: f64| self.point_and_tangent(s).1.norm();
        let inner_node = (3.0_f64 / 7.0).sqrt();
        let pieces = ARC_TABLE_PIECES_PER_SPAN * self.span_count();
        let mut node = ArcNode {
            s: 0.0,
            length: 0.0,
            speed: speed(0.0),
        };
        table.clear();
        table.push(node);
        for k in 1..=pieces {
            let end = k as f64 / pieces as f64;
            let (mid, half) = (0.5 * (node.s + end), 0.5 * (end - node.s));
            let end_speed = speed(end);
            let weighted = (node.speed + end_speed) / 10.0
                + (speed(mid - half * inner_node) + speed(mid + half * inner_node)) * 49.0 / 90.0
                + speed(mid) * 32.0 / 45.0;
            node = ArcNode {
                s: end,
                length: node.length + half * weighted,
                speed: end_speed,
            };
            table.push(node);
        }
    }

    /// Newton's method on the equal-chord equations, from the initial parameters. Fills
    /// in the samples and returns the chord, or `None` if it has not converged within
    /// `NEWTON_MAX_PASSES` passes.
    fn newton_equal_chords(
        &self,
        samples: &mut Samples,
        elimination: &mut [(f64, f64)],
        rounding: f64,
    ) -> Option<f64> {
        for _ in 0..NEWTON_MAX_PASSES {
            let pass = self.chord_pass(samples, elimination);
            if pass.spread <= CHORD_TOLERANCE * pass.mean_chord + rounding {
                return Some(pass.mean_chord);
            }
            if !take_newton_step(samples.params, elimination, pass.chord_squared) {
                return None;
            }
        }
        None
    }

    /// One pass of Newton's method: evaluates the points, measures the chords, and runs
    /// the forward elimination of the Newton system.
    ///
    /// With `d_j = C(s_{j+1}) - C(s_j)`, `α_j = 2 d_j·C'(s_j)` and `β_j = 2 d_j·C'(s_{j+1})`,
    /// the linearised equations are `|d_j|² - α_j δs_j + β_j δs_{j+1} = Δ²`, with
    /// `δs_0 = δs_{n-1} = 0` and the new `Δ²` itself as unknown. Forward elimination writes
    /// `δs_j = a_j + b_j Δ²` into `elimination`, and the last equation gives `Δ²`.
    fn chord_pass(&self, samples: &mut Samples, elimination: &mut [(f64, f64)]) -> ChordPass {
        let n = samples.params.len();
        let mut previous = self.sample(samples.params[0]);
        samples.set(0, previous);
        let mut coefficients = (0.0, 0.0);
        elimination[0] = coefficients;
        let (mut shortest, mut longest, mut total) = (f64::INFINITY, 0.0_f64, 0.0);
        let mut chord_squared = f64::NAN;
        for (j, entry) in elimination.iter_mut().enumerate().skip(1) {
            let current = self.sample(samples.params[j]);
            samples.set(j, current);
            let difference = current.point - previous.point;
            let squared = difference.norm_squared();
            let length = squared.sqrt();
            shortest = shortest.min(length);
            longest = longest.max(length);
            total += length;
            let alpha = 2.0 * difference.dot(&previous.tangent);
            let beta = 2.0 * difference.dot(&current.tangent);
            let (a, b) = coefficients;
            if j < n - 1 {
                // A reciprocal, off the recurrence's critical path, rather than a division.
                let inverse_beta = beta.recip();
                coefficients = (
                    (alpha * a - squared) * inverse_beta,
                    (1.0 + alpha * b) * inverse_beta,
                );
                *entry = coefficients;
            } else {
                chord_squared = (squared - alpha * a) / (1.0 + alpha * b);
            }
            previous = current;
        }
        ChordPass {
            mean_chord: total / (n - 1) as f64,
            spread: longest - shortest,
            chord_squared,
        }
    }

    /// Equal chords by marching, for the curves where Newton's method fails.
    ///
    /// For a trial chord `Δ`, each point is the first one past the previous at distance
    /// `Δ` from it (bracketed on a dense grid, then located by a safeguarded Newton
    /// method), and `Δ` is adjusted by the Illinois method on the residual of
    /// [`Self::march`] until the last point lands on `C(1)`. `Δ` starts bracketed by 0 and
    /// the control polygon's length over `n - 1`: the curve is no longer than its control
    /// polygon and chords are shorter than arcs, so no march with a longer chord completes.
    ///
    /// Where the curve folds back within a chord, the march's end point jumps as `Δ`
    /// grows past the value at which a first crossing vanishes, and there may be no exact
    /// solution. The search then stops at the jump, keeping the march that falls one point
    /// short (its last chord to `C(1)` is shorter than the others) or, if the jump skips
    /// more than one point, the longest complete one (its last point moved to `C(1)`).
    fn march_equal_chords(&self, samples: &mut Samples, grid: &mut Vec<Sample>) -> f64 {
        let n = samples.params.len();
        self.fill_grid(grid, n);
        let polygon_length: f64 = self
            .control_points()
            .windows(2)
            .map(|w| (w[1] - w[0]).norm())
            .sum();
        let bound = polygon_length / (n - 1) as f64 * (1.0 + 1e-9);
        let mut short = Trial::new(0.0, f64::INFINITY);
        let mut long = Trial::new(bound, self.march(bound, grid, samples));
        let mut last_was_short = None;
        for _ in 0..MARCH_MAX_TRIALS {
            let width = long.chord - short.chord;
            // Near a continuous root the residuals are about (n - 1) width / chord.
            let stalled_at_jump = (n - 1) as f64 * width <= 0.1 * JUMP_RESIDUAL * long.chord
                && short.residual.min(-long.residual) > JUMP_RESIDUAL;
            if width <= 4.0 * f64::EPSILON * long.chord || stalled_at_jump || short.residual == 0.0
            {
                break;
            }
            let chord = if short.residual.is_finite() {
                Trial::false_position(&short, &long)
            } else {
                0.5 * (short.chord + long.chord)
            };
            let trial = Trial::new(chord, self.march(chord, grid, samples));
            let is_short = trial.residual >= 0.0;
            if is_short {
                short = trial;
                if last_was_short == Some(true) {
                    long.weight *= 0.5;
                }
            } else {
                long = trial;
                if last_was_short == Some(false) {
                    short.weight *= 0.5;
                }
            }
            last_was_short = Some(is_short);
        }
        let chosen = if short.residual != 0.0 && long.residual > -1.0 {
            long
        } else {
            short
        };
        self.march(chosen.chord, grid, samples);
        samples.set(n - 1, grid[grid.len() - 1]);
        let points = &samples.points;
        points.windows(2).map(|w| (w[1] - w[0]).norm()).sum::<f64>() / (n - 1) as f64
    }

    /// Fills `grid` with samples at uniform parameters, fine enough for
    /// [`next_crossing`] to bracket each crossing on its own.
    fn fill_grid(&self, grid: &mut Vec<Sample>, n: usize) {
        let intervals =
            (GRID_NODES_PER_SPAN * self.span_count()).max(GRID_NODES_PER_CHORD * (n - 1));
        grid.clear();
        grid.extend((0..=intervals).map(|k| self.sample(k as f64 / intervals as f64)));
    }

    /// `C` and `C'` at `s`.
    fn sample(&self, s: f64) -> Sample {
        let (point, tangent) = self.point_and_tangent(s);
        Sample { s, point, tangent }
    }

    /// Marches `n - 1` chords of length `chord` from `C(0)`, writing the `n` samples (or as
    /// many as it reaches), and returns a residual that is positive when `chord` is too short, negative
    /// when too long, and 0 when the last point is `C(1)`: the parameter still left after
    /// the last point, in units of the chord (`(1 - s) |C'(s)| / chord`), or, for a march
    /// that stops `m` points short, `|C(1) - last point| / chord - m`. Both measure the
    /// curve left over in chords, so the residual is continuous where the march is.
    fn march(&self, chord: f64, grid: &[Sample], samples: &mut Samples) -> f64 {
        let n = samples.params.len();
        let mut current = grid[0];
        samples.set(0, current);
        let mut cursor = 1;
        for j in 1..n {
            let Some(next) = next_crossing(self, grid, &mut cursor, &current, chord) else {
                let end = grid[grid.len() - 1].point;
                return (end - current.point).norm() / chord - (n - j) as f64;
            };
            current = next;
            samples.set(j, current);
        }
        (1.0 - current.s) * current.tangent.norm() / chord
    }
}

/// A point of the curve with its parameter and tangent.
#[derive(Debug, Clone, Copy)]
struct Sample {
    s: f64,
    point: Point2<f64>,
    tangent: Vector2<f64>,
}

/// The output buffers of a [`Resampled`] (all of length `n`), as the solvers write them.
struct Samples<'a> {
    params: &'a mut [f64],
    points: &'a mut [Point2<f64>],
    tangents: &'a mut [Vector2<f64>],
}

impl Samples<'_> {
    fn set(&mut self, j: usize, sample: Sample) {
        self.params[j] = sample.s;
        self.points[j] = sample.point;
        self.tangents[j] = sample.tangent;
    }
}

/// The first point past `from` at distance `chord` from it, if any. The first grid node
/// from `cursor` on that is at least that far brackets it with the node before (`cursor`
/// is left there), and [`locate_crossing`] refines it.
fn next_crossing(
    curve: &BSplineCurve,
    grid: &[Sample],
    cursor: &mut usize,
    from: &Sample,
    chord: f64,
) -> Option<Sample> {
    let mut inside = from.s;
    let chord_squared = chord * chord;
    while let Some(node) = grid.get(*cursor) {
        if (node.point - from.point).norm_squared() >= chord_squared {
            return Some(locate_crossing(curve, from.point, chord, inside, *node));
        }
        inside = node.s;
        *cursor += 1;
    }
    None
}

/// The root of `f(s) = |C(s) - origin| - chord` in `[inside, outside.s]`, where
/// `f(inside) < 0 <= f(outside.s)`, by Newton's method (`f' = C'·(C - origin) / |C - origin|`)
/// kept inside the shrinking bracket by bisection steps.
fn locate_crossing(
    curve: &BSplineCurve,
    origin: Point2<f64>,
    chord: f64,
    inside: f64,
    outside: Sample,
) -> Sample {
    let (mut low, mut high) = (inside, outside.s);
    let mut current = outside;
    for _ in 0..CROSSING_MAX_ITERATIONS {
        let offset = current.point - origin;
        let distance = offset.norm();
        let excess = distance - chord;
        if excess >= 0.0 {
            high = current.s;
        } else {
            low = current.s;
        }
        let step = excess * distance / offset.dot(&current.tangent);
        if excess == 0.0 || step.abs() <= 2.0 * f64::EPSILON * current.s {
            break;
        }
        let newton = current.s - step;
        let next = if newton > low && newton < high {
            newton
        } else {
            0.5 * (low + high)
        };
        current = curve.sample(next);
    }
    current
}

/// A trial chord of the marching fallback and the residual of its march.
#[derive(Debug, Clone, Copy)]
struct Trial {
    chord: f64,
    residual: f64,
    /// The Illinois method's down-weighting of a residual kept for too long.
    weight: f64,
}

impl Trial {
    fn new(chord: f64, residual: f64) -> Self {
        Self {
            chord,
            residual,
            weight: 1.0,
        }
    }

    /// The false-position estimate of the root between a short and a long trial, or the
    /// midpoint if it falls outside.
    fn false_position(short: &Self, long: &Self) -> f64 {
        let (fs, fl) = (short.residual * short.weight, long.residual * long.weight);
        let chord = (short.chord * fl - long.chord * fs) / (fl - fs);
        if chord > short.chord && chord < long.chord {
            chord
        } else {
            0.5 * (short.chord + long.chord)
        }
    }
}

/// What one [`BSplineCurve::chord_pass`] measured.
struct ChordPass {
    mean_chord: f64,
    /// Longest minus shortest chord.
    spread: f64,
    /// Newton's next iterate for `Δ²`.
    chord_squared: f64,
}

/// Applies the Newton step `δs_j = a_j + b_j Δ²` to the interior parameters, shortened if
/// needed so that they stay increasing (to half the way to the first collision). Returns
/// false when the step is unusable: not finite, or too small to move any parameter.
fn take_newton_step(
    params: &mut [f64],
    elimination: &mut [(f64, f64)],
    chord_squared: f64,
) -> bool {
    let n = params.len();
    for entry in &mut elimination[1..n - 1] {
        entry.0 += entry.1 * chord_squared;
    }
    elimination[n - 1].0 = 0.0;
    let mut fraction = 1.0_f64;
    for j in 0..n - 1 {
        let closing = elimination[j].0 - elimination[j + 1].0;
        if !closing.is_finite() {
            return false;
        }
        let half_gap = 0.5 * (params[j + 1] - params[j]);
        if closing * fraction > half_gap {
            fraction = half_gap / closing;
        }
    }
    let mut moved = false;
    for (s, &(step, _)) in params[1..n - 1].iter_mut().zip(&elimination[1..n - 1]) {
        let next = *s + fraction * step;
        moved |= next != *s;
        *s = next;
    }
    moved
}

/// A node of the arc-length table.
#[derive(Debug, Clone, Copy)]
struct ArcNode {
    s: f64,
    /// Arc length from 0 to `s`.
    length: f64,
    /// `|C'(s)|`.
    speed: f64,
}

/// `n` parameters at uniform arc length, inverting the arc-length `table` (whose total must
/// be positive) by cubic Hermite interpolation of `s(L)` with slopes `ds/dL = 1 / speed`.
/// The slopes are capped at three times the secant's, which keeps the cubic increasing
/// (Fritsch & Carlson, SIAM J. Numer. Anal. 17, 1980) even where the speed vanishes.
fn params_at_uniform_arc_length(table: &[ArcNode], n: usize, params: &mut Vec<f64>) {
    let total = table[table.len() - 1].length;
    let target = |k: usize| total * k as f64 / (n - 1) as f64;
    params.clear();
    params.push(0.0);
    let mut k = 1;
    for piece in table.windows(2) {
        let (start, end) = (piece[0], piece[1]);
        if k == n - 1 {
            break;
        }
        if target(k) > end.length {
            continue;
        }
        // At least one target lies in (start.length, end.length], so `rise > 0`.
        let (rise, run) = (end.length - start.length, end.s - start.s);
        let inverse_rise = rise.recip();
        let slope_start = (rise / start.speed).min(3.0 * run);
        let slope_end = (rise / end.speed).min(3.0 * run);
        while k < n - 1 && target(k) <= end.length {
            let t = (target(k) - start.length) * inverse_rise;
            let (t2, t3) = (t * t, t * t * t);
            params.push(
                (2.0 * t3 - 3.0 * t2 + 1.0) * start.s
                    + (t3 - 2.0 * t2 + t) * slope_start
                    + (3.0 * t2 - 2.0 * t3) * end.s
                    + (t3 - t2) * slope_end,
            );
            k += 1;
        }
    }
    params.push(1.0);
}

#[cfg(test)]
mod tests {
    use super::*;

    fn curve(points: &[(f64, f64)], degree: usize) -> BSplineCurve {
        let points = points.iter().map(|&(x, y)| Point2::new(x, y)).collect();
        BSplineCurve::new(points, degree).unwrap()
    }

    const PATH: [(f64, f64); 8] = [
        (0.1, 0.1),
        (0.2, 0.12),
        (0.35, 0.3),
        (0.3, 0.5),
        (0.55, 0.6),
        (0.7, 0.55),
        (0.85, 0.75),
        (0.9, 0.9),
    ];

    /// A random-looking curve with a hairpin much narrower than a chord (curvature 4e5).
    const HAIRPIN: [(f64, f64); 8] = [
        (0.072_827_464_668_289_46, 0.104_698_518_247_693_77),
        (0.360_561_838_384_672_4, 0.183_209_985_265_041_1),
        (0.345_097_637_106_327_85, 0.194_490_966_849_812_46),
        (0.377_570_421_881_996_4, 0.402_646_340_247_677),
        (0.678_265_962_216_203_5, 0.408_427_267_083_432_24),
        (0.801_151_275_315_057_5, 0.781_281_885_353_977_2),
        (0.686_101_972_515_251_7, 0.759_399_546_681_784_8),
        (1.046_057_236_673_040_5, 0.822_545_197_808_813),
    ];

    /// The output buffers and the scratch of `resampled`, to call the solvers directly.
    fn parts(resampled: &mut Resampled) -> (Samples<'_>, &mut Scratch) {
        let Resampled {
            params,
            points,
            tangents,
            scratch,
            ..
        } = resampled;
        let samples = Samples {
            params,
            points,
            tangents,
        };
        (samples, scratch)
    }

    fn chords(resampled: &Resampled) -> Vec<f64> {
        resampled
            .points
            .windows(2)
            .map(|w| (w[1] - w[0]).norm())
            .collect()
    }

    /// Relative spread (longest minus shortest, over the chord) of some chords.
    fn spread(chords: &[f64], chord: f64) -> f64 {
        let longest = chords.iter().copied().fold(0.0, f64::max);
        let shortest = chords.iter().copied().fold(f64::INFINITY, f64::min);
        (longest - shortest) / chord
    }

    /// `n` points from C(0) to C(1) on the curve, with increasing parameters.
    fn assert_well_formed(c: &BSplineCurve, resampled: &Resampled, n: usize) {
        let (params, points) = (&resampled.params, &resampled.points);
        assert_eq!(
            (params.len(), points.len(), resampled.tangents.len()),
            (n, n, n)
        );
        assert_eq!((params[0], params[n - 1]), (0.0, 1.0));
        assert!(params.windows(2).all(|w| w[0] < w[1]));
        let tolerance = 1e-14 * c.coordinate_scale().max(1.0);
        for ((&s, point), tangent) in params.iter().zip(points).zip(&resampled.tangents) {
            assert!((point - c.evaluate(s)).norm() < tolerance);
            let expected = c.derivative(s, 1);
            assert!((tangent - expected).norm() < tolerance * expected.norm().max(1.0));
        }
    }

    #[test]
    fn resamples_a_path_into_equal_chords() {
        let c = curve(&PATH, 2);
        for n in [2, 3, 10, 64, 200] {
            let resampled = c.resample(n);
            assert_well_formed(&c, &resampled, n);
            let chords = chords(&resampled);
            assert!(spread(&chords, resampled.chord) <= 1e-10, "n = {n}");
            assert!((chords[0] - resampled.chord).abs() <= 1e-10 * resampled.chord);
        }
        let resampled = c.resample(2);
        assert!((resampled.chord - 0.8 * 2.0_f64.sqrt()).abs() < 1e-15);
    }

    #[test]
    fn resamples_other_degrees_and_far_from_the_origin() {
        let cubic = curve(&PATH, 3);
        let far: Vec<_> = PATH.iter().map(|&(x, y)| (1e4 + x, y - 2e4)).collect();
        let far = curve(&far, 2);
        for c in [cubic, far] {
            let resampled = c.resample(64);
            assert_well_formed(&c, &resampled, 64);
            let rounding = ROUNDING_EPSILONS * f64::EPSILON * c.coordinate_scale();
            let tolerance = CHORD_TOLERANCE + rounding / resampled.chord;
            assert!(spread(&chords(&resampled), resampled.chord) <= tolerance);
        }
    }

    #[test]
    fn reuses_its_buffers() {
        let c = curve(&PATH, 2);
        let mut resampled = Resampled::default();
        c.resample_into(64, &mut resampled);
        let buffers = (resampled.params.as_ptr(), resampled.points.as_ptr());
        curve(&HAIRPIN, 2).resample_into(64, &mut resampled);
        c.resample_into(64, &mut resampled);
        assert_eq!(
            (resampled.params.as_ptr(), resampled.points.as_ptr()),
            buffers
        );
        c.resample_into(10, &mut resampled);
        assert_eq!(resampled.points.len(), 10);
    }

    #[test]
    fn a_curve_of_zero_length_gives_uniform_parameters() {
        let c = curve(&[(1.0, 2.0); 4], 2);
        let resampled = c.resample(5);
        assert_eq!(resampled.params, [0.0, 0.25, 0.5, 0.75, 1.0]);
        assert_eq!(resampled.chord, 0.0);
        assert!(resampled
            .points
            .iter()
            .all(|p| (p - Point2::new(1.0, 2.0)).norm() < 1e-15));
    }

    #[test]
    fn initial_parameters_are_at_uniform_arc_length() {
        let c = curve(&PATH, 2);
        let mut table = Vec::new();
        c.fill_arc_table(&mut table);
        let total = table[table.len() - 1].length;
        assert!((total - c.length()).abs() < 1e-9 * total);
        let mut params = Vec::new();
        params_at_uniform_arc_length(&table, 11, &mut params);
        // Arc length between two parameters by the composite midpoint rule.
        let arc_length = |a: f64, b: f64| {
            let h = (b - a) / 1000.0;
            (0..1000)
                .map(|i| c.derivative(a + (i as f64 + 0.5) * h, 1).norm() * h)
                .sum::<f64>()
        };
        for pair in params.windows(2) {
            let piece = arc_length(pair[0], pair[1]);
            assert!((piece - total / 10.0).abs() < 1e-4 * total);
        }
    }

    #[test]
    fn marching_agrees_with_newton_where_both_work() {
        let c = curve(&PATH, 2);
        let newton = c.resample(64);
        let mut marched = Resampled::default();
        c.resample_into(64, &mut marched);
        let (mut samples, scratch) = parts(&mut marched);
        let chord = c.march_equal_chords(&mut samples, &mut scratch.grid);
        assert!((chord - newton.chord).abs() < 1e-12 * chord);
        assert!(spread(&chords(&marched), chord) < 1e-10);
        for (a, b) in marched.params.iter().zip(&newton.params) {
            assert!((a - b).abs() < 1e-9);
        }
    }

    #[test]
    fn a_hairpin_narrower_than_a_chord_falls_back_to_marching() {
        let c = curve(&HAIRPIN, 2);
        let n = 64;
        let mut resampled = Resampled::default();
        c.resample_into(n, &mut resampled);
        assert_well_formed(&c, &resampled, n);
        // Every chord but the last is equal; the last absorbs the jump.
        let chords = chords(&resampled);
        assert!(spread(&chords[..n - 2], chords[0]) < 1e-10);
        assert!(chords[n - 2] > 0.0);

        // Newton's method alone does not converge here.
        let (mut samples, scratch) = parts(&mut resampled);
        c.fill_arc_table(&mut scratch.arc_table);
        let mut params = Vec::new();
        params_at_uniform_arc_length(&scratch.arc_table, n, &mut params);
        samples.params.copy_from_slice(&params);
        let found = c.newton_equal_chords(&mut samples, &mut scratch.elimination, 0.0);
        assert_eq!(found, None);
    }

    #[test]
    fn hermite_inversion_stays_increasing_where_the_speed_vanishes() {
        let table = [
            ArcNode {
                s: 0.0,
                length: 0.0,
                speed: 0.0,
            },
            ArcNode {
                s: 0.5,
                length: 1.0,
                speed: 0.0,
            },
            ArcNode {
                s: 1.0,
                length: 1.5,
                speed: 10.0,
            },
        ];
        let mut params = Vec::new();
        params_at_uniform_arc_length(&table, 50, &mut params);
        assert!(params.windows(2).all(|w| w[0] < w[1]));
    }
}
