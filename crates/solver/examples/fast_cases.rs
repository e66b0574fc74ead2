//! Numeric fast mode (analytic path off) on the ground-truth cases, one thread: recall, median and p95 per pose, FK
//! evaluations. The harness `perf record` and `valgrind --tool=callgrind` profile:
//!
//! ```text
//! cargo run --release -p modik-solver --example fast_cases -- gen6r 3
//! ```
//! (robots comma-separated — `near_singular/puma560` for a near-singular set —, the runs
//! (seeds) per pose, optionally `fast.patience`,
//! `fast.min_starts` and `fast.even_patience`). Prints the poses with a missed solution and, per outcome of a
//! refinement start, the starts per solve and the FK evaluations per start.

use std::time::Instant;

use modik_cases::{CaseSet, compare, compare_grouped};
use modik_solver::{Observe, Refined, SolveOptions, solve_with};

/// Starts and FK evaluations by outcome.
#[derive(Default)]
struct Tally {
    /// duplicate exit, abandoned, converged, other
    starts: [u64; 4],
    fk: [u64; 4],
}

impl Observe for Tally {
    fn on_refined(&mut self, r: &Refined) {
        let k = if r.duplicate_of.is_some() {
            0
        } else if r.abandoned {
            1
        } else if r.converged {
            2
        } else {
            3
        };
        self.starts[k] += 1;
        self.fk[k] += r.fk_evals;
    }
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let robots = args
        .next()
        .unwrap_or_else(|| "puma560,ur5,gen6r".to_string());
    let runs: u64 = args.next().map_or(Ok(1), |s| s.parse())?;
    // the numeric path: decomposable chains (PUMA, UR5) would take the closed form
    let mut fast = modik_solver::FastParams {
        analytic: false,
        ..modik_solver::FastParams::default()
    };
    if let Some(p) = args.next() {
        fast.patience = p.parse()?;
    }
    if let Some(p) = args.next() {
        fast.min_starts = p.parse()?;
    }
    if let Some(p) = args.next() {
        fast.even_patience = p.parse()?;
    }
    let data = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../tests/data");
    for robot in robots.split(',') {
        // `near_singular/NAME`: the near-singular set, δ > 0, roots within 1e-4 one solution
        let near = robot.strip_prefix("near_singular/");
        let dir = match near {
            Some(name) => data.join("near_singular").join(name),
            None => data.join("cases").join(robot),
        };
        let (cases, chain) = CaseSet::load(&dir)?;
        let (mut matched, mut truth, mut wrong, mut fk) = (0, 0, 0, 0u64);
        let mut us = Vec::new();
        let mut tally = Tally::default();
        let poses = cases
            .poses
            .iter()
            .filter(|p| p.reachable && (near.is_none() || p.delta.is_some_and(|d| d > 0.0)));
        for pose in poses {
            let problem = pose.problem(&chain)?;
            for run in 0..runs {
                let opts = SolveOptions {
                    seed: 1 + run,
                    fast: fast.clone(),
                    ..SolveOptions::default()
                };
                let t = Instant::now();
                let set = solve_with(&problem, &opts, &mut tally)?;
                us.push(t.elapsed().as_secs_f64() * 1e6);
                let found: Vec<Vec<f64>> = set.solutions.iter().map(|s| s.q.clone()).collect();
                let m = match near {
                    Some(_) => compare_grouped(chain.joints(), &pose.solutions, &found, 1e-4),
                    None => compare(chain.joints(), &pose.solutions, &found),
                };
                if m.matched < m.truth || m.extra + m.duplicates > 0 {
                    println!(
                        "    miss: pose {} seed {} found {}/{}, {} extra, {} duplicates",
                        pose.index,
                        1 + run,
                        m.matched,
                        m.truth,
                        m.extra,
                        m.duplicates
                    );
                }
                wrong += m.extra + m.duplicates;
                matched += m.matched;
                truth += m.truth;
                fk += set.stats.fk_evaluations;
            }
        }
        us.sort_by(f64::total_cmp);
        let at = |p: f64| us[((us.len() - 1) as f64 * p).round() as usize];
        println!(
            "{robot:<8} solves {:>4} recall {:.5} ({matched}/{truth}) wrong {wrong} median {:>7.1} µs p95 {:>7.1} µs FK/solve {:>6.0}",
            us.len(),
            matched as f64 / truth.max(1) as f64,
            at(0.5),
            at(0.95),
            fk as f64 / us.len() as f64
        );
        let n = us.len() as f64;
        for (k, label) in ["duplicate exit", "abandoned", "converged", "other"]
            .iter()
            .enumerate()
        {
            println!(
                "    {label:<15} starts/solve {:>6.1}  FK/start {:>5.1}",
                tally.starts[k] as f64 / n,
                tally.fk[k] as f64 / tally.starts[k].max(1) as f64
            );
        }
    }
    Ok(())
}
