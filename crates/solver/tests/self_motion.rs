//! The self-motion stage against the dense ground truth of
//! `tests/data/self_motion/*.json` (written by `crates/cases/examples/self_motion_truth.rs`:
//! a fine grid of three held joints solved in closed form, components by connectivity).

use modik_kinematics::Chain;
use modik_kinematics::nalgebra::{Isometry3, Quaternion, Translation3, UnitQuaternion};
use modik_solver::{
    FamilyEnd, FamilyKind, LimitSide, Problem, SelfMotionFamily, SolutionSet, SolveOptions, solve,
};
use serde::Deserialize;

#[derive(Deserialize)]
struct Truth {
    robot: String,
    poses: Vec<TruthPose>,
}

#[derive(Deserialize)]
struct TruthPose {
    name: String,
    position: [f64; 3],
    quaternion: [f64; 4],
    families: Vec<TruthFamily>,
    /// (family index, point)
    points: Vec<(usize, Vec<f64>)>,
}

#[derive(Deserialize)]
struct TruthFamily {
    kind: String,
    limits: Vec<(String, String)>,
}

fn root() -> String {
    format!("{}/../..", env!("CARGO_MANIFEST_DIR"))
}

fn truth(name: &str) -> (Chain, Truth) {
    let text =
        std::fs::read_to_string(format!("{}/tests/data/self_motion/{name}.json", root())).unwrap();
    let truth: Truth = serde_json::from_str(&text).unwrap();
    let urdf = std::fs::read_to_string(format!("{}/{}", root(), truth.robot)).unwrap();
    (Chain::from_urdf_str(&urdf, None, None).unwrap(), truth)
}

/// The chain of `robot`'s truth file and its pose named `name`.
fn truth_pose(robot: &str, name: &str) -> (Chain, TruthPose) {
    let (chain, truth) = truth(robot);
    let p = truth.poses.into_iter().find(|p| p.name == name).unwrap();
    (chain, p)
}

fn pose(p: &TruthPose) -> Isometry3<f64> {
    let [w, x, y, z] = p.quaternion;
    Isometry3::from_parts(
        Translation3::new(p.position[0], p.position[1], p.position[2]),
        UnitQuaternion::from_quaternion(Quaternion::new(w, x, y, z)),
    )
}

fn periodic(chain: &Chain) -> Vec<bool> {
    chain
        .joints()
        .iter()
        .map(|j| (j.upper - j.lower - std::f64::consts::TAU).abs() <= 1e-6)
        .collect()
}

fn dist_inf(per: &[bool], a: &[f64], b: &[f64]) -> f64 {
    modik_cases::self_motion::max_dist(per, a, b)
}

fn solve_pose(chain: &Chain, p: &TruthPose, opts: &SolveOptions) -> SolutionSet {
    let problem = Problem::new(chain, pose(p)).unwrap();
    solve(&problem, opts).unwrap()
}

fn samples<'s>(set: &'s SolutionSet, f: &SelfMotionFamily) -> &'s [modik_solver::Solution] {
    &set.solutions[f.first..f.first + f.samples]
}

const ROBOTS: [&str; 3] = ["iiwa14", "panda_like", "canadarm2_like"];

/// `check(robot, chain, pose, set)` for every truth pose of every robot, solved with `opts`.
fn each_solved_truth_pose(
    opts: &SolveOptions,
    mut check: impl FnMut(&str, &Chain, &TruthPose, &SolutionSet),
) {
    for robot in ROBOTS {
        let (chain, truth) = truth(robot);
        for p in &truth.poses {
            let set = solve_pose(&chain, p, opts);
            check(robot, &chain, p, &set);
        }
    }
}

#[test]
fn every_truth_point_lies_within_max_step_of_a_family_sample() {
    let opts = SolveOptions::default();
    each_solved_truth_pose(&opts, |robot, chain, p, set| {
        let per = periodic(chain);
        for (_, q) in &p.points {
            let near = set
                .solutions
                .iter()
                .map(|s| dist_inf(&per, &s.q, q))
                .fold(f64::INFINITY, f64::min);
            assert!(
                near <= opts.self_motion.max_step,
                "{robot} {}: truth point {q:?} is {near} from every sample",
                p.name
            );
        }
    });
}

#[test]
fn every_family_sample_is_an_in_limit_solution_a_max_step_from_the_next() {
    let opts = SolveOptions::default();
    each_solved_truth_pose(&opts, |robot, chain, p, set| {
        let per = periodic(chain);
        let target = pose(p);
        for s in &set.solutions {
            let e = modik_kinematics::pose_error(&target, &chain.fk(&s.q).unwrap());
            assert!(
                e.position <= 1e-9 && e.orientation <= 1e-9,
                "{robot}: {e:?}"
            );
            assert!(chain.within_limits(&s.q, 1e-9), "{robot}: {:?}", s.q);
            assert!(s.family.is_some());
        }
        for (i, f) in set.families.iter().enumerate() {
            let ss = samples(set, f);
            assert!(ss.iter().all(|s| s.family == Some(i)));
            for w in ss.windows(2) {
                let d = dist_inf(&per, &w[0].q, &w[1].q);
                assert!(
                    d <= opts.self_motion.max_step * (1.0 + 1e-9),
                    "{robot}: step {d}"
                );
            }
            if f.kind == FamilyKind::Loop {
                let d = dist_inf(&per, &ss[0].q, &ss[ss.len() - 1].q);
                assert!(
                    d <= opts.self_motion.max_step * (1.0 + 1e-9),
                    "{robot}: closing {d}"
                );
            }
            assert_eq!(f.arclength.len(), f.samples);
            assert!(f.length >= f.arclength[f.samples - 1]);
            assert!(f.sigma_min[0] <= f.sigma_min[1]);
        }
    });
}

/// The solver family that holds most of a truth family's points.
fn owner(per: &[bool], set: &SolutionSet, pts: &[&Vec<f64>]) -> Option<usize> {
    let mut votes = vec![0usize; set.families.len()];
    for q in pts {
        let best = set
            .solutions
            .iter()
            .min_by(|a, b| dist_inf(per, &a.q, q).total_cmp(&dist_inf(per, &b.q, q)))?;
        votes[best.family?] += 1;
    }
    (0..votes.len()).max_by_key(|&i| votes[i])
}

fn end_set(f: &SelfMotionFamily) -> Vec<(String, String)> {
    let mut v: Vec<(String, String)> = f
        .ends
        .iter()
        .filter_map(|e| match e {
            FamilyEnd::JointLimit { joint, side } => Some((
                joint.clone(),
                match side {
                    LimitSide::Lower => "lower".to_string(),
                    LimitSide::Upper => "upper".to_string(),
                },
            )),
            _ => None,
        })
        .collect();
    v.sort();
    v.dedup();
    v
}

/// The robots whose truth sampling has no gaps: `canadarm2_like`'s three parallel elbow
/// joints move fast where its four cheaply held joints barely move, so its dense sampling
/// falls apart into many small pieces there (it still serves the coverage test).
const CONNECTED_TRUTH: [&str; 2] = ["iiwa14", "panda_like"];

#[test]
fn family_count_kinds_and_arc_ends_equal_the_truth() {
    let opts = SolveOptions::default();
    for robot in CONNECTED_TRUTH {
        let (chain, truth) = truth(robot);
        let per = periodic(&chain);
        for p in &truth.poses {
            let set = solve_pose(&chain, p, &opts);
            assert_eq!(
                set.families.len(),
                p.families.len(),
                "{robot} {}: family count",
                p.name
            );
            let mut seen = vec![false; set.families.len()];
            for (ti, tf) in p.families.iter().enumerate() {
                let pts: Vec<&Vec<f64>> = p
                    .points
                    .iter()
                    .filter(|(f, _)| *f == ti)
                    .map(|(_, q)| q)
                    .collect();
                let k = owner(&per, &set, &pts).unwrap();
                assert!(!seen[k], "{robot} {}: two truth families on one", p.name);
                seen[k] = true;
                let f = &set.families[k];
                let kind = match f.kind {
                    FamilyKind::Loop => "loop",
                    FamilyKind::Arc => "arc",
                    FamilyKind::Point => "point",
                };
                assert_eq!(kind, tf.kind, "{robot} {}: family {ti}", p.name);
                // the truth lists every limit the family comes within its link distance of:
                // the ends, and limits an arc or loop merely passes close to
                let ends = end_set(f);
                assert!(
                    ends.iter().all(|e| tf.limits.contains(e)),
                    "{robot} {}: family {ti} ends {ends:?}, truth {:?}",
                    p.name,
                    tf.limits
                );
                if f.kind == FamilyKind::Arc {
                    assert!(!ends.is_empty(), "{robot} {}: family {ti}", p.name);
                }
            }
        }
    }
}

#[test]
fn the_same_families_on_any_thread_count_and_seed() {
    let (chain, truth) = truth("panda_like");
    let p = &truth.poses[0];
    let run = |threads: usize, seed: u64| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        let opts = SolveOptions {
            seed,
            ..SolveOptions::default()
        };
        let mut set = pool.install(|| solve_pose(&chain, p, &opts));
        set.stats.seconds = 0.0;
        set
    };
    let one = run(1, 1);
    assert!(!one.families.is_empty());
    assert_eq!(one, run(3, 1));
    assert_eq!(one, run(2, 99));
}

#[test]
fn families_passing_close_near_the_straight_elbow_stay_apart() {
    // the elbow 0.02 rad from straight: the elbow-up and elbow-down families run 0.04 rad
    // apart in joint 4 and must not be joined (the truth counts them apart too)
    let (chain, p) = truth_pose("iiwa14", "near_elbow_singular");
    let p = &p;
    let set = solve_pose(&chain, p, &SolveOptions::default());
    assert_eq!(set.families.len(), p.families.len());
    let mut signs = [0, 0];
    for f in &set.families {
        let s = samples(&set, f);
        let sign = s[0].q[3].signum();
        assert!(s.iter().all(|x| x.q[3].signum() == sign));
        signs[usize::from(sign > 0.0)] += 1;
    }
    assert!(signs[0] > 0 && signs[1] > 0, "{signs:?}");
}

#[test]
fn an_unreachable_pose_has_no_family_and_no_solution() {
    let (chain, p) = truth_pose("iiwa14", "unreachable");
    let p = &p;
    assert!(p.families.is_empty());
    let problem = Problem::new(&chain, pose(p)).unwrap();
    let traced =
        modik_solver::trace_self_motion(&problem, &Default::default(), &Default::default())
            .unwrap()
            .unwrap();
    assert!(traced.families.is_empty());
    assert_eq!(traced.roots, 0);
    let set = solve(&problem, &SolveOptions::default()).unwrap();
    assert!(set.solutions.is_empty() && set.families.is_empty());
}

#[test]
fn a_loop_cut_by_the_joint_limits_is_an_arc_ending_at_them() {
    let (chain, truth) = truth("panda_like");
    let arcs: Vec<&TruthPose> = truth
        .poses
        .iter()
        .filter(|p| p.families.iter().any(|f| f.kind == "arc"))
        .collect();
    assert!(!arcs.is_empty(), "the Panda-like truth has no cut loop");
    for p in arcs {
        let set = solve_pose(&chain, p, &SolveOptions::default());
        let arc = set
            .families
            .iter()
            .find(|f| f.kind == FamilyKind::Arc)
            .unwrap();
        assert_eq!(arc.ends.len(), 2);
        for (e, s) in arc.ends.iter().zip([
            &set.solutions[arc.first],
            &set.solutions[arc.first + arc.samples - 1],
        ]) {
            let FamilyEnd::JointLimit { joint, side } = e else {
                panic!("{}: arc end {e:?}", p.name);
            };
            let i = chain.joint_index(joint).unwrap();
            let j = &chain.joints()[i];
            let limit = match side {
                LimitSide::Lower => j.lower,
                LimitSide::Upper => j.upper,
            };
            assert!(
                (s.q[i] - limit).abs() <= 1e-9,
                "{}: {joint} at {}",
                p.name,
                s.q[i]
            );
        }
    }
}

#[test]
fn a_smaller_max_step_gives_denser_samples_of_the_same_families() {
    let (chain, truth) = truth("iiwa14");
    let p = &truth.poses[0];
    let coarse = solve_pose(&chain, p, &SolveOptions::default());
    let mut opts = SolveOptions::default();
    opts.self_motion.max_step = 0.005;
    let fine = solve_pose(&chain, p, &opts);
    assert_eq!(coarse.families.len(), fine.families.len());
    assert!(fine.solutions.len() > 3 * coarse.solutions.len());
    // chords under-measure a curve by at most θ²/24 per step (θ ≤ max_turn)
    let lengths = |s: &SolutionSet| {
        let mut v: Vec<f64> = s.families.iter().map(|f| f.length).collect();
        v.sort_by(f64::total_cmp);
        v
    };
    for (a, b) in lengths(&coarse).iter().zip(lengths(&fine)) {
        assert!((a - b).abs() <= 0.01 * a.max(1e-3), "{a} vs {b}");
    }
}

/// Arcs along which the check joints barely move (less than one grid cell) and that end at
/// limits of joints no check grid holds (the Panda-like arm's joints 1–3): the limits of
/// those joints are solved too, so the arcs are found. The poses are three of the bench's
/// seeded ones; the truth is `modik_cases::self_motion`'s refined dense sampling.
#[test]
fn arcs_ending_at_limits_of_joints_without_a_check_grid_are_found() {
    let chain = Chain::from_urdf_str(
        &std::fs::read_to_string(format!("{}/tests/data/robots/panda_like.urdf", root())).unwrap(),
        None,
        None,
    )
    .unwrap();
    let held = modik_cases::self_motion::held_joints(&chain, 3);
    let targets = modik_cases::fk_targets(&chain, None, 100, 2026);
    let per = periodic(&chain);
    for i in [4, 58, 77] {
        let truth =
            modik_cases::self_motion::dense_self_motion(&chain, &targets[i], &held, 0.002, 0.015);
        let set = solve(
            &Problem::new(&chain, targets[i]).unwrap(),
            &SolveOptions::default(),
        )
        .unwrap();
        assert_eq!(set.families.len(), truth.families.len(), "pose {i}");
        for p in &truth.points {
            assert!(
                set.solutions
                    .iter()
                    .any(|s| dist_inf(&per, &s.q, p) <= 0.02),
                "pose {i}: truth point {p:?} is no sample's"
            );
        }
    }
}
