//! Recall and correctness against the ground-truth cases in tests/data/cases.

mod common;

use modik_cases::compare;
use modik_solver::{Mode, Problem, SolveOptions, solve};

/// Solves every reachable pose of `robot`; checks FK of each solution and returns
/// (matched, total, extra) where extra counts solutions not in the ground truth.
fn run(robot: &str, opts: &SolveOptions, max_poses: usize) -> (usize, usize, usize) {
    let (cases, chain) = common::load(robot);
    let (mut hit, mut total, mut extra) = (0, 0, 0);
    for pose in cases.poses.iter().filter(|p| p.reachable).take(max_poses) {
        let target = pose.target();
        let problem = Problem::new(&chain, target).unwrap();
        let set = solve(&problem, opts).unwrap();
        for s in &set.solutions {
            let e = modik_kinematics::pose_error(&target, &chain.fk(&s.q).unwrap());
            assert!(
                e.position <= 1e-6 && e.orientation <= 1e-6,
                "{robot} pose {}: FK error {e:?}",
                pose.index
            );
            assert!(
                chain.within_limits(&s.q, 1e-12),
                "{robot} pose {}: out of limits",
                pose.index
            );
        }
        let found: Vec<Vec<f64>> = set.solutions.iter().map(|s| s.q.clone()).collect();
        let h = compare(chain.joints(), &pose.solutions, &found).matched;
        if h < pose.solutions.len() {
            eprintln!(
                "{robot} pose {}: {h}/{} (found {})",
                pose.index,
                pose.solutions.len(),
                found.len()
            );
        }
        hit += h;
        total += pose.solutions.len();
        extra += found.len().saturating_sub(h);
    }
    (hit, total, extra)
}

fn check_recall(robot: &str, mode: Mode, max_poses: usize, min_recall: f64) {
    let opts = SolveOptions {
        mode,
        ..SolveOptions::default()
    };
    check_recall_with(robot, &opts, max_poses, min_recall);
}

fn check_recall_with(robot: &str, opts: &SolveOptions, max_poses: usize, min_recall: f64) {
    let mode = opts.mode;
    let (hit, total, extra) = run(robot, opts, max_poses);
    let recall = hit as f64 / total as f64;
    eprintln!("{robot} {mode:?}: recall {hit}/{total} = {recall:.4}, extra {extra}");
    assert!(
        recall >= min_recall,
        "{robot} {mode:?} recall {recall} < {min_recall}"
    );
    assert_eq!(extra, 0, "{robot}: solutions not in the ground truth");
}

#[test]
fn fast_mode_puma560_recall() {
    check_recall("puma560", Mode::Fast, 30, 0.99);
}

#[test]
fn fast_mode_ur5_recall() {
    check_recall("ur5", Mode::Fast, 30, 0.99);
}

#[test]
fn fast_mode_gen6r_recall() {
    check_recall("gen6r", Mode::Fast, 30, 0.99);
}

/// The numeric path fast mode falls back on (chains without a closed form, poses the
/// general-6R elimination calls incomplete), on the general 6R.
#[test]
fn numeric_fast_mode_gen6r_recall() {
    let mut opts = SolveOptions::default();
    opts.fast.analytic = false;
    check_recall_with("gen6r", &opts, 30, 0.99);
}

#[test]
fn fast_mode_arm4_recall() {
    check_recall("arm4", Mode::Fast, 15, 0.99);
}

#[test]
fn paper_mode_puma560_finds_all_eight() {
    check_recall("puma560", Mode::Paper, 3, 0.99);
}

#[test]
fn quasi_newton_refinement_finds_the_puma560_solutions() {
    // the paper's refinement (argmin L-BFGS on eq. 8) followed by the same polish
    let (cases, chain) = common::load("puma560");
    let mut opts = SolveOptions::default();
    opts.refine.method = modik_solver::RefineMethod::QuasiNewton;
    for pose in cases.poses.iter().filter(|p| p.reachable).take(3) {
        let set = solve(&Problem::new(&chain, pose.target()).unwrap(), &opts).unwrap();
        let found: Vec<Vec<f64>> = set.solutions.iter().map(|s| s.q.clone()).collect();
        let m = compare(chain.joints(), &pose.solutions, &found);
        assert_eq!(
            (m.matched, m.extra, m.duplicates),
            (m.truth, 0, 0),
            "pose {}",
            pose.index
        );
    }
}

#[test]
fn an_odd_solution_count_on_a_full_turn_6r_keeps_the_search_going() {
    // even patience 1: once a root is known the search would stop at the first start
    // without a new one, and at every regular general-6R pose an odd count means a root is
    // still missing (its count is even), so the parity rule is what makes every count here
    // even (patience 32 applies until the first root is found)
    let (cases, chain) = common::load("gen6r");
    let mut opts = SolveOptions::default();
    opts.fast.analytic = false;
    opts.fast.patience = 32;
    opts.fast.even_patience = 1;
    opts.fast.min_starts = 1;
    for pose in cases.poses.iter().filter(|p| p.reachable) {
        for seed in 1..=3 {
            opts.seed = seed;
            let set = solve(&Problem::new(&chain, pose.target()).unwrap(), &opts).unwrap();
            assert_eq!(
                set.solutions.len() % 2,
                0,
                "pose {} seed {seed}: {} solutions",
                pose.index,
                set.solutions.len()
            );
        }
    }
}
