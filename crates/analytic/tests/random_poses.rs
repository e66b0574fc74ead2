//! Every decomposable robot in the repository: FK of random joint vectors, solved back.

use modik_analytic::{Analytic, Options};
use modik_kinematics::wrap_pi;
use modik_kinematics::{Chain, JointKind};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn read(rel: &str) -> String {
    let path = format!("{}/../../{rel}", env!("CARGO_MANIFEST_DIR"));
    std::fs::read_to_string(&path).unwrap()
}

fn load(rel: &str) -> Chain {
    Chain::from_urdf_str(&read(rel), None, None).unwrap()
}

/// Solves FK(q) for `n` random q (angles in [−π, π), prismatic joints within their
/// limits): the generating q is among the solutions, every solution passes FK. Returns how
/// many poses had each number of solutions; answers marked incomplete are skipped.
fn round_trip(
    chain: &Chain,
    locks: &[(usize, f64)],
    family: &str,
    n: usize,
    seed: u64,
) -> std::collections::BTreeMap<usize, usize> {
    let a = Analytic::new(chain, locks).unwrap();
    assert_eq!(a.family().name(), family, "{}", a.describe());
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut missed = Vec::new();
    let mut counts = std::collections::BTreeMap::new();
    for _ in 0..n {
        let mut q: Vec<f64> = chain
            .joints()
            .iter()
            .map(|j| match j.kind {
                JointKind::Prismatic => rng.random_range(j.lower..=j.upper),
                _ => rng.random_range(-std::f64::consts::PI..std::f64::consts::PI),
            })
            .collect();
        for &(i, v) in locks {
            q[i] = v;
        }
        let target = chain.fk(&q).unwrap();
        let set = a.solve(&target, &Options::default()).unwrap();
        if set.incomplete {
            // no claim: fast mode solves such a pose numerically (the tests bound how often)
            continue;
        }
        *counts.entry(set.solutions.len()).or_insert(0) += 1;
        for s in &set.solutions {
            for (v, j) in s.q.iter().zip(chain.joints()) {
                if j.kind == JointKind::Prismatic {
                    assert!(*v >= j.lower - 1e-9 && *v <= j.upper + 1e-9, "{v} outside");
                }
            }
            let fk = chain.fk(&s.q).unwrap();
            let e = modik_kinematics::pose_error(&target, &fk);
            assert!(e.position <= 1e-6 && e.orientation <= 1e-6, "{e:?}");
        }
        let found = set
            .solutions
            .iter()
            .any(|s| s.q.iter().zip(&q).all(|(a, b)| wrap_pi(a - b).abs() < 1e-6));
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
    counts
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

/// Of `n` FK poses of random joint vectors of a 6R, how many the closed form answers as
/// incomplete (fast mode then solves them numerically).
fn incomplete_answers(chain: &Chain, n: usize, seed: u64) -> usize {
    let a = Analytic::new(chain, &[]).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    (0..n)
        .filter(|_| {
            let q: Vec<f64> = (0..6)
                .map(|_| rng.random_range(-std::f64::consts::PI..std::f64::consts::PI))
                .collect();
            let target = chain.fk(&q).unwrap();
            a.solve(&target, &Options::default()).unwrap().incomplete
        })
        .count()
}

/// No axis relations: the general-6R elimination. Of 2 000 random poses every generating
/// vector is found; the elimination may call a rare pose incomplete (fast mode then solves
/// it numerically), and the test bounds how rare.
#[test]
fn general_6r() {
    let chain = load("tests/data/cases/gen6r/robot.urdf");
    let counts = round_trip(&chain, &[], "general-6r", 2000, 6);
    // up to 16 solutions, in pairs
    assert!(counts.keys().all(|&k| k <= 16), "{counts:?}");
    let incomplete = incomplete_answers(&chain, 2000, 7);
    eprintln!("general 6R: {incomplete} of 2000 random poses incomplete");
    assert!(incomplete <= 4, "{incomplete} of 2000 poses incomplete");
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

const STANFORD: &str = "spherical-wrist+2-intersecting+prismatic";

#[test]
fn stanford_arm() {
    let urdf = read("tests/data/robots/stanford_arm.urdf");
    let chain = Chain::from_urdf_str(&urdf, None, None).unwrap();
    let a = Analytic::new(&chain, &[]).unwrap();
    assert!(!a.reversed());
    let counts = round_trip(&chain, &[], STANFORD, 500, 21);
    // the wrist centre in front of the shoulder: of the two boom lengths only the positive
    // one is within the travel, then two shoulder and two wrist branches
    assert_eq!(counts.keys().copied().max(), Some(4), "{counts:?}");

    // the sleeve set back 0.4 m behind the shoulder: the wrist centre runs from 0.2 m
    // behind the shoulder to 0.6 m in front, and both roots 0.4 ± x of the quadratic are
    // within the travel when |x| ≤ 0.2 (8 solutions), one root otherwise (4)
    let back = urdf.replace(
        r#"<origin xyz="0 0.154 0" rpy="0 0 0"/><axis xyz="1 0 0"/>"#,
        r#"<origin xyz="-0.4 0.154 0" rpy="0 0 0"/><axis xyz="1 0 0"/>"#,
    );
    assert_ne!(back, urdf);
    let chain = Chain::from_urdf_str(&back, None, None).unwrap();
    let counts = round_trip(&chain, &[], STANFORD, 300, 22);
    assert!(counts.get(&8).is_some_and(|&n| n > 0), "{counts:?}");
    assert!(counts.get(&4).is_some_and(|&n| n > 0), "{counts:?}");
    // x = 0: the two roots meet (the wrist centre as close to the shoulder as the offset
    // allows), one boom length; the wrist centre then lies on the shoulder axis, whose
    // angle is free: a continuum, sampled
    let q = [0.4, -0.3, 0.4, 1.0, 0.7, -0.2];
    let set = solve_back(&chain, &q, false);
    let note = set.continuum.as_deref().expect("a continuum");
    assert!(note.contains("`shoulder`"), "{note}");
    assert!(set.solutions.len() >= 8, "{set:?}");
    assert!(set.solutions.iter().all(|s| (s.q[2] - 0.4).abs() < 1e-6));
}

/// Solves FK(q) back: every solution FK-checked, and when `generating` the generating
/// vector among them (a continuum has samples instead).
fn solve_back(chain: &Chain, q: &[f64], generating: bool) -> modik_analytic::AnalyticSet {
    let a = Analytic::new(chain, &[]).unwrap();
    let target = chain.fk(q).unwrap();
    let set = a.solve(&target, &Options::default()).unwrap();
    for s in &set.solutions {
        let e = modik_kinematics::pose_error(&target, &chain.fk(&s.q).unwrap());
        assert!(e.position <= 1e-6 && e.orientation <= 1e-6, "{e:?}");
    }
    assert!(
        !generating
            || set.solutions.iter().any(|s| s
                .q
                .iter()
                .zip(q)
                .all(|(a, b)| wrap_pi(a - b).abs() < 1e-6)),
        "{q:?} not in {set:?}"
    );
    set
}

#[test]
fn stanford_arm_singular_wrist_is_a_continuum() {
    let chain = load("tests/data/robots/stanford_arm.urdf");
    // wrist pitch 0: the roll axes 4 and 6 aligned, only q4 + q6 fixed
    let set = solve_back(&chain, &[0.5, -0.4, 0.6, 0.3, 0.0, -0.9], false);
    let note = set.continuum.as_deref().expect("a continuum");
    assert!(
        note.contains("wrist_roll") && note.contains("wrist_yaw"),
        "{note}"
    );
    assert!(set.solutions.len() > 4, "{}", set.solutions.len());
    // the family: joint 4 + joint 6 constant along it
    let sums: Vec<f64> = set
        .solutions
        .iter()
        .filter(|s| s.q[4].abs() < 1e-9)
        .map(|s| wrap_pi(s.q[3] + s.q[5] - (0.3 - 0.9)))
        .collect();
    assert!(
        sums.len() >= 8 && sums.iter().all(|d| d.abs() < 1e-9),
        "{sums:?}"
    );
    // a boom length outside the travel is no solution: the same wrist centre at 1.2 m
    let set = solve_back(&chain, &[0.5, -0.4, 0.6, 0.3, 0.8, -0.9], true);
    assert_eq!(set.solutions.len(), 4);
    let far = chain.fk(&[0.5, -0.4, 1.2, 0.3, 0.8, -0.9]).unwrap();
    let a = Analytic::new(&chain, &[]).unwrap();
    let out = a.solve(&far, &Options::default()).unwrap();
    assert!(out.solutions.is_empty(), "{out:?}");
    assert_eq!(out.candidates, 0);
}

/// A revolute joint with its frame at `xyz` about `axis`, or prismatic along it.
fn joint(i: usize, kind: &str, xyz: &str, axis: &str, limits: &str) -> String {
    format!(
        r#"<link name="l{i}"/><joint name="j{i}" type="{kind}"><parent link="l{}"/>
           <child link="l{i}"/><origin xyz="{xyz}"/><axis xyz="{axis}"/>
           <limit lower="{}" upper="{}" effort="1" velocity="1"/></joint>"#,
        i - 1,
        limits.split(' ').next().unwrap(),
        limits.split(' ').nth(1).unwrap()
    )
}

fn urdf(joints: &[(&str, &str, &str, &str)], tool: &str) -> String {
    let mut s = String::from(r#"<robot name="synthetic"><link name="l0"/>"#);
    for (i, (kind, xyz, axis, limits)) in joints.iter().enumerate() {
        s += &joint(i + 1, kind, xyz, axis, limits);
    }
    s += &format!(
        r#"<link name="tool"/><joint name="t" type="fixed"><parent link="l{}"/>
           <child link="tool"/><origin xyz="{tool}"/></joint></robot>"#,
        joints.len()
    );
    s
}

const R: &str = "-3.1 3.1";

#[test]
fn stanford_arm_mirrored() {
    // the spherical "wrist" at the base (joints 1–3), the boom at joint 4, joints 5 and 6
    // meeting: solved from the tip, the prismatic joint run backwards
    let chain = Chain::from_urdf_str(
        &urdf(
            &[
                ("revolute", "0 0 0.3", "0 0 1", R),
                ("revolute", "0 0 0", "0 1 0", R),
                ("revolute", "0 0 0", "1 0 0", R),
                ("prismatic", "0.1 0 0", "1 0 0", "0.2 0.9"),
                ("revolute", "0 0.12 0", "0 1 0", R),
                ("revolute", "0 0 0", "0 0 1", R),
            ],
            "0.15 0 0.05",
        ),
        None,
        None,
    )
    .unwrap();
    let a = Analytic::new(&chain, &[]).unwrap();
    assert!(a.reversed(), "{}", a.describe());
    round_trip(&chain, &[], STANFORD, 300, 23);
}

#[test]
fn prismatic_outside_the_family_does_not_decompose() {
    // why a chain does not decompose
    let refusal = |joints: &[(&str, &str, &str, &str)]| {
        let chain = Chain::from_urdf_str(&urdf(joints, "0.1 0 0"), None, None).unwrap();
        Analytic::new(&chain, &[]).unwrap_err().to_string()
    };
    // the boom at joint 2: no family
    let e = refusal(&[
        ("revolute", "0 0 0.3", "0 0 1", R),
        ("prismatic", "0 0 0", "1 0 0", "0.2 0.9"),
        ("revolute", "0 0 0", "0 1 0", R),
        ("revolute", "0.3 0 0", "1 0 0", R),
        ("revolute", "0 0 0", "0 1 0", R),
        ("revolute", "0 0 0", "1 0 0", R),
    ]);
    assert!(e.contains("free joint 2 of 6 is prismatic"), "{e}");
    // the Stanford arm with the wrist centre off joint 6's axis
    let e = refusal(&[
        ("revolute", "0 0 0.3", "0 0 1", R),
        ("revolute", "0 0 0", "0 1 0", R),
        ("prismatic", "0 0.1 0", "1 0 0", "0.2 0.9"),
        ("revolute", "0 0 0", "1 0 0", R),
        ("revolute", "0 0 0", "0 1 0", R),
        ("revolute", "0 0 0.05", "1 0 0", R),
    ]);
    assert!(e.contains("axes 4–6 do not meet in a point"), "{e}");
}

/// 5R and 4R chains (a 6R with one or two joints locked) have no family of their own: the
/// virtual joints make them 6R. Every generating vector is found at FK poses.
#[test]
fn five_and_four_joint_chains_through_virtual_joints() {
    let gen6r = load("tests/data/cases/gen6r/robot.urdf");
    let puma = load("tests/data/cases/puma560/robot.urdf");
    let ur5 = load("tests/data/cases/ur5/robot.urdf");
    for (name, chain) in [("gen6r", &gen6r), ("puma560", &puma), ("ur5", &ur5)] {
        for lock in 0..6 {
            let locks = [(lock, 0.7)];
            let a = Analytic::new(chain, &locks).unwrap();
            assert_eq!(
                a.virtual_joints(),
                1,
                "{name} lock {lock}: {}",
                a.describe()
            );
            let family = a.family().name();
            let counts = round_trip(chain, &locks, family, 200, 30 + lock as u64);
            eprintln!("{name} lock {lock}: {} {counts:?}", a.name());
        }
    }
    for locks in [
        [(0, 0.4), (5, -0.9)],
        [(2, 0.4), (3, 1.2)],
        [(4, 0.4), (5, 1.2)],
    ] {
        let a = Analytic::new(&gen6r, &locks).unwrap();
        assert_eq!(a.virtual_joints(), 2, "{}", a.describe());
        let counts = round_trip(&gen6r, &locks, a.family().name(), 200, 40);
        eprintln!("gen6r locks {locks:?}: {} {counts:?}", a.name());
    }
}

/// The `n`-th `<axis xyz=…/>` of a URDF turned the other way round.
fn flip_axis(urdf: &str, n: usize, from: &str, to: &str) -> String {
    let mut count = 0;
    urdf.lines()
        .map(|line| {
            if line.contains(from) {
                count += 1;
                if count == n {
                    return line.replace(from, to);
                }
            }
            line.to_string()
        })
        .collect::<Vec<_>>()
        .join("\n")
}

/// A joint of a parallel run mounted the other way round turns by −q about the run's
/// direction: the sum of the run's angles has a sign per joint (a module kit mounts
/// modules both ways; the last angle of the run came out with the wrong sign before).
#[test]
fn anti_parallel_axes_in_a_parallel_run() {
    let ur5 = read("tests/data/cases/ur5/robot.urdf");
    for n in [2, 3, 4] {
        let urdf = flip_axis(&ur5, n, r#"xyz="0 1 0""#, r#"xyz="0 -1 0""#);
        let chain = Chain::from_urdf_str(&urdf, None, None).unwrap();
        round_trip(&chain, &[], "3-parallel+2-intersecting", 300, 50 + n as u64);
    }
    let arm4 = read("tests/data/cases/arm4/robot.urdf");
    for n in [2, 3, 4] {
        let urdf = flip_axis(&arm4, n, r#"xyz="0.0 0.0 1.0""#, r#"xyz="0.0 0.0 -1.0""#);
        let chain = Chain::from_urdf_str(&urdf, None, None).unwrap();
        round_trip(&chain, &[], "4r-1+3-parallel", 300, 60 + n as u64);
    }
}

/// A KC of the shipped inventory (`modik enumerate modules/wmrr.ron --inventory
/// modules/wmrr_inventory.ron --max-dof 6`, number 16 005): two coaxial base rotations,
/// three parallel pivots, some mounted the other way round. With j2 locked it is a 5R,
/// solved as a 3-parallel 6R with a virtual joint.
#[test]
fn wmrr_kc_with_a_locked_coaxial_joint() {
    let chain = load("tests/data/robots/wmrr_a016005.urdf");
    let counts = round_trip(&chain, &[(1, 0.0)], "3-parallel+2-intersecting", 300, 70);
    assert!(counts.keys().all(|&k| k >= 2), "{counts:?}");
}

/// 6R KCs of the shipped inventory that no family fits, from the spread over the whole
/// stream (`modik assemble` of their modules and clockings; KC numbers of
/// `modik enumerate modules/wmrr.ron --inventory modules/wmrr_inventory.ron --max-dof 6`):
/// perpendicular and intersecting axes with offsets. The elimination as numbered fails on
/// every pose of them (dependent products of joints 1–2, a singular leading coefficient,
/// or — 992000001, axes 3 ∥ 4 and 5 ∥ 6 — pairs of solutions sharing q3, whose mixed null
/// vector gave wrong q4, q5 and lost solutions); a cyclic renumbering of the loop, or the
/// loop read backwards, does not.
#[test]
fn module_kit_6r_kcs_through_a_renumbered_loop() {
    for kc in [
        "144000013",
        "320000016",
        "192000005",
        "608000001",
        "992000001",
    ] {
        let chain = load(&format!("tests/data/robots/wmrr_kc{kc}.urdf"));
        round_trip(&chain, &[], "general-6r", 300, kc.parse::<u64>().unwrap());
        let incomplete = incomplete_answers(&chain, 300, 9);
        eprintln!("kc {kc}: {incomplete} of 300 poses incomplete");
        assert!(incomplete <= 3, "kc {kc}: {incomplete} of 300 incomplete");
    }
}

/// The general-6R chains of the repository (the case robot, the module-kit KCs and four
/// real arm geometries: a Piper-like and three CRX-like, whose axes 2, 3 and 5 are parallel
/// and most neighbours intersect), 1 000 random poses each: every generating vector is
/// found, and the count of answers the elimination cannot vouch for (each a numeric
/// fallback in fast mode) stays at the handful that no numbering of the loop carries.
#[test]
fn general_6r_chains_over_ten_thousand_poses() {
    let mut chains: Vec<String> = vec!["tests/data/cases/gen6r/robot.urdf".into()];
    for kc in [
        "144000013",
        "320000016",
        "192000005",
        "608000001",
        "992000001",
    ] {
        chains.push(format!("tests/data/robots/wmrr_kc{kc}.urdf"));
    }
    for arm in ["piper", "crx10ial", "crx10ialp", "crx5ia"] {
        chains.push(format!("tests/data/closed_form_fallbacks/{arm}_like.urdf"));
    }
    let mut fallbacks = 0;
    for (i, rel) in chains.iter().enumerate() {
        let chain = load(rel);
        let a = Analytic::new(&chain, &[]).unwrap();
        assert_eq!(a.name(), "general-6r", "{rel}");
        let mut rng = ChaCha8Rng::seed_from_u64(100 + i as u64);
        let mut here = 0;
        for _ in 0..1000 {
            let q: Vec<f64> = (0..6)
                .map(|_| rng.random_range(-std::f64::consts::PI..std::f64::consts::PI))
                .collect();
            let target = chain.fk(&q).unwrap();
            let set = a.solve(&target, &Options::default()).unwrap();
            if set.incomplete {
                here += 1;
                continue;
            }
            let found = set
                .solutions
                .iter()
                .any(|s| s.q.iter().zip(&q).all(|(a, b)| wrap_pi(a - b).abs() < 1e-6));
            assert!(found, "{rel}: generating vector {q:?} missed");
        }
        eprintln!("{rel}: {here} of 1000 poses not vouched for");
        fallbacks += here;
    }
    eprintln!("general 6R: {fallbacks} of 10000 poses not vouched for");
    // measured: 0 (2 on kc 144000013 until a near-real complex pair there, whose null
    // space holds no monomial vector, no longer counted as a lost solution)
    assert_eq!(fallbacks, 0, "{fallbacks} of 10000 poses not vouched for");
}
