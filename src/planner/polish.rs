//! The extended planner's last step: a local polish of the best feasible path, a pattern
//! search on its genes. The GA's last generations move a converged population by
//! mutation alone, one gene at a time at random; the polish tries every gene a step either
//! way, keeps any move that stays feasible and shortens the path on the Bump-Surface, and
//! halves the step when none does. Only feasible moves are taken, and the result is
//! evaluated in full again: when that evaluation does not confirm it, the path the GA
//! found is kept.

use crate::cancel::Cancel;
use crate::ga::Problem;
use crate::path::EvaluatedPath;
use crate::Result;

use super::problem::PathScratch;
use super::search::path_problem;
use super::PlanRequest;
use crate::world::World;

/// The first step, in the planner's unit square.
const FIRST_STEP: f64 = 0.01;
/// The polish ends when the step falls below this.
const LAST_STEP: f64 = 1.0e-4;
/// Scores at most, per gene.
const EVALUATIONS_PER_GENE: usize = 60;

/// The polished path and the number of scores it took.
pub(super) fn polish(
    world: &World,
    request: &PlanRequest,
    path: EvaluatedPath,
    cancel: &Cancel,
) -> Result<(EvaluatedPath, usize)> {
    let k = path.control_points.len();
    let problem = path_problem(
        world,
        &PlanRequest {
            control_points: k,
            guesses: Vec::new(),
            ..request.clone()
        },
    );
    let n = world.normalization();
    let unit: Vec<_> = path.control_points.iter().map(|p| n.to_unit(p)).collect();
    let mut genes = problem.encoding.encode(&unit);
    let mut scratch = PathScratch::default();
    let mut best = problem.score(&genes, &mut scratch);
    let mut evaluations = 1;
    if !best.feasible {
        return Ok((path, evaluations));
    }
    let (lower, upper) = (problem.lower().to_vec(), problem.upper().to_vec());
    let budget = EVALUATIONS_PER_GENE * genes.len();
    let mut step = FIRST_STEP;
    while step >= LAST_STEP && evaluations < budget {
        cancel.check()?;
        let mut improved = false;
        for g in 0..genes.len() {
            for direction in [1.0, -1.0] {
                let mut candidate = genes.clone();
                candidate[g] = (candidate[g] + direction * step).clamp(lower[g], upper[g]);
                let score = problem.score(&candidate, &mut scratch);
                evaluations += 1;
                if score.feasible && score.cost < best.cost {
                    genes = candidate;
                    best = score;
                    improved = true;
                    break;
                }
            }
        }
        if !improved {
            step /= 2.0;
        }
    }
    let mut control_points = Vec::new();
    problem.control_points(&genes, &mut control_points);
    let polished = problem.evaluator.evaluate_path(&control_points)?;
    let confirmed = polished.evaluation.feasible && polished.evaluation.length.is_finite();
    Ok((if confirmed { polished } else { path }, evaluations))
}
