//! Catalogs, assemblies and inventories found by the bad-input audit: each test is named
//! after the defect it pins down.

use std::error::Error as _;
use std::path::{Path, PathBuf};

use modik_catalog::enumerate::MAX_PARTS;
use modik_catalog::{Assembly, Catalog, Enumeration, Error, Inventory, MAX_MAGNITUDE, Rules};

fn wmrr_path() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../modules/wmrr.ron")
}

fn wmrr_text() -> String {
    std::fs::read_to_string(wmrr_path()).unwrap()
}

/// The shipped catalog with the first occurrence of `from` replaced by `to`.
fn changed(from: &str, to: &str) -> String {
    let text = wmrr_text();
    assert!(text.contains(from), "`{from}` not in wmrr.ron");
    text.replacen(from, to, 1)
}

fn wmrr() -> Catalog {
    Catalog::from_file(wmrr_path()).unwrap()
}

const ROT_LIMITS: &str = "lower: -3.141592653589793, upper: 3.141592653589793";

#[test]
fn unreadable_file_prints_the_os_error_once() {
    // "cannot read x.ron: No such file … (os error 2): No such file … (os error 2)" with
    // anyhow's `{:#}`: the OS error was both in the message and the source
    let e = Catalog::from_file("/nonexistent/x.ron").unwrap_err();
    assert_eq!(e.to_string(), "cannot read /nonexistent/x.ron");
    assert!(
        e.source()
            .is_some_and(|s| s.to_string().contains("os error"))
    );
    let e = Assembly::from_file("/nonexistent/a.ron").unwrap_err();
    assert_eq!(e.to_string(), "cannot read /nonexistent/a.ron");
    let e = Inventory::from_file("/nonexistent/i.ron").unwrap_err();
    assert_eq!(e.to_string(), "cannot read /nonexistent/i.ron");
}

#[test]
fn invalid_module_in_a_catalog_file_names_the_file() {
    // "module `rot`: joint limits [NaN, 3.14] …" without the file
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("nan_limits.ron");
    std::fs::write(&path, changed(ROT_LIMITS, "lower: NaN, upper: 3.14")).unwrap();
    let e = Catalog::from_file(&path).unwrap_err();
    assert!(
        matches!(&e, Error::InFile { path: p, error } if p == &path
            && matches!(**error, Error::InvalidModule { ref module, .. } if module == "rot")),
        "{e:?}"
    );
    let msg = e.to_string();
    assert!(msg.contains("nan_limits.ron: module `rot`"), "{msg}");
}

#[test]
fn axis_with_huge_components_is_normalised_not_zeroed() {
    // the catalog normalised (0, 0, 1e308) by its norm, which overflows to inf: a zero axis
    // in the URDF
    let text = changed("axis: (0, 0, 1)", "axis: (0, 0, 1e308)");
    let catalog = Catalog::from_ron_str(&text, "axis.ron").unwrap();
    let robot = Assembly::serial("a", [("base", 0), ("rot", 0), ("tool", 0)])
        .assemble(&catalog)
        .unwrap();
    let chain =
        modik_kinematics::Chain::from_urdf_str(&robot.to_urdf_string(), None, None).unwrap();
    let axis = chain.joints()[0].axis;
    assert!((axis.norm() - 1.0).abs() < 1e-12, "{axis:?}");
    let reference = Catalog::from_ron_str(&wmrr_text(), "wmrr.ron").unwrap();
    let expected = Assembly::serial("a", [("base", 0), ("rot", 0), ("tool", 0)])
        .assemble(&reference)
        .unwrap()
        .to_urdf_string();
    assert_eq!(robot.to_urdf_string(), expected);
}

#[test]
fn huge_clockings_are_rejected_before_the_walk() {
    // Discrete(4294967295) on both sides of a mating: billions of orientations per joint
    let text = wmrr_text().replace("Discrete(4)", "Discrete(4294967295)");
    let e = Catalog::from_ron_str(&text, "clk.ron").unwrap_err();
    assert!(e.to_string().contains("more than 3600"), "{e}");
    let ok = wmrr_text().replace("Discrete(4)", "Discrete(3600)");
    Catalog::from_ron_str(&ok, "clk.ron").unwrap();
    let inv = Inventory::from_ron_str(r#"{"base": 1, "rot": 1, "tool": 1}"#, "i").unwrap();
    let rules = Rules {
        continuous_steps: u32::MAX,
        ..Rules::default()
    };
    let e = Enumeration::new(&wmrr(), &inv, rules).unwrap_err();
    assert!(matches!(e, Error::InvalidRules { .. }), "{e:?}");
}

#[test]
fn absurd_lengths_and_limits_are_rejected_with_the_module() {
    for (from, to, needle) in [
        ("xyz: (0, 0, 0.12)", "xyz: (0, 0, 1e308)", "beyond"),
        (ROT_LIMITS, "lower: -1e300, upper: 1e300", "beyond"),
        (
            "radius: 0.055, length: 0.11",
            "radius: 0.055, length: 1e300",
            "beyond",
        ),
    ] {
        let e = Catalog::from_ron_str(&changed(from, to), "big.ron").unwrap_err();
        assert!(
            matches!(e, Error::InvalidModule { .. }) && e.to_string().contains(needle),
            "{to}: {e}"
        );
    }
    assert_eq!(MAX_MAGNITUDE, modik_kinematics::MAX_MAGNITUDE);
}

#[test]
fn absurd_inventories_are_rejected_not_walked_for_ever() {
    // 4 billion rot modules: the depth-first walk grew its stack without end, even with
    // `--limit 3`
    let catalog = wmrr();
    let huge = Inventory::from_ron_str(
        r#"{"base": 1, "rot": 4294967295, "tool": 4294967295}"#,
        "huge.ron",
    )
    .unwrap();
    let e = Enumeration::new(&catalog, &huge, Rules::default()).unwrap_err();
    assert!(
        matches!(&e, Error::InvalidRules { reason } if reason.contains("4294967297 parts")),
        "{e:?}"
    );
    // tools end an assembly: a shelf of them does not make assemblies longer
    let tools =
        Inventory::from_ron_str(r#"{"base": 1, "rot": 2, "tool": 4294967295}"#, "t").unwrap();
    assert_eq!(
        Enumeration::new(&catalog, &tools, Rules::default())
            .unwrap()
            .count(),
        Enumeration::new(
            &catalog,
            &Inventory::from_ron_str(r#"{"base": 1, "rot": 2, "tool": 1}"#, "t").unwrap(),
            Rules::default()
        )
        .unwrap()
        .count()
    );
    // a maximum DOF bounds the joint modules: then the same inventory is fine
    let rules = Rules {
        max_dof: Some(2),
        ..Rules::default()
    };
    let n = Enumeration::new(&catalog, &huge, rules).unwrap().count();
    assert!(n > 0);
    // but not link modules, which add no DOF
    let links = Inventory::from_ron_str(
        r#"{"base": 1, "rot": 1, "link_200": 1000, "tool": 1}"#,
        "links.ron",
    )
    .unwrap();
    let rules = Rules {
        max_dof: Some(1),
        ..Rules::default()
    };
    assert!(Enumeration::new(&catalog, &links, rules).is_err());
    // the bound itself is allowed
    let text = format!(r#"{{"base": 1, "rot": {}, "tool": 1}}"#, MAX_PARTS - 2);
    let at_bound = Inventory::from_ron_str(&text, "bound.ron").unwrap();
    let rules = Rules {
        max_dof: Some(2),
        ..Rules::default()
    };
    Enumeration::new(&catalog, &at_bound, Rules::default()).unwrap();
    Enumeration::new(&catalog, &at_bound, rules).unwrap();
}
