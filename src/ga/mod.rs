//! The real-coded genetic algorithm of the paper (Static/GA, eq. 7).
//!
//! A generation: score every chromosome (in parallel on a dedicated pool of at most two
//! threads), turn the scores into fitnesses, keep the `elitism` best unchanged, and fill
//! the rest by roulette-wheel reproduction (on linearly scaled fitness), one-point
//! crossover and mutation.
//!
//! Constraint handling: a feasible chromosome's fitness is `1 / cost` (cost = length on
//! the Bump-Surface); an infeasible one's is scaled so that it lies below every feasible
//! fitness of its generation, whatever their values, and orders the infeasible ones by
//! their penalised cost. Every infeasible candidate therefore ranks below every feasible
//! one.
//!
//! Determinism: all random draws come from one ChaCha8 generator seeded by `seed`, in the
//! calling thread; scoring is a pure function of the chromosome, so the result is
//! bit-identical with one thread or two.
//!
//! The population may instead be split into islands that evolve apart and exchange their
//! best at a fixed interval ([`islands`]): a setting of the search, not of the threads.

mod islands;
pub mod operators;

use std::ops::ControlFlow;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;

use crate::cancel::Cancel;
use crate::{Error, Result};

/// The most worker threads the genetic algorithm uses.
pub const MAX_THREADS: usize = 2;

/// Expected copies of the best chromosome under linear fitness scaling.
pub const SCALING_MULTIPLE: f64 = 2.0;

/// Settings of one run.
#[derive(Debug, Clone, PartialEq)]
pub struct GaConfig {
    /// Chromosomes per generation.
    pub population: usize,
    /// Generations at most.
    pub generations: usize,
    /// Probability that a selected pair is crossed.
    pub crossover_rate: f64,
    /// Probability that one gene mutates.
    pub mutation_rate: f64,
    /// Best chromosomes copied unchanged into the next generation.
    pub elitism: usize,
    /// Seed of the random generator.
    pub seed: u64,
    /// Worker threads, capped at [`MAX_THREADS`].
    pub threads: usize,
    /// Stop when the best cost has not improved for this many generations.
    pub stall_generations: Option<usize>,
    /// Stop when this much wall-clock time has passed.
    pub time_limit: Option<Duration>,
    /// How the population is split into islands (one, the paper's, by default).
    pub islands: Islands,
}

/// Populations evolving apart ([`islands`]): `count` islands sharing the population, each
/// sending copies of its `migrants` best to the next, in a ring, every `interval`
/// generations. One island is the paper's single population.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Islands {
    /// How many (>= 1).
    pub count: usize,
    /// Generations between two migrations (>= 1).
    pub interval: usize,
    /// Chromosomes each island sends at a migration.
    pub migrants: usize,
}

impl Islands {
    /// The paper's single population.
    pub const ONE: Islands = Islands {
        count: 1,
        interval: 20,
        migrants: 2,
    };
}

/// The score of one chromosome: smaller cost is better, feasible beats infeasible.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Score {
    /// Whether the constraints hold.
    pub feasible: bool,
    /// The objective when feasible, the penalised objective when not. Positive.
    pub cost: f64,
}

impl Score {
    /// Whether `self` is strictly better than `other`.
    pub fn better_than(&self, other: &Score) -> bool {
        (self.feasible, -self.cost) > (other.feasible, -other.cost)
    }
}

/// What the genetic algorithm optimises.
pub trait Problem: Sync {
    /// Per-thread buffers.
    type Scratch: Default + Send;
    /// What scoring keeps from one generation of a population to the next (work shared
    /// between chromosomes), one per population: an island's stays its own.
    type Memo: Default + Send;
    /// Lower bound of every gene.
    fn lower(&self) -> &[f64];
    /// Upper bound of every gene.
    fn upper(&self) -> &[f64];
    /// First gene of every group (crossover cuts only there).
    fn groups(&self) -> &[usize];
    /// Scores a chromosome.
    fn score(&self, genes: &[f64], scratch: &mut Self::Scratch) -> Score;

    /// Scores a whole generation on `pool`, in order. The default scores each chromosome
    /// on its own; a problem whose chromosomes share parts may reuse work between them
    /// (and, through `memo`, across generations), as long as every score stays a pure
    /// function of its chromosome, which keeps runs bit-identical whatever the thread
    /// count. Once `cancel` is raised the scores may be anything: the run discards them
    /// and ends.
    fn score_all(
        &self,
        population: &[Vec<f64>],
        (pool, spread): (&rayon::ThreadPool, Spread),
        cancel: &Cancel,
        memo: &mut Self::Memo,
    ) -> Vec<Score> {
        let _ = memo;
        pool.install(|| {
            population
                .par_iter()
                .with_min_len(spread.min_len())
                .map_init(Self::Scratch::default, |scratch, genes| {
                    if cancel.is_cancelled() {
                        return Score {
                            feasible: false,
                            cost: f64::MAX,
                        };
                    }
                    self.score(genes, scratch)
                })
                .collect()
        })
    }
}

/// A pool of `threads` workers, capped at [`MAX_THREADS`]; `field` names the setting in
/// the error should the system refuse the threads.
pub fn pool(threads: usize, field: &str) -> Result<rayon::ThreadPool> {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads.clamp(1, MAX_THREADS))
        .thread_name(|i| format!("bumpsurf-ga-{i}"))
        .build()
        .map_err(|e| Error::argument(field, e))
}

/// Runs `serial` (a generation's breeding, on one of `pool`'s threads) while the pool's
/// other threads wait for the scoring that follows awake, spinning, rather than fall
/// asleep and be woken for it: a wake-up costs a system call and the scheduler's latency,
/// tenths of a millisecond on a virtual machine, against a generation of a few. The
/// result is `serial`'s; only where the other threads wait changes.
fn with_pool_awake<T: Send>(pool: &rayon::ThreadPool, serial: impl FnOnce() -> T + Send) -> T {
    let others = pool.current_num_threads() - 1;
    if others == 0 {
        return serial();
    }
    let done = AtomicBool::new(false);
    pool.scope(|scope| {
        for _ in 0..others {
            // (a spinner left unclaimed is run by this thread at the scope's end, and
            // returns at once)
            scope.spawn(|_| {
                while !done.load(Ordering::Acquire) {
                    std::hint::spin_loop();
                }
            });
        }
        let out = serial();
        done.store(true, Ordering::Release);
        out
    })
}

/// How a population's generation is scored: spread over the pool's threads, or on the
/// calling thread alone (an island, whose siblings keep the other threads busy).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Spread {
    /// Over the pool.
    Pool,
    /// On the calling thread.
    Here,
}

impl Spread {
    /// The fewest items a parallel iterator hands a thread: one, or all of them.
    pub fn min_len(self) -> usize {
        match self {
            Spread::Pool => 1,
            Spread::Here => usize::MAX,
        }
    }
}

/// What sees every generation of a run, and may stop it. `Send`: a run goes on on its
/// pool's threads.
pub type Observer<'o> = dyn FnMut(&GenerationStats) -> ControlFlow<()> + Send + 'o;

/// What one generation looked like.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GenerationStats {
    /// 0 for the initial population.
    pub generation: usize,
    /// Fitness of the best chromosome.
    pub best_fitness: f64,
    /// Mean fitness of the population.
    pub mean_fitness: f64,
    /// Cost of the best chromosome.
    pub best_cost: f64,
    /// Whether the best chromosome is feasible.
    pub best_feasible: bool,
    /// How many chromosomes are feasible.
    pub feasible: usize,
}

/// Why the search ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StopReason {
    /// All generations ran.
    Generations,
    /// The best cost stalled for `stall_generations`.
    Stalled,
    /// The time limit passed.
    TimeLimit,
}

/// The result of a run.
#[derive(Debug, Clone)]
pub struct GaOutcome {
    /// The best chromosome found.
    pub best: Vec<f64>,
    /// Its score.
    pub best_score: Score,
    /// One entry per generation, the initial population first.
    pub history: Vec<GenerationStats>,
    /// Why it ended.
    pub stop: StopReason,
    /// Chromosomes scored.
    pub evaluations: usize,
}

/// Runs the genetic algorithm. `initial` chromosomes (clamped to the bounds) start the
/// population; the rest is drawn uniformly within the bounds. `observer` sees every
/// generation and may stop the run; so may `cancel`, looked at while a generation is
/// scored. Either ends the run with [`Error::Interrupted`].
pub fn run<P: Problem>(
    problem: &P,
    config: &GaConfig,
    initial: Vec<Vec<f64>>,
    observer: &mut Observer<'_>,
    cancel: &Cancel,
) -> Result<GaOutcome> {
    let pool = pool(config.threads, "threads")?;
    run_on(&pool, problem, config, initial, (observer, cancel))
}

/// [`run`] on a pool the caller keeps (its thread count, not `config.threads`, is the
/// run's; the result is the same whatever it is).
pub fn run_on<P: Problem>(
    pool: &rayon::ThreadPool,
    problem: &P,
    config: &GaConfig,
    initial: Vec<Vec<f64>>,
    (observer, cancel): (&mut Observer<'_>, &Cancel),
) -> Result<GaOutcome> {
    let started = Instant::now();
    if config.islands.count > 1 {
        return islands::run(
            problem,
            config,
            initial,
            (observer, cancel),
            (pool, started),
        );
    }
    let mut rng = ChaCha8Rng::seed_from_u64(config.seed);
    let mut population = first_population(problem, initial, config.population, &mut rng);

    let mut memo = P::Memo::default();
    let mut score_all = |population: &[Vec<f64>]| {
        let scores = problem.score_all(population, (pool, Spread::Pool), cancel, &mut memo);
        cancel.check().map(|()| scores)
    };

    let mut scores = score_all(&population)?;
    let mut evaluations = population.len();
    // Grows as the search goes: a large `generations` with a time limit allocates nothing
    // up front.
    let mut history = Vec::new();
    let (mut best, mut best_score) = best_of(&population, &scores);
    let mut since_improvement = 0;
    let mut generation = 0;
    let stop = loop {
        let fitness = fitnesses(&scores);
        let watch = (&mut *observer, &mut history);
        let why = (since_improvement, started);
        if let Some(stop) = recorded(config, watch, (generation, &fitness, &scores), why)? {
            break stop;
        }

        let progress = generation as f64 / config.generations as f64;
        let size = config.population;
        population = with_pool_awake(pool, || {
            next_generation(
                problem,
                config,
                (&population, &fitness, size),
                progress,
                &mut rng,
            )
        });
        scores = score_all(&population)?;
        evaluations += population.len();
        let (candidate, candidate_score) = best_of(&population, &scores);
        if candidate_score.better_than(&best_score) {
            best = candidate;
            best_score = candidate_score;
            since_improvement = 0;
        } else {
            since_improvement += 1;
        }
        generation += 1;
    };
    Ok(GaOutcome {
        best,
        best_score,
        history,
        stop,
        evaluations,
    })
}

/// Generation `generation` (its fitnesses and scores) recorded in `history` and shown
/// to the observer, and why the run ends after it, if it does: all generations run, the
/// best stalled for `stall_generations` (none better for `since_improvement`), or the
/// time limit past since `started`. The observer's stop is [`Error::Interrupted`].
fn recorded(
    config: &GaConfig,
    (observer, history): (&mut Observer<'_>, &mut Vec<GenerationStats>),
    (generation, fitness, scores): (usize, &[f64], &[Score]),
    (since_improvement, started): (usize, Instant),
) -> Result<Option<StopReason>> {
    let stats = statistics(generation, fitness, scores);
    history.push(stats);
    if observer(&stats).is_break() {
        return Err(Error::Interrupted);
    }
    Ok(if generation == config.generations {
        Some(StopReason::Generations)
    } else if (config.stall_generations).is_some_and(|n| since_improvement >= n) {
        Some(StopReason::Stalled)
    } else if config.time_limit.is_some_and(|t| started.elapsed() >= t) {
        Some(StopReason::TimeLimit)
    } else {
        None
    })
}

/// A first population of `size`: `initial` (clamped to the bounds, as many as fit), the
/// rest drawn uniformly within the bounds.
fn first_population<P: Problem>(
    problem: &P,
    initial: Vec<Vec<f64>>,
    size: usize,
    rng: &mut ChaCha8Rng,
) -> Vec<Vec<f64>> {
    let (lower, upper) = (problem.lower(), problem.upper());
    let mut population: Vec<Vec<f64>> = initial
        .into_iter()
        .take(size)
        .map(|g| clamp_to(g, lower, upper))
        .collect();
    while population.len() < size {
        population.push(random_chromosome(lower, upper, rng));
    }
    population
}

fn clamp_to(mut genes: Vec<f64>, lower: &[f64], upper: &[f64]) -> Vec<f64> {
    for (g, (&lo, &hi)) in genes.iter_mut().zip(lower.iter().zip(upper)) {
        *g = g.clamp(lo, hi);
    }
    genes
}

fn random_chromosome(lower: &[f64], upper: &[f64], rng: &mut impl Rng) -> Vec<f64> {
    lower
        .iter()
        .zip(upper)
        .map(|(&lo, &hi)| lo + (hi - lo) * rng.random::<f64>())
        .collect()
}

fn best_of(population: &[Vec<f64>], scores: &[Score]) -> (Vec<f64>, Score) {
    let mut best = 0;
    for (i, s) in scores.iter().enumerate() {
        if s.better_than(&scores[best]) {
            best = i;
        }
    }
    (population[best].clone(), scores[best])
}

/// Fitness for reproduction: `1 / cost` when feasible; when infeasible
/// `c / cost` with `c` chosen so that the best infeasible fitness is half the worst
/// feasible one (or `c = 1` when none is feasible).
fn fitnesses(scores: &[Score]) -> Vec<f64> {
    let worst_feasible = scores
        .iter()
        .filter(|s| s.feasible)
        .map(|s| 1.0 / s.cost)
        .fold(f64::INFINITY, f64::min);
    let best_infeasible_cost = scores
        .iter()
        .filter(|s| !s.feasible)
        .map(|s| s.cost)
        .fold(f64::INFINITY, f64::min);
    let c = if worst_feasible.is_finite() {
        0.5 * worst_feasible * best_infeasible_cost
    } else {
        1.0
    };
    scores
        .iter()
        .map(|s| if s.feasible { 1.0 / s.cost } else { c / s.cost })
        .collect()
}

fn statistics(generation: usize, fitness: &[f64], scores: &[Score]) -> GenerationStats {
    let (i, _) =
        fitness.iter().enumerate().fold(
            (0, f64::MIN),
            |(bi, bf), (i, &f)| if f > bf { (i, f) } else { (bi, bf) },
        );
    GenerationStats {
        generation,
        best_fitness: fitness[i],
        mean_fitness: fitness.iter().sum::<f64>() / fitness.len() as f64,
        best_cost: scores[i].cost,
        best_feasible: scores[i].feasible,
        feasible: scores.iter().filter(|s| s.feasible).count(),
    }
}

/// The next generation, of `size` chromosomes, of `population` with its `fitness`:
/// elitism, roulette-wheel reproduction on linearly scaled fitness, crossover and
/// mutation (`progress`: how far the run is, in `[0, 1]`).
fn next_generation<P: Problem>(
    problem: &P,
    config: &GaConfig,
    (population, fitness, size): (&[Vec<f64>], &[f64], usize),
    progress: f64,
    rng: &mut ChaCha8Rng,
) -> Vec<Vec<f64>> {
    // the elite: the fittest first, equal fitness in population order (a total order, so
    // selecting the few needs no sort of the rest)
    let elite = config.elitism.min(population.len());
    let mut order: Vec<usize> = (0..population.len()).collect();
    let fitter = |a: &usize, b: &usize| fitness[*b].total_cmp(&fitness[*a]).then(a.cmp(b));
    if elite > 0 && elite < order.len() {
        order.select_nth_unstable_by(elite - 1, fitter);
    }
    order[..elite].sort_unstable_by(fitter);
    let mut next: Vec<Vec<f64>> = order[..elite]
        .iter()
        .map(|&i| population[i].clone())
        .collect();
    let cumulative: Vec<f64> = operators::linear_scaling(fitness, SCALING_MULTIPLE)
        .iter()
        .scan(0.0, |sum, &f| {
            *sum += f;
            Some(*sum)
        })
        .collect();
    while next.len() < size {
        let a = &population[operators::roulette(&cumulative, rng)];
        let b = &population[operators::roulette(&cumulative, rng)];
        let (mut c, mut d) = if rng.random::<f64>() < config.crossover_rate {
            operators::one_point_crossover(a, b, problem.groups(), rng)
        } else {
            (a.clone(), b.clone())
        };
        for child in [&mut c, &mut d] {
            operators::mutate(
                child,
                problem.lower(),
                problem.upper(),
                config.mutation_rate,
                progress,
                rng,
            );
        }
        next.push(c);
        if next.len() < size {
            next.push(d);
        }
    }
    next
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Minimise the distance to a point, feasible only on one side of a line.
    struct Sphere;
    impl Problem for Sphere {
        type Scratch = ();
        type Memo = ();
        fn lower(&self) -> &[f64] {
            &[-1.0, -1.0, -1.0]
        }
        fn upper(&self) -> &[f64] {
            &[1.0, 1.0, 1.0]
        }
        fn groups(&self) -> &[usize] {
            &[0, 1, 2]
        }
        fn score(&self, g: &[f64], _: &mut ()) -> Score {
            let d = (g[0] - 0.3).powi(2) + (g[1] + 0.2).powi(2) + (g[2] - 0.5).powi(2);
            Score {
                feasible: g[0] > 0.0,
                cost: 1.0 + d,
            }
        }
    }

    fn config(threads: usize) -> GaConfig {
        GaConfig {
            population: 60,
            generations: 80,
            crossover_rate: 0.75,
            mutation_rate: 0.05,
            elitism: 2,
            seed: 9,
            threads,
            stall_generations: None,
            time_limit: None,
            islands: Islands::ONE,
        }
    }

    #[test]
    fn converges_and_is_bit_identical_across_thread_counts() {
        let mut keep_going = |_: &GenerationStats| ControlFlow::Continue(());
        let one = run(&Sphere, &config(1), vec![], &mut keep_going, &Cancel::new()).unwrap();
        let two = run(&Sphere, &config(2), vec![], &mut keep_going, &Cancel::new()).unwrap();
        assert_eq!(one.best, two.best);
        assert_eq!(one.history, two.history);
        assert!(one.best_score.feasible);
        assert!(one.best_score.cost < 1.01, "{:?}", one.best_score);
        assert_eq!(one.history.len(), 81);
        assert_eq!(one.evaluations, 60 * 81);
    }

    #[test]
    fn islands_converge_and_are_bit_identical_across_thread_counts() {
        let mut keep_going = |_: &GenerationStats| ControlFlow::Continue(());
        let on_islands = |threads: usize| GaConfig {
            islands: Islands {
                count: 3,
                interval: 7,
                migrants: 2,
            },
            ..config(threads)
        };
        let run_on = |threads| {
            let c = on_islands(threads);
            run(&Sphere, &c, vec![], &mut keep_going.clone(), &Cancel::new()).unwrap()
        };
        let (one, two) = (run_on(1), run_on(2));
        assert_eq!(one.best, two.best);
        assert_eq!(one.history, two.history);
        assert!(one.best_score.feasible);
        assert!(one.best_score.cost < 1.01, "{:?}", one.best_score);
        assert_eq!(one.history.len(), 81);
        assert_eq!(one.evaluations, 60 * 81);
        // not the single population's run: the islands draw their own streams
        let single = run(&Sphere, &config(1), vec![], &mut keep_going, &Cancel::new()).unwrap();
        assert_ne!(single.history, one.history);
        // every island keeps its elites, and a migration replaces only the worst: the
        // best of the islands never gets worse from one generation to the next
        let best: Vec<f64> = one.history.iter().map(|h| h.best_cost).collect();
        assert!(best.windows(2).all(|w| w[1] <= w[0]), "{best:?}");
        assert_eq!(one.best_score.cost, best[80]);
    }

    #[test]
    fn a_stall_on_islands_stops_within_a_batch_as_a_single_population_would() {
        let mut keep_going = |_: &GenerationStats| ControlFlow::Continue(());
        let c = GaConfig {
            islands: Islands {
                count: 2,
                interval: 50,
                migrants: 1,
            },
            stall_generations: Some(5),
            ..config(2)
        };
        let r = run(&Sphere, &c, vec![], &mut keep_going, &Cancel::new()).unwrap();
        assert_eq!(r.stop, StopReason::Stalled);
        assert!(r.history.len() < 81);
        assert_eq!(r.evaluations, 60 * r.history.len());
    }

    #[test]
    fn island_sizes_share_the_population() {
        assert_eq!(islands::island_sizes(250, 4), vec![63, 63, 62, 62]);
        assert_eq!(islands::island_sizes(60, 3), vec![20, 20, 20]);
    }

    #[test]
    fn infeasible_fitness_is_below_every_feasible_one() {
        let scores = [
            Score {
                feasible: true,
                cost: 100.0,
            },
            Score {
                feasible: false,
                cost: 1.0,
            },
            Score {
                feasible: true,
                cost: 2.0,
            },
        ];
        let f = fitnesses(&scores);
        assert!(f[1] < f[0] && f[0] < f[2]);
    }

    #[test]
    fn observer_can_interrupt() {
        let mut stop_at_3 = |s: &GenerationStats| {
            if s.generation == 3 {
                ControlFlow::Break(())
            } else {
                ControlFlow::Continue(())
            }
        };
        let r = run(&Sphere, &config(1), vec![], &mut stop_at_3, &Cancel::new());
        assert!(matches!(r, Err(Error::Interrupted)));
    }

    #[test]
    fn a_raised_cancel_ends_the_run_while_it_scores() {
        let cancel = Cancel::new();
        cancel.cancel();
        let mut never_asked = |_: &GenerationStats| -> ControlFlow<()> {
            panic!("a cancelled run must stop before the first generation is reported")
        };
        let r = run(&Sphere, &config(1), vec![], &mut never_asked, &cancel);
        assert!(matches!(r, Err(Error::Interrupted)));
    }
}
