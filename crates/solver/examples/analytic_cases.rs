//! Whole analytic solves (`Mode::Analytic`: classification, closed form, the collector's
//! limits mapping, FK check, deduplication, σ_min per solution), one thread: the ground-truth
//! poses of the case robots (recall) and FK-generated poses of iiwa14 with joint 3 locked
//! and the decomposable shipped assemblies. The harness `valgrind --tool=callgrind` profiles:
//!
//! ```text
//! cargo run --release -p modik-solver --example analytic_cases -- puma560,iiwa14 20
//! valgrind --tool=callgrind --toggle-collect='modik_solver::solve::solve_with*' \
//!     target/release/examples/analytic_cases puma560 1
//! ```
//! (subjects comma-separated: `puma560`, `ur5`, `arm4`, `gen6r`, `iiwa14`, `puma_like`, `spatial4`,
//! `gen6r_5r` — gen6r with joint 3 locked, a 5R, at its own FK poses — and `gen6r_5r_out`,
//! the same 5R at FK poses of gen6r; then the rounds over the poses). Every solution is FK-checked here again and its σ_min
//! compared with the SVD's; `first` is the time of the chain's first solve, with the minor
//! page faults it took (Linux).

use std::time::Instant;

use modik_cases::{CaseSet, compare};
use modik_kinematics::Chain;
use modik_kinematics::nalgebra::{DMatrix, Isometry3, Matrix6xX};
use modik_solver::{Mode, Problem, SolveOptions, solve};

/// The process's minor page faults so far (Linux: field 10 of `/proc/self/stat`), which
/// tell a first solve's cold code and data (pages mapped on first touch) from its own work.
fn minor_faults() -> Option<u64> {
    let stat = std::fs::read_to_string("/proc/self/stat").ok()?;
    // the command name (field 2) is parenthesised and may hold spaces
    let rest = &stat[stat.rfind(')')? + 2..];
    rest.split(' ').nth(7)?.parse().ok()
}

/// A subject: its chain, the locks, its poses and (case robots) the true solutions.
struct Subject {
    chain: Chain,
    lock: Option<(&'static str, f64)>,
    targets: Vec<Isometry3<f64>>,
    truth: Vec<Option<Vec<Vec<f64>>>>,
}

fn load(name: &str) -> Result<Subject, Box<dyn std::error::Error>> {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let (file, lock) = match name {
        "puma560" | "ur5" | "arm4" | "gen6r" => {
            let (cases, chain) = CaseSet::load(&root.join("tests/data/cases").join(name))?;
            let poses: Vec<_> = cases.poses.iter().filter(|p| p.reachable).collect();
            return Ok(Subject {
                targets: poses.iter().map(|p| p.target()).collect(),
                truth: poses.iter().map(|p| Some(p.solutions.clone())).collect(),
                chain,
                lock: None,
            });
        }
        "gen6r_5r" | "gen6r_5r_out" => {
            // a 5R (joint 3 locked), at its own FK poses or at the 6R's (out of its reach
            // but for a 5-dimensional set)
            let (_, chain) = CaseSet::load(&root.join("tests/data/cases/gen6r"))?;
            let lock = Some(("joint3", 0.4));
            let own = if name == "gen6r_5r" { lock } else { None };
            return Ok(Subject {
                targets: modik_cases::fk_targets(&chain, own, 30, 11),
                truth: vec![None; 30],
                chain,
                lock,
            });
        }
        "iiwa14" => ("tests/data/robots/iiwa14.urdf", Some(("iiwa_joint_3", 0.4))),
        "puma_like" => ("assemblies/puma_like.urdf", None),
        "spatial4" => ("assemblies/spatial4.urdf", None),
        _ => return Err(format!("unknown subject `{name}`").into()),
    };
    let urdf = std::fs::read_to_string(root.join(file))?;
    let chain = Chain::from_urdf_str(&urdf, None, None)?;
    let targets = modik_cases::fk_targets(&chain, lock, 30, 11);
    Ok(Subject {
        truth: vec![None; targets.len()],
        chain,
        lock,
        targets,
    })
}

/// σ_min by a full SVD of the free Jacobian, the reference.
fn svd_sigma(problem: &Problem<'_>, q: &[f64]) -> f64 {
    let chain = problem.chain();
    let mut jac = Matrix6xX::zeros(chain.dof());
    let _ = chain.jacobian_unchecked(q, &mut jac);
    let free = problem.free_joints();
    DMatrix::from_fn(6, free.len(), |r, c| jac[(r, free[c])])
        .singular_values()
        .min()
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let names = args
        .next()
        .unwrap_or_else(|| "puma560,ur5,iiwa14,puma_like,spatial4,arm4".to_string());
    let reps: usize = args.next().map_or(Ok(1), |s| s.parse())?;
    let opts = SolveOptions {
        mode: Mode::Analytic,
        ..SolveOptions::default()
    };
    for name in names.split(',') {
        let subject = load(name)?;
        let chain = &subject.chain;
        let (mut matched, mut truth, mut solutions) = (0, 0, 0);
        let mut worst_sigma: f64 = 0.0;
        let mut us = Vec::new();
        let mut problems = Vec::new();
        for target in &subject.targets {
            let mut problem = Problem::new(chain, *target)?;
            if let Some((j, v)) = subject.lock {
                problem = problem.with_lock(j, v)?;
            }
            problems.push(problem);
        }
        // the poses in turn, `reps` rounds: one pose over and over would train the branch
        // predictors on its path
        let mut sets = Vec::new();
        let mut first_faults = None;
        for _ in 0..reps {
            sets.clear();
            for problem in &problems {
                // read only around the first solve: the system call and its parsing,
                // between two solves, would leave the next one colder caches
                let faults = first_faults.is_none().then(minor_faults).flatten();
                let t = Instant::now();
                sets.push(solve(problem, &opts)?);
                us.push(t.elapsed().as_secs_f64() * 1e6);
                if first_faults.is_none() {
                    first_faults = Some(minor_faults().zip(faults).map(|(b, a)| b - a));
                }
            }
        }
        for (((target, reference), problem), set) in subject
            .targets
            .iter()
            .zip(&subject.truth)
            .zip(&problems)
            .zip(&sets)
        {
            for s in &set.solutions {
                let e = modik_kinematics::pose_error(target, &chain.fk(&s.q)?);
                assert!(e.position <= 1e-6 && e.orientation <= 1e-6, "{name}: {e:?}");
                let reference = svd_sigma(problem, &s.q);
                worst_sigma = worst_sigma.max((s.sigma_min - reference).abs() / reference);
            }
            solutions += set.solutions.len();
            if let Some(reference) = reference {
                let found: Vec<Vec<f64>> = set.solutions.iter().map(|s| s.q.clone()).collect();
                let m = compare(chain.joints(), reference, &found);
                matched += m.matched;
                truth += m.truth;
            }
        }
        // the chain's first solve: the classification, and for the first subject the
        // process's cold code and data
        let first = us[0];
        us.sort_by(f64::total_cmp);
        let at = |p: f64| us[((us.len() - 1) as f64 * p).round() as usize];
        let mean = us.iter().sum::<f64>() / us.len() as f64;
        println!(
            "{name:<10} solves {:>5} solutions/pose {:>4.1} recall {} median {:>6.1} µs p95 {:>6.1} µs p99 {:>6.1} µs mean {mean:>6.1} µs first {first:>6.1} µs{} σ_min rel. err. ≤ {worst_sigma:.1e}",
            us.len(),
            solutions as f64 / subject.targets.len() as f64,
            if truth > 0 {
                format!("{:.4}", matched as f64 / truth as f64)
            } else {
                "n/a   ".into()
            },
            at(0.5),
            at(0.95),
            at(0.99),
            match first_faults.flatten() {
                Some(n) => format!(" ({n} page faults)"),
                None => String::new(),
            },
        );
    }
    Ok(())
}
