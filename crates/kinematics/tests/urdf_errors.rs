//! Every variant of `modik_kinematics::Error`, each triggered by a small inline URDF (or a bad
//! joint vector), checked for the variant, the names and values it carries, and its message.

use modik_kinematics::nalgebra::{Isometry3, Matrix6xX};
use modik_kinematics::{Chain, Error};

/// A revolute joint `name` from `parent` to `child` about z with limits ±1.
fn revolute(name: &str, parent: &str, child: &str) -> String {
    format!(
        r#"<joint name="{name}" type="revolute"><parent link="{parent}"/><child link="{child}"/>
           <origin xyz="0 0 0.1" rpy="0 0 0"/><axis xyz="0 0 1"/>
           <limit lower="-1" upper="1" effort="1" velocity="1"/></joint>"#
    )
}

/// A robot with these links and joint elements.
fn robot(links: &[&str], joints: &[String]) -> String {
    let links: String = links
        .iter()
        .map(|l| format!(r#"<link name="{l}"/>"#))
        .collect();
    format!(r#"<robot name="t">{links}{}</robot>"#, joints.concat())
}

/// base → a → b with joint `j2` (a → b) written by hand.
fn two_joints_with(j2: &str) -> String {
    robot(
        &["base", "a", "b"],
        &[revolute("j1", "base", "a"), j2.to_string()],
    )
}

fn build(urdf: &str) -> Result<Chain, Error> {
    Chain::from_urdf_str(urdf, None, None)
}

fn err(urdf: &str) -> Error {
    build(urdf).expect_err("this URDF must be rejected")
}

#[test]
fn a_valid_two_joint_robot_builds() {
    let chain = build(&robot(
        &["base", "a", "b"],
        &[revolute("j1", "base", "a"), revolute("j2", "a", "b")],
    ))
    .unwrap();
    assert_eq!(chain.dof(), 2);
    assert_eq!((chain.base_link(), chain.tip_link()), ("base", "b"));
}

#[test]
fn malformed_xml_is_a_urdf_error() {
    let e = err(r#"<robot name="t"><link name="a"></robot>"#);
    assert!(matches!(e, Error::Urdf(_)), "{e:?}");
    assert!(e.to_string().starts_with("cannot parse URDF"), "{e}");
}

#[test]
fn floating_joint_is_unsupported() {
    let e = err(&two_joints_with(
        r#"<joint name="free" type="floating"><parent link="a"/><child link="b"/></joint>"#,
    ));
    assert_eq!(
        e,
        Error::UnsupportedJoint {
            joint: "free".into(),
            kind: "floating"
        }
    );
    assert!(e.to_string().contains("`free` is floating"), "{e}");
}

#[test]
fn planar_joint_is_unsupported() {
    let e = err(&two_joints_with(
        r#"<joint name="flat" type="planar"><parent link="a"/><child link="b"/>
           <axis xyz="0 0 1"/></joint>"#,
    ));
    assert_eq!(
        e,
        Error::UnsupportedJoint {
            joint: "flat".into(),
            kind: "planar"
        }
    );
}

#[test]
fn spherical_joint_is_unsupported() {
    let e = err(&two_joints_with(
        r#"<joint name="ball" type="spherical"><parent link="a"/><child link="b"/></joint>"#,
    ));
    assert_eq!(
        e,
        Error::UnsupportedJoint {
            joint: "ball".into(),
            kind: "spherical"
        }
    );
}

#[test]
fn mimic_joint_is_rejected_naming_both_joints() {
    let e = err(&two_joints_with(
        r#"<joint name="follower" type="revolute"><parent link="a"/><child link="b"/>
           <axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/>
           <mimic joint="j1" multiplier="2" offset="0"/></joint>"#,
    ));
    assert_eq!(
        e,
        Error::MimicJoint {
            joint: "follower".into(),
            mimicked: "j1".into()
        }
    );
    assert!(e.to_string().contains("`follower` mimics `j1`"), "{e}");
}

#[test]
fn zero_axis_is_rejected() {
    let e = err(&two_joints_with(
        r#"<joint name="nowhere" type="revolute"><parent link="a"/><child link="b"/>
           <axis xyz="0 0 0"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>"#,
    ));
    assert_eq!(
        e,
        Error::ZeroAxis {
            joint: "nowhere".into()
        }
    );
}

#[test]
fn inverted_limits_are_rejected_with_both_values() {
    let e = err(&two_joints_with(
        r#"<joint name="upside" type="prismatic"><parent link="a"/><child link="b"/>
           <axis xyz="1 0 0"/><limit lower="0.5" upper="-0.25" effort="1" velocity="1"/></joint>"#,
    ));
    assert_eq!(
        e,
        Error::InvertedLimits {
            joint: "upside".into(),
            lower: 0.5,
            upper: -0.25
        }
    );
    assert!(e.to_string().contains("lower 0.5 > upper -0.25"), "{e}");
}

fn non_finite(urdf: &str, name: &str, field: &'static str) {
    let e = err(urdf);
    assert_eq!(
        e,
        Error::NonFinite {
            owner: "joint",
            name: name.into(),
            field
        },
        "{urdf}"
    );
    assert!(
        e.to_string()
            .contains(&format!("`{name}` has a non-finite {field}")),
        "{e}"
    );
}

#[test]
fn nan_in_origin_xyz_is_rejected() {
    non_finite(
        &two_joints_with(
            r#"<joint name="bad" type="revolute"><parent link="a"/><child link="b"/>
               <origin xyz="0 NaN 0" rpy="0 0 0"/><axis xyz="0 0 1"/>
               <limit lower="-1" upper="1" effort="1" velocity="1"/></joint>"#,
        ),
        "bad",
        "origin xyz",
    );
}

#[test]
fn inf_in_origin_rpy_is_rejected() {
    non_finite(
        &two_joints_with(
            r#"<joint name="bad" type="revolute"><parent link="a"/><child link="b"/>
               <origin xyz="0 0 0" rpy="0 inf 0"/><axis xyz="0 0 1"/>
               <limit lower="-1" upper="1" effort="1" velocity="1"/></joint>"#,
        ),
        "bad",
        "origin rpy",
    );
}

#[test]
fn inf_in_a_fixed_joint_origin_is_rejected() {
    non_finite(
        &robot(
            &["base", "a", "b"],
            &[
                revolute("j1", "base", "a"),
                r#"<joint name="mount" type="fixed"><parent link="a"/><child link="b"/>
                   <origin xyz="-inf 0 0" rpy="0 0 0"/></joint>"#
                    .to_string(),
            ],
        ),
        "mount",
        "origin xyz",
    );
}

#[test]
fn nan_axis_is_rejected() {
    non_finite(
        &two_joints_with(
            r#"<joint name="bad" type="revolute"><parent link="a"/><child link="b"/>
               <axis xyz="nan 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>"#,
        ),
        "bad",
        "axis",
    );
}

#[test]
fn nan_limit_is_rejected() {
    non_finite(
        &two_joints_with(
            r#"<joint name="bad" type="revolute"><parent link="a"/><child link="b"/>
               <axis xyz="0 0 1"/><limit lower="NaN" upper="1" effort="1" velocity="1"/></joint>"#,
        ),
        "bad",
        "limit",
    );
}

#[test]
fn infinite_prismatic_limit_is_rejected() {
    non_finite(
        &two_joints_with(
            r#"<joint name="rail" type="prismatic"><parent link="a"/><child link="b"/>
               <axis xyz="1 0 0"/><limit lower="0" upper="inf" effort="1" velocity="1"/></joint>"#,
        ),
        "rail",
        "limit",
    );
}

#[test]
fn link_with_two_parents_names_both_joints() {
    let e = err(&robot(
        &["base", "a", "b"],
        &[
            revolute("j1", "base", "a"),
            revolute("j2", "a", "b"),
            revolute("j3", "base", "b"),
        ],
    ));
    assert_eq!(
        e,
        Error::MultipleParents {
            link: "b".into(),
            first: "j2".into(),
            second: "j3".into()
        }
    );
    assert!(
        e.to_string()
            .contains("`b` has two parent joints: `j2` and `j3`"),
        "{e}"
    );
}

#[test]
fn cycle_is_rejected_naming_a_link_on_it() {
    let e = err(&robot(
        &["base", "x", "a", "b"],
        &[
            revolute("j0", "base", "x"),
            revolute("j1", "a", "b"),
            revolute("j2", "b", "a"),
        ],
    ));
    match &e {
        Error::Cycle { link } => assert!(link == "a" || link == "b", "{e}"),
        other => panic!("expected Cycle, got {other:?}"),
    }
    assert!(e.to_string().contains("cycle through link"), "{e}");
}

#[test]
fn joint_to_an_undefined_link_is_rejected() {
    let e = err(&robot(
        &["base", "a"],
        &[revolute("j1", "base", "a"), revolute("j2", "a", "ghost")],
    ));
    assert_eq!(
        e,
        Error::UndefinedLink {
            joint: "j2".into(),
            link: "ghost".into()
        }
    );
}

fn serial() -> String {
    robot(
        &["base", "a", "b"],
        &[revolute("j1", "base", "a"), revolute("j2", "a", "b")],
    )
}

#[test]
fn unknown_base_lists_the_links() {
    let e = Chain::from_urdf_str(&serial(), Some("nope"), None).unwrap_err();
    assert_eq!(
        e,
        Error::UnknownLink {
            role: "base",
            name: "nope".into(),
            known: "base, a, b".into()
        }
    );
    assert_eq!(
        e.to_string(),
        "unknown base link `nope` (links: base, a, b)"
    );
}

#[test]
fn unknown_tip_lists_the_links() {
    let e = Chain::from_urdf_str(&serial(), None, Some("tool")).unwrap_err();
    assert_eq!(
        e,
        Error::UnknownLink {
            role: "tip",
            name: "tool".into(),
            known: "base, a, b".into()
        }
    );
}

/// base with two branches: base → a → a2 and base → b.
fn tree() -> String {
    robot(
        &["base", "a", "a2", "b"],
        &[
            revolute("ja", "base", "a"),
            revolute("ja2", "a", "a2"),
            revolute("jb", "base", "b"),
        ],
    )
}

#[test]
fn several_leaves_are_listed() {
    let e = err(&tree());
    assert_eq!(
        e,
        Error::MultipleLeaves {
            leaves: "a2, b".into()
        }
    );
    assert!(e.to_string().contains("(a2, b)"), "{e}");
    // naming the tip picks a branch
    let c = Chain::from_urdf_str(&tree(), None, Some("a2")).unwrap();
    assert_eq!(c.joint_names(), ["ja", "ja2"]);
    // below a chosen base there is only one leaf
    let c = Chain::from_urdf_str(&tree(), Some("a"), None).unwrap();
    assert_eq!((c.tip_link(), c.dof()), ("a2", 1));
}

#[test]
fn tip_on_another_branch_has_no_path() {
    let e = Chain::from_urdf_str(&tree(), Some("a"), Some("b")).unwrap_err();
    assert_eq!(
        e,
        Error::NoPath {
            base: "a".into(),
            tip: "b".into()
        }
    );
    // a tip above the base has no path either
    let e = Chain::from_urdf_str(&tree(), Some("a2"), Some("base")).unwrap_err();
    assert!(matches!(e, Error::NoPath { .. }), "{e:?}");
}

#[test]
fn two_roots_are_listed() {
    let e = err(&robot(
        &["base", "a", "other", "b"],
        &[revolute("j1", "base", "a"), revolute("j2", "other", "b")],
    ));
    assert_eq!(
        e,
        Error::NoSingleRoot {
            roots: "base, other".into()
        }
    );
}

#[test]
fn chain_of_fixed_joints_has_no_joints() {
    let e = err(&robot(
        &["base", "a"],
        &[
            r#"<joint name="weld" type="fixed"><parent link="base"/><child link="a"/></joint>"#
                .to_string(),
        ],
    ));
    assert_eq!(
        e,
        Error::NoJoints {
            base: "base".into(),
            tip: "a".into()
        }
    );
    // base = tip: an empty path
    let e = Chain::from_urdf_str(&serial(), Some("a"), Some("a")).unwrap_err();
    assert!(matches!(e, Error::NoJoints { .. }), "{e:?}");
}

#[test]
fn wrong_joint_vector_length_is_a_dof_mismatch() {
    let chain = build(&serial()).unwrap();
    let e = chain.fk(&[0.1, 0.2, 0.3]).unwrap_err();
    assert_eq!(
        e,
        Error::DofMismatch {
            expected: 2,
            got: 3
        }
    );
    assert_eq!(e.to_string(), "expected 2 joint values, got 3");
    let mut jac = Matrix6xX::zeros(2);
    assert_eq!(
        chain.jacobian(&[0.1], &mut jac).unwrap_err(),
        Error::DofMismatch {
            expected: 2,
            got: 1
        }
    );
    let mut poses = vec![Isometry3::identity(); chain.links().len()];
    assert_eq!(
        chain.link_poses(&[], &mut poses).unwrap_err(),
        Error::DofMismatch {
            expected: 2,
            got: 0
        }
    );
}

#[test]
fn non_finite_joint_value_names_its_index() {
    let chain = build(&serial()).unwrap();
    let e = chain.fk(&[0.1, f64::NAN]).unwrap_err();
    assert!(
        matches!(e, Error::NonFiniteJointValue { index: 1, value } if value.is_nan()),
        "{e:?}"
    );
    assert_eq!(e.to_string(), "joint value 1 is not finite (NaN)");
    let e = chain.fk(&[f64::NEG_INFINITY, 0.0]).unwrap_err();
    assert_eq!(
        e,
        Error::NonFiniteJointValue {
            index: 0,
            value: f64::NEG_INFINITY
        }
    );
    let mut jac = Matrix6xX::zeros(2);
    assert!(matches!(
        chain.jacobian(&[0.0, f64::INFINITY], &mut jac),
        Err(Error::NonFiniteJointValue { index: 1, .. })
    ));
    let mut poses = vec![Isometry3::identity(); chain.links().len()];
    assert!(matches!(
        chain.link_poses(&[f64::NAN, 0.0], &mut poses),
        Err(Error::NonFiniteJointValue { index: 0, .. })
    ));
}

#[test]
fn output_buffers_of_the_wrong_size_are_refused() {
    let chain = build(&serial()).unwrap();
    let mut poses = vec![Isometry3::identity(); chain.links().len() + 1];
    let e = chain.link_poses(&[0.0, 0.0], &mut poses).unwrap_err();
    assert_eq!(
        e,
        Error::BufferSize {
            buffer: "link poses",
            expected: 3,
            got: 4
        }
    );
    assert_eq!(
        e.to_string(),
        "the link poses buffer has 4 entries, the chain needs 3"
    );
    let mut jac = Matrix6xX::zeros(5);
    assert_eq!(
        chain.jacobian(&[0.0, 0.0], &mut jac).unwrap_err(),
        Error::BufferSize {
            buffer: "Jacobian columns",
            expected: 2,
            got: 5
        }
    );
}
