//! FK against the ground-truth cases: every reachable pose of `tests/data/cases/` carries the
//! joint vector it was generated from, and FK must reproduce its 4×4 pose to 1e-9.

mod common;

use common::{CASE_ROBOTS, load_case, max_abs_diff};
use modik_kinematics::nalgebra::Isometry3;

const TOL: f64 = 1e-9;

fn check_case_fk(robot: &str, expected_poses: usize) {
    let case = load_case(robot);
    assert_eq!(
        case.poses.len(),
        expected_poses,
        "{robot}: reachable poses with q_generating"
    );
    for (index, q, t) in &case.poses {
        let got = case.chain.fk(q).expect("fk").to_homogeneous();
        let err = max_abs_diff(&got, t);
        assert!(
            err <= TOL,
            "{robot} pose {index}: |FK(q) - T|_max = {err:e}\nFK = {got}\nT = {t}"
        );
    }
}

#[test]
fn puma560_fk_reproduces_every_case_pose() {
    check_case_fk("puma560", 30);
}

#[test]
fn ur5_fk_reproduces_every_case_pose() {
    check_case_fk("ur5", 30);
}

#[test]
fn gen6r_fk_reproduces_every_case_pose() {
    check_case_fk("gen6r", 30);
}

#[test]
fn arm4_fk_reproduces_every_case_pose() {
    check_case_fk("arm4", 15);
}

/// The chain's joints are the case's joints, in the case's order, with the case's limits.
#[test]
fn case_chains_match_the_case_metadata() {
    for robot in CASE_ROBOTS {
        let case = load_case(robot);
        assert_eq!(case.chain.joint_names(), case.joint_names, "{robot}");
        for (j, [lo, hi]) in case.chain.joints().iter().zip(&case.joint_limits) {
            assert!(
                (j.lower - lo).abs() < 1e-9 && (j.upper - hi).abs() < 1e-9,
                "{robot} {}",
                j.name
            );
        }
    }
}

/// Every other solution of a pose is an IK solution too: FK maps it to the same pose. This
/// checks FK away from the generating configurations (other branches, wrapped angles).
#[test]
fn fk_of_every_listed_solution_reaches_its_pose() {
    for robot in CASE_ROBOTS {
        let dir = common::cases_dir().join(robot);
        let json: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(dir.join("cases.json")).unwrap())
                .unwrap();
        let chain = load_case(robot).chain;
        let mut checked = 0;
        for p in json["poses"].as_array().unwrap() {
            let rows: Vec<Vec<f64>> = serde_json::from_value(p["T"].clone()).unwrap();
            let t = modik_kinematics::nalgebra::Matrix4::from_row_slice(&rows.concat());
            let sols: Vec<Vec<f64>> = serde_json::from_value(p["solutions"].clone()).unwrap();
            for q in sols {
                let err = max_abs_diff(&chain.fk(&q).unwrap().to_homogeneous(), &t);
                assert!(
                    err <= TOL,
                    "{robot} pose {}: solution {q:?} off by {err:e}",
                    p["index"]
                );
                checked += 1;
            }
        }
        assert!(checked > 0, "{robot}: no solutions checked");
    }
}

/// `link_poses` agrees with `fk`: the child link of the last joint, times the tip offset, is
/// the tip; the tip link itself is reported with the FK pose; and every path link's pose
/// equals FK of the sub-chain that ends at that link.
#[test]
fn link_poses_agree_with_fk_on_case_robots() {
    for robot in CASE_ROBOTS {
        let case = load_case(robot);
        let chain = &case.chain;
        let urdf = std::fs::read_to_string(&case.urdf_path).unwrap();
        let parsed = modik_kinematics::urdf_rs::read_from_string(&urdf).unwrap();
        let mut poses = vec![Isometry3::identity(); chain.links().len()];
        for (index, q, _) in case.poses.iter().take(5) {
            chain.link_poses(q, &mut poses).unwrap();
            let tip = chain.fk(q).unwrap();
            let pose_of = |name: &str| {
                let i = chain.links().iter().position(|l| l.name == name);
                poses[i.unwrap_or_else(|| panic!("{robot}: link {name} not reported"))]
            };
            let last_child = &chain.joints().last().unwrap().child_link;
            let via_last = pose_of(last_child) * chain.tip_offset();
            assert!(
                max_abs_diff(&via_last.to_homogeneous(), &tip.to_homogeneous()) <= 1e-12,
                "{robot} pose {index}: last link × tip offset ≠ fk"
            );
            assert!(
                max_abs_diff(
                    &pose_of(chain.tip_link()).to_homogeneous(),
                    &tip.to_homogeneous()
                ) <= 1e-12,
                "{robot} pose {index}: tip link pose ≠ fk"
            );
            for (i, j) in chain.joints().iter().enumerate() {
                let sub = modik_kinematics::Chain::from_urdf(
                    &parsed,
                    Some(chain.base_link()),
                    Some(&j.child_link),
                )
                .unwrap();
                let sub_tip = sub.fk(&q[..=i]).unwrap();
                assert!(
                    max_abs_diff(
                        &pose_of(&j.child_link).to_homogeneous(),
                        &sub_tip.to_homogeneous()
                    ) <= 1e-12,
                    "{robot} pose {index}: link {} ≠ FK of its sub-chain",
                    j.child_link
                );
            }
        }
        let base = chain
            .links()
            .iter()
            .position(|l| l.name == chain.base_link())
            .unwrap();
        assert_eq!(chain.links()[base].segment, None);
        assert_eq!(
            poses[base],
            Isometry3::identity(),
            "{robot}: base link pose"
        );
    }
}
