//! Heap allocations of a closed-form solve: one per reported solution (its joint vector) and
//! a few for the set itself. A decomposable arm's pose takes about 5 µs, of which each
//! allocation and its free cost tens of nanoseconds; this keeps the count from creeping up.

use std::path::Path;

use modik_cases::CaseSet;
use modik_solver::{Mode, Problem, SolveOptions, solve};

/// Allocations a typical pose's solve makes besides one vector per solution, per chain: for
/// the decomposable families the solution list, the closed form's list, the method name, a
/// buffer of free values and the search's record per solution; for the general 6R also the
/// elimination's renumbered loop.
const TYPICAL: [(&str, usize); 3] = [("puma560", 5), ("ur5", 5), ("gen6r", 10)];
/// At most this many on any pose: an ill-conditioned solution's σ_min takes an SVD
/// (5 allocations each), and a general-6R pose may try a second numbering of the loop.
const WORST: usize = 32;

#[test]
fn a_closed_form_solve_allocates_once_per_solution_and_a_few_times_more() {
    let cases = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../tests/data/cases");
    let opts = SolveOptions {
        mode: Mode::Analytic,
        ..SolveOptions::default()
    };
    for (name, typical) in TYPICAL {
        let (set, chain) = CaseSet::load(&cases.join(name)).expect("the case set loads");
        let problems: Vec<Problem<'_>> = set
            .poses
            .iter()
            .filter(|p| p.reachable)
            .map(|p| Problem::new(&chain, p.target()).expect("a valid target"))
            .collect();
        // the first solve classifies the chain and makes the thread's buffers
        solve(&problems[0], &opts).expect("a closed-form answer");
        let mut extra: Vec<usize> = problems
            .iter()
            .map(|problem| {
                let mut solutions = 0;
                let info = allocation_counter::measure(|| {
                    let set = solve(problem, &opts).expect("a closed-form answer");
                    solutions = set.solutions.len();
                });
                assert!(solutions > 0, "{name}: a reachable pose without solutions");
                info.count_total as usize - solutions
            })
            .collect();
        extra.sort_unstable();
        let (median, worst) = (extra[extra.len() / 2], extra[extra.len() - 1]);
        println!("{name}: besides the solutions, {median} allocations (median), {worst} at most");
        assert!(
            median <= typical,
            "{name}: {median} allocations besides the solutions"
        );
        assert!(
            worst <= WORST,
            "{name}: a pose with {worst} besides its solutions"
        );
    }
}
