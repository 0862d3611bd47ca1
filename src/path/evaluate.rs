//! Scoring a candidate path (docs/method.md §3, paper eqs. 4-6).
//!
//! The curve is sampled piece by piece (a quadratic B-spline is one polynomial per knot
//! span), at parameters spaced so that consecutive samples are at most
//! [`AUTO_SPACING`] of the robot's smaller side apart along the curve. At every sample the
//! robot's rectangle is placed with its heading along the tangent; the points are lifted
//! onto the Bump-Surface and the length of that surfaced polyline is the objective.
//!
//! Both constraints hold on the whole curve, not only at the samples:
//! * curvature: the exact maximum over every piece, in closed form;
//! * clearance: certified between samples by the bound of [`certify`](super::certify):
//!   every stretch between two samples is shown to keep `d_safe`, halving it where the
//!   samples alone cannot show it. `min_clearance` is a lower bound for the whole curve.
//!
//! Inside the genetic algorithm ([`PathEvaluator::evaluate_fast`]) clearances are bounded
//! from the distance field first and measured exactly only where that cannot decide, and
//! stretches are halved at most [`SEARCH_DEPTH`] times: a sound screen, a little stricter
//! than the full certification of [`PathEvaluator::evaluate_path`], which measures every
//! sample exactly and halves deeper. Whatever the screen calls feasible, the full
//! certification does too. The paper's second-difference curvature estimate
//! `‖C_{j-1} - 2C_j + C_{j+1}‖ / Δ²` over equal chords is reported beside the exact one.

use parry2d_f64::na::{Point2, Vector2};
use rayon::prelude::*;
use serde::Serialize;
use serde_json::Value;

use super::certify::{certify, Grade, Probe, Station, Target};
use crate::geometry::Pose2;
use crate::spline::{BSplineCurve, QuadraticPiece};
use crate::world::World;
use crate::Result;

/// Inside the genetic algorithm, consecutive samples are at most this many times the
/// robot's smaller side apart along the curve when `samples` is automatic. Far from the
/// obstacles one stretch between two samples is certified at once; near them it is halved
/// (see [`SEARCH_DEPTH`]), so the work goes where the clearance is tight.
pub const AUTO_SPACING: f64 = 3.2;
/// A full evaluation cuts every stretch of the search into this many (a power of two, so
/// its stretches are halvings of the search's and certify whatever the search certified):
/// its samples, the poses of a result, are [`AUTO_SPACING`] / 4 = 0.8 of the robot's
/// smaller side apart, and consecutive footprints overlap.
pub const REPORT_SUBDIVISION: usize = 4;
/// The objective's lift onto the Bump-Surface is sampled at most this many Bump-Surface
/// cells apart: a bump of the bi-quadratic surface spans three cells, so none is stepped
/// over.
pub const LIFT_SPACING: f64 = 1.0;
/// No piece of the curve gets more stretches (or lift samples) than this.
pub const MAX_PIECE_SAMPLES: usize = 4096;

/// The constraints a path must meet.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PathLimits {
    /// Largest curvature, `tan(max_steer) / wheelbase` (1 / world units).
    pub max_curvature: f64,
    /// Smallest clearance of the footprint at every point of the path (world units).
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
    /// A certified lower bound of the clearance over the whole curve: no pose of the path
    /// comes closer to an obstacle or the border. After a full evaluation it is within
    /// [`REPORT_TOLERANCE`] of the robot's smaller side of the smallest sampled clearance;
    /// inside the genetic algorithm, values are capped just above `d_safe`.
    pub min_clearance: f64,
    /// How far the curvature bound is exceeded, relative: `max(0, κ / κmax - 1)`.
    pub curvature_excess: f64,
    /// The largest shortfall of the certified clearance below `d_safe` over the stretches
    /// between samples.
    pub clearance_shortfall: f64,
    /// How many of the `samples - 1` stretches between consecutive samples could not be
    /// shown to keep `d_safe` everywhere.
    pub clearance_violations: usize,
    /// Number of samples `Np`.
    pub samples: usize,
    /// Poses whose clearance was bounded or measured: the samples and the midpoints of
    /// the halved stretches.
    pub clearance_checks: usize,
    /// The mean distance between consecutive samples.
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
    /// The path as JSON (arrays as nested lists): its [`PathRecord`].
    pub fn to_value(&self) -> Value {
        serde_json::to_value(PathRecord::of(self)).expect("a path record is JSON")
    }
}

impl Serialize for EvaluatedPath {
    fn serialize<S: serde::Serializer>(
        &self,
        serializer: S,
    ) -> std::result::Result<S::Ok, S::Error> {
        PathRecord::of(self).serialize(serializer)
    }
}

/// What a path's JSON holds: its figures against its bounds and its samples as plain
/// lists. [`PathRecord::none`] is the same record for no path at all: every figure
/// `null`, every list empty, so a result has the same keys with or without a path.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PathRecord<'a> {
    /// Whether every constraint holds.
    pub feasible: bool,
    /// Length in the plane.
    pub length: Option<f64>,
    /// Length on the Bump-Surface.
    pub surface_length: Option<f64>,
    /// Largest curvature (closed form on every span).
    pub max_curvature: Option<f64>,
    /// Largest curvature at the samples.
    pub max_curvature_discrete: Option<f64>,
    /// Smallest clearance, certified.
    pub min_clearance: Option<f64>,
    /// By how much the bounds are missed.
    pub violations: Option<Violations>,
    /// The curvature bound.
    pub curvature_limit: f64,
    /// The clearance bound.
    pub d_safe: f64,
    /// Samples of the evaluation.
    pub samples: usize,
    /// Clearance queries made.
    pub clearance_checks: usize,
    /// Arc length between samples.
    pub sample_spacing: Option<f64>,
    /// The control polygon, `[x, y]` rows.
    pub control_points: Vec<[f64; 2]>,
    /// The samples' poses, `[x, y, theta]` rows.
    pub poses: Vec<[f64; 3]>,
    /// Curvature at each sample.
    pub curvature: &'a [f64],
    /// Clearance at each sample.
    pub clearance: &'a [f64],
}

/// By how much a path misses its bounds.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Violations {
    /// Relative excess of the largest curvature over the bound (0 when within).
    pub curvature_excess: f64,
    /// Total clearance shortfall below `d_safe`.
    pub clearance_shortfall: f64,
    /// Stretches closer than `d_safe`.
    pub clearance_stretches: usize,
}

impl<'a> PathRecord<'a> {
    /// The record of a path.
    pub fn of(path: &'a EvaluatedPath) -> Self {
        let e = &path.evaluation;
        let s = &path.samples;
        PathRecord {
            feasible: e.feasible,
            length: Some(e.length),
            surface_length: Some(e.surface_length),
            max_curvature: Some(e.max_curvature),
            max_curvature_discrete: Some(e.max_curvature_discrete),
            min_clearance: Some(e.min_clearance),
            violations: Some(Violations {
                curvature_excess: e.curvature_excess,
                clearance_shortfall: e.clearance_shortfall,
                clearance_stretches: e.clearance_violations,
            }),
            curvature_limit: path.limits.max_curvature,
            d_safe: path.limits.d_safe,
            samples: e.samples,
            clearance_checks: e.clearance_checks,
            sample_spacing: Some(e.sample_spacing),
            control_points: path.control_points.iter().map(|p| [p.x, p.y]).collect(),
            poses: s.poses.iter().map(|p| [p.x, p.y, p.theta]).collect(),
            curvature: &s.curvature,
            clearance: &s.clearance,
        }
    }

    /// The record of no path under `limits`.
    pub fn none(limits: &PathLimits) -> Self {
        PathRecord {
            feasible: false,
            length: None,
            surface_length: None,
            max_curvature: None,
            max_curvature_discrete: None,
            min_clearance: None,
            violations: None,
            curvature_limit: limits.max_curvature,
            d_safe: limits.d_safe,
            samples: 0,
            clearance_checks: 0,
            sample_spacing: None,
            control_points: Vec::new(),
            poses: Vec::new(),
            curvature: &[],
            clearance: &[],
        }
    }
}

/// Reusable buffers, one per worker thread.
#[derive(Debug, Default)]
pub struct Scratch {
    stations: Vec<Station>,
}

/// Halvings of a stretch inside the genetic algorithm: `2^-SEARCH_DEPTH` of a sample
/// spacing is the finest stretch the screen examines, so a path it accepts keeps
/// `d_safe` plus at most about `spacing (1 + κ r) 2^-(SEARCH_DEPTH + 1)`.
pub const SEARCH_DEPTH: u32 = 6;
/// Halvings of a stretch in a full evaluation.
pub const REPORT_DEPTH: u32 = 14;
/// A full evaluation tightens the certified minimum to within this fraction of the
/// robot's smaller side of the smallest sampled clearance.
pub const REPORT_TOLERANCE: f64 = 1e-3;

/// What the evaluation found on one piece (knot span) of the curve: the unit of work, and
/// of reuse inside the genetic algorithm, where a crossover child inherits most pieces of
/// its parents. A pure function of the piece's polynomial and the sample spacing.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PieceFigures {
    /// The piece's exact maximum curvature.
    pub max_curvature: f64,
    /// Arc length of the piece (world units).
    pub length: f64,
    /// What the lift onto the Bump-Surface adds to that polyline (unit-square units).
    pub lift_extra: f64,
    /// Certified lower bound of the clearance over the piece.
    pub min_clearance: f64,
    /// Stretches between consecutive samples.
    pub stretches: usize,
    /// Stretches not shown to keep `d_safe`.
    pub violations: usize,
    /// Sum and largest of those stretches' shortfalls below `d_safe`.
    pub shortfall_sum: f64,
    /// See `shortfall_sum`.
    pub shortfall_max: f64,
    /// Poses whose clearance was bounded or measured.
    pub checks: usize,
}

impl PieceFigures {
    /// A piece's figures before any stretch is certified, `stations` bounded or measured.
    fn before_stretches(plan: &PiecePlan, stations: usize) -> Self {
        PieceFigures {
            max_curvature: plan.max_curvature,
            length: 0.0,
            lift_extra: 0.0,
            min_clearance: f64::INFINITY,
            stretches: plan.stretches,
            violations: 0,
            shortfall_sum: 0.0,
            shortfall_max: 0.0,
            checks: stations,
        }
    }

    /// Adds a stretch certified to keep `lower`, a violation below `d_safe`.
    fn add_stretch(&mut self, lower: f64, d_safe: f64) {
        self.min_clearance = self.min_clearance.min(lower);
        // NaN (a degenerate stretch) counts as a violation too.
        if lower.is_nan() || lower < d_safe {
            self.violations += 1;
            let shortfall = (d_safe - lower.max(0.0)).min(d_safe);
            self.shortfall_sum += shortfall;
            self.shortfall_max = self.shortfall_max.max(shortfall);
        }
    }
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

    /// Scores a control polygon (world units) for the genetic algorithm: clearances are
    /// bounded from the distance field where that decides, measured exactly (up to a
    /// cutoff just above `d_safe`) where not, and stretches between samples halved at most
    /// [`SEARCH_DEPTH`] times. Returns the figures and the mean clearance shortfall.
    pub fn evaluate_fast(
        &self,
        control_points: &[Point2<f64>],
        scratch: &mut Scratch,
    ) -> Result<(Evaluation, f64)> {
        let pieces = pieces_of(&quadratic_curve(control_points)?);
        let spacing = self.spacing(&pieces);
        let figures: Vec<PieceFigures> = pieces
            .iter()
            .map(|piece| self.search_piece(piece, spacing, &mut scratch.stations))
            .collect();
        Ok(self.combine(&figures, None))
    }

    /// The sample spacing of a curve given by its pieces: automatic (see
    /// [`AUTO_SPACING`]), or its length bound over the fixed sample count.
    pub fn spacing(&self, pieces: &[QuadraticPiece]) -> f64 {
        let total: f64 = pieces.iter().map(|p| p.arc_bound(0.0, 1.0)).sum();
        match self.samples {
            Some(n) => total / (n.max(2) - 1) as f64,
            None => {
                let fp = self.world.footprint();
                AUTO_SPACING * fp.width.min(fp.length)
            }
        }
    }

    /// The figures of one piece as the genetic algorithm scores it: samples bounded first
    /// and measured where needed, stretches halved at most [`SEARCH_DEPTH`] times (not at
    /// all on a piece that bends too sharply, which is infeasible anyway).
    pub fn search_piece(
        &self,
        piece: &QuadraticPiece,
        spacing: f64,
        stations: &mut Vec<Station>,
    ) -> PieceFigures {
        let plan = self.piece_plan(piece, spacing, 1);
        let d_safe = self.limits.d_safe;
        let probe = Probe {
            clearance: self.world.planning_clearance(),
            cutoff: if plan.drivable {
                // A clearance this high at both ends certifies a whole stretch.
                d_safe + 0.5 * plan.longest * plan.lipschitz * (1.0 + 1e-9)
            } else {
                d_safe
            },
            grade: Grade::Refined,
        };
        sample_piece(&probe, piece, plan.stretches, stations);
        let target = Target {
            clearance: d_safe,
            d_safe,
            depth: if plan.drivable { SEARCH_DEPTH } else { 0 },
            stop_at_violation: true,
        };
        self.certify_piece(&probe, piece, &plan, &target, stations)
    }

    /// Scores a control polygon (world units) with every per-sample figure: every sample
    /// measured exactly and in full, the clearance certified over the whole curve.
    pub fn evaluate_path(&self, control_points: &[Point2<f64>]) -> Result<EvaluatedPath> {
        self.evaluate_path_with(control_points, false)
    }

    /// [`PathEvaluator::evaluate_path`] with the pieces measured side by side on `pool`'s
    /// threads: the same figures bit for bit (each piece is measured on its own, and the
    /// path's least sampled clearance, which sets how tightly each is certified, is a
    /// minimum).
    pub fn evaluate_path_in(
        &self,
        control_points: &[Point2<f64>],
        pool: &rayon::ThreadPool,
    ) -> Result<EvaluatedPath> {
        pool.install(|| self.evaluate_path_with(control_points, true))
    }

    /// The full evaluation, its pieces side by side on the current pool or one by one.
    fn evaluate_path_with(
        &self,
        control_points: &[Point2<f64>],
        side_by_side: bool,
    ) -> Result<EvaluatedPath> {
        let curve = quadratic_curve(control_points)?;
        let spacing = self.spacing(&pieces_of(&curve));
        let probe = Probe {
            clearance: self.world.planning_clearance(),
            cutoff: f64::INFINITY,
            grade: Grade::Exact,
        };
        let plans: Vec<PiecePlan> = (0..curve.span_count())
            .map(|k| self.piece_plan(&curve.quadratic_piece(k), spacing, REPORT_SUBDIVISION))
            .collect();
        let sample = |(k, plan): (usize, &PiecePlan)| {
            let mut out = Vec::new();
            sample_piece(&probe, &curve.quadratic_piece(k), plan.stretches, &mut out);
            out
        };
        let stations: Vec<Vec<Station>> = if side_by_side {
            plans.par_iter().enumerate().map(sample).collect()
        } else {
            plans.iter().enumerate().map(sample).collect()
        };
        let smallest = stations
            .iter()
            .flatten()
            .map(|s| s.clearance)
            .fold(f64::INFINITY, f64::min);
        let fp = self.world.footprint();
        let d_safe = self.limits.d_safe;
        // Halve wherever the bound is below d_safe or more than the tolerance below the
        // smallest sampled clearance (a bound to report tightly); a path that violates
        // d_safe at a sample is halved only around its minimum.
        let tight = smallest - REPORT_TOLERANCE * fp.width.min(fp.length);
        let target = Target {
            clearance: if smallest >= d_safe {
                d_safe.max(tight)
            } else {
                tight
            },
            d_safe,
            depth: REPORT_DEPTH,
            stop_at_violation: false,
        };
        let figures = self.certify_exact_stretches(
            &probe,
            &curve,
            (&plans, &stations),
            &target,
            side_by_side,
        );
        let mut samples = PathSamples::default();
        let spans = curve.span_count() as f64;
        let normalization = self.world.normalization();
        for (k, piece_stations) in stations.iter().enumerate() {
            for station in piece_stations.iter().skip(usize::from(k > 0)) {
                let s = (k as f64 + station.x) / spans;
                let unit = normalization.to_unit(&station.point);
                samples.params.push(s);
                samples.poses.push(Pose2::new(
                    station.point.x,
                    station.point.y,
                    station.heading.y.atan2(station.heading.x),
                ));
                samples.curvature.push(curve.curvature(s));
                samples.clearance.push(station.clearance);
                samples
                    .height
                    .push(self.world.bump_surface().height(unit.x, unit.y));
            }
        }
        let (mut evaluation, _) = self.combine(&figures, Some(&curve));
        evaluation.max_curvature_discrete = paper_curvature_estimate(&curve, evaluation.samples);
        Ok(EvaluatedPath {
            control_points: control_points.to_vec(),
            evaluation,
            samples,
            limits: self.limits,
        })
    }

    /// The path's figures from its pieces' (in order), and the mean clearance shortfall
    /// per stretch. With the curve, the length is its arc length to 1e-13; without, the
    /// sum of the pieces' 5-point quadratures, which is as good for ranking candidates.
    pub fn combine(
        &self,
        figures: &[PieceFigures],
        curve: Option<&BSplineCurve>,
    ) -> (Evaluation, f64) {
        let mut total = PieceFigures {
            max_curvature: f64::NEG_INFINITY,
            length: 0.0,
            lift_extra: 0.0,
            min_clearance: f64::INFINITY,
            stretches: 0,
            violations: 0,
            shortfall_sum: 0.0,
            shortfall_max: 0.0,
            checks: 0,
        };
        for f in figures {
            total.max_curvature = total.max_curvature.max(f.max_curvature);
            total.length += f.length;
            total.lift_extra += f.lift_extra;
            total.min_clearance = total.min_clearance.min(f.min_clearance);
            total.stretches += f.stretches;
            total.violations += f.violations;
            total.shortfall_sum += f.shortfall_sum;
            total.shortfall_max = total.shortfall_max.max(f.shortfall_max);
            // Each piece after the first shares its first sample with the one before.
            total.checks += f.checks;
        }
        let pieces = figures.len();
        let curvature_excess = (total.max_curvature / self.limits.max_curvature - 1.0).max(0.0);
        let length = curve.map_or(total.length, BSplineCurve::length);
        let stretches = total.stretches.max(1);
        let evaluation = Evaluation {
            length,
            surface_length: length + total.lift_extra * self.world.normalization().scale,
            max_curvature: total.max_curvature,
            max_curvature_discrete: 0.0,
            min_clearance: total.min_clearance,
            curvature_excess,
            clearance_shortfall: total.shortfall_max,
            clearance_violations: total.violations,
            samples: total.stretches + 1,
            clearance_checks: total.checks - pieces.saturating_sub(1),
            sample_spacing: total.length / stretches as f64,
            feasible: curvature_excess == 0.0 && total.violations == 0,
        };
        (evaluation, total.shortfall_sum / stretches as f64)
    }

    /// How a piece is cut into stretches (times `subdivision`), and how fast its
    /// rectangle can move.
    fn piece_plan(&self, piece: &QuadraticPiece, spacing: f64, subdivision: usize) -> PiecePlan {
        let (kappa, _) = piece.max_curvature();
        let bound = piece.arc_bound(0.0, 1.0);
        let stretches = count_for(bound, spacing) * subdivision;
        PiecePlan {
            max_curvature: kappa,
            drivable: kappa <= self.limits.max_curvature,
            lipschitz: 1.0 + kappa * self.world.footprint().reach(),
            stretches,
            longest: bound / stretches as f64,
        }
    }

    /// Certifies every stretch of a sampled piece, and measures its polyline and lift.
    fn certify_piece(
        &self,
        probe: &Probe,
        piece: &QuadraticPiece,
        plan: &PiecePlan,
        target: &Target,
        stations: &mut [Station],
    ) -> PieceFigures {
        let d_safe = self.limits.d_safe;
        let mut figures = PieceFigures::before_stretches(plan, stations.len());
        for i in 0..plan.stretches {
            let (left, right) = stations.split_at_mut(i + 1);
            let lower = certify(
                probe,
                piece,
                &mut left[i],
                &mut right[0],
                plan.lipschitz,
                target,
                &mut figures.checks,
            );
            figures.add_stretch(lower, d_safe);
        }
        (figures.length, figures.lift_extra) = self.piece_objective(piece);
        figures
    }

    /// [`PathEvaluator::certify_piece`] of every piece of a full evaluation, stretch by
    /// stretch, side by side on the current pool or one after the other: there every
    /// station is exact from the start, so certifying a stretch refines neither end and
    /// the stretches are independent. The same figures either way (each piece's stretches
    /// are folded in order), and side by side a piece that takes most of the time no
    /// longer holds the others up.
    fn certify_exact_stretches(
        &self,
        probe: &Probe,
        curve: &BSplineCurve,
        (plans, stations): (&[PiecePlan], &[Vec<Station>]),
        target: &Target,
        side_by_side: bool,
    ) -> Vec<PieceFigures> {
        debug_assert!(stations.iter().flatten().all(|s| s.exact));
        let stretches: Vec<(usize, usize)> = (plans.iter().enumerate())
            .flat_map(|(k, plan)| (0..plan.stretches).map(move |i| (k, i)))
            .collect();
        let certify_one = |&(k, i): &(usize, usize)| {
            let (mut a, mut b) = (stations[k][i], stations[k][i + 1]);
            let mut checks = 0;
            let piece = curve.quadratic_piece(k);
            let lip = plans[k].lipschitz;
            let lower = certify(probe, &piece, &mut a, &mut b, lip, target, &mut checks);
            (lower, checks)
        };
        let objective = |k| self.piece_objective(&curve.quadratic_piece(k));
        // each stretch's certified bound and halvings; each piece's length and lift
        let certified: Vec<(f64, usize)>;
        let objectives: Vec<(f64, f64)>;
        if side_by_side {
            certified = stretches.par_iter().map(certify_one).collect();
            objectives = (0..plans.len()).into_par_iter().map(objective).collect();
        } else {
            certified = stretches.iter().map(certify_one).collect();
            objectives = (0..plans.len()).map(objective).collect();
        }
        let mut next = certified.iter();
        (plans.iter().zip(stations).zip(objectives))
            .map(|((plan, piece_stations), (length, lift_extra))| {
                let mut figures = PieceFigures::before_stretches(plan, piece_stations.len());
                for &(lower, checks) in next.by_ref().take(plan.stretches) {
                    figures.checks += checks;
                    figures.add_stretch(lower, self.limits.d_safe);
                }
                (figures.length, figures.lift_extra) = (length, lift_extra);
                figures
            })
            .collect()
    }

    /// A piece's arc length (Gauss-Legendre, 5 points) and what lifting it onto the
    /// Bump-Surface adds (unit-square units), from samples at most [`LIFT_SPACING`] cells
    /// apart: the objective, the same in the search and in a full evaluation.
    fn piece_objective(&self, piece: &QuadraticPiece) -> (f64, f64) {
        let length = gauss_legendre_length(piece);
        let normalization = self.world.normalization();
        let bump = self.world.bump_surface();
        let spacing = LIFT_SPACING * bump.cell() * normalization.scale;
        let n = count_for(piece.arc_bound(0.0, 1.0), spacing);
        let mut lift_extra = 0.0;
        let mut previous: Option<(Point2<f64>, f64)> = None;
        for i in 0..=n {
            let unit = normalization.to_unit(&piece.point(i as f64 / n as f64));
            let z = bump.height(unit.x, unit.y);
            if let Some((u0, z0)) = previous {
                if z != 0.0 || z0 != 0.0 {
                    let c2 = (unit - u0).norm_squared();
                    lift_extra += (c2 + (z - z0) * (z - z0)).sqrt() - c2.sqrt();
                }
            }
            previous = Some((unit, z));
        }
        (length, lift_extra)
    }
}

/// How one piece is evaluated.
#[derive(Debug, Clone, Copy)]
struct PiecePlan {
    max_curvature: f64,
    drivable: bool,
    /// How far a point of the rectangle moves per unit of arc: `1 + κ r`.
    lipschitz: f64,
    stretches: usize,
    /// The largest arc-length bound of a stretch.
    longest: f64,
}

/// The quadratic B-spline of a control polygon, or the error naming it.
fn quadratic_curve(control_points: &[Point2<f64>]) -> Result<BSplineCurve> {
    Ok(BSplineCurve::new(control_points.to_vec(), 2)?)
}

/// How many equal parts a length bound is cut into so that each is at most `spacing`.
fn count_for(bound: f64, spacing: f64) -> usize {
    if spacing > 0.0 && bound.is_finite() {
        ((bound / spacing).ceil() as usize).clamp(1, MAX_PIECE_SAMPLES)
    } else {
        1
    }
}

/// `∫_0^1 |C'(x)| dx` by the 5-point Gauss-Legendre rule: the speed of a quadratic piece
/// is the square root of a quadratic, smooth away from a cusp (which the curvature bound
/// rejects), and the rule is accurate to about 1e-9 relative on a drivable piece.
fn gauss_legendre_length(piece: &QuadraticPiece) -> f64 {
    const NODES: [f64; 5] = [
        0.0,
        0.538_469_310_105_683,
        -0.538_469_310_105_683,
        0.906_179_845_938_664,
        -0.906_179_845_938_664,
    ];
    const WEIGHTS: [f64; 5] = [
        0.568_888_888_888_888_9,
        0.478_628_670_499_366_5,
        0.478_628_670_499_366_5,
        0.236_926_885_056_189_1,
        0.236_926_885_056_189_1,
    ];
    NODES
        .iter()
        .zip(WEIGHTS)
        .map(|(&t, w)| w * piece.tangent(0.5 + 0.5 * t).norm())
        .sum::<f64>()
        * 0.5
}

/// Every piece of a quadratic curve, in order.
fn pieces_of(curve: &BSplineCurve) -> Vec<QuadraticPiece> {
    (0..curve.span_count())
        .map(|k| curve.quadratic_piece(k))
        .collect()
}

/// The samples of a piece, `stretches + 1` of them at uniform parameters from `x = 0` to
/// `x = 1`, into `stations`.
fn sample_piece(
    probe: &Probe,
    piece: &QuadraticPiece,
    stretches: usize,
    stations: &mut Vec<Station>,
) {
    stations.clear();
    // Where the tangent vanishes (only at a cusp, which the curvature bound rejects) the
    // heading of the piece's chord stands in.
    let chord = piece.point(1.0) - piece.point(0.0);
    let mut heading = if chord.norm() > 0.0 {
        chord / chord.norm()
    } else {
        Vector2::x()
    };
    for i in 0..=stretches {
        let station = probe.station(piece, i as f64 / stretches as f64, &heading);
        heading = station.heading;
        stations.push(station);
    }
}

/// The paper's curvature estimate, `max_j ‖C_{j-1} - 2C_j + C_{j+1}‖ / Δ²` over `n`
/// points joined by equal chords `Δ`.
fn paper_curvature_estimate(curve: &BSplineCurve, n: usize) -> f64 {
    let resampled = curve.resample(n.max(3));
    let chord = resampled.chord;
    resampled
        .points
        .windows(3)
        .map(|w| (w[0].coords - 2.0 * w[1].coords + w[2].coords).norm() / (chord * chord))
        .fold(0.0, f64::max)
}
