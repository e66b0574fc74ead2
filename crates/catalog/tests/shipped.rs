//! The shipped catalog and assemblies: valid URDF (urdfdom's `check_urdf`, urdf-rs, the
//! kinematics crate), FK of the export equal to FK of the assembly, committed URDFs equal
//! to a fresh export, and the kinematic structure each assembly promises.

use std::f64::consts::PI;
use std::path::{Path, PathBuf};

use modik_catalog::nalgebra::{Isometry3, Matrix6xX, Vector3, Vector6};
use modik_catalog::{
    AssembledRobot, Catalog, KinematicSignature, SIGNATURE_TOLERANCE, load_assembly,
};
use modik_kinematics::Chain;
use modik_kinematics::wrap_pi;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

const SHIPPED: [(&str, usize); 3] = [("spatial4", 4), ("puma_like", 6), ("canadarm2_like", 7)];

fn with_assembly(name: &str, f: impl FnOnce(&AssembledRobot<'_>)) {
    let path = root().join(format!("assemblies/{name}.ron"));
    let (assembly, catalog) =
        load_assembly(&path, None).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let robot = assembly
        .assemble(&catalog)
        .unwrap_or_else(|e| panic!("{name}: {e}"));
    f(&robot);
}

fn close(a: &Isometry3<f64>, b: &Isometry3<f64>) -> f64 {
    let dp = (a.translation.vector - b.translation.vector).norm();
    let dr = (a.rotation.to_rotation_matrix().into_inner()
        - b.rotation.to_rotation_matrix().into_inner())
    .norm();
    dp.max(dr)
}

fn random_q(chain: &Chain, rng: &mut ChaCha8Rng) -> Vec<f64> {
    chain
        .joints()
        .iter()
        .map(|j| rng.random_range(j.lower..j.upper))
        .collect()
}

#[test]
fn catalog_loads_with_every_module_kind() {
    let catalog = Catalog::from_file(root().join("modules/wmrr.ron")).expect("wmrr.ron");
    for name in [
        "base", "rot", "pivot", "perp_rot", "link_100", "link_200", "link_300", "elbow90", "tool",
    ] {
        catalog.module(name).unwrap_or_else(|e| panic!("{e}"));
    }
    // round modules are symmetric under quarter turns; the others are not
    assert_eq!(
        catalog.symmetry_order(catalog.module_index("rot").unwrap()),
        4
    );
    assert_eq!(
        catalog.symmetry_order(catalog.module_index("link_300").unwrap()),
        4
    );
    assert_eq!(
        catalog.symmetry_order(catalog.module_index("pivot").unwrap()),
        1
    );
    assert_eq!(
        catalog.symmetry_order(catalog.module_index("tool").unwrap()),
        1
    );
    let text = std::fs::read_to_string(root().join("modules/wmrr.ron")).unwrap();
    assert!(text.contains("REAL DIMENSIONS, MASSES AND LIMITS ARE NOT PUBLIC"));
}

#[test]
fn exports_pass_check_urdf() {
    let dir = tempfile::tempdir().unwrap();
    for (name, _) in SHIPPED {
        with_assembly(name, |robot| {
            let path = dir.path().join(format!("{name}.urdf"));
            std::fs::write(&path, robot.to_urdf_string()).unwrap();
            let out = std::process::Command::new("check_urdf").arg(&path).output().unwrap_or_else(|e| {
                panic!("cannot run check_urdf ({e}); install it: apt-get install liburdfdom-tools (scripts/test does)")
            });
            let stdout = String::from_utf8_lossy(&out.stdout);
            assert!(
                out.status.success() && stdout.contains("Successfully Parsed XML"),
                "{name}: check_urdf failed:\n{stdout}\n{}",
                String::from_utf8_lossy(&out.stderr)
            );
        });
    }
}

#[test]
fn committed_urdfs_equal_a_fresh_export() {
    for (name, _) in SHIPPED {
        with_assembly(name, |robot| {
            let path = root().join(format!("assemblies/{name}.urdf"));
            let committed = std::fs::read_to_string(&path)
                .unwrap_or_else(|e| panic!("{}: {e}", path.display()));
            assert!(
                committed == robot.to_urdf_string(),
                "{} is out of date: run `modik assemble assemblies/{name}.ron -o assemblies/{name}.urdf`",
                path.display()
            );
        });
    }
}

#[test]
fn the_direct_urdf_model_equals_the_parsed_export() {
    for (name, _) in SHIPPED {
        with_assembly(name, |robot| {
            // urdf-rs' types have no PartialEq; Debug prints every field, f64s exactly
            assert_eq!(
                format!("{:?}", robot.to_urdf_model()),
                format!("{:?}", robot.to_urdf().unwrap()),
                "{name}"
            );
        });
    }
}

#[test]
fn the_model_without_geometry_is_the_model_with_its_geometry_dropped() {
    for (name, _) in SHIPPED {
        with_assembly(name, |robot| {
            let mut full = robot.to_urdf_model();
            for link in &mut full.links {
                link.visual.clear();
                link.collision.clear();
            }
            assert_eq!(
                format!("{:?}", robot.to_urdf_model_without_geometry()),
                format!("{full:?}"),
                "{name}"
            );
        });
    }
}

/// FK through urdf-rs and the kinematics crate equals FK computed from the modules.
#[test]
fn urdf_fk_equals_assembly_fk() {
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    for (name, dof) in SHIPPED {
        with_assembly(name, |robot| {
            let urdf = robot.to_urdf().unwrap();
            let chain = Chain::from_urdf(&urdf, None, None).unwrap();
            assert_eq!(chain.dof(), dof, "{name}");
            assert_eq!(robot.dof(), dof, "{name}");
            assert_eq!(chain.tip_link(), "tool0");
            assert_eq!(chain.base_link(), "p0_base");
            let names: Vec<String> = chain.links().iter().map(|l| l.name.clone()).collect();
            let mut poses = vec![Isometry3::identity(); names.len()];
            let mut worst: f64 = 0.0;
            for _ in 0..200 {
                let q = random_q(&chain, &mut rng);
                let direct_tool = robot.tool_pose(&q).unwrap();
                worst = worst.max(close(&chain.fk(&q).unwrap(), &direct_tool));
                chain.link_poses(&q, &mut poses).unwrap();
                let direct = robot.link_poses(&q).unwrap();
                for (n, p) in names.iter().zip(&poses) {
                    let d = &direct
                        .iter()
                        .find(|(dn, _)| dn == n)
                        .unwrap_or_else(|| panic!("{name}: no link {n}"))
                        .1;
                    worst = worst.max(close(p, d));
                }
            }
            // every body is a chain link: nothing is left out of the export
            assert_eq!(
                names.len(),
                robot.link_poses(&vec![0.0; dof]).unwrap().len(),
                "{name}"
            );
            assert!(worst < 1e-9, "{name}: FK differs by {worst}");
        });
    }
}

/// Pose error as a 6-vector (position, rotation vector), base frame.
fn pose_residual(target: &Isometry3<f64>, t: &Isometry3<f64>) -> Vector6<f64> {
    let dp = target.translation.vector - t.translation.vector;
    let dr = (target.rotation * t.rotation.inverse()).scaled_axis();
    Vector6::new(dp.x, dp.y, dp.z, dr.x, dr.y, dr.z)
}

/// Every IK solution of `target` that damped Gauss–Newton finds from `starts` random starts.
fn all_solutions(
    chain: &Chain,
    target: &Isometry3<f64>,
    starts: usize,
    rng: &mut ChaCha8Rng,
) -> Vec<Vec<f64>> {
    let n = chain.dof();
    let mut jac = Matrix6xX::zeros(n);
    let mut found: Vec<Vec<f64>> = Vec::new();
    for _ in 0..starts {
        let mut q: Vec<f64> = (0..n).map(|_| rng.random_range(-PI..PI)).collect();
        let mut err = f64::INFINITY;
        for _ in 0..100 {
            let t = chain.jacobian(&q, &mut jac).unwrap();
            let e = pose_residual(target, &t);
            err = e.norm();
            if err < 1e-13 {
                break;
            }
            let jt = jac.transpose();
            let h = &jt * &jac + modik_catalog::nalgebra::DMatrix::identity(n, n) * 1e-9;
            let Some(dq) = h.lu().solve(&(&jt * e)) else {
                break;
            };
            let scale = (0.5 / dq.norm()).min(1.0);
            for (v, d) in q.iter_mut().zip(dq.iter()) {
                *v += d * scale;
            }
        }
        if err < 1e-10 {
            let q: Vec<f64> = q.into_iter().map(wrap_pi).collect();
            let same = |a: &Vec<f64>| a.iter().zip(&q).all(|(x, y)| wrap_pi(x - y).abs() < 1e-6);
            if !found.iter().any(same) {
                found.push(q);
            }
        }
    }
    found
}

fn count_solutions(name: &str, expected: usize) {
    with_assembly(name, |robot| {
        let chain = Chain::from_urdf(&robot.to_urdf().unwrap(), None, None).unwrap();
        let mut rng = ChaCha8Rng::seed_from_u64(11);
        for _ in 0..5 {
            let q_gen = random_q(&chain, &mut rng);
            let target = chain.fk(&q_gen).unwrap();
            let sols = all_solutions(&chain, &target, 400, &mut rng);
            assert_eq!(
                sols.len(),
                expected,
                "{name}: pose from {q_gen:?} has solutions {sols:?}"
            );
            let has_gen = sols.iter().any(|s| {
                s.iter()
                    .zip(&q_gen)
                    .all(|(a, b)| wrap_pi(a - b).abs() < 1e-6)
            });
            assert!(
                has_gen,
                "{name}: the generating configuration was not found"
            );
        }
    });
}

#[test]
fn spatial4_has_two_solutions_per_reachable_pose() {
    count_solutions("spatial4", 2);
}

#[test]
fn puma_like_has_eight_solutions_per_pose() {
    count_solutions("puma_like", 8);
}

#[test]
fn puma_like_has_a_spherical_wrist_and_parallel_shoulder_and_elbow() {
    with_assembly("puma_like", |robot| {
        let mut rng = ChaCha8Rng::seed_from_u64(2);
        let q: Vec<f64> = (0..6).map(|_| rng.random_range(-PI..PI)).collect();
        let axes = axes_from_urdf(robot, &q);
        assert!(axes[1].1.cross(&axes[2].1).norm() < 1e-12, "j2 ∥ j3");
        assert!(line_distance(&axes[0], &axes[1]) < 1e-12, "j1 meets j2");
        // j4, j5, j6 meet in one point: the foot of j4–j5 lies on j6
        let w = closest_point(&axes[3], &axes[4]);
        assert!(point_line_distance(&w, &axes[5]) < 1e-12);
        assert!(line_distance(&axes[3], &axes[4]) < 1e-12);
    });
}

/// The 7-DOF arm: links 1, 2, 5, 6 of zero length, links 3 and 4 the booms, j3 ∥ j4 ∥ j5.
#[test]
fn canadarm2_like_has_zero_length_links_1_2_5_6() {
    with_assembly("canadarm2_like", |robot| {
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        for _ in 0..20 {
            let q: Vec<f64> = (0..7).map(|_| rng.random_range(-PI..PI)).collect();
            let axes = axes_from_urdf(robot, &q);
            let a: Vec<f64> = (0..6)
                .map(|i| line_distance(&axes[i], &axes[i + 1]))
                .collect();
            for i in [0, 1, 4, 5] {
                assert!(a[i] < 1e-12, "link {} has length {}", i + 1, a[i]);
            }
            for i in [2, 3] {
                assert!(a[i] > 0.4, "link {} has length {}", i + 1, a[i]);
            }
            assert!(
                axes[2].1.cross(&axes[3].1).norm() < 1e-12
                    && axes[3].1.cross(&axes[4].1).norm() < 1e-12
            );
        }
        // the catalog's own signature sees the same link lengths
        let sig = KinematicSignature::of(robot, SIGNATURE_TOLERANCE).unwrap();
        let a: Vec<f64> = sig.links().iter().map(|l| l.a).collect();
        for i in [1, 2, 5, 6] {
            assert!(a[i] < 1e-9, "signature link {i}: {}", a[i]);
        }
    });
}

type Line = (Vector3<f64>, Vector3<f64>);

/// Joint axis lines in the base frame at `q`, from the exported URDF's chain.
fn axes_from_urdf(robot: &AssembledRobot<'_>, q: &[f64]) -> Vec<Line> {
    let chain = Chain::from_urdf(&robot.to_urdf().unwrap(), None, None).unwrap();
    let mut t = Isometry3::identity();
    let mut out = Vec::new();
    for (j, &v) in chain.joints().iter().zip(q) {
        t *= j.origin;
        out.push((t.translation.vector, t.rotation * j.axis.into_inner()));
        t *= j.motion(v);
    }
    out
}

fn line_distance(a: &Line, b: &Line) -> f64 {
    let n = a.1.cross(&b.1);
    if n.norm() < 1e-12 {
        point_line_distance(&b.0, a)
    } else {
        (b.0 - a.0).dot(&n.normalize()).abs()
    }
}

fn point_line_distance(p: &Vector3<f64>, l: &Line) -> f64 {
    let d = p - l.0;
    (d - l.1 * d.dot(&l.1)).norm()
}

fn closest_point(a: &Line, b: &Line) -> Vector3<f64> {
    let w = a.0 - b.0;
    let bb = a.1.dot(&b.1);
    let (d, e) = (a.1.dot(&w), b.1.dot(&w));
    let s = (bb * e - d) / (1.0 - bb * bb);
    a.0 + a.1 * s
}
