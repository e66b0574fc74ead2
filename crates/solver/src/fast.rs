//! Fast mode: an optional small niching GA whose businessmen are the first starts, then
//! refinement from random starts until the completion rule says no solution is left.

use modik_kinematics::PoseError;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::Real;
use crate::collect::Collector;
use crate::niching::Niching;
use crate::params::{GaParams, SolveOptions};
use crate::problem::Problem;
use crate::refine::Refiner;

pub(crate) fn run_fast(
    problem: &Problem<'_>,
    params: GaParams,
    opts: &SolveOptions,
    out: &mut Collector<'_, '_>,
) {
    let fast = &opts.fast;
    let m = problem.dim();
    let mut refiner = Refiner::new(problem);
    let mut seq = StartSequence::default();

    // a small niching GA for a few generations: its businessmen are spread ≥ d_min apart
    // over the low-error regions, so they seed refinement in distinct basins
    if fast.generations > 0 {
        let scale = fast.population_scale;
        let b = ((params.businessmen as Real * scale).round() as usize).max(4);
        let c = ((params.customers as Real * scale).round() as usize)
            .max(4 * m)
            .max(2 * b);
        let small = GaParams {
            businessmen: b,
            customers: c,
            n_limit: 3 * b,
            t_max: params.t_max.min(fast.generations * 4),
            ..params
        };
        let mut ga = Niching::new(problem, small, opts.seed);
        out.observer.on_generation(&ga);
        for _ in 0..fast.generations {
            if ga.terminated().is_some() {
                break;
            }
            ga.next_iter();
            out.observer.on_generation(&ga);
        }
        out.stats.generations = ga.generation();
        out.stats.fk_evaluations += ga.fk_evaluations();
        let mut order: Vec<usize> = (0..b).collect();
        let f = ga.businessman_fitness();
        order.sort_by(|&i, &j| f[i].total_cmp(&f[j]));
        out.stats.niches_ga = b;
        let mut full = problem.full_buffer();
        let budget = fast.max_fk_evaluations.unwrap_or(u64::MAX);
        for &k in &order {
            if out.stats.fk_evaluations >= budget {
                break;
            }
            let x = &ga.businessmen()[k * m..(k + 1) * m];
            let before = problem.error_at(x, &mut full);
            seq.start(&mut refiner, problem, x, Some(before), opts, out);
        }
    }

    // completion: random restarts until no new solution for `patience` starts and for as
    // many starts again as it took to find the last one (a rare basin found late is a sign
    // that more may be left)
    let mut rng = ChaCha8Rng::seed_from_u64(opts.seed ^ 0x9E37_79B9_7F4A_7C15);
    let (lo, hi) = problem.limits();
    let mut x = vec![0.0; m];
    let mut completion = 0usize;
    let budget = fast.max_fk_evaluations.unwrap_or(u64::MAX);
    while completion < fast.max_starts
        && out.stats.fk_evaluations < budget
        && (completion < fast.min_starts
            || seq.since_new < fast.patience.max(seq.last_new)
            || out.unseen_mass(seq.starts) > fast.unseen_mass)
    {
        for k in 0..m {
            x[k] = rng.random_range(lo[k]..=hi[k]);
        }
        seq.start(&mut refiner, problem, &x, None, opts, out);
        completion += 1;
    }
}

/// Counts refinement starts for the completion rule.
#[derive(Debug, Default)]
struct StartSequence {
    starts: usize,
    since_new: usize,
    last_new: usize,
}

impl StartSequence {
    /// One refinement start; `centre` is the start's error when it is a GA niche centre.
    fn start(
        &mut self,
        refiner: &mut Refiner,
        problem: &Problem<'_>,
        x: &[Real],
        centre: Option<PoseError>,
        opts: &SolveOptions,
        out: &mut Collector<'_, '_>,
    ) {
        let r = refiner.refine_near(problem, x, &opts.refine, out.known());
        self.starts += 1;
        let new = match centre {
            Some(before) => out.add_centre(x, before, &r),
            None => out.add(&r),
        };
        if new {
            self.since_new = 0;
            self.last_new = self.starts;
        } else {
            self.since_new += 1;
        }
    }
}
