//! Regression tests of issue 13 (hostile and extreme input), named after the item they pin.

use std::path::{Path, PathBuf};

use modik_catalog::{Assembly, Catalog, Error, Inventory};

fn wmrr_path() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../modules/wmrr.ron")
}

fn puma_with_turn(turn: &str) -> Assembly {
    Assembly::from_ron_str(
        &format!(
            r#"(name: "p", parts: [(module: "base"), (module: "rot", turn: {turn}),
                (module: "pivot"), (module: "tool")])"#
        ),
        "p.ron",
    )
    .unwrap()
}

#[test]
fn issue_13_8_huge_degree_turns_are_refused() {
    // `turn: Degrees(1e308)` passed `modik assemble` (1e308 is a multiple of 90 in f64)
    let catalog = Catalog::from_file(wmrr_path()).unwrap();
    puma_with_turn("Degrees(90)").assemble(&catalog).unwrap();
    for turn in ["Degrees(1e308)", "Degrees(-1e300)", "Degrees(9e7)"] {
        let e = puma_with_turn(turn).assemble(&catalog).unwrap_err();
        assert!(matches!(e, Error::TurnTooLarge { .. }), "{turn}: {e:?}");
        assert!(e.to_string().contains("beyond ±1e6 rad"), "{e}");
    }
}

#[test]
fn issue_13_8_huge_rpy_in_a_module_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let text = std::fs::read_to_string(wmrr_path()).unwrap();
    let from = "frame: (rpy_deg: (180, 0, 0))";
    assert!(text.contains(from));
    let path = dir.path().join("c.ron");
    std::fs::write(&path, text.replacen(from, "frame: (rpy: (1e308, 0, 0))", 1)).unwrap();
    let e = Catalog::from_file(&path).unwrap_err().to_string();
    assert!(
        e.contains("c.ron") && e.contains("rpy") && e.contains("beyond"),
        "{e}"
    );
}

#[test]
fn issue_13_6_assembly_and_inventory_files_must_be_regular() {
    let dev_zero = Path::new("/dev/zero");
    for e in [
        Catalog::from_file(dev_zero).unwrap_err(),
        Assembly::from_file(dev_zero).unwrap_err(),
        Inventory::from_file(dev_zero).unwrap_err(),
    ] {
        assert!(matches!(e, Error::Io { .. }), "{e:?}");
        let source = std::error::Error::source(&e).map(ToString::to_string);
        assert_eq!(
            source.as_deref(),
            Some("it is a character device, not a regular file"),
            "{e:?}"
        );
    }
    let dir = tempfile::tempdir().unwrap();
    let big = dir.path().join("inv.ron");
    std::fs::File::create(&big)
        .unwrap()
        .set_len(modik_io::FileKind::Inventory.cap() + 1)
        .unwrap();
    let e = Inventory::from_file(&big).unwrap_err();
    let source = std::error::Error::source(&e).unwrap().to_string();
    assert!(
        source.contains("16 MiB") && source.contains("inventory"),
        "{source}"
    );
}
