//! The world's rectangle, whose outside counts as an obstacle.

use parry2d_f64::na::Point2;

/// An axis-aligned rectangle `[xmin, xmax] × [ymin, ymax]`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Bounds {
    /// Left edge.
    pub xmin: f64,
    /// Bottom edge.
    pub ymin: f64,
    /// Right edge.
    pub xmax: f64,
    /// Top edge.
    pub ymax: f64,
}

impl Bounds {
    /// A rectangle from its edges.
    pub const fn new(xmin: f64, ymin: f64, xmax: f64, ymax: f64) -> Self {
        Bounds {
            xmin,
            ymin,
            xmax,
            ymax,
        }
    }

    /// Width along x.
    pub fn width(&self) -> f64 {
        self.xmax - self.xmin
    }

    /// Height along y.
    pub fn height(&self) -> f64 {
        self.ymax - self.ymin
    }

    /// Whether `p` lies inside or on the rectangle.
    pub fn contains(&self, p: &Point2<f64>) -> bool {
        p.x >= self.xmin && p.x <= self.xmax && p.y >= self.ymin && p.y <= self.ymax
    }

    /// Distance from `p` to the border when `p` is inside, 0 otherwise.
    pub fn inner_distance(&self, p: &Point2<f64>) -> f64 {
        let d = (p.x - self.xmin)
            .min(self.xmax - p.x)
            .min(p.y - self.ymin)
            .min(self.ymax - p.y);
        d.max(0.0)
    }

    /// Distance from a convex polygon given by its vertices to the outside of the
    /// rectangle: 0 when any vertex is on or beyond the border.
    ///
    /// For a convex shape inside a rectangle the nearest point to the border is a vertex,
    /// so this is exact and needs no general distance query.
    pub fn border_distance(&self, vertices: &[Point2<f64>]) -> f64 {
        vertices
            .iter()
            .map(|p| self.inner_distance(p))
            .fold(f64::INFINITY, f64::min)
    }
}
