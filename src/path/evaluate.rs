//! Scoring a candidate path (ALGORITHM.md section 3, paper eqs. 4-6).
//!
//! The curve is resampled into `Np` points joined by equal chords. At every sample the
//! robot's rectangle is placed with its heading along the tangent and its clearance
//! measured; the points are lifted onto the Bump-Surface and the length of that surfaced
//! polyline is the objective. The curvature constraint uses the exact maximum curvature of
//! the whole curve (closed form for a quadratic B-spline), so "drivable" holds everywhere,
//! not only at the samples; the paper's second-difference estimate
//! `‖C_{j-1} - 2C_j + C_{j+1}‖ / Δ²` is reported beside it.

use parry2d_f64::na::{Point2, Vector2};
use serde::Serialize;
use serde_json::{json, Value};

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
    /// Length of the path lifted onto the Bump-Surface: the planar length plus what the
    /// bumps add between consecutive samples. The objective.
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

/// A control polygon with everything its evaluation found: what a planner returns and
/// what [`PathEvaluator::evaluate_path`] gives for a path from anywhere else.
#[derive(Debug, Clone, PartialEq)]
pub struct EvaluatedPath {
    /// The control polygon (world units).
    pub control_points: Vec<Point2<f64>>,
    /// The scalar figures.
    pub evaluation: Evaluation,
    /// The per-sample figures.
    pub samples: PathSamples,
    /// The bounds it was held to.
    pub limits: PathLimits,
}

impl EvaluatedPath {
    /// The path as JSON (arrays as nested lists).
    pub fn to_value(&self) -> Value {
        let e = &self.evaluation;
        let s = &self.samples;
        json!({
            "feasible": e.feasible,
            "length": e.length,
            "surface_length": e.surface_length,
            "max_curvature": e.max_curvature,
            "max_curvature_discrete": e.max_curvature_discrete,
            "min_clearance": e.min_clearance,
            "violations": {
                "curvature_excess": e.curvature_excess,
                "clearance_shortfall": e.clearance_shortfall,
                "clearance_samples": e.clearance_violations,
            },
            "curvature_limit": self.limits.max_curvature,
            "d_safe": self.limits.d_safe,
            "samples": e.samples,
            "sample_spacing": e.sample_spacing,
            "control_points": self.control_points.iter().map(|p| [p.x, p.y]).collect::<Vec<_>>(),
            "poses": s.poses.iter().map(|p| [p.x, p.y, p.theta]).collect::<Vec<_>>(),
            "curvature": s.curvature,
            "clearance": s.clearance,
        })
    }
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
    pub fn evaluate_path(&self, control_points: &[Point2<f64>]) -> Result<EvaluatedPath> {
        let mut samples = PathSamples::default();
        let (evaluation, _) = self.run(
            control_points,
            &mut Scratch::default(),
            f64::INFINITY,
            Some(&mut samples),
        )?;
        Ok(EvaluatedPath {
            control_points: control_points.to_vec(),
            evaluation,
            samples,
            limits: self.limits,
        })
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

        // The lift onto the surface adds `sqrt(c² + Δz²) - c` to each chord `c`.
        let mut lift_extra = 0.0;
        let mut previous: Option<(Point2<f64>, f64)> = None;
        let mut min_clearance = f64::INFINITY;
        let (mut shortfall_max, mut shortfall_sum, mut violations) = (0.0_f64, 0.0, 0usize);
        let mut max_discrete = 0.0_f64;
        let mut heading = Vector2::new(1.0, 0.0);
        for (j, ((&s, p), tangent)) in resampled
            .params
            .iter()
            .zip(&resampled.points)
            .zip(&resampled.tangents)
            .enumerate()
        {
            // Where control points coincide the tangent can vanish: keep the last heading.
            if tangent.norm() > 0.0 {
                heading = tangent / tangent.norm();
            }
            let clearance = self.world.clearance_at_heading(p, &heading, cutoff);
            min_clearance = min_clearance.min(clearance);
            if clearance < d_safe {
                violations += 1;
                shortfall_sum += d_safe - clearance;
                shortfall_max = shortfall_max.max(d_safe - clearance);
            }
            let unit = normalization.to_unit(p);
            let z = bump.height(unit.x, unit.y);
            if let Some((u0, z0)) = previous {
                let c2 = (unit - u0).norm_squared();
                lift_extra += (c2 + (z - z0) * (z - z0)).sqrt() - c2.sqrt();
            }
            previous = Some((unit, z));
            if j > 0 && j + 1 < n {
                let second = resampled.points[j - 1].coords - 2.0 * p.coords
                    + resampled.points[j + 1].coords;
                max_discrete = max_discrete.max(second.norm() / (chord * chord));
            }
            if let Some(d) = detail.as_deref_mut() {
                d.params.push(s);
                d.poses
                    .push(Pose2::new(p.x, p.y, heading.y.atan2(heading.x)));
                d.curvature.push(curve.curvature(s));
                d.clearance.push(clearance);
                d.height.push(z);
            }
        }
        let curvature_excess = (max_curvature / self.limits.max_curvature - 1.0).max(0.0);
        // The exact arc length costs a quadrature: only for detailed results; the genetic
        // algorithm uses the sampled polyline's, which ranks candidates the same way.
        let length = if detail.is_some() {
            curve.length()
        } else {
            chord * (n - 1) as f64
        };
        let evaluation = Evaluation {
            length,
            surface_length: length + lift_extra * normalization.scale,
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
