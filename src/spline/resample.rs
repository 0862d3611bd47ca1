//! Resampling a curve into points joined by equal chords: the planner's `C_1 … C_Np`
//! (ALGORITHM.md, section 3), whose second differences over the squared chord estimate the
//! curvature.

use nalgebra::Point2;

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
    /// `(s, C(s))` on the dense grid of the marching fallback.
    grid: Vec<(f64, Point2<f64>)>,
}

/// Pieces per knot span of the arc-length table that places the initial points.
const ARC_TABLE_PIECES_PER_SPAN: usize = 4;
/// Relative spread of the chords (longest minus shortest, over the chord) accepted as
/// equal...
const CHORD_TOLERANCE: f64 = 1e-10;
/// ...plus this many ulps of the largest coordinate, the rounding error of an evaluated
/// point (which dominates for curves far from the origin).
const ROUNDING_ULPS: f64 = 32.0;
/// Newton passes before the marching fallback takes over.
const NEWTON_MAX_PASSES: usize = 12;
/// Grid nodes of the marching fallback: at least this many per knot span...
const GRID_NODES_PER_SPAN: usize = 32;
/// ...and per chord.
const GRID_NODES_PER_CHORD: usize = 8;
/// Trial chords the marching fallback may try.
const MARCH_MAX_TRIALS: usize = 200;
/// The marching fallback stops at a jump of the march's end point when the trial chords
/// bracket it to this relative width...
const JUMP_WIDTH: f64 = 1e-9;
/// ...and both residuals still exceed this (they vanish at a continuous root).
const JUMP_RESIDUAL: f64 = 1e-3;
/// Iterations of the Illinois method that locates one crossing.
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
    /// The points start at uniform arc length (from a Gauss-Legendre arc-length table).
    /// Newton's method then solves the `n - 1` equations `|C(s_{j+1}) - C(s_j)|² = Δ²` for
    /// the `n - 2` interior parameters and `Δ²` together: the Jacobian is bidiagonal plus
    /// one column, so a step costs one pass over the points, and steps are shortened where
    /// needed to keep the parameters increasing. Where a turn is tighter than a chord the
    /// equations degenerate and Newton's method can fail; a robust march takes over there
    /// (see [`Self::march_equal_chords`]). Either way the chords come out equal to 1e-12
    /// relative, or to the rounding error of the coordinates when that is larger (points
    /// far from the origin). A curve of zero length gives uniform parameters and chord 0.
    ///
    /// # Panics
    /// If `n < 2`.
    pub fn resample_into(&self, n: usize, out: &mut Resampled) {
        assert!(n >= 2, "n: need at least 2 points, got {n}");
        let Resampled {
            params,
            points,
            chord,
            scratch,
        } = out;
        points.resize(n, Point2::origin());
        self.fill_arc_table(&mut scratch.arc_table);
        let length = scratch.arc_table[scratch.arc_table.len() - 1].length;
        if length == 0.0 {
            params.clear();
            params.extend((0..n).map(|j| j as f64 / (n - 1) as f64));
            for (point, &s) in points.iter_mut().zip(params.iter()) {
                *point = self.point_and_tangent(s).0;
            }
            *chord = 0.0;
            return;
        }
        params_at_uniform_arc_length(&scratch.arc_table, n, params);
        let rounding = ROUNDING_ULPS * f64::EPSILON * self.coordinate_scale();
        scratch.elimination.resize(n, (0.0, 0.0));
        *chord = self
            .newton_equal_chords(params, points, &mut scratch.elimination, rounding)
            .unwrap_or_else(|| { FALLBACKS.fetch_add(1, std::sync::atomic::Ordering::Relaxed); self.march_equal_chords(params, points, &mut scratch.grid) });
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

    /// Newton's method on the equal-chord equations, from the initial `params`. Fills
    /// `points` and returns the chord, or `None` if it has not converged within
    /// `NEWTON_MAX_PASSES` passes.
    fn newton_equal_chords(
        &self,
        params: &mut [f64],
        points: &mut [Point2<f64>],
        elimination: &mut [(f64, f64)],
        rounding: f64,
    ) -> Option<f64> {
        for _ in 0..NEWTON_MAX_PASSES {
            let pass = self.chord_pass(params, points, elimination);
            if pass.spread <= CHORD_TOLERANCE * pass.mean_chord + rounding {
                return Some(pass.mean_chord);
            }
            if !take_newton_step(params, elimination, pass.chord_squared) {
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
    fn chord_pass(
        &self,
        params: &[f64],
        points: &mut [Point2<f64>],
        elimination: &mut [(f64, f64)],
    ) -> ChordPass {
        let n = params.len();
        let (mut previous_point, mut previous_tangent) = self.point_and_tangent(params[0]);
        points[0] = previous_point;
        PASSES.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        let mut coefficients = (0.0, 0.0);
        elimination[0] = coefficients;
        let (mut shortest, mut longest, mut total) = (f64::INFINITY, 0.0_f64, 0.0);
        let mut chord_squared = f64::NAN;
        for j in 1..n {
            let (point, tangent) = self.point_and_tangent(params[j]);
            points[j] = point;
            let difference = point - previous_point;
            let squared = difference.norm_squared();
            let length = squared.sqrt();
            shortest = shortest.min(length);
            longest = longest.max(length);
            total += length;
            let alpha = 2.0 * difference.dot(&previous_tangent);
            let beta = 2.0 * difference.dot(&tangent);
            let (a, b) = coefficients;
            if j < n - 1 {
                // A reciprocal, off the recurrence's critical path, rather than a division.
                let inverse_beta = beta.recip();
                coefficients = (
                    (alpha * a - squared) * inverse_beta,
                    (1.0 + alpha * b) * inverse_beta,
                );
                elimination[j] = coefficients;
            } else {
                chord_squared = (squared - alpha * a) / (1.0 + alpha * b);
            }
            (previous_point, previous_tangent) = (point, tangent);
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
    /// `Δ` from it (bracketed on a dense grid, then located by the Illinois method), and
    /// `Δ` is adjusted until the last point lands on `C(1)`: by the Illinois method on the
    /// residual of [`Self::march`], bisecting while a march stops more than one point short.
    /// `Δ` starts bracketed by 0 and the control polygon's length over `n - 1`: the curve is
    /// no longer than its control polygon, and chords are shorter than arcs, so no march
    /// with a longer chord can complete.
    ///
    /// Where the march's end point jumps as `Δ` grows (a first crossing vanishes where the
    /// curve folds back within a chord), there may be no exact solution; the search stops
    /// at the jump, and the last chord comes out shorter than the others.
    fn march_equal_chords(
        &self,
        params: &mut Vec<f64>,
        points: &mut [Point2<f64>],
        grid: &mut Vec<(f64, Point2<f64>)>,
    ) -> f64 {
        let n = points.len();
        params.resize(n, 0.0);
        self.fill_grid(grid, n);
        let polygon_length: f64 = self
            .control_points()
            .windows(2)
            .map(|w| (w[1] - w[0]).norm())
            .sum();
        let bound = polygon_length / (n - 1) as f64 * (1.0 + 1e-9);
        let mut short = Trial::new(0.0, f64::INFINITY);
        let mut long = Trial::new(bound, self.march(bound, grid, params, points));
        let mut last_was_short = None;
        for _ in 0..MARCH_MAX_TRIALS {
            let width = long.chord - short.chord;
            let stalled_at_jump = width <= JUMP_WIDTH * long.chord
                && short.residual.min(-long.residual) > JUMP_RESIDUAL;
            if width <= 4.0 * f64::EPSILON * long.chord || stalled_at_jump || short.residual == 0.0
            {
                break;
            }
            let chord = if short.residual.is_finite() && long.residual > -1.0 {
                Trial::false_position(&short, &long)
            } else {
                0.5 * (short.chord + long.chord)
            };
            let trial = Trial::new(chord, self.march(chord, grid, params, points));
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
        // A march one point short ends with a shorter chord to C(1); otherwise the longest
        // complete march ends as near C(1) as the search got.
        let chosen = if short.residual != 0.0 && long.residual > -1.0 {
            long
        } else {
            short
        };
        self.march(chosen.chord, grid, params, points);
        params[n - 1] = 1.0;
        points[n - 1] = grid[grid.len() - 1].1;
        points.windows(2).map(|w| (w[1] - w[0]).norm()).sum::<f64>() / (n - 1) as f64
    }

    /// Fills `grid` with `(s, C(s))` at uniform parameters, fine enough for
    /// [`Self::next_crossing`] to bracket each crossing on its own.
    fn fill_grid(&self, grid: &mut Vec<(f64, Point2<f64>)>, n: usize) {
        let intervals = (GRID_NODES_PER_SPAN * self.span_count()).max(GRID_NODES_PER_CHORD * (n - 1));
        grid.clear();
        grid.extend((0..=intervals).map(|k| {
            let s = k as f64 / intervals as f64;
            (s, self.point_and_tangent(s).0)
        }));
    }

    /// Marches `points.len() - 1` chords of length `chord` from `C(0)`, writing the points
    /// reached, and returns a residual that is positive when `chord` is too short, negative
    /// when too long, and 0 when the last point is `C(1)`: the parameter still left after
    /// the last point, in units of the chord (`(1 - s) |C'(s)| / chord`), or, for a march
    /// that stops `m` points short, `|C(1) - last point| / chord - m`.
    fn march(
        &self,
        chord: f64,
        grid: &[(f64, Point2<f64>)],
        params: &mut [f64],
        points: &mut [Point2<f64>],
    ) -> f64 {
        let n = points.len();
        (params[0], points[0]) = grid[0];
        let mut cursor = 1;
        for j in 1..n {
            let Some((s, point)) =
                self.next_crossing(grid, &mut cursor, (params[j - 1], points[j - 1]), chord)
            else {
                let end = grid[grid.len() - 1].1;
                return (end - points[j - 1]).norm() / chord - (n - j) as f64;
            };
            (params[j], points[j]) = (s, point);
        }
        let (s, tangent) = (params[n - 1], self.point_and_tangent(params[n - 1]).1);
        (1.0 - s) * tangent.norm() / chord
    }

    /// The first parameter past `from = (s, C(s))` where the curve is `chord` away from
    /// `C(s)`, if any: the first grid node from `cursor` on that is at least that far
    /// brackets it with the node before, and the Illinois method locates it. `cursor`
    /// is left at that node, the first one past the crossing.
    fn next_crossing(
        &self,
        grid: &[(f64, Point2<f64>)],
        cursor: &mut usize,
        from: (f64, Point2<f64>),
        chord: f64,
    ) -> Option<(f64, Point2<f64>)> {
        let (origin_s, origin) = from;
        let mut inside = (origin_s, -chord);
        while let Some(&(s, point)) = grid.get(*cursor) {
            let excess = (point - origin).norm() - chord;
            if excess >= 0.0 {
                return Some(self.locate_crossing(origin, chord, inside, (s, excess, point)));
            }
            inside = (s, excess);
            *cursor += 1;
        }
        None
    }

    /// The Illinois method on `f(s) = |C(s) - origin| - chord` between `inside` (`f < 0`)
    /// and `outside` (`f >= 0`, with its point); returns the final outside point.
    fn locate_crossing(
        &self,
        origin: Point2<f64>,
        chord: f64,
        inside: (f64, f64),
        outside: (f64, f64, Point2<f64>),
    ) -> (f64, Point2<f64>) {
        let ((mut a, mut fa), (mut b, mut fb, mut point_b)) = (inside, outside);
        let mut last_moved_outside = None;
        for _ in 0..CROSSING_MAX_ITERATIONS {
            if fb == 0.0 || b - a <= f64::EPSILON * b {
                break;
            }
            let mut s = (a * fb - b * fa) / (fb - fa);
            if !(s > a && s < b) {
                s = 0.5 * (a + b);
            }
            let point = self.point_and_tangent(s).0;
            EVALS.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
            let f = (point - origin).norm() - chord;
            let moved_outside = f >= 0.0;
            if moved_outside {
                (b, fb, point_b) = (s, f, point);
                if last_moved_outside == Some(true) {
                    fa *= 0.5;
                }
            } else {
                (a, fa) = (s, f);
                if last_moved_outside == Some(false) {
                    fb *= 0.5;
                }
            }
            last_moved_outside = Some(moved_outside);
        }
        (b, point_b)
    }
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
fn take_newton_step(params: &mut [f64], elimination: &mut [(f64, f64)], chord_squared: f64) -> bool {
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
        if closing > 0.0 {
            fraction = fraction.min(0.5 * (params[j + 1] - params[j]) / closing);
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
/// The slopes are capped at three times the secant's (Fritsch & Carlson's condition), so
/// that the interpolant stays increasing even where the speed vanishes.
fn params_at_uniform_arc_length(table: &[ArcNode], n: usize, params: &mut Vec<f64>) {
    let total = table[table.len() - 1].length;
    params.clear();
    params.push(0.0);
    let mut piece = 1;
    for k in 1..n - 1 {
        let target = total * k as f64 / (n - 1) as f64;
        while table[piece].length < target {
            piece += 1;
        }
        let (start, end) = (table[piece - 1], table[piece]);
        let (rise, run) = (end.length - start.length, end.s - start.s);
        let t = (target - start.length) / rise;
        let slope_start = (rise / start.speed).min(3.0 * run);
        let slope_end = (rise / end.speed).min(3.0 * run);
        let (t2, t3) = (t * t, t * t * t);
        params.push(
            (2.0 * t3 - 3.0 * t2 + 1.0) * start.s
                + (t3 - 2.0 * t2 + t) * slope_start
                + (3.0 * t2 - 2.0 * t3) * end.s
                + (t3 - t2) * slope_end,
        );
    }
    params.push(1.0);
}

/// TEMP
pub static FALLBACKS: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);
/// TEMP
pub static PASSES: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);
/// TEMP
pub static EVALS: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);
