//! The entry points and the paper and multistart modes; fast mode is `fast.rs`, the
//! post-processing stages `postprocess.rs` and `collect.rs`.

use std::time::Instant;

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::collect::Collector;
use crate::error::Result;
use crate::fast::run_fast;
use crate::niching::Niching;
use crate::observe::Observe;
use crate::params::{GaParams, Mode, SolveOptions};
use crate::postprocess::{cluster_twice, filter};
use crate::problem::Problem;
use crate::refine::Refiner;
use crate::solution::SolutionSet;

/// Finds all IK solutions of `problem`.
///
/// * [`Mode::Paper`]: Table V GA to termination (eq. 16), filter by ε, cluster in [-π, π]
///   then [0, 2π), refine every centre.
/// * [`Mode::Fast`]: optionally a GA at a fraction of Table V's populations for a few
///   generations whose businessmen are the first starts (off by default, see
///   [`FastParams`](crate::FastParams)), then refinement from random starts until no new
///   solution has appeared for `patience` starts and as many again as the last one took.
///   On a chain whose free joints are all rotational with a full turn and as many as the
///   task's dimensions (a 6R with ±π limits and a full pose), FK maps a torus onto the task
///   space and misses some targets, so its mod-2 degree is 0 and every regular target has an
///   even number of solutions: there, while the solutions known are all well-conditioned,
///   an odd count keeps the search going (up to `max_starts`) and an even one stops after
///   the shorter `even_patience`.
/// * [`Mode::Multistart`]: refinement from uniformly random starts only, within an FK budget.
///
/// Free rotational joints in a row about one line (two base rotations stacked) move the tip
/// through the sum of their angles only: such a chain is solved with each run merged into
/// one joint, and each solution is reported as samples of its continuum (`continuum`, a
/// note naming the joints; σ_min is the merged chain's, the original's being 0).
///
/// The same problem, options and seed give the same result on any number of threads.
pub fn solve(problem: &Problem<'_>, opts: &SolveOptions) -> Result<SolutionSet> {
    solve_with(problem, opts, &mut ())
}

/// [`solve`] reporting every GA generation and refinement to `observer` as it runs.
pub fn solve_with<O: Observe>(
    problem: &Problem<'_>,
    opts: &SolveOptions,
    observer: &mut O,
) -> Result<SolutionSet> {
    let start = Instant::now();
    opts.validate()?;
    let mut set = solve_classes(problem, opts, observer)?;
    if opts.windings {
        crate::windings::lift(problem, &mut set);
    }
    set.stats.seconds = start.elapsed().as_secs_f64();
    Ok(set)
}

/// [`solve_with`] up to one solution per class modulo 2π.
fn solve_classes<O: Observe>(
    problem: &Problem<'_>,
    opts: &SolveOptions,
    observer: &mut O,
) -> Result<SolutionSet> {
    if let Some(rolled) = crate::axis::Rolled::of(problem) {
        return rolled.solve(problem, opts.self_motion.max_step, |p| {
            solve_classes(p, opts, observer)
        });
    }
    let families_apply = opts.self_motion.enabled
        && matches!(opts.mode, Mode::Fast | Mode::Analytic)
        && crate::self_motion::applies(problem);
    if families_apply && let Some(set) = crate::self_motion::solve_families(problem, opts)? {
        return Ok(set);
    }
    if let Some(merged) = crate::coaxial::Merged::cached(problem) {
        return merged.solve(problem, |p| solve_regular(p, opts, observer));
    }
    solve_regular(problem, opts, observer)
}

/// [`solve_with`] on a chain without coaxial neighbours.
fn solve_regular<O: Observe>(
    problem: &Problem<'_>,
    opts: &SolveOptions,
    observer: &mut O,
) -> Result<SolutionSet> {
    let (ga_params, capped) = opts
        .ga
        .clone()
        .unwrap_or_default()
        .resolve_noting(problem.dim());
    let mut out = Collector::new(problem, &opts.refine, observer);
    if opts.runs_ga() {
        ga_params.validate()?;
        out.notes.extend(capped);
    }
    let mut analytic = None;
    match opts.mode {
        Mode::Paper => run_paper(problem, ga_params, opts, &mut out),
        Mode::Fast => {
            let answer = match opts.fast.analytic {
                true => crate::analytic::run(problem, opts, false)?,
                false => None,
            };
            // no closed-form solution (out of reach) or a continuum: the numeric search
            // reports the closest local optima or traces the singular family
            let keep = |a: &crate::analytic::Answer| {
                a.is_regular() || (!opts.fast.local_optima && a.is_surely_empty())
            };
            match answer.filter(keep) {
                Some(a) => analytic = Some(a.collect(problem, &mut out)),
                None => run_fast(problem, ga_params, opts, &mut out),
            }
        }
        Mode::Multistart => run_multistart(problem, opts, &mut out),
        Mode::Analytic => {
            analytic =
                crate::analytic::run(problem, opts, true)?.map(|a| a.collect(problem, &mut out));
        }
    }
    Ok(match analytic {
        Some(a) => {
            let mut set = out.finish(a.method);
            set.continuum |= a.continuum;
            set.incomplete |= a.incomplete;
            set
        }
        None => out.finish("numeric".to_string()),
    })
}

fn run_paper(
    problem: &Problem<'_>,
    params: GaParams,
    opts: &SolveOptions,
    out: &mut Collector<'_, '_>,
) {
    let (filter_mu, r_cluster) = (params.filter_mu, params.r_cluster);
    let mut ga = Niching::new(problem, params, opts.seed);
    out.observer.on_generation(&ga);
    while ga.terminated().is_none() {
        ga.next_iter();
        out.observer.on_generation(&ga);
    }
    out.stats.generations = ga.generation();
    out.stats.fk_evaluations += ga.fk_evaluations();
    let pts = filter(&ga, filter_mu);
    let centres = cluster_twice(problem, &pts, r_cluster);
    out.refine_centres(problem, &centres, &opts.refine);
}

fn run_multistart(problem: &Problem<'_>, opts: &SolveOptions, out: &mut Collector<'_, '_>) {
    let m = problem.dim();
    let budget = opts.multistart_fk_budget;
    let mut rng = ChaCha8Rng::seed_from_u64(opts.seed);
    let (lo, hi) = problem.limits();
    let mut refiner = Refiner::new(problem);
    let mut x = vec![0.0; m];
    let mut starts = 0usize;
    loop {
        let done = match budget {
            Some(b) => out.stats.fk_evaluations >= b,
            None => starts >= 200,
        };
        if done {
            break;
        }
        for k in 0..m {
            x[k] = rng.random_range(lo[k]..=hi[k]);
        }
        let r = refiner.refine(problem, &x, &opts.refine);
        out.add(&r);
        starts += 1;
    }
}
