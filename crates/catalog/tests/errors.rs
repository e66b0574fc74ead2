//! Clear, typed errors: invalid matings, unknown module names, empty inventories, malformed
//! RON (naming the file), bad turns and false symmetry claims.

use std::path::Path;

use modik_catalog::{Assembly, Catalog, Enumeration, Error, Inventory, Rules};

fn wmrr_path() -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../modules/wmrr.ron")
}

fn wmrr() -> Catalog {
    Catalog::from_file(wmrr_path()).unwrap()
}

fn assemble(text: &str) -> Result<usize, Error> {
    let catalog = wmrr();
    let a = Assembly::from_ron_str(text, "inline.ron")?;
    a.assemble(&catalog).map(|r| r.dof())
}

#[test]
fn male_to_male_is_an_invalid_mating() {
    let e = assemble(
        r#"(name: "x", parts: [(module: "base"), (module: "rot", at: "out", via: "out")])"#,
    )
    .unwrap_err();
    match &e {
        Error::InvalidMating(m) => {
            assert_eq!(
                (
                    m.parent.as_str(),
                    m.parent_connector.as_str(),
                    m.child_connector.as_str()
                ),
                ("p0_base", "out", "out")
            );
            assert!(m.reason.contains("polarities"), "{}", m.reason);
        }
        other => panic!("expected InvalidMating, got {other:?}"),
    }
    assert!(e.to_string().contains("wmrr/90 male"), "{e}");
    // without explicit connectors: no pair of the two modules mates
    let e = assemble(r#"(name: "x", parts: [(module: "base"), (module: "base")])"#).unwrap_err();
    assert!(matches!(e, Error::NoMatingConnector { .. }), "{e:?}");
}

#[test]
fn interface_size_mismatch_is_named() {
    let text = std::fs::read_to_string(wmrr_path()).unwrap();
    // a second flange size for the tool only
    let tool_start = text.find("name: \"tool\"").unwrap();
    let (head, tail) = text.split_at(tool_start);
    let changed = format!("{head}{}", tail.replacen("size: 90", "size: 63", 1));
    let catalog = Catalog::from_ron_str(&changed, "changed.ron").unwrap();
    let a = Assembly::serial("x", [("base", 0), ("rot", 0)]);
    assert_eq!(a.assemble(&catalog).unwrap().dof(), 1);
    let mut bad = Assembly::serial("x", [("base", 0), ("tool", 0)]);
    bad.parts[1].at = Some("out".into());
    bad.parts[1].via = Some("in".into());
    let e = bad.assemble(&catalog).unwrap_err();
    assert!(
        e.to_string().contains("interface sizes differ (90 vs 63)"),
        "{e}"
    );
}

#[test]
fn unknown_module_names_list_the_known_ones() {
    let e = assemble(r#"(name: "x", parts: [(module: "base"), (module: "rott")])"#).unwrap_err();
    match &e {
        Error::UnknownModule {
            name,
            catalog,
            known,
        } => {
            assert_eq!((name.as_str(), catalog.as_str()), ("rott", "wmrr"));
            assert!(known.contains("rot") && known.contains("perp_rot"));
        }
        other => panic!("expected UnknownModule, got {other:?}"),
    }
    let inv = Inventory::from_ron_str(r#"{"base": 1, "pivott": 2}"#, "inv.ron").unwrap();
    let e = Enumeration::new(&wmrr(), &inv, Rules::default()).unwrap_err();
    assert!(
        matches!(&e, Error::UnknownModule { name, .. } if name == "pivott"),
        "{e:?}"
    );
}

#[test]
fn empty_inventories_are_errors() {
    for text in ["{}", r#"{"rot": 0, "base": 0}"#] {
        let e = Inventory::from_ron_str(text, "empty.ron").unwrap_err();
        assert!(
            matches!(&e, Error::EmptyInventory { origin } if origin == "empty.ron"),
            "{e:?}"
        );
        assert!(e.to_string().contains("empty.ron"));
    }
    let e = Enumeration::new(&wmrr(), &Inventory::default(), Rules::default()).unwrap_err();
    assert!(matches!(e, Error::EmptyInventory { .. }), "{e:?}");
}

#[test]
fn malformed_ron_names_the_file_and_line() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("broken_catalog.ron");
    std::fs::write(
        &path,
        "(\n  name: \"x\",\n  modules: [ (name: \"a\" role: Base) ],\n)",
    )
    .unwrap();
    let e = Catalog::from_file(&path).unwrap_err();
    match &e {
        Error::Ron {
            path: p,
            what,
            line,
            ..
        } => {
            assert_eq!(p, &path);
            assert_eq!(*what, "catalog");
            assert_eq!(*line, 3);
        }
        other => panic!("expected Ron, got {other:?}"),
    }
    assert!(e.to_string().contains("broken_catalog.ron:3:"), "{e}");
    let e =
        Assembly::from_ron_str("(name: \"x\", parts: [(modul: \"rot\")])", "a.ron").unwrap_err();
    assert!(
        e.to_string().starts_with("a.ron:1:") && e.to_string().contains("assembly"),
        "{e}"
    );
    let e = Inventory::from_ron_str("{\"rot\": -1}", "i.ron").unwrap_err();
    assert!(
        matches!(
            e,
            Error::Ron {
                what: "inventory",
                ..
            }
        ),
        "{e:?}"
    );
    let e = Catalog::from_file(dir.path().join("missing.ron")).unwrap_err();
    assert!(
        matches!(e, Error::Io { .. }) && e.to_string().contains("missing.ron"),
        "{e}"
    );
}

#[test]
fn turns_outside_the_clocking_are_rejected() {
    let e = assemble(r#"(name: "x", parts: [(module: "base"), (module: "pivot", turn: Step(4))])"#)
        .unwrap_err();
    assert!(
        matches!(&e, Error::InvalidTurn { part, .. } if part == "p1_pivot"),
        "{e:?}"
    );
    assert!(e.to_string().contains("4 discrete orientations"), "{e}");
    let e =
        assemble(r#"(name: "x", parts: [(module: "base"), (module: "pivot", turn: Degrees(45))])"#)
            .unwrap_err();
    assert!(matches!(e, Error::InvalidTurn { .. }), "{e:?}");
    assert_eq!(
        assemble(
            r#"(name: "x", parts: [(module: "base"), (module: "pivot", turn: Degrees(-90))])"#
        )
        .unwrap(),
        1
    );
}

#[test]
fn structural_errors_in_assemblies() {
    let e = assemble(r#"(name: "x", parts: [])"#).unwrap_err();
    assert!(matches!(e, Error::EmptyAssembly { .. }), "{e:?}");
    let e = assemble(r#"(name: "x", parts: [(module: "base"), (module: "rot", at: "side")])"#)
        .unwrap_err();
    assert!(
        matches!(&e, Error::UnknownConnector { connector, .. } if connector == "side"),
        "{e:?}"
    );
    let e =
        assemble(r#"(name: "x", parts: [(module: "base"), (module: "rot", parent: "nowhere")])"#)
            .unwrap_err();
    assert!(matches!(e, Error::UnknownPart { .. }), "{e:?}");
    let e = assemble(
        r#"(name: "x", parts: [(module: "base"), (module: "rot"), (module: "pivot", parent: "p0_base")])"#,
    )
    .unwrap_err();
    assert!(
        matches!(
            &e,
            Error::ConnectorInUse { .. } | Error::NoMatingConnector { .. }
        ),
        "{e:?}"
    );
    let e = assemble(
        r#"(name: "x", parts: [(module: "base", name: "a"), (module: "rot", name: "a")])"#,
    )
    .unwrap_err();
    assert!(matches!(e, Error::DuplicatePart { .. }), "{e:?}");
}

#[test]
fn false_symmetry_claims_are_rejected() {
    let text = std::fs::read_to_string(wmrr_path()).unwrap();
    // the pivot module is not round: its joint axis turns with a quarter turn
    let pivot = text.find("name: \"pivot\"").unwrap();
    let conn_end = pivot
        + text[pivot..]
            .find("        ),\n        (\n            name: \"perp_rot\"")
            .unwrap();
    let connectors_end = text[..conn_end].rfind("],").unwrap() + 2;
    let changed = format!(
        "{}\n            symmetries: [(rpy_deg: (0, 0, 90))],{}",
        &text[..connectors_end],
        &text[connectors_end..]
    );
    let e = Catalog::from_ron_str(&changed, "claims.ron").unwrap_err();
    match &e {
        Error::InvalidSymmetry { module, reason, .. } => {
            assert_eq!(module, "pivot");
            assert!(!reason.is_empty());
        }
        other => panic!("expected InvalidSymmetry, got {other:?}"),
    }
    // a module listed twice
    let modules_at = text.find("modules: [").unwrap() + "modules: [".len();
    let base_end = text.find("        (\n            name: \"rot\"").unwrap();
    let doubled = format!(
        "{}{}{}",
        &text[..modules_at],
        &text[modules_at..base_end],
        &text[modules_at..]
    );
    let e = Catalog::from_ron_str(&doubled, "double.ron").unwrap_err();
    assert!(
        matches!(&e, Error::DuplicateModule { name, .. } if name == "base"),
        "{e:?}"
    );
}

#[test]
fn contradictory_rules_are_rejected() {
    let inv = Inventory::from_ron_str(r#"{"base": 1, "rot": 1, "tool": 1}"#, "i.ron").unwrap();
    let rules = Rules {
        min_dof: 3,
        max_dof: Some(2),
        ..Rules::default()
    };
    let e = Enumeration::new(&wmrr(), &inv, rules).unwrap_err();
    assert!(matches!(e, Error::InvalidRules { .. }), "{e:?}");
}
