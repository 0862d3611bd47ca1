//! Where the GA's first generation starts: around the A* route (`init = "seeded"`) and
//! around guessed control polygons.

use parry2d_f64::na::Point2;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use super::{seeding, PlanRequest};
use crate::path::PathEncoding;
use crate::world::World;

/// Each guessed control polygon as a chromosome, with jittered copies while there is
/// room (a quarter of the population at most, the first guesses first).
pub(super) fn guessed_population(
    world: &World,
    request: &PlanRequest,
    encoding: &PathEncoding,
) -> Vec<Vec<f64>> {
    let n = world.normalization();
    let mut rng = ChaCha8Rng::seed_from_u64(request.ga.seed ^ 0x6E55);
    let guesses: Vec<&Vec<Point2<f64>>> = request
        .guesses
        .iter()
        .filter(|g| g.len() == request.control_points)
        .collect();
    let room = request.ga.population / 4;
    let copies = (room / guesses.len().max(1)).max(1);
    let jitter = 0.005;
    let mut out = Vec::new();
    for guess in guesses {
        let unit: Vec<Point2<f64>> = guess.iter().map(|p| n.to_unit(p)).collect();
        let centre = encoding.encode(&unit);
        for copy in 0..copies {
            out.push(if copy == 0 {
                centre.clone()
            } else {
                centre
                    .iter()
                    .map(|g| g + jitter * (2.0 * rng.random::<f64>() - 1.0))
                    .collect()
            });
        }
    }
    out.truncate(room);
    out
}

/// A quarter of the population around the A* route's control polygon, jittered; the
/// rest is left to the random draw. Without a route, nothing is seeded.
pub(super) fn seeded_population(
    world: &World,
    request: &PlanRequest,
    encoding: &PathEncoding,
) -> Vec<Vec<f64>> {
    let Some(route) = seeding::coarse_route(
        world,
        request.start.position(),
        request.goal.position(),
        request.limits.d_safe,
    ) else {
        return Vec::new();
    };
    let k = request.control_points;
    let n = world.normalization();
    let mut polygon = vec![request.start.position()];
    polygon.extend(seeding::spread_along(&route, k - 2));
    polygon.push(request.goal.position());
    let unit: Vec<Point2<f64>> = polygon.iter().map(|p| n.to_unit(p)).collect();
    let centre = encoding.encode(&unit);
    let mut rng = ChaCha8Rng::seed_from_u64(request.ga.seed ^ 0x5EED);
    let jitter = 0.02;
    let mut seeds = vec![centre.clone()];
    while seeds.len() < request.ga.population / 4 {
        seeds.push(
            centre
                .iter()
                .map(|g| g + jitter * (2.0 * rng.random::<f64>() - 1.0))
                .collect(),
        );
    }
    seeds
}
