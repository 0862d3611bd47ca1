//! Scoring a candidate path (ALGORITHM.md section 3, paper eqs. 4-6).
//!
//! The curve is resampled into `Np` points joined by equal chords. At every sample the
//! robot's rectangle is placed with its heading along the tangent and its clearance
//! measured; the points are lifted onto the Bump-Surface and the length of that surfaced
//! polyline is the objective. The curvature constraint uses the exact maximum curvature of
//! the whole curve (closed form for a quadratic B-spline), so "drivable" holds everywhere,
//! not only at the samples; the paper's second-difference estimate
//! `‖C_{j-1} - 2C_j + C_{j+1}‖ / Δ²` is reported beside it.

use parry2d_f64::na::Point2;
use serde::Serialize;

use crate::geometry::Pose2;
use crate::spline::{BSplineCurve, Resampled};
use crate::world::World;
use crate::{Error, Result};

/// Consecutive samples are at most this fraction of the robot's smaller side apart when
/// `samples` is automatic, so consecutive footprints always overlap.
pub const AUTO_SPACING: f64 = 0.8;
/// Bounds of the automatic sample count.
pub const AUTO_SAMPLES: (usize, usize) = (16, 4096);

/// The constraints a path must meet.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PathLimits {
    /// Largest curvature, `tan(max_steer) / wheelbase` (1 / world units).
    pub max_curvature: f64,
    /// Smallest clearance of the footprint at every sample (world units).
    pub d_safe: f64,
}

/// The figures of one candidate path (world units).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Evaluation {
    /// Arc length of the planar curve.
    pub length: f64,
    /// Length of the samples lifted onto the Bump-Surface: the objective.
    pub surface_length: f64,
    /// Exact maximum curvature over the whole curve.
    pub max_curvature: f64,
    /// The paper's estimate, `max_j ‖C_{j-1} - 2C_j + C_{j+1}‖ / Δ²` over the samples.
    pub max_curvature_discrete: f64,
    /// Smallest clearance over the samples. When the evaluation ran with a cutoff (inside
    /// the genetic algorithm) values above `d_safe` are reported as `d_safe`.
    pub min_clearance: f64,
    /// How far the curvature bound is exceeded, relative: `max(0, κ / κmax - 1)`.
    pub curvature_excess: f64,
    /// The largest shortfall of clearance below `d_safe` over the samples.
    pub clearance_shortfall: f64,
    /// How many samples are closer than `d_safe`.
    pub clearance_violations: usize,
    /// Number of samples `Np`.
    pub samples: usize,
    /// The equal chord between consecutive samples.
    pub sample_spacing: f64,
    /// Whether both constraints hold.
    pub feasible: bool,
}

impl Evaluation {
    /// The number that orders infeasible candidates: surface length grown by the
    /// violations (the relative curvature excess plus the mean clearance shortfall in
    /// units of `d_ref`). Smaller is better.
    pub fn penalised_length(&self, mean_shortfall: f64, d_ref: f64) -> f64 {
        self.surface_length * (1.0 + self.curvature_excess + mean_shortfall / d_ref)
    }
}

/// The per-sample figures of a path, for results and plots.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct PathSamples {
    /// Curve parameter of each sample.
    pub params: Vec<f64>,
    /// Pose of each sample, heading along the tangent.
    pub poses: Vec<Pose2>,
    /// Exact curvature at each sample.
    pub curvature: Vec<f64>,
    /// Clearance at each sample (virtual obstacles included).
    pub clearance: Vec<f64>,
    /// Height of the Bump-Surface under each sample.
    pub height: Vec<f64>,
}

/// Reusable buffers, one per worker thread.
#[derive(Debug, Default)]
pub struct Scratch {
    resampled: Resampled,
}

/// Scores control polygons in one world under one set of limits.
#[derive(Debug, Clone)]
pub struct PathEvaluator<'w> {
    world: &'w World,
    limits: PathLimits,
    samples: Option<usize>,
}

impl<'w> PathEvaluator<'w> {
    /// An evaluator; `samples` fixes `Np`, `None` chooses it per path (see
    /// [`AUTO_SPACING`]).
    pub fn new(world: &'w World, limits: PathLimits, samples: Option<usize>) -> Self {
        PathEvaluator {
            world,
            limits,
            samples,
        }
    }

    /// The world.
    pub fn world(&self) -> &'w World {
        self.world
    }

    /// The limits.
    pub fn limits(&self) -> &PathLimits {
        &self.limits
    }

    /// `Np` for a control polygon: fixed, or enough that consecutive samples are at most
    /// [`AUTO_SPACING`] of the robot's smaller side apart (the polygon's length bounds the
    /// curve's, so the bound holds whatever the curve's shape).
    pub fn sample_count(&self, polygon: &[Point2<f64>]) -> usize {
        self.samples.unwrap_or_else(|| {
            let fp = self.world.footprint();
            let spacing = AUTO_SPACING * fp.width.min(fp.length);
            let length: f64 = polygon.windows(2).map(|w| (w[1] - w[0]).norm()).sum();
            let n = (length / spacing).ceil() as usize + 1;
            n.clamp(AUTO_SAMPLES.0, AUTO_SAMPLES.1)
        })
    }

    /// Scores a control polygon (world units) for the genetic algorithm: clearances are
    /// measured only up to `d_safe`, which decides feasibility and the shortfall exactly
    /// at a fraction of the cost. Returns the figures and the mean clearance shortfall.
    pub fn evaluate_fast(
        &self,
        control_points: &[Point2<f64>],
        scratch: &mut Scratch,
    ) -> Result<(Evaluation, f64)> {
        self.run(control_points, scratch, self.limits.d_safe, None)
    }

    /// Scores a control polygon (world units) with every per-sample figure, clearances
    /// measured in full.
    pub fn evaluate(&self, control_points: &[Point2<f64>]) -> Result<(Evaluation, PathSamples)> {
        let mut samples = PathSamples::default();
        let (evaluation, _) = self.run(
            control_points,
            &mut Scratch::default(),
            f64::INFINITY,
            Some(&mut samples),
        )?;
        Ok((evaluation, samples))
    }

    fn run(
        &self,
        control_points: &[Point2<f64>],
        scratch: &mut Scratch,
        cutoff: f64,
        mut detail: Option<&mut PathSamples>,
    ) -> Result<(Evaluation, f64)> {
        let curve = BSplineCurve::new(control_points.to_vec(), 2)
            .map_err(|e| Error::argument("control_points", e))?;
        let n = self.sample_count(control_points);
        curve.resample_into(n, &mut scratch.resampled);
        let resampled = &scratch.resampled;
        let chord = resampled.chord;
        let (max_curvature, _) = curve.max_curvature();
        let normalization = self.world.normalization();
        let bump = self.world.bump_surface();
        let d_safe = self.limits.d_safe;

        let mut surface_length = 0.0;
        let mut previous: Option<(Point2<f64>, f64)> = None;
        let mut min_clearance = f64::INFINITY;
        let (mut shortfall_max, mut shortfall_sum, mut violations) = (0.0_f64, 0.0, 0usize);
        let mut max_discrete = 0.0_f64;
        for (j, (&s, p)) in resampled.params.iter().zip(&resampled.points).enumerate() {
            let tangent = curve.derivative(s, 1);
            let pose = Pose2::new(p.x, p.y, tangent.y.atan2(tangent.x));
            let clearance = self.world.clearance_below(&pose, true, cutoff);
            min_clearance = min_clearance.min(clearance);
            if clearance < d_safe {
                violations += 1;
                shortfall_sum += d_safe - clearance;
                shortfall_max = shortfall_max.max(d_safe - clearance);
            }
            let unit = normalization.to_unit(p);
            let z = bump.height(unit.x, unit.y);
            if let Some((u0, z0)) = previous {
                surface_length += ((unit - u0).norm_squared() + (z - z0) * (z - z0)).sqrt();
            }
            previous = Some((unit, z));
            if j > 0 && j + 1 < n {
                let second = resampled.points[j - 1].coords - 2.0 * p.coords
                    + resampled.points[j + 1].coords;
                max_discrete = max_discrete.max(second.norm() / (chord * chord));
            }
            if let Some(d) = detail.as_deref_mut() {
                d.params.push(s);
                d.poses.push(pose);
                d.curvature.push(curve.curvature(s));
                d.clearance.push(clearance);
                d.height.push(z);
            }
        }
        let curvature_excess = (max_curvature / self.limits.max_curvature - 1.0).max(0.0);
        let evaluation = Evaluation {
            length: curve.length(),
            surface_length: surface_length * normalization.scale,
            max_curvature,
            max_curvature_discrete: max_discrete,
            min_clearance,
            curvature_excess,
            clearance_shortfall: shortfall_max,
            clearance_violations: violations,
            samples: n,
            sample_spacing: chord,
            feasible: curvature_excess == 0.0 && violations == 0,
        };
        Ok((evaluation, shortfall_sum / n as f64))
    }
}
