//! Shapes and points the geometry tests share.

use parry2d_f64::na::Point2;

/// A regular `n`-gon of radius 2 around (5, 5), counter-clockwise.
pub fn ring(n: usize) -> Vec<Point2<f64>> {
    (0..n)
        .map(|k| {
            let a = std::f64::consts::TAU * k as f64 / n as f64;
            Point2::new(5.0 + 2.0 * a.cos(), 5.0 + 2.0 * a.sin())
        })
        .collect()
}

/// A star of `n` vertices about (5, 5) alternating between radii 1 and 1.3: `n / 2` long,
/// thin spikes whose edges crowd every cell of a grid they cross.
pub fn crowded_star(n: usize) -> Vec<Point2<f64>> {
    (0..n)
        .map(|k| {
            let a = std::f64::consts::TAU * k as f64 / n as f64;
            let r = if k % 2 == 0 { 1.0 } else { 1.3 };
            Point2::new(5.0 + r * a.cos(), 5.0 + r * a.sin())
        })
        .collect()
}

/// `count` points spread over `[0, 10]²` by two irrational strides (deterministic).
pub fn scattered(count: usize) -> impl Iterator<Item = Point2<f64>> {
    (0..count).map(|k| {
        Point2::new(
            (k as f64 * 0.618_034).fract() * 10.0,
            (k as f64 * 0.414_214).fract() * 10.0,
        )
    })
}
