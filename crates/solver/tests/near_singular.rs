//! Near-singular poses (issue 9): recall without extra points against
//! `tests/data/near_singular`, and the three examples.

use std::path::PathBuf;

use modik_cases::{CaseSet, compare_grouped};
use modik_kinematics::Chain;
use modik_solver::{Mode, SolveOptions, solve};

fn load(robot: &str) -> (CaseSet, Chain) {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../tests/data/near_singular");
    CaseSet::load(&dir.join(robot)).expect("case files load")
}

/// (matched, truth, extra + duplicates, poses) over the δ > 0 poses of `robot` with δ in
/// `deltas`.
fn run(robot: &str, mode: Mode, deltas: &[f64]) -> (usize, usize, usize) {
    let (cases, chain) = load(robot);
    let opts = SolveOptions {
        mode,
        ..SolveOptions::default()
    };
    let (mut hit, mut total, mut wrong) = (0, 0, 0);
    for pose in &cases.poses {
        let delta = pose.delta.expect("near-singular case");
        if !deltas.contains(&delta) {
            continue;
        }
        let problem = pose.problem(&chain).unwrap();
        let set = solve(&problem, &opts).unwrap();
        let found: Vec<Vec<f64>> = set.solutions.iter().map(|s| s.q.clone()).collect();
        let m = compare_grouped(chain.joints(), &pose.solutions, &found, 1e-4);
        if m.matched < m.truth || m.extra + m.duplicates > 0 {
            eprintln!(
                "{robot} {mode:?} pose {} ({} δ={delta:e}): {}/{} extra {} dups {} (found {})",
                pose.index,
                pose.moved_joint.as_deref().unwrap_or("?"),
                m.matched,
                m.truth,
                m.extra,
                m.duplicates,
                found.len()
            );
        }
        hit += m.matched;
        total += m.truth;
        wrong += m.extra + m.duplicates;
    }
    eprintln!("{robot} {mode:?}: {hit}/{total}, wrong {wrong}");
    (hit, total, wrong)
}

const ALL: [f64; 5] = [1e-2, 1e-3, 1e-4, 1e-5, 1e-6];

#[test]
fn near_singular_fast_mode_finds_every_solution_and_nothing_else() {
    for robot in ["puma560", "ur5", "arm4", "canadarm2_like_j4_locked"] {
        let (hit, total, wrong) = run(robot, Mode::Fast, &ALL);
        assert_eq!((hit, wrong), (total, 0), "{robot}");
    }
}
