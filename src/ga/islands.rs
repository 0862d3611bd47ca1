//! The population split into islands (an island model, Whitley, Rana & Heckendorn 1999):
//! `count` populations evolve apart by the paper's operators, each of its share of the
//! population with its own elitism and its own random stream, and every `interval`
//! generations each sends copies of its `migrants` best to the next island of a ring,
//! where they replace the worst.
//!
//! What it changes against the paper's single population: selection compares a
//! chromosome with its own island only, so a good path spreads island by island, not at
//! once, and the islands may settle on different ways round the obstacles before the
//! best spreads; the search keeps more diversity and takes longer to converge
//! everywhere. What it gains: the islands need one another only at a migration, so
//! they evolve in parallel without waiting every generation.
//!
//! Determinism: island `k` draws from the ChaCha8 stream `k` of the run's seed, and the
//! migrations fall at fixed generations, so the run is the same whatever the thread
//! count. Between migrations the islands are evolved side by side on the pool, each
//! scoring its generations on the thread it runs on; the
//! run's history merges them generation by generation (every island's chromosomes
//! counted as one population), and a stop (all generations, a stall of the best, the
//! time limit) is decided on that merged history, as a single population's.

use std::collections::VecDeque;
use std::time::Instant;

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;

use super::{
    best_of, first_population, fitnesses, next_generation, recorded, GaConfig, GaOutcome, Observer,
    Problem, Score, Spread,
};
use crate::cancel::Cancel;
use crate::Result;

/// One island: its population and scores, its random stream and its scoring memo, and
/// the generations it ran since the last migration.
struct Island<M> {
    population: Vec<Vec<f64>>,
    scores: Vec<Score>,
    rng: ChaCha8Rng,
    memo: M,
    /// Each generation since the last migration, the latest last.
    ran: VecDeque<Ran>,
}

/// An island's generation as the run merges it: its scores, and its best chromosome.
type Ran = (Vec<Score>, (Vec<f64>, Score));

/// What watches the run: the observer of every generation, and the flag that stops it.
type Watch<'a> = (&'a mut Observer<'a>, &'a Cancel);

/// The sizes of `count` islands sharing `population` chromosomes (the first ones one
/// larger where it does not divide).
pub(super) fn island_sizes(population: usize, count: usize) -> Vec<usize> {
    (0..count)
        .map(|k| population / count + usize::from(k < population % count))
        .collect()
}

/// [`super::run`] on islands (see the module's note).
pub(super) fn run<P: Problem>(
    problem: &P,
    config: &GaConfig,
    initial: Vec<Vec<f64>>,
    (observer, cancel): Watch<'_>,
    (pool, started): (&rayon::ThreadPool, Instant),
) -> Result<GaOutcome> {
    let plan = config.islands;
    let sizes = island_sizes(config.population, plan.count);
    // the initial chromosomes dealt round the islands
    let mut dealt: Vec<Vec<Vec<f64>>> = vec![Vec::new(); plan.count];
    for (i, genes) in initial.into_iter().enumerate() {
        dealt[i % plan.count].push(genes);
    }
    let mut islands: Vec<Island<P::Memo>> = (dealt.into_iter().zip(&sizes).enumerate())
        .map(|(k, (initial, &size))| {
            let mut rng = ChaCha8Rng::seed_from_u64(config.seed);
            rng.set_stream(k as u64);
            let population = first_population(problem, initial, size, &mut rng);
            Island {
                population,
                scores: Vec::new(),
                rng,
                memo: P::Memo::default(),
                ran: VecDeque::new(),
            }
        })
        .collect();
    pool.install(|| {
        islands.par_iter_mut().for_each(|island| {
            island.scores = problem.score_all(
                &island.population,
                (pool, Spread::Here),
                cancel,
                &mut island.memo,
            );
        })
    });
    cancel.check()?;

    let mut history = Vec::new();
    let merged: Vec<Score> = islands.iter().flat_map(|i| i.scores.clone()).collect();
    let everyone: Vec<Vec<f64>> = islands.iter().flat_map(|i| i.population.clone()).collect();
    let (mut best, mut best_score) = best_of(&everyone, &merged);
    let mut evaluations = merged.len();
    let mut since_improvement = 0;
    let mut generation = 0;
    let mut scores = merged;
    let stop = loop {
        let watch = (&mut *observer, &mut history);
        let fitness = fitnesses(&scores);
        let why = (since_improvement, started);
        if let Some(stop) = recorded(config, watch, (generation, &fitness, &scores), why)? {
            break stop;
        }
        // the generations up to the next migration, every island on its own
        if islands[0].ran.is_empty() {
            let batch = plan.interval.min(config.generations - generation);
            pool.install(|| {
                islands.par_iter_mut().for_each(|island| {
                    for g in generation..generation + batch {
                        if cancel.is_cancelled() {
                            return;
                        }
                        evolve(problem, config, island, g, (pool, cancel));
                    }
                })
            });
            cancel.check()?;
        }
        // the next generation, merged
        generation += 1;
        let mut merged = Vec::with_capacity(config.population);
        let (mut candidate, mut candidate_score): (Option<Vec<f64>>, Option<Score>) = (None, None);
        for island in &mut islands {
            let (island_scores, (genes, score)) =
                island.ran.pop_front().expect("every island ran the batch");
            if candidate_score.is_none_or(|c| score.better_than(&c)) {
                (candidate, candidate_score) = (Some(genes), Some(score));
            }
            merged.extend(island_scores);
        }
        evaluations += merged.len();
        scores = merged;
        let (candidate, candidate_score) = (
            candidate.expect("there is an island"),
            candidate_score.expect("there is an island"),
        );
        if candidate_score.better_than(&best_score) {
            (best, best_score) = (candidate, candidate_score);
            since_improvement = 0;
        } else {
            since_improvement += 1;
        }
        if islands[0].ran.is_empty() && generation < config.generations {
            migrate(&mut islands, plan.migrants);
        }
    };
    Ok(GaOutcome {
        best,
        best_score,
        history,
        stop,
        evaluations,
    })
}

/// Island `island`'s generation after generation `g`: bred from its own, scored, and
/// recorded.
fn evolve<P: Problem>(
    problem: &P,
    config: &GaConfig,
    island: &mut Island<P::Memo>,
    g: usize,
    (pool, cancel): (&rayon::ThreadPool, &Cancel),
) {
    let fitness = fitnesses(&island.scores);
    let progress = g as f64 / config.generations as f64;
    let size = island.population.len();
    let next = next_generation(
        problem,
        config,
        (&island.population, &fitness, size),
        progress,
        &mut island.rng,
    );
    island.scores = problem.score_all(&next, (pool, Spread::Here), cancel, &mut island.memo);
    island.population = next;
    let best = best_of(&island.population, &island.scores);
    island.ran.push_back((island.scores.clone(), best));
}

/// Copies of every island's `migrants` best replace the `migrants` worst of the next
/// island of the ring (with their scores: a score is a pure function of its chromosome).
fn migrate<M>(islands: &mut [Island<M>], migrants: usize) {
    let ranked = |island: &Island<M>| {
        let mut order: Vec<usize> = (0..island.population.len()).collect();
        // best first; a stable sort keeps equal scores in population order
        order.sort_by(|&a, &b| {
            let (x, y) = (&island.scores[a], &island.scores[b]);
            if x.better_than(y) {
                std::cmp::Ordering::Less
            } else if y.better_than(x) {
                std::cmp::Ordering::Greater
            } else {
                std::cmp::Ordering::Equal
            }
        });
        order
    };
    let sent: Vec<Vec<(Vec<f64>, Score)>> = (islands.iter())
        .map(|island| {
            let order = ranked(island);
            let n = migrants.min(island.population.len());
            (order[..n].iter())
                .map(|&i| (island.population[i].clone(), island.scores[i]))
                .collect()
        })
        .collect();
    let count = islands.len();
    for (k, island) in islands.iter_mut().enumerate() {
        let from = &sent[(k + count - 1) % count];
        let order = ranked(island);
        for (slot, (genes, score)) in order.iter().rev().zip(from) {
            island.population[*slot] = genes.clone();
            island.scores[*slot] = *score;
        }
    }
}
