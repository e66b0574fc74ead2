//! Axis targets (position and tool axis, the rotation about the axis free) against an
//! independent dense truth: the arm's own closed form at the full poses that turn the target
//! about the axis by every angle of a fine grid.

use modik_kinematics::Chain;
use modik_kinematics::nalgebra::{Isometry3, Translation3, Unit, UnitQuaternion, Vector3};
use modik_solver::{
    FamilyEnd, FamilyKind, Mode, Problem, SolutionSet, SolveOptions, solve, wrap_pi,
};

fn chain(path: &str) -> Chain {
    let root = format!("{}/../..", env!("CARGO_MANIFEST_DIR"));
    let urdf = std::fs::read_to_string(format!("{root}/{path}")).unwrap();
    Chain::from_urdf_str(&urdf, None, None).unwrap()
}

fn puma() -> Chain {
    chain("tests/data/cases/puma560/robot.urdf")
}

/// Max-norm distance, every joint modulo 2π (the PUMA's joints all turn a full circle).
fn dist(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| wrap_pi(x - y).abs())
        .fold(0.0, f64::max)
}

/// Tip position and the world direction of `tool` at the configuration `q`.
fn axis_at(chain: &Chain, q: &[f64], tool: &Vector3<f64>) -> (Vector3<f64>, Vector3<f64>) {
    let t = chain.fk_unchecked(q);
    (t.translation.vector, t.rotation * tool)
}

/// Every solution of the axis target by the chain's closed form at `n` roll angles: the full
/// poses whose rotation turns `tool` onto `axis`, turned about `tool` by each angle.
fn dense_truth(
    chain: &Chain,
    p: Vector3<f64>,
    axis: Vector3<f64>,
    tool: Vector3<f64>,
    n: usize,
) -> Vec<Vec<f64>> {
    let base = UnitQuaternion::rotation_between(&tool, &axis).unwrap();
    let tool = Unit::new_normalize(tool);
    let opts = SolveOptions {
        mode: Mode::Analytic,
        ..SolveOptions::default()
    };
    let mut out = Vec::new();
    for k in 0..n {
        let roll = UnitQuaternion::from_axis_angle(
            &tool,
            -std::f64::consts::PI + k as f64 * std::f64::consts::TAU / n as f64,
        );
        let target = Isometry3::from_parts(Translation3::from(p), base * roll);
        let set = solve(&Problem::new(chain, target).unwrap(), &opts).unwrap();
        assert!(
            !set.incomplete && !set.continuum,
            "roll step {k}: {:?}",
            set.notes
        );
        out.extend(set.solutions.into_iter().map(|s| s.q));
    }
    out
}

/// The axis target through `q0` with the tool axis `tool`, and its answer.
fn solve_through(
    chain: &Chain,
    q0: &[f64],
    tool: Vector3<f64>,
) -> (Vector3<f64>, Vector3<f64>, SolutionSet) {
    let (p, axis) = axis_at(chain, q0, &tool);
    let problem = Problem::axis(chain, p, axis, tool).unwrap();
    (p, axis, solve(&problem, &SolveOptions::default()).unwrap())
}

/// The checks every axis answer passes: samples in order, FK-exact, a max step apart.
fn check_families(
    chain: &Chain,
    set: &SolutionSet,
    p: &Vector3<f64>,
    axis: &Vector3<f64>,
    tool: &Vector3<f64>,
) {
    assert!(set.continuum);
    assert!(!set.families.is_empty(), "{:?}", set.notes);
    let total: usize = set.families.iter().map(|f| f.samples).sum();
    assert_eq!(total, set.solutions.len());
    for (i, f) in set.families.iter().enumerate() {
        let samples = &set.solutions[f.first..f.first + f.samples];
        for s in samples {
            assert_eq!(s.family, Some(i));
            assert_eq!(s.q.len(), chain.dof());
            assert!(chain.within_limits(&s.q, 1e-9));
            let (at, dir) = axis_at(chain, &s.q, tool);
            assert!(
                (at - p).norm() <= 1e-9,
                "position error {}",
                (at - p).norm()
            );
            let angle = angle(&dir, axis);
            assert!(angle <= 1e-9, "axis error {angle}");
            assert!(s.error.position <= 1e-9 && s.error.orientation <= 1e-9);
        }
        for w in samples.windows(2) {
            assert!(dist(&w[0].q, &w[1].q) <= 0.02 + 1e-9);
        }
        if f.kind == FamilyKind::Loop {
            assert!(dist(&samples[0].q, &samples[f.samples - 1].q) <= 0.02 + 1e-9);
        }
        assert!(f.length > 0.0 && f.sigma_min[0] <= f.sigma_min[1]);
    }
}

/// The angle between two directions, accurate near 0 (unlike `acos`).
fn angle(a: &Vector3<f64>, b: &Vector3<f64>) -> f64 {
    a.cross(b).norm().atan2(a.dot(b))
}

fn covers(set: &SolutionSet, truth: &[Vec<f64>], within: f64) -> usize {
    truth
        .iter()
        .filter(|t| set.solutions.iter().any(|s| dist(&s.q, t) <= within))
        .count()
}

#[test]
fn a_tool_axis_on_the_last_joint_gives_one_loop_of_it_per_solution() {
    let chain = puma();
    let q0 = [0.4, -0.6, 0.9, 0.7, -1.1, 0.3];
    let z = Vector3::z();
    let (p, axis, set) = solve_through(&chain, &q0, z);
    check_families(&chain, &set, &p, &axis, &z);
    // the closed form of the pose through q0 has as many solutions as there are loops
    let full = solve(
        &Problem::new(&chain, chain.fk_unchecked(&q0)).unwrap(),
        &SolveOptions::default(),
    )
    .unwrap();
    assert_eq!(set.families.len(), full.solutions.len(), "{:?}", set.notes);
    for f in &set.families {
        assert_eq!(f.kind, FamilyKind::Loop);
        let samples = &set.solutions[f.first..f.first + f.samples];
        // only joint 6 moves along a family
        assert!(
            samples
                .iter()
                .all(|s| dist(&s.q[..5], &samples[0].q[..5]) == 0.0)
        );
    }
    let truth = dense_truth(&chain, p, axis, z, 720);
    assert_eq!(covers(&set, &truth, 0.02), truth.len());
}

#[test]
fn a_tilted_tool_axis_is_traced_as_self_motion_and_covers_the_dense_truth() {
    let chain = puma();
    // the tool axis 35° off the flange axis: no joint spins the tool about it
    let tool = Vector3::new(0.0, 35f64.to_radians().sin(), 35f64.to_radians().cos());
    for q0 in [
        [0.4, -0.6, 0.9, 0.7, -1.1, 0.3],
        [-1.2, 0.3, -0.4, 2.0, 0.8, -2.5],
        [2.5, -1.4, 1.6, -0.3, 1.9, 1.0],
    ] {
        let (p, axis) = axis_at(&chain, &q0, &tool);
        let set = solve(
            &Problem::axis(&chain, p, axis, tool).unwrap(),
            &SolveOptions::default(),
        )
        .unwrap();
        assert_eq!(set.method, "self-motion", "{:?}", set.notes);
        check_families(&chain, &set, &p, &axis, &tool);
        assert!(set.solutions.iter().any(|s| dist(&s.q, &q0) <= 0.02));
        let truth = dense_truth(&chain, p, axis, tool, 2000);
        let covered = covers(&set, &truth, 0.02);
        assert_eq!(
            covered,
            truth.len(),
            "q0 {q0:?}: {covered} of {} truth points",
            truth.len()
        );
        for f in &set.families {
            assert!(
                f.ends
                    .iter()
                    .all(|e| !matches!(e, FamilyEnd::Truncated | FamilyEnd::Stalled))
            );
        }
    }
}

#[test]
fn five_free_joints_and_an_axis_target_have_discrete_solutions() {
    let chain = puma();
    let q0 = [0.4, -0.6, 0.9, 0.7, -1.1, 0.3];
    let z = Vector3::z();
    let (p, axis) = axis_at(&chain, &q0, &z);
    // joint 6 held: the axis fixes joints 1-5, the eight closed-form branches of the pose
    let problem = Problem::axis(&chain, p, axis, z)
        .unwrap()
        .with_lock("joint6", -2.0)
        .unwrap();
    let set = solve(&problem, &SolveOptions::default()).unwrap();
    assert!(!set.continuum && set.families.is_empty(), "{:?}", set.notes);
    let full = solve(
        &Problem::new(&chain, chain.fk_unchecked(&q0)).unwrap(),
        &SolveOptions::default(),
    )
    .unwrap();
    assert_eq!(set.solutions.len(), full.solutions.len());
    for s in &set.solutions {
        assert_eq!(s.q[5], -2.0);
        assert!(
            full.solutions
                .iter()
                .any(|f| dist(&f.q[..5], &s.q[..5]) <= 1e-8)
        );
        assert!(s.error.position <= 1e-9 && s.error.orientation <= 1e-9);
    }
}

#[test]
fn the_axis_error_is_the_angle_between_the_axes_and_bad_axes_are_named() {
    let chain = puma();
    let z = Vector3::z();
    let problem = Problem::axis(
        &chain,
        Vector3::new(0.3, 0.2, 0.4),
        Vector3::new(0.0, 0.0, -2.0),
        z,
    )
    .unwrap();
    assert_eq!(problem.task_dim(), 5);
    assert!(problem.is_redundant());
    let q = [0.1, 0.2, -0.3, 0.4, 0.5, 0.6];
    let (_, dir) = axis_at(&chain, &q, &z);
    let e = problem.error_of_pose(&chain.fk_unchecked(&q));
    assert!((e.orientation - angle(&dir, &-z)).abs() < 1e-12);
    for (axis, tool, what) in [
        (Vector3::zeros(), z, "target axis"),
        (z, Vector3::new(f64::NAN, 0.0, 1.0), "tool axis"),
    ] {
        let err = Problem::axis(&chain, Vector3::new(0.3, 0.2, 0.4), axis, tool).unwrap_err();
        assert!(err.to_string().contains(what), "{err}");
    }
}

#[test]
fn axis_answers_are_the_same_on_any_thread_count() {
    let chain = puma();
    let tool = Vector3::new(0.0, 0.5, 0.8);
    let (p, axis) = axis_at(&chain, &[0.4, -0.6, 0.9, 0.7, -1.1, 0.3], &tool);
    let problem = Problem::axis(&chain, p, axis, tool).unwrap();
    let one = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    let a = one.install(|| solve(&problem, &SolveOptions::default()).unwrap());
    let b = solve(
        &problem,
        &SolveOptions {
            seed: 7,
            ..SolveOptions::default()
        },
    )
    .unwrap();
    assert_eq!(a.solutions, b.solutions);
    assert_eq!(a.families, b.families);
}

#[test]
fn a_seven_joint_arm_at_an_axis_target_has_a_two_dimensional_set_sampled_without_families() {
    let chain = chain("tests/data/robots/iiwa14.urdf");
    let q0 = [0.3, 0.5, -0.4, -1.2, 0.6, 0.9, 0.2];
    let z = Vector3::z();
    let (p, axis, set) = solve_through(&chain, &q0, z);
    assert!(set.continuum && set.families.is_empty() && !set.solutions.is_empty());
    assert!(
        set.notes[0].contains("more than one dimension"),
        "{:?}",
        set.notes
    );
    for s in &set.solutions {
        assert!(s.family.is_none());
        let (at, dir) = axis_at(&chain, &s.q, &z);
        assert!((at - p).norm() <= 1e-9 && angle(&dir, &axis) <= 1e-9);
    }
}

/// A position-only target of a four-joint arm leaves one degree of redundancy: families too,
/// checked against an independent sweep of joint 2 (the three other joints solved
/// numerically for the position at each of 720 values).
#[test]
fn a_four_joint_arm_at_a_position_has_families_covering_a_joint_sweep() {
    let chain = chain("tests/data/cases/arm4/robot.urdf");
    for q0 in [
        [0.3, -0.4, 0.5, 0.2],
        [-2.0, 1.1, -0.7, 2.4],
        [1.2, 2.5, 1.9, -1.0],
    ] {
        let p = chain.fk_unchecked(&q0).translation.vector;
        let set = solve(
            &Problem::position_only(&chain, p).unwrap(),
            &SolveOptions::default(),
        )
        .unwrap();
        assert_eq!(set.method, "self-motion", "{:?}", set.notes);
        assert!(set.continuum && !set.families.is_empty());
        for f in &set.families {
            let samples = &set.solutions[f.first..f.first + f.samples];
            for s in samples {
                assert_eq!(s.q.len(), 4);
                assert!(chain.within_limits(&s.q, 1e-9));
                let at = chain.fk_unchecked(&s.q).translation.vector;
                assert!((at - p).norm() <= 1e-9 && s.error.orientation == 0.0);
            }
            for w in samples.windows(2) {
                assert!(dist(&w[0].q, &w[1].q) <= 0.02 + 1e-9);
            }
            assert!(
                f.ends
                    .iter()
                    .all(|e| matches!(e, FamilyEnd::JointLimit { .. })),
                "q0 {q0:?}: {:?} {:?}",
                f.ends,
                set.notes
            );
        }
        assert!(set.solutions.iter().any(|s| dist(&s.q, &q0) <= 0.02));
        let mut truth = 0;
        for k in 0..720 {
            let t = -std::f64::consts::PI + k as f64 * std::f64::consts::TAU / 720.0;
            let locked = Problem::position_only(&chain, p)
                .unwrap()
                .with_lock("joint2", t)
                .unwrap();
            for s in solve(&locked, &SolveOptions::default()).unwrap().solutions {
                truth += 1;
                assert!(
                    set.solutions.iter().any(|f| dist(&f.q, &s.q) <= 0.02),
                    "q0 {q0:?}: the solution {:?} at joint 2 = {t} is no family's",
                    s.q
                );
            }
        }
        assert!(truth > 0);
    }
}
