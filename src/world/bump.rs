//! The Bump-Surface (docs/method.md §2B, after Azariadis & Aspragathos 2005).
//!
//! The unit square is covered by an `Ng × Ng` control net `p_ij = (u_ij, v_ij, z_ij)` of a
//! bi-quadratic B-spline surface `S`. The net's `(u, v)` sit at the Greville abscissae of
//! the clamped uniform knot vectors ("improved local isometry", Xidias & Azariadis 2011),
//! so `S` reproduces `(x, y)` exactly and its flat part is an isometric copy of the free
//! plane. `z_ij = 0` in free space; inside an obstacle (real, virtual, or outside the
//! world) it rises with the depth below the obstacle's boundary,
//! `z = Z_FLOOR + (1 - Z_FLOOR) · min(1, depth / DEPTH_RAMP)`, so a path that cuts
//! through an obstacle is longer on the surface the deeper it cuts, which gives the genetic
//! algorithm a slope to descend.
//!
//! Each point of `S` depends on the 3 × 3 net points whose abscissae lie within 1.5 knot
//! spans of it: `S` is exactly flat (z = 0) wherever that square is free, and at least
//! `Z_FLOOR` high wherever it lies inside obstacles.

use parry2d_f64::na::{Point2, Point3};

use super::normalize::Normalization;
use crate::geometry::{Bounds, ObstacleSet};
use crate::spline::basis::{clamped_uniform_knots, greville_abscissae};
use crate::spline::BSplineSurface;
use crate::{Error, Result};

/// Height of the net at an obstacle's boundary.
pub const Z_FLOOR: f64 = 0.25;
/// Depth (in unit-square units) at which the net reaches its full height 1.
pub const DEPTH_RAMP: f64 = 0.05;

/// The Bump-Surface of a world.
#[derive(Debug, Clone)]
pub struct BumpSurface {
    surface: BSplineSurface,
    ng: usize,
    /// For each knot-span cell (row-major, `u` slow), whether the 3 × 3 net points that
    /// shape it are all at height 0: the surface is exactly flat there, and
    /// [`BumpSurface::height`] answers 0 without evaluating it.
    flat: Vec<bool>,
}

impl BumpSurface {
    /// Builds the surface of a world from its obstacles (real and virtual together).
    ///
    /// `bounds` are the world's, in world units; grid points outside them are obstacles.
    pub fn build(
        ng: usize,
        normalization: &Normalization,
        bounds: &Bounds,
        obstacles: &ObstacleSet,
    ) -> Result<Self> {
        if ng < 4 {
            return Err(Error::argument("grid", format!("must be >= 4, got {ng}")));
        }
        let abscissae = greville_abscissae(&clamped_uniform_knots(ng, 2), 2);
        let mut net = Vec::with_capacity(ng * ng);
        for &u in &abscissae {
            for &v in &abscissae {
                let world = normalization.to_world(&Point2::new(u, v));
                let z = net_height(
                    depth_below_boundary(&world, bounds, obstacles),
                    normalization,
                );
                net.push(Point3::new(u, v, z));
            }
        }
        let spans = ng - 2;
        let flat = (0..spans * spans)
            .map(|cell| {
                let (i, j) = (cell / spans, cell % spans);
                (i..i + 3).all(|a| (j..j + 3).all(|b| net[a * ng + b].z == 0.0))
            })
            .collect();
        let surface =
            BSplineSurface::biquadratic(net, ng, ng).map_err(|e| Error::argument("grid", e))?;
        Ok(BumpSurface { surface, ng, flat })
    }

    /// The grid size `Ng`.
    pub fn ng(&self) -> usize {
        self.ng
    }

    /// The control net, `Ng × Ng` points in unit-square coordinates, row-major with
    /// `u` (x) the slow index.
    pub fn net(&self) -> &[Point3<f64>] {
        self.surface.net()
    }

    /// The spline surface itself.
    pub fn surface(&self) -> &BSplineSurface {
        &self.surface
    }

    /// The surface's height over the unit-square point `(u, v)` (clamped to the square).
    #[inline]
    pub fn height(&self, u: f64, v: f64) -> f64 {
        let spans = self.ng - 2;
        let cell = |t: f64| ((t.clamp(0.0, 1.0) * spans as f64) as usize).min(spans - 1);
        if self.flat[cell(u) * spans + cell(v)] {
            0.0
        } else {
            self.surface.evaluate_z(u, v)
        }
    }

    /// The width of one knot span, the "cell" of the grid, in unit-square units.
    pub fn cell(&self) -> f64 {
        1.0 / (self.ng - 2) as f64
    }
}

/// `None` in free space, otherwise how deep (world units) the point lies inside the
/// obstacles or beyond the world's border.
fn depth_below_boundary(p: &Point2<f64>, bounds: &Bounds, obstacles: &ObstacleSet) -> Option<f64> {
    if !bounds.contains(p) {
        let dx = (bounds.xmin - p.x).max(p.x - bounds.xmax).max(0.0);
        let dy = (bounds.ymin - p.y).max(p.y - bounds.ymax).max(0.0);
        return Some(dx.hypot(dy));
    }
    obstacles.contains_point(p).then(|| obstacles.depth(p))
}

fn net_height(depth: Option<f64>, normalization: &Normalization) -> f64 {
    match depth {
        None => 0.0,
        Some(d) => Z_FLOOR + (1.0 - Z_FLOOR) * (d / normalization.scale / DEPTH_RAMP).min(1.0),
    }
}
