//! Regression tests of issue 13 (hostile and extreme URDFs), one per item, named after it.

use modik_kinematics::{Chain, Error, MAX_MAGNITUDE, MAX_XML_DEPTH, parse_urdf};

/// A serial chain of `n` revolute joints, each link with a fixed sensor link hanging off it.
fn long_chain(n: usize) -> String {
    let mut s = String::from("<robot name=\"long\"><link name=\"l0\"/>");
    for i in 1..=n {
        s += &format!("<link name=\"l{i}\"/><link name=\"s{i}\"/>");
    }
    for i in 1..=n {
        s += &format!(
            "<joint name=\"j{i}\" type=\"revolute\"><parent link=\"l{}\"/><child link=\"l{i}\"/>\
             <origin xyz=\"0 0 0.01\"/><axis xyz=\"0 1 0\"/>\
             <limit lower=\"-1\" upper=\"1\" effort=\"1\" velocity=\"1\"/></joint>\
             <joint name=\"f{i}\" type=\"fixed\"><parent link=\"l{i}\"/><child link=\"s{i}\"/></joint>",
            i - 1
        );
    }
    s + "</robot>"
}

#[test]
fn issue_13_1_thirty_thousand_nested_elements_are_an_error_not_an_abort() {
    let text = format!(
        "<robot name=\"r\"><link name=\"a\">{}{}</link></robot>",
        "<unknown>".repeat(30_000),
        "</unknown>".repeat(30_000)
    );
    let e = Chain::from_urdf_str(&text, None, None).unwrap_err();
    assert!(
        matches!(e, Error::XmlLimit { limit, .. } if limit == MAX_XML_DEPTH),
        "{e:?}"
    );
    assert!(e.to_string().contains("levels of nested elements"), "{e}");
}

#[test]
fn issue_13_4_chain_building_is_linear_in_links() {
    // 20 000 joints took 13.8 s with the quadratic path finding; now 0.14 s (plus 3.2 s in
    // urdf-rs's parser). Not timed here (noisy machines): this pins the result on a long
    // chain whose every link also carries a fixed child.
    let n = 10_000;
    let robot = parse_urdf(&long_chain(n)).unwrap();
    // with a tip: the sensor links make the tree have many leaves
    let chain = Chain::from_urdf(&robot, None, Some(&format!("l{n}"))).unwrap();
    assert_eq!(chain.dof(), n);
    // base, the n path links and the n fixed sensor links
    assert_eq!(chain.links().len(), 2 * n + 1);
    let e = Chain::from_urdf(&robot, None, None).unwrap_err();
    assert!(matches!(e, Error::MultipleLeaves { .. }), "{e:?}");
}

#[test]
fn issue_13_4_cycles_are_still_found() {
    let text = r#"<robot name="c"><link name="a"/><link name="b"/><link name="c"/><link name="d"/>
      <joint name="j0" type="fixed"><parent link="d"/><child link="a"/></joint>
      <joint name="j1" type="fixed"><parent link="a"/><child link="b"/></joint>
      <joint name="j2" type="fixed"><parent link="b"/><child link="c"/></joint>
      <joint name="j3" type="fixed"><parent link="c"/><child link="a"/></joint></robot>"#;
    // `a` has two parents (j0, j3): reported before the cycle
    assert!(matches!(
        Chain::from_urdf_str(text, None, None).unwrap_err(),
        Error::MultipleParents { .. }
    ));
    let text = text.replace(
        r#"<joint name="j0" type="fixed"><parent link="d"/><child link="a"/></joint>"#,
        "",
    );
    let e = Chain::from_urdf_str(&text, None, None).unwrap_err();
    assert!(matches!(e, Error::Cycle { .. }), "{e:?}");
}

#[test]
fn issue_13_7_revolute_without_limit_is_refused_with_the_joint_named() {
    let text = r#"<robot name="r"><link name="a"/><link name="b"/>
      <joint name="elbow" type="revolute"><parent link="a"/><child link="b"/>
      <axis xyz="0 0 1"/></joint></robot>"#;
    let e = Chain::from_urdf_str(text, None, None).unwrap_err();
    assert_eq!(
        e,
        Error::MissingLimit {
            joint: "elbow".into(),
            kind: "revolute"
        }
    );
    let e = Chain::from_urdf_str(&text.replace("revolute", "prismatic"), None, None).unwrap_err();
    assert!(e.to_string().contains("`elbow` is prismatic"), "{e}");
}

#[test]
fn issue_13_8_huge_rpy_and_other_numbers_obey_the_magnitude_rule() {
    let joint = |origin: &str, axis: &str, limit: &str| {
        format!(
            r#"<robot name="r"><link name="a"/><link name="b"/>
               <joint name="j1" type="revolute"><parent link="a"/><child link="b"/>
               <origin {origin}/><axis xyz="{axis}"/><limit {limit}/></joint></robot>"#
        )
    };
    let ok_limit = r#"lower="-1" upper="1" effort="1" velocity="1""#;
    for (text, field) in [
        (
            joint(r#"xyz="0 0 0" rpy="1e308 0 0""#, "0 0 1", ok_limit),
            "origin rpy",
        ),
        (joint(r#"xyz="0 0 1e308""#, "0 0 1", ok_limit), "origin xyz"),
        (
            joint(
                r#"xyz="0 0 0""#,
                "0 0 1",
                r#"lower="-1" upper="1" effort="1e9" velocity="1""#,
            ),
            "effort",
        ),
        (
            joint(
                r#"xyz="0 0 0""#,
                "0 0 1",
                r#"lower="-1" upper="1" effort="1" velocity="1e9""#,
            ),
            "velocity",
        ),
    ] {
        let e = Chain::from_urdf_str(&text, None, None).unwrap_err();
        assert!(
            matches!(e, Error::TooLarge { field: f, .. } if f == field),
            "{field}: {e:?}"
        );
        assert!(e.to_string().contains(&format!("{MAX_MAGNITUDE:e}")), "{e}");
    }
    // an axis is a direction, normalised: its scale carries no unit (bad_input.rs)
    Chain::from_urdf_str(&joint(r#"xyz="0 0 0""#, "0 0 1e300", ok_limit), None, None).unwrap();
    // at the bound is fine
    Chain::from_urdf_str(
        &joint(r#"xyz="0 0 0" rpy="1e6 0 0""#, "0 0 1", ok_limit),
        None,
        None,
    )
    .unwrap();
}
