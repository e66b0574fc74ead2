//! The analytic path against the ground truth and against the numeric fast mode.

mod common;

use modik_cases::compare;
use modik_kinematics::Chain;
use modik_solver::{
    Error, Mode, Problem, RefineParams, Refiner, SolutionSet, SolveOptions, same_configuration,
    solve,
};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;

fn analytic() -> SolveOptions {
    SolveOptions {
        mode: Mode::Analytic,
        ..SolveOptions::default()
    }
}

fn numeric() -> SolveOptions {
    let mut o = SolveOptions::default();
    o.fast.analytic = false;
    o
}

fn load(rel: &str) -> Chain {
    let path = format!("{}/../../{rel}", env!("CARGO_MANIFEST_DIR"));
    let urdf = std::fs::read_to_string(&path).unwrap();
    Chain::from_urdf_str(&urdf, None, None).unwrap()
}

fn problem<'a>(chain: &'a Chain, q: &[f64], locks: &[(usize, f64)]) -> Problem<'a> {
    let mut p = Problem::new(chain, chain.fk(q).unwrap()).unwrap();
    for &(i, v) in locks {
        p = p.with_lock(&chain.joints()[i].name, v).unwrap();
    }
    p
}

#[test]
fn ground_truth_recall_is_one() {
    for (robot, family) in [
        ("puma560", "analytic:spherical-wrist+2-parallel"),
        ("ur5", "analytic:3-parallel+2-intersecting"),
        ("arm4", "analytic:4r-1+3-parallel"),
        ("gen6r", "analytic:general-6r"),
    ] {
        let (cases, chain) = common::load(robot);
        let (mut hit, mut total, mut extra) = (0, 0, 0);
        for pose in &cases.poses {
            let target = pose.target();
            let set = solve(&Problem::new(&chain, target).unwrap(), &analytic()).unwrap();
            assert_eq!(set.method, family);
            assert!(!set.continuum, "{robot} pose {}", pose.index);
            for s in &set.solutions {
                let e = modik_kinematics::pose_error(&target, &chain.fk(&s.q).unwrap());
                assert!(e.position <= 1e-9 && e.orientation <= 1e-9, "{e:?}");
                assert!(chain.within_limits(&s.q, 1e-12));
            }
            let found: Vec<Vec<f64>> = set.solutions.iter().map(|s| s.q.clone()).collect();
            let m = compare(chain.joints(), &pose.solutions, &found);
            hit += m.matched;
            total += pose.solutions.len();
            extra += found.len() - m.matched;
            if !pose.reachable {
                assert!(
                    found.is_empty(),
                    "{robot} pose {} is unreachable",
                    pose.index
                );
            }
        }
        eprintln!("{robot}: recall {hit}/{total}, extra {extra}");
        assert_eq!(hit, total, "{robot}: recall below 1");
        assert_eq!(extra, 0, "{robot}: solutions not in the ground truth");
    }
}

/// Analytic and numeric solution sets of `n` random reachable poses: every numeric
/// solution, Newton-polished to 1e-12 (near a singular pose the numeric acceptance at 1e-6
/// takes points up to 1e-2 rad from the root), is an analytic one. Returns
/// (analytic solutions, analytic solutions the numeric mode missed, numeric points that
/// polish onto no root).
fn cross_check(
    chain: &Chain,
    locks: &[(usize, f64)],
    n: usize,
    seed: u64,
) -> (usize, usize, usize) {
    let poses: Vec<Vec<f64>> = {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        (0..n)
            .map(|_| {
                let mut q: Vec<f64> = chain
                    .joints()
                    .iter()
                    .map(|j| rng.random_range(j.lower..=j.upper))
                    .collect();
                for &(i, v) in locks {
                    q[i] = v;
                }
                q
            })
            .collect()
    };
    let joints = chain.joints();
    let same = |a: &[f64], b: &[f64]| same_configuration(joints, a, b, 1e-4, 1e-6);
    let results: Vec<(usize, usize, usize)> = poses
        .par_iter()
        .map(|q| {
            let p = problem(chain, q, locks);
            let a: SolutionSet = solve(&p, &analytic()).unwrap();
            let num: SolutionSet = solve(&p, &numeric()).unwrap();
            assert_eq!(num.method, "numeric");
            assert!(
                a.solutions.iter().any(|s| same(&s.q, q)),
                "{}: generating vector {q:?} not among the analytic solutions",
                chain.name()
            );
            let tight = RefineParams {
                position_tol: 1e-12,
                orientation_tol: 1e-12,
                ..RefineParams::default()
            };
            let mut refiner = Refiner::new(&p);
            let mut full = p.full_buffer();
            // a numeric point the polish cannot bring to 1e-12 is no root at all (a spurious
            // near-singular point): counted, not matched
            let mut spurious = 0;
            let mut polished: Vec<Vec<f64>> = Vec::new();
            for s in &num.solutions {
                let r = refiner.polish(&p, &p.gather(&s.q), &tight);
                if !r.converged {
                    spurious += 1;
                    continue;
                }
                p.scatter(&r.x, &mut full);
                polished.push(full.clone());
            }
            for s in &polished {
                assert!(
                    a.solutions.iter().any(|t| same(s, &t.q)),
                    "{}: numeric solution {:?} of FK({q:?}) missing from the analytic set",
                    chain.name(),
                    s
                );
            }
            let missed = a
                .solutions
                .iter()
                .filter(|s| !polished.iter().any(|t| same(&s.q, t)))
                .count();
            (a.solutions.len(), missed, spurious)
        })
        .collect();
    let total = results.iter().map(|r| r.0).sum();
    let missed = results.iter().map(|r| r.1).sum();
    let spurious = results.iter().map(|r| r.2).sum();
    (total, missed, spurious)
}

#[test]
fn analytic_and_numeric_sets_agree_on_random_poses() {
    let iiwa = load("tests/data/robots/iiwa14.urdf");
    let canadarm = load("assemblies/canadarm2_like.urdf");
    // name, chain, locks, poses
    type Case = (String, Chain, Vec<(usize, f64)>, usize);
    let robots: Vec<Case> = vec![
        ("puma560".into(), common::load("puma560").1, vec![], 600),
        ("ur5".into(), common::load("ur5").1, vec![], 600),
        ("arm4".into(), common::load("arm4").1, vec![], 300),
        ("gen6r".into(), common::load("gen6r").1, vec![], 600),
        // 5R and 4R: completed to a 6R by virtual joints
        (
            "gen6r (joint 3 locked)".into(),
            common::load("gen6r").1,
            vec![(2, 0.4)],
            300,
        ),
        (
            "puma560 (joint 3 locked)".into(),
            common::load("puma560").1,
            vec![(2, 0.4)],
            300,
        ),
        (
            "ur5 (joint 1 locked)".into(),
            common::load("ur5").1,
            vec![(0, 0.4)],
            300,
        ),
        (
            "gen6r (joints 1, 6 locked)".into(),
            common::load("gen6r").1,
            vec![(0, 0.4), (5, -0.9)],
            200,
        ),
        ("iiwa14 (joint 3 locked)".into(), iiwa, vec![(2, 0.4)], 400),
        // general 6R KCs of the shipped inventory (a renumbered loop)
        (
            "wmrr_kc144000013".into(),
            load("tests/data/robots/wmrr_kc144000013.urdf"),
            vec![],
            200,
        ),
        (
            "wmrr_kc608000001".into(),
            load("tests/data/robots/wmrr_kc608000001.urdf"),
            vec![],
            200,
        ),
        (
            "wmrr_kc992000001".into(),
            load("tests/data/robots/wmrr_kc992000001.urdf"),
            vec![],
            200,
        ),
        (
            "puma_like".into(),
            load("assemblies/puma_like.urdf"),
            vec![],
            300,
        ),
        (
            "spatial4".into(),
            load("assemblies/spatial4.urdf"),
            vec![],
            300,
        ),
        (
            "canadarm2_like (j1 locked)".into(),
            canadarm,
            vec![(0, 0.5)],
            300,
        ),
    ];
    for (name, chain, locks, n) in &robots {
        let (total, missed, spurious) = cross_check(chain, locks, *n, 12);
        eprintln!(
            "{name}: {n} poses, {total} analytic solutions; numeric fast missed {missed}, \
             returned {spurious} points that are no root"
        );
        // numeric fast mode's own recall on random (sometimes near-singular) poses
        assert!(
            missed as f64 <= 0.01 * total as f64,
            "{name}: numeric missed {missed} of {total}"
        );
    }
}

/// The one family with a prismatic joint: the Stanford arm (boom travel 0.2–1.0 m, revolute
/// limits narrower than a turn, so the collector drops branches outside them).
#[test]
fn stanford_arm_analytic_and_numeric_sets_agree() {
    let chain = load("tests/data/robots/stanford_arm.urdf");
    let p = problem(&chain, &[0.3, -0.5, 0.6, 1.0, 0.6, -0.2], &[]);
    let set = solve(&p, &SolveOptions::default()).unwrap();
    assert_eq!(
        set.method,
        "analytic:spherical-wrist+2-intersecting+prismatic"
    );
    assert!(!set.solutions.is_empty());
    for s in &set.solutions {
        assert!(chain.within_limits(&s.q, 1e-12), "{:?}", s.q);
    }
    let n = 300;
    let (total, missed, spurious) = cross_check(&chain, &[], n, 13);
    eprintln!(
        "stanford_arm: {n} poses, {total} analytic solutions; numeric fast missed {missed}, \
         returned {spurious} points that are no root"
    );
    assert!(total >= n, "{total}");
    assert!(
        missed as f64 <= 0.01 * total as f64,
        "stanford_arm: numeric missed {missed} of {total}"
    );
}

#[test]
fn fast_mode_takes_the_analytic_path_when_it_can() {
    let (_, puma) = common::load("puma560");
    let p = problem(&puma, &[0.3, -0.5, 0.4, 1.0, 0.6, -0.2], &[]);
    let set = solve(&p, &SolveOptions::default()).unwrap();
    assert_eq!(set.method, "analytic:spherical-wrist+2-parallel");
    assert_eq!(set.solutions.len(), 8);
    let (_, gen6r) = common::load("gen6r");
    let p = problem(&gen6r, &[0.3, -0.5, 0.4, 1.0, 0.6, -0.2], &[]);
    assert_eq!(
        solve(&p, &SolveOptions::default()).unwrap().method,
        "analytic:general-6r"
    );
    // 7 free joints: the self-motion families (closed form on grids of locked joints);
    // without that stage no closed-form family, the numeric path
    let iiwa = load("tests/data/robots/iiwa14.urdf");
    let p = problem(&iiwa, &[0.3, -0.5, 0.4, 1.0, 0.6, -0.2, 0.7], &[]);
    assert_eq!(
        solve(&p, &SolveOptions::default()).unwrap().method,
        "self-motion"
    );
    let mut no_families = SolveOptions::default();
    no_families.self_motion.enabled = false;
    assert_eq!(solve(&p, &no_families).unwrap().method, "numeric");
    no_families.mode = Mode::Analytic;
    match solve(&p, &no_families) {
        Err(Error::NotDecomposable { reason }) => {
            assert!(reason.contains("this problem has 7"), "{reason}")
        }
        other => panic!("expected NotDecomposable, got {other:?}"),
    }
}

/// UR5 with the wrist exactly singular (q5 = 0) is a continuum, flagged with
/// the aligned joints named; every sample is a solution.
#[test]
fn singular_wrist_is_a_flagged_continuum() {
    let (_, ur5) = common::load("ur5");
    let q = [0.3, -1.0, 1.2, -0.5, 0.0, 0.7];
    let p = problem(&ur5, &q, &[]);
    let set = solve(&p, &analytic()).unwrap();
    assert!(set.continuum);
    assert!(
        set.notes.iter().any(|n| n.contains("aligned")),
        "{:?}",
        set.notes
    );
    assert!(set.solutions.len() > 8, "{}", set.solutions.len());
    // 1e-4 from the singularity the set is discrete again: the 8 branches
    let q = [0.3, -1.0, 1.2, -0.5, 1e-4, 0.7];
    let set = solve(&problem(&ur5, &q, &[]), &analytic()).unwrap();
    assert!(!set.continuum);
    let joints = ur5.joints();
    assert!(
        set.solutions
            .iter()
            .any(|s| same_configuration(joints, &s.q, &q, 1e-6, 1e-9))
    );
}

#[test]
fn same_result_for_any_thread_count() {
    let (cases, chain) = common::load("ur5");
    let targets: Vec<_> = cases.poses.iter().map(|p| p.target()).collect();
    let run = |threads: usize| -> Vec<Vec<Vec<f64>>> {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| {
                targets
                    .par_iter()
                    .map(|t| {
                        let set = solve(&Problem::new(&chain, *t).unwrap(), &analytic()).unwrap();
                        set.solutions.into_iter().map(|s| s.q).collect()
                    })
                    .collect()
            })
    };
    assert_eq!(run(1), run(2));
}

/// Out of reach, fast mode runs the numeric search for the closest local optima unless
/// `fast.local_optima` is off (the sweep): then the closed form's empty answer stands.
#[test]
fn out_of_reach_without_local_optima_is_the_closed_form_answer() {
    for robot in ["puma560", "gen6r"] {
        let (_, chain) = common::load(robot);
        let mut far = chain.fk(&[0.3, -0.5, 0.4, 1.0, 0.6, -0.2]).unwrap();
        far.translation.vector *= 4.0;
        let p = Problem::new(&chain, far).unwrap();
        let full = solve(&p, &SolveOptions::default()).unwrap();
        assert!(full.solutions.is_empty(), "{robot}");
        assert_eq!(full.method, "numeric", "{robot}");
        assert!(!full.local_optima.is_empty(), "{robot}");
        let mut opts = SolveOptions::default();
        opts.fast.local_optima = false;
        let quick = solve(&p, &opts).unwrap();
        assert!(
            quick.solutions.is_empty() && quick.local_optima.is_empty(),
            "{robot}"
        );
        assert!(
            quick.method.starts_with("analytic:"),
            "{robot}: {}",
            quick.method
        );
        assert!(
            quick.stats.fk_evaluations < full.stats.fk_evaluations / 10,
            "{robot}"
        );
    }
}

/// Three CRX-like general-6R geometries (axes 2, 3 and 5 parallel, most neighbours
/// intersecting) at a reachable, well-conditioned pose each where the elimination as first
/// numbered cannot vouch for its answer (two solutions share the eliminated joint's angle,
/// or nearly), and a Piper-like arm next to a wrist singularity (q5 ≈ −0.015, σ_min 8e-4)
/// whose elimination leaves a spurious root beside the true one: analytic mode answers in
/// closed form with the complete set, the generating vector among it, and no note that it
/// could not vouch for it.
#[test]
fn closed_form_fallback_poses_solve_in_closed_form() {
    let dir = format!(
        "{}/../../tests/data/closed_form_fallbacks",
        env!("CARGO_MANIFEST_DIR")
    );
    let poses: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(format!("{dir}/poses.json")).unwrap())
            .unwrap();
    let poses = poses["poses"].as_array().unwrap();
    assert_eq!(poses.len(), 4);
    for pose in poses {
        let robot = pose["robot"].as_str().unwrap();
        let urdf = std::fs::read_to_string(format!("{dir}/{robot}")).unwrap();
        let chain = Chain::from_urdf_str(
            &urdf,
            Some(pose["base"].as_str().unwrap()),
            Some(pose["tip"].as_str().unwrap()),
        )
        .unwrap();
        let m: Vec<Vec<f64>> = serde_json::from_value(pose["matrix"].clone()).unwrap();
        let rotation = modik_kinematics::nalgebra::Matrix3::from_fn(|i, j| m[i][j]);
        let target = modik_kinematics::nalgebra::Isometry3::from_parts(
            modik_kinematics::nalgebra::Translation3::new(m[0][3], m[1][3], m[2][3]),
            modik_kinematics::nalgebra::UnitQuaternion::from_matrix(&rotation),
        );
        let generating: Vec<f64> = serde_json::from_value(pose["q_generating"].clone()).unwrap();
        let set = solve(&Problem::new(&chain, target).unwrap(), &analytic()).unwrap();
        assert_eq!(set.method, "analytic:general-6r", "{robot}");
        assert!(!set.incomplete, "{robot}: {:?}", set.notes);
        assert_eq!(
            set.solutions.len() as u64,
            pose["num_solutions"].as_u64().unwrap(),
            "{robot}: {:?}",
            set.notes
        );
        let joints = chain.joints();
        assert!(
            set.solutions
                .iter()
                .any(|s| same_configuration(joints, &s.q, &generating, 1e-6, 1e-6)),
            "{robot}: the generating vector is not among the solutions"
        );
    }
}

/// A general 6R (no two axes parallel or meeting) at a pose with 16 real solutions, the most a
/// 6R has: the closed form finds all 16, each FK-exact, the generating vector among them,
/// and the numeric search without the closed form finds the same set.
#[test]
fn a_general_6r_pose_with_sixteen_real_solutions() {
    let chain = load("tests/data/robots/general_6r_16.urdf");
    let generating = [
        -2.9918858,
        1.28783487,
        -1.64700132,
        -2.53173304,
        2.51229878,
        -1.20741045,
    ];
    let target = chain.fk(&generating).unwrap();
    let problem = Problem::new(&chain, target).unwrap();
    let closed = solve(&problem, &analytic()).unwrap();
    assert_eq!(closed.method, "analytic:general-6r");
    assert!(!closed.incomplete, "{:?}", closed.notes);
    assert_eq!(closed.solutions.len(), 16);
    let joints = chain.joints();
    for s in &closed.solutions {
        let e = modik_kinematics::pose_error(&target, &chain.fk(&s.q).unwrap());
        assert!(e.position < 1e-9 && e.orientation < 1e-9, "{e:?}");
    }
    assert!(contains(joints, &closed, &generating));
    let numeric = solve(&problem, &numeric()).unwrap();
    assert_eq!(numeric.solutions.len(), 16);
    assert_within(joints, &numeric, &closed);
}

/// Whether `q` is one of the solutions of `set` (every joint within 1e-6).
fn contains(joints: &[modik_kinematics::Joint], set: &SolutionSet, q: &[f64]) -> bool {
    set.solutions
        .iter()
        .any(|c| same_configuration(joints, &c.q, q, 1e-6, 1e-6))
}

/// Every solution of `a` is one of `b`.
fn assert_within(joints: &[modik_kinematics::Joint], a: &SolutionSet, b: &SolutionSet) {
    for s in &a.solutions {
        assert!(contains(joints, b, &s.q), "{:?} is missing", s.q);
    }
}

/// Two poses of a module-kit general 6R where the one numbering of the loop that carries the
/// elimination meets a near-real complex pair of eigenvalues (imaginary part ~2e-3) whose
/// null space holds no monomial vector: no solution is lost there, so the closed form vouches
/// for its answer, the generating vector among it, and the numeric search (no closed form)
/// finds the same set.
#[test]
fn a_near_real_complex_pair_is_no_lost_solution() {
    let chain = load("tests/data/robots/wmrr_kc144000013.urdf");
    let joints = chain.joints();
    for generating in [
        [
            -2.853761895449609,
            0.353980457389174,
            2.02603317284921,
            1.751925671572144,
            -1.387472334508636,
            -1.446672001589884,
        ],
        [
            -1.906323410390828,
            -1.60274748511525,
            -2.221704207477576,
            1.462236308571223,
            -0.965021139891058,
            -0.09391642533774,
        ],
    ] {
        let target = chain.fk(&generating).unwrap();
        let problem = Problem::new(&chain, target).unwrap();
        let closed = solve(&problem, &analytic()).unwrap();
        assert!(!closed.incomplete, "{:?}", closed.notes);
        assert_eq!(closed.method, "analytic:general-6r");
        assert!(contains(joints, &closed, &generating));
        let numeric = solve(&problem, &numeric()).unwrap();
        assert_eq!(numeric.solutions.len(), closed.solutions.len());
        assert_within(joints, &numeric, &closed);
    }
}
