//! Every decomposable robot in the repository: FK of random joint vectors, solved back.

use modik_analytic::{Analytic, Options};
use modik_kinematics::Chain;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn load(rel: &str) -> Chain {
    let path = format!("{}/../../{rel}", env!("CARGO_MANIFEST_DIR"));
    let urdf = std::fs::read_to_string(&path).unwrap();
    Chain::from_urdf_str(&urdf, None, None).unwrap()
}

fn wrap(x: f64) -> f64 {
    let t = std::f64::consts::TAU;
    let w = x.rem_euclid(t);
    if w > std::f64::consts::PI { w - t } else { w }
}

/// Solves FK(q) for `n` random q; returns (found generating q, total solutions).
fn round_trip(chain: &Chain, locks: &[(usize, f64)], family: &str, n: usize, seed: u64) {
    let a = Analytic::new(chain, locks).unwrap();
    assert_eq!(a.family().name(), family, "{}", a.describe());
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut missed = Vec::new();
    let mut counts = std::collections::BTreeMap::new();
    for _ in 0..n {
        let mut q: Vec<f64> = (0..chain.dof())
            .map(|_| rng.random_range(-std::f64::consts::PI..std::f64::consts::PI))
            .collect();
        for &(i, v) in locks {
            q[i] = v;
        }
        let target = chain.fk(&q).unwrap();
        let set = a.solve(&target, &Options::default()).unwrap();
        *counts.entry(set.solutions.len()).or_insert(0) += 1;
        for s in &set.solutions {
            let fk = chain.fk(&s.q).unwrap();
            let e = modik_kinematics::pose_error(&target, &fk);
            assert!(e.position <= 1e-6 && e.orientation <= 1e-6, "{e:?}");
        }
        let found = set
            .solutions
            .iter()
            .any(|s| s.q.iter().zip(&q).all(|(a, b)| wrap(a - b).abs() < 1e-6));
        if !found {
            missed.push((q, set));
        }
    }
    assert!(
        missed.is_empty(),
        "{}: {} of {n} generating vectors missed, e.g. {:?}",
        chain.name(),
        missed.len(),
        missed.first()
    );
    eprintln!("{}: solution counts {counts:?}", chain.name());
}

#[test]
fn puma560() {
    round_trip(
        &load("tests/data/cases/puma560/robot.urdf"),
        &[],
        "spherical-wrist+2-parallel",
        500,
        1,
    );
}

#[test]
fn ur5() {
    round_trip(
        &load("tests/data/cases/ur5/robot.urdf"),
        &[],
        "3-parallel+2-intersecting",
        500,
        2,
    );
}

#[test]
fn arm4() {
    round_trip(
        &load("tests/data/cases/arm4/robot.urdf"),
        &[],
        "4r-1+3-parallel",
        500,
        3,
    );
}

#[test]
fn shipped_assemblies() {
    round_trip(
        &load("assemblies/puma_like.urdf"),
        &[],
        "spherical-wrist+2-parallel",
        300,
        4,
    );
    round_trip(
        &load("assemblies/spatial4.urdf"),
        &[],
        "4r-1+3-parallel",
        300,
        5,
    );
}

#[test]
fn general_6r_does_not_decompose() {
    let chain = load("tests/data/cases/gen6r/robot.urdf");
    let e = Analytic::new(&chain, &[]).unwrap_err();
    assert!(e.to_string().contains("does not decompose"), "{e}");
}

#[test]
fn iiwa14_with_one_joint_locked() {
    let chain = load("tests/data/robots/iiwa14.urdf");
    assert_eq!(chain.dof(), 7);
    // joint 3 locked (the IK-Geo/EAIK case), and the other locks that leave a 6R
    round_trip(
        &chain,
        &[(2, 0.4)],
        "spherical-wrist+2-intersecting",
        300,
        6,
    );
    // at 0 axes 2 and 4 are parallel instead
    round_trip(&chain, &[(2, 0.0)], "spherical-wrist+2-parallel", 100, 7);
    round_trip(
        &chain,
        &[(0, -0.3)],
        "spherical-wrist+2-intersecting",
        100,
        8,
    );
    round_trip(
        &chain,
        &[(1, 0.7)],
        "spherical-wrist+2-intersecting",
        100,
        9,
    );
    round_trip(
        &chain,
        &[(6, 0.2)],
        "spherical-wrist+2-intersecting",
        100,
        11,
    );
    // the elbow locked leaves two spherical joints: the wrist centre is held on a sphere
    // about the shoulder, every reachable pose has a circle of solutions
    let a = Analytic::new(&chain, &[(3, 1.1)]).unwrap();
    let q = [0.3, -0.4, 0.2, 1.1, 1.0, -0.6, 0.9];
    let target = chain.fk(&q).unwrap();
    let set = a.solve(&target, &Options::default()).unwrap();
    let note = set.continuum.expect("a continuum");
    assert!(note.contains("iiwa_joint_3"), "{note}");
    assert!(set.solutions.len() >= 8, "{}", set.solutions.len());
    // joint 2 at 0 puts axes 1 and 3 on one line: not a 6-DOF chain
    let e = Analytic::new(&chain, &[(1, 0.0)]).unwrap_err();
    assert!(e.to_string().contains("one line"), "{e}");
}
