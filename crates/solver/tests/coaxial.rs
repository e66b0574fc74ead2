//! Chains with coaxial neighbours (two base rotations stacked, as the first KCs of the
//! shipped inventory): σ_min is 0 at every solution, which the root test alone accepted
//! none of; they are solved on the merged chain and answered as continua.

use modik_kinematics::Chain;
use modik_solver::{Mode, Problem, SolveOptions, solve, wrap_pi};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// z, z (coaxial with the first), x, x, x, z: the axes of the stream's first KC.
fn chain() -> Chain {
    let joints = [
        ("0 0 0.2", "0 0 1"),
        ("0 0 0.1", "0 0 1"),
        ("0 0 0.1", "1 0 0"),
        ("0 0.05 0.3", "1 0 0"),
        ("0 0 0.25", "1 0 0"),
        ("0 0 0.1", "0 0 1"),
    ];
    let mut s = String::from(r#"<robot name="coaxial"><link name="l0"/>"#);
    for (i, (xyz, axis)) in joints.iter().enumerate() {
        s += &format!(
            r#"<link name="l{n}"/><joint name="j{n}" type="revolute"><parent link="l{i}"/>
            <child link="l{n}"/><origin xyz="{xyz}"/><axis xyz="{axis}"/>
            <limit lower="-3.14159" upper="3.14159" effort="1" velocity="1"/></joint>"#,
            n = i + 1
        );
    }
    s += r#"<link name="tool"/><joint name="t" type="fixed"><parent link="l6"/>
        <child link="tool"/><origin xyz="0 0 0.08"/></joint></robot>"#;
    Chain::from_urdf_str(&s, None, None).unwrap()
}

#[test]
fn a_chain_with_coaxial_joints_reaches_its_own_fk_poses_as_continua() {
    let chain = chain();
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    for mode in [Mode::Fast, Mode::Fast, Mode::Fast, Mode::Paper] {
        let q: Vec<f64> = (0..6).map(|_| rng.random_range(-3.0..3.0)).collect();
        let problem = Problem::new(&chain, chain.fk(&q).unwrap()).unwrap();
        let opts = SolveOptions {
            mode,
            ..SolveOptions::default()
        };
        let set = solve(&problem, &opts).unwrap();
        assert!(set.continuum, "{mode:?}");
        assert!(
            set.notes[0].starts_with("joints 1 (j1) and 2 (j2) turn about one line (q1 + q2"),
            "{:?}",
            set.notes
        );
        assert!(
            set.solutions.len() >= 12,
            "{mode:?}: {}",
            set.solutions.len()
        );
        for s in &set.solutions {
            let e = problem.error_of_pose(&chain.fk(&s.q).unwrap());
            assert!(e.position <= 1e-9 && e.orientation <= 1e-9, "{e:?}");
            assert!(chain.within_limits(&s.q, 0.0));
            assert!(s.sigma_min > 1e-6 && !s.singular, "merged chain's σ_min");
        }
        // the generating vector's continuum is among them: joints 3–6 and q1 + q2 agree
        let same = |s: &[f64]| {
            (2..6).all(|k| wrap_pi(s[k] - q[k]).abs() < 1e-6)
                && wrap_pi(s[0] + s[1] - q[0] - q[1]).abs() < 1e-6
        };
        assert!(
            set.solutions.iter().any(|s| same(&s.q)),
            "{mode:?} q = {q:?}"
        );
    }
}

#[test]
fn locking_one_of_the_coaxial_joints_gives_finite_solutions() {
    let chain = chain();
    let q = [0.4, -0.9, 0.7, -1.2, 0.5, 2.0];
    let problem = Problem::new(&chain, chain.fk(&q).unwrap())
        .unwrap()
        .with_lock("j2", q[1])
        .unwrap();
    let set = solve(&problem, &SolveOptions::default()).unwrap();
    assert!(!set.continuum);
    assert!(
        set.solutions
            .iter()
            .any(|s| s.q.iter().zip(&q).all(|(a, b)| wrap_pi(a - b).abs() < 1e-6))
    );
}
