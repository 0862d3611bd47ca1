//! A sampled distance field of an obstacle set: a cheap, sound lower bound on the distance
//! from a shape to the obstacles, so that exact queries are made only near them.
//!
//! The distance to a set is 1-Lipschitz, so for any grid node `g` and any point `q`,
//! `d(q) ≥ d(g) - |q - g|`; for a shape within radius `R` of a point `c`, its distance to
//! the obstacles is at least `d(g) - |c - g| - R`. When that bound already reaches the
//! distance one cares about, the exact query can be skipped without changing any answer.

use parry2d_f64::na::Point2;

use super::{Bounds, ObstacleSet};

/// Distances from the nodes of a regular grid to an obstacle set.
#[derive(Debug, Clone)]
pub struct DistanceField {
    origin: Point2<f64>,
    step: f64,
    nx: usize,
    ny: usize,
    values: Vec<f64>,
}

impl DistanceField {
    /// Samples the distance to `obstacles` over `bounds` with grid step `step`.
    pub fn new(obstacles: &ObstacleSet, bounds: &Bounds, step: f64) -> Self {
        let nx = (bounds.width() / step).ceil() as usize + 1;
        let ny = (bounds.height() / step).ceil() as usize + 1;
        let origin = Point2::new(bounds.xmin, bounds.ymin);
        let mut values = Vec::with_capacity(nx * ny);
        for i in 0..nx {
            for j in 0..ny {
                let p = origin + parry2d_f64::na::Vector2::new(i as f64, j as f64) * step;
                values.push(obstacles.distance_to_point(&p));
            }
        }
        DistanceField {
            origin,
            step,
            nx,
            ny,
            values,
        }
    }

    /// A lower bound on the distance from `point` to the obstacles (`-∞` outside the grid).
    #[inline]
    pub fn lower_bound(&self, point: &Point2<f64>) -> f64 {
        let local = (point - self.origin) / self.step;
        let (i, j) = (local.x.round(), local.y.round());
        if i < 0.0 || j < 0.0 || i >= self.nx as f64 || j >= self.ny as f64 {
            return f64::NEG_INFINITY;
        }
        let offset = (local - parry2d_f64::na::Vector2::new(i, j)).norm() * self.step;
        self.values[i as usize * self.ny + j as usize] - offset
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_bound_never_exceeds_the_true_distance() {
        let square = vec![
            Point2::new(4.0, 4.0),
            Point2::new(6.0, 4.0),
            Point2::new(6.0, 6.0),
            Point2::new(4.0, 6.0),
        ];
        let set = ObstacleSet::new(vec![square]).unwrap();
        let field = DistanceField::new(&set, &Bounds::new(0.0, 0.0, 10.0, 10.0), 0.3);
        for k in 0..2000 {
            let p = Point2::new(
                (k as f64 * 0.618_034).fract() * 10.0,
                (k as f64 * 0.414_214).fract() * 10.0,
            );
            let exact = set.distance_to_point(&p);
            let bound = field.lower_bound(&p);
            assert!(bound <= exact + 1e-12);
            // the nearest node is within step / √2, and the bound loses twice that at most
            assert!(
                bound >= exact - 0.3 * std::f64::consts::SQRT_2 - 1e-12,
                "{bound} {exact}"
            );
        }
    }
}
