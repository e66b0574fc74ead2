//! Replays every committed crash input (`regressions/TARGET/*`) through its target's
//! property, and the seeds too: `cargo test` in `fuzz/`, no libFuzzer needed.

use std::path::Path;

type Property = fn(&[u8]);

const TARGETS: [(&str, Property); 10] = [
    ("urdf_chain", modik_fuzz::urdf_chain),
    ("targets_json", modik_fuzz::targets_json),
    ("catalog_ron", modik_fuzz::catalog_ron),
    ("inventory_ron", modik_fuzz::inventory_ron),
    ("assembly_ron", modik_fuzz::assembly_ron),
    ("params_ron", modik_fuzz::params_ron),
    ("obstacles_ron", modik_fuzz::obstacles_ron),
    ("acm_ron", modik_fuzz::acm_ron),
    ("mesh_stl", modik_fuzz::mesh_stl),
    ("mesh_obj", modik_fuzz::mesh_obj),
];

#[test]
fn committed_inputs_do_not_crash() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    for (target, property) in TARGETS {
        for folder in ["regressions", "seeds"] {
            let Ok(entries) = std::fs::read_dir(root.join(folder).join(target)) else {
                continue;
            };
            for e in entries.flatten() {
                let data = std::fs::read(e.path()).unwrap();
                eprintln!("{target}: {}", e.path().display());
                property(&data);
            }
        }
    }
}
