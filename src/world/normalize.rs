//! The map from world units to the planner's unit square (docs/method.md §0).
//!
//! One uniform scale, the larger side of the world, and one offset, the world's lower-left
//! corner: the aspect ratio is kept, so a non-square world fills only part of `[0,1]²` and
//! the rest of the square lies outside the world (an obstacle).

use parry2d_f64::na::Point2;

use crate::geometry::Bounds;

/// `world = origin + scale · unit`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Normalization {
    /// World units per unit of the normalised square.
    pub scale: f64,
    /// The world point that maps to `(0, 0)`.
    pub origin: Point2<f64>,
}

impl Normalization {
    /// The normalisation of a world rectangle.
    pub fn of(bounds: &Bounds) -> Self {
        Normalization {
            scale: bounds.width().max(bounds.height()),
            origin: Point2::new(bounds.xmin, bounds.ymin),
        }
    }

    /// A world point in the unit square.
    pub fn to_unit(&self, p: &Point2<f64>) -> Point2<f64> {
        Point2::from((p - self.origin) / self.scale)
    }

    /// A unit-square point in world units.
    pub fn to_world(&self, q: &Point2<f64>) -> Point2<f64> {
        self.origin + q.coords * self.scale
    }

    /// The world rectangle in unit-square coordinates.
    pub fn unit_bounds(&self, bounds: &Bounds) -> Bounds {
        let lo = self.to_unit(&Point2::new(bounds.xmin, bounds.ymin));
        let hi = self.to_unit(&Point2::new(bounds.xmax, bounds.ymax));
        Bounds::new(lo.x, lo.y, hi.x, hi.y)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_trip_keeps_the_aspect_ratio() {
        let b = Bounds::new(-2.0, 1.0, 10.0, 7.0);
        let n = Normalization::of(&b);
        assert_eq!(n.scale, 12.0);
        let u = n.unit_bounds(&b);
        assert_eq!((u.xmax, u.ymax), (1.0, 0.5));
        let p = Point2::new(3.3, 4.4);
        assert!((n.to_world(&n.to_unit(&p)) - p).norm() < 1e-14);
    }
}
