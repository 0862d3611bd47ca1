//! The extended planner's last step: a local polish of the best feasible path, a pattern
//! search on its genes. The GA's last generations move a converged population by
//! mutation alone, one gene at a time at random; the polish tries every gene a step either
//! way, keeps any move that stays feasible and shortens the path on the Bump-Surface, and
//! halves the step when none does. Only feasible moves are taken, and the result is
//! evaluated in full again: when that evaluation does not confirm it, the path the GA
//! found is kept.

use crate::cancel::Cancel;
use crate::ga::{self, Problem, Spread};
use crate::path::EvaluatedPath;
use crate::Result;

use super::problem::{PathProblem, PieceCache};
use super::search::path_problem;
use super::PlanRequest;
use crate::world::World;

/// The first step, in the planner's unit square.
const FIRST_STEP: f64 = 0.01;
/// The polish ends when the step falls below this.
const LAST_STEP: f64 = 1.0e-4;
/// Scores at most, per gene, counted as the one-move-at-a-time search takes them.
const EVALUATIONS_PER_GENE: usize = 60;
/// Moves scored at once, side by side on the planner's threads: the next ones in the
/// search's order, all from the current genes. The first that shortens the path is taken,
/// as the one-at-a-time search would take it, and the moves after it are dropped, so the
/// polished path is the same as scoring one move at a time. A constant, not the thread
/// count, so that the count of scores is the same whatever the threads.
const MOVES_AT_ONCE: usize = 4;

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
    // on the pool's threads throughout, as the search (see `plan_in`)
    let pool = ga::pool(request.ga.threads, "planner.threads")?;
    pool.install(|| polish_on(&pool, &problem, world, path, cancel))
}

/// [`polish`] on `pool`.
fn polish_on(
    pool: &rayon::ThreadPool,
    problem: &PathProblem,
    world: &World,
    path: EvaluatedPath,
    cancel: &Cancel,
) -> Result<(EvaluatedPath, usize)> {
    // pieces a move leaves as they were are scored once (the GA's piece cache)
    let mut memo = PieceCache::default();
    let mut score_all = |batch: &[Vec<f64>]| {
        let scores = problem.score_all(batch, (pool, Spread::Pool), cancel, &mut memo);
        cancel.check().map(|()| scores)
    };
    let n = world.normalization();
    let unit: Vec<_> = path.control_points.iter().map(|p| n.to_unit(p)).collect();
    let mut genes = problem.encoding.encode(&unit);
    let mut best = score_all(std::slice::from_ref(&genes))?[0];
    // scored in all, and as the one-at-a-time search would have (what the budget counts)
    let (mut scored, mut searched) = (1, 1);
    if !best.feasible {
        return Ok((path, scored));
    }
    let (lower, upper) = (problem.lower().to_vec(), problem.upper().to_vec());
    let budget = EVALUATIONS_PER_GENE * genes.len();
    // a sweep's moves in order: move `m` steps gene `m / 2` up (`m` even) or down
    let moves = 2 * genes.len();
    let mut step = FIRST_STEP;
    while step >= LAST_STEP && searched < budget {
        let mut improved = false;
        let mut next = 0;
        while next < moves {
            let batch: Vec<Vec<f64>> = (next..(next + MOVES_AT_ONCE).min(moves))
                .map(|m| {
                    let (g, direction) = (m / 2, if m % 2 == 0 { 1.0 } else { -1.0 });
                    let mut candidate = genes.clone();
                    candidate[g] = (candidate[g] + direction * step).clamp(lower[g], upper[g]);
                    candidate
                })
                .collect();
            let scores = score_all(&batch)?;
            scored += batch.len();
            let shorter = scores
                .iter()
                .position(|score| score.feasible && score.cost < best.cost);
            match shorter {
                Some(i) => {
                    searched += i + 1;
                    best = scores[i];
                    genes.clone_from(&batch[i]);
                    improved = true;
                    // the moved gene's other direction is not tried: on to the next gene
                    next = ((next + i) / 2 + 1) * 2;
                }
                None => {
                    searched += batch.len();
                    next += batch.len();
                }
            }
        }
        if !improved {
            step /= 2.0;
        }
    }
    let mut control_points = Vec::new();
    problem.control_points(&genes, &mut control_points);
    let polished = problem.evaluator.evaluate_path_in(&control_points, pool)?;
    let confirmed = polished.evaluation.feasible && polished.evaluation.length.is_finite();
    Ok((if confirmed { polished } else { path }, scored))
}
