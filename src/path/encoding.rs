//! Chromosome ↔ control polygon (docs/method.md §3).
//!
//! The path is a clamped quadratic B-spline with `K` control points `p_0 … p_{K-1}`,
//! `p_0` the start and `p_{K-1}` the goal. The start and goal headings are honoured by
//! placing `p_1` on the start ray `p_0 + λ (cos θ0, sin θ0)` and `p_{K-2}` on the goal ray
//! `p_{K-1} - μ (cos θg, sin θg)`: a clamped spline leaves `p_0` towards `p_1` and arrives at
//! `p_{K-1}` from `p_{K-2}`, so the tangent there is the heading exactly. A chromosome is
//!
//! ```text
//! K ≥ 4:  [λ, μ, x_2, y_2, …, x_{K-3}, y_{K-3}]     (2K - 6 genes)
//! K = 3:  [λ]                                          (the start heading only)
//! ```
//!
//! all in the planner's unit square. The genes form *groups* (λ, μ, then each free point's
//! pair), and one-point crossover cuts only between groups, so a control point is never
//! split between two parents.

use parry2d_f64::na::{Point2, Vector2};

use crate::geometry::{Bounds, Pose2};

/// How chromosomes map to control polygons for one planning query.
#[derive(Debug, Clone)]
pub struct PathEncoding {
    start: Point2<f64>,
    goal: Point2<f64>,
    start_dir: Vector2<f64>,
    goal_dir: Vector2<f64>,
    control_points: usize,
    lower: Vec<f64>,
    upper: Vec<f64>,
    groups: Vec<usize>,
}

impl PathEncoding {
    /// The encoding of paths between two poses (unit-square coordinates) with
    /// `control_points` (≥ 3) control points whose free ones stay inside `region`.
    ///
    /// `lambda` bounds the distance from `p_0` to `p_1` (and from `p_{K-2}` to `p_{K-1}`).
    pub fn new(
        start: &Pose2,
        goal: &Pose2,
        control_points: usize,
        region: &Bounds,
        lambda: (f64, f64),
    ) -> Self {
        assert!(control_points >= 3, "validated by the scenario");
        let (mut lower, mut upper, mut groups) = (vec![lambda.0], vec![lambda.1], vec![0]);
        if control_points >= 4 {
            lower.push(lambda.0);
            upper.push(lambda.1);
            groups.push(1);
            for _ in 0..control_points - 4 {
                groups.push(lower.len());
                lower.extend([region.xmin, region.ymin]);
                upper.extend([region.xmax, region.ymax]);
            }
        }
        PathEncoding {
            start: start.position(),
            goal: goal.position(),
            start_dir: start.heading(),
            goal_dir: goal.heading(),
            control_points,
            lower,
            upper,
            groups,
        }
    }

    /// Number of genes.
    pub fn genes(&self) -> usize {
        self.lower.len()
    }

    /// Number of control points `K`.
    pub fn control_points(&self) -> usize {
        self.control_points
    }

    /// Lower bound of every gene.
    pub fn lower(&self) -> &[f64] {
        &self.lower
    }

    /// Upper bound of every gene.
    pub fn upper(&self) -> &[f64] {
        &self.upper
    }

    /// The index of the first gene of every group, increasing, starting at 0.
    pub fn groups(&self) -> &[usize] {
        &self.groups
    }

    /// The control polygon of a chromosome, written into `out` (unit square).
    pub fn decode_into(&self, genes: &[f64], out: &mut Vec<Point2<f64>>) {
        out.clear();
        out.push(self.start);
        out.push(self.start + self.start_dir * genes[0]);
        if self.control_points >= 4 {
            out.extend(
                genes[2..]
                    .chunks_exact(2)
                    .map(|xy| Point2::new(xy[0], xy[1])),
            );
            out.push(self.goal - self.goal_dir * genes[1]);
        }
        out.push(self.goal);
    }

    /// The control polygon of a chromosome (unit square).
    pub fn decode(&self, genes: &[f64]) -> Vec<Point2<f64>> {
        let mut out = Vec::with_capacity(self.control_points);
        self.decode_into(genes, &mut out);
        out
    }

    /// The chromosome closest to a control polygon of `K` points: `p_1` and `p_{K-2}`
    /// projected on their rays, every gene clamped to its bounds.
    pub fn encode(&self, polygon: &[Point2<f64>]) -> Vec<f64> {
        let k = self.control_points;
        let mut genes = vec![(polygon[1] - self.start).dot(&self.start_dir)];
        if k >= 4 {
            genes.push((self.goal - polygon[k - 2]).dot(&self.goal_dir));
            genes.extend(polygon[2..k - 2].iter().flat_map(|p| [p.x, p.y]));
        }
        for (g, (lo, hi)) in genes.iter_mut().zip(self.lower.iter().zip(&self.upper)) {
            *g = g.clamp(*lo, *hi);
        }
        genes
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn decode_puts_the_second_points_on_the_heading_rays() {
        let enc = PathEncoding::new(
            &Pose2::new(0.1, 0.1, 0.0),
            &Pose2::new(0.9, 0.9, std::f64::consts::FRAC_PI_2),
            8,
            &Bounds::new(0.0, 0.0, 1.0, 1.0),
            (0.01, 0.5),
        );
        assert_eq!(enc.genes(), 10);
        assert_eq!(enc.groups(), &[0, 1, 2, 4, 6, 8]);
        let genes = [0.2, 0.3, 0.3, 0.3, 0.4, 0.4, 0.5, 0.5, 0.6, 0.6];
        let poly = enc.decode(&genes);
        assert_eq!(poly.len(), 8);
        assert!((poly[1] - Point2::new(0.3, 0.1)).norm() < 1e-15);
        assert!((poly[6] - Point2::new(0.9, 0.6)).norm() < 1e-15);
        let back = enc.encode(&poly);
        for (a, b) in back.iter().zip(genes) {
            assert!((a - b).abs() < 1e-15);
        }
    }
}
