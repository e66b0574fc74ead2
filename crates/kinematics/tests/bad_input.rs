//! URDFs found by the bad-input audit: each test is named after the defect it pins down.

use modik_kinematics::{Chain, Error, MAX_MAGNITUDE};

fn robot(body: &str) -> String {
    format!(r#"<?xml version="1.0"?><robot name="r">{body}</robot>"#)
}

fn joint(name: &str, parent: &str, child: &str, xyz: &str, axis: &str, lim: &str) -> String {
    format!(
        r#"<joint name="{name}" type="revolute"><parent link="{parent}"/><child link="{child}"/>
           <origin xyz="{xyz}"/><axis xyz="{axis}"/><limit {lim} effort="1" velocity="1"/></joint>"#
    )
}

const LIM: &str = r#"lower="-1" upper="1""#;

#[test]
fn axis_with_huge_components_is_normalised_not_zeroed() {
    // the norm of (1e308, 1e308, 0) overflows to inf; dividing by it gave a zero axis and a
    // non-rigid FK (scaled rotation block)
    let urdf = robot(&format!(
        r#"<link name="a"/><link name="b"/>{}"#,
        joint("j1", "a", "b", "0 0 1", "1e308 1e308 0", LIM)
    ));
    let chain = Chain::from_urdf_str(&urdf, None, None).unwrap();
    let axis = chain.joints()[0].axis;
    let s = std::f64::consts::FRAC_1_SQRT_2;
    assert!((axis.x - s).abs() < 1e-12 && (axis.y - s).abs() < 1e-12 && axis.z == 0.0);
    let r = chain.fk(&[0.5]).unwrap().rotation.to_rotation_matrix();
    let m = r.matrix();
    assert!(
        (m.transpose() * m - nalgebra::Matrix3::identity())
            .abs()
            .max()
            < 1e-12
    );
    assert!((r.angle() - 0.5).abs() < 1e-12);
}

#[test]
fn tiny_axis_is_normalised_too() {
    let urdf = robot(&format!(
        r#"<link name="a"/><link name="b"/>{}"#,
        joint("j1", "a", "b", "0 0 1", "0 0 1e-300", LIM)
    ));
    let chain = Chain::from_urdf_str(&urdf, None, None).unwrap();
    assert_eq!(chain.joints()[0].axis.z, 1.0);
}

#[test]
fn duplicate_joint_names_are_rejected() {
    // a lock or lookup by name picked the first of the two silently
    let urdf = robot(&format!(
        r#"<link name="a"/><link name="b"/><link name="c"/>{}{}"#,
        joint("j1", "a", "b", "0 0 0", "0 0 1", LIM),
        joint("j1", "b", "c", "0 0 1", "0 1 0", LIM)
    ));
    let e = Chain::from_urdf_str(&urdf, None, None).unwrap_err();
    assert_eq!(
        e,
        Error::DuplicateName {
            kind: "joint",
            name: "j1".into()
        }
    );
    assert!(e.to_string().contains("two joints are named `j1`"), "{e}");
}

#[test]
fn duplicate_link_names_are_named_not_reported_as_two_roots() {
    let urdf = robot(&format!(
        r#"<link name="a"/><link name="a"/><link name="b"/>{}"#,
        joint("j1", "a", "b", "0 0 1", "0 0 1", LIM)
    ));
    let e = Chain::from_urdf_str(&urdf, None, None).unwrap_err();
    assert!(
        matches!(&e, Error::DuplicateName { kind: "link", name } if name == "a"),
        "{e:?}"
    );
}

#[test]
fn xml_without_links_says_so() {
    // `<foo/>` parses as a robot without links; the message was "no single root link
    // (roots: )"
    let e = Chain::from_urdf_str("<foo/>", None, None).unwrap_err();
    assert_eq!(e, Error::NoLinks);
    assert_eq!(e.to_string(), "the URDF defines no links");
}

#[test]
fn absurd_origins_and_limits_are_rejected_with_the_value() {
    // 1e308 m origins gave infinite link lengths (JSON null) and infinite pose errors
    let huge_origin = robot(&format!(
        r#"<link name="a"/><link name="b"/>{}"#,
        joint("j1", "a", "b", "1e308 0 0", "0 0 1", LIM)
    ));
    let e = Chain::from_urdf_str(&huge_origin, None, None).unwrap_err();
    assert!(
        matches!(&e, Error::TooLarge { joint, field: "origin xyz", value } if joint == "j1" && *value == 1e308),
        "{e:?}"
    );
    assert!(e.to_string().contains("1e308"), "{e}");
    let huge_limit = robot(&format!(
        r#"<link name="a"/><link name="b"/>{}"#,
        joint(
            "j1",
            "a",
            "b",
            "0 0 1",
            "0 0 1",
            r#"lower="-1e300" upper="1e300""#
        )
    ));
    let e = Chain::from_urdf_str(&huge_limit, None, None).unwrap_err();
    assert!(
        matches!(&e, Error::TooLarge { field: "limit", value, .. } if *value == -1e300),
        "{e:?}"
    );
    // the bound itself and multi-turn limits are fine
    let at_bound = robot(&format!(
        r#"<link name="a"/><link name="b"/>{}"#,
        joint(
            "j1",
            "a",
            "b",
            &format!("{MAX_MAGNITUDE} 0 0"),
            "0 0 1",
            r#"lower="-12.5" upper="12.5""#
        )
    ));
    let chain = Chain::from_urdf_str(&at_bound, None, None).unwrap();
    assert_eq!(chain.joints()[0].upper, 12.5);
}
