//! `modik view`, `solve --html/--gltf` end to end: the page's safety rules, the glTF's tip
//! against `modik fk`, the mesh fallback, contacts, and the output-file rules.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn data(rel: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data")
        .join(rel)
}

fn modik(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_modik"))
        .args(args)
        .env_remove("ROS_PACKAGE_PATH")
        .output()
        .expect("modik runs")
}

fn ok(args: &[&str]) -> Output {
    let out = modik(args);
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    out
}

/// The scene JSON embedded in a page.
fn page_scene(page: &str) -> serde_json::Value {
    let start = page
        .find("<script type=\"application/json\" id=\"scene\">")
        .unwrap();
    let rest = &page[start..];
    let body = &rest[rest.find('>').unwrap() + 1..rest.find("</script>").unwrap()];
    assert!(!body.contains('<'), "raw < inside the data");
    serde_json::from_str(body).unwrap()
}

/// The scene of `modik view --sweep DIR -o PAGE`.
fn sweep_page(dir: &std::path::Path, page: &std::path::Path) -> serde_json::Value {
    ok(&[
        "view",
        "--sweep",
        dir.to_str().unwrap(),
        "-o",
        page.to_str().unwrap(),
    ]);
    page_scene(&std::fs::read_to_string(page).unwrap())
}

/// The JSON chunk of a .glb.
fn glb_json(bytes: &[u8]) -> serde_json::Value {
    assert_eq!(&bytes[..4], b"glTF");
    let len = u32::from_le_bytes(bytes[12..16].try_into().unwrap()) as usize;
    serde_json::from_slice(&bytes[20..20 + len]).unwrap()
}

fn matrix(n: &serde_json::Value) -> [[f64; 4]; 4] {
    let t: Vec<f64> = (0..3)
        .map(|i| n["translation"][i].as_f64().unwrap_or(0.0))
        .collect();
    let r: Vec<f64> = (0..4)
        .map(|i| {
            n["rotation"][i]
                .as_f64()
                .unwrap_or(if i == 3 { 1.0 } else { 0.0 })
        })
        .collect();
    let (x, y, z, w) = (r[0], r[1], r[2], r[3]);
    [
        [
            1.0 - 2.0 * (y * y + z * z),
            2.0 * (x * y - z * w),
            2.0 * (x * z + y * w),
            t[0],
        ],
        [
            2.0 * (x * y + z * w),
            1.0 - 2.0 * (x * x + z * z),
            2.0 * (y * z - x * w),
            t[1],
        ],
        [
            2.0 * (x * z - y * w),
            2.0 * (y * z + x * w),
            1.0 - 2.0 * (x * x + y * y),
            t[2],
        ],
        [0.0, 0.0, 0.0, 1.0],
    ]
}

fn mul(a: &[[f64; 4]; 4], b: &[[f64; 4]; 4]) -> [[f64; 4]; 4] {
    let mut o = [[0.0; 4]; 4];
    for r in 0..4 {
        for c in 0..4 {
            o[r][c] = (0..4).map(|k| a[r][k] * b[k][c]).sum();
        }
    }
    o
}

/// The base-frame pose of node `name` below scene `scene`'s root.
fn node_world(doc: &serde_json::Value, scene: usize, name: &str) -> [[f64; 4]; 4] {
    let root = doc["scenes"][scene]["nodes"][0].as_u64().unwrap() as usize;
    let ident = matrix(&serde_json::json!({}));
    let mut stack: Vec<(usize, [[f64; 4]; 4])> = doc["nodes"][root]["children"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| (c.as_u64().unwrap() as usize, ident))
        .collect();
    while let Some((i, parent)) = stack.pop() {
        let n = &doc["nodes"][i];
        let m = mul(&parent, &matrix(n));
        if n["name"] == name {
            return m;
        }
        for c in n["children"].as_array().into_iter().flatten() {
            stack.push((c.as_u64().unwrap() as usize, m));
        }
    }
    panic!("no node {name}");
}

#[test]
fn view_writes_a_safe_page_and_a_gltf_whose_tip_is_modik_fk() {
    let dir = tempfile::tempdir().unwrap();
    let ur5 = data("cases/ur5/robot.urdf");
    let (html, glb) = (dir.path().join("ur5.html"), dir.path().join("ur5.glb"));
    let qs = ["0.1,-0.7,1.2,0.3,-2.0,2.9", "-2.5,0.4,-1.9,3.0,0.8,-0.2"];
    ok(&[
        "view",
        ur5.to_str().unwrap(),
        "--q",
        qs[0],
        "--q",
        qs[1],
        "-o",
        html.to_str().unwrap(),
        "--gltf",
        glb.to_str().unwrap(),
    ]);
    let page = std::fs::read_to_string(&html).unwrap();
    assert!(page.contains("http-equiv=\"Content-Security-Policy\""));
    assert!(page.contains("default-src 'none'") && page.contains("connect-src 'none'"));
    let scene = page_scene(&page);
    let urdf = std::fs::read_to_string(&ur5).unwrap();
    let links = scene["robots"][0]["links"].as_array().unwrap();
    assert_eq!(links.len(), urdf.matches("<link name=").count());
    assert_eq!(
        scene["targets"][0]["solutions"].as_array().unwrap().len(),
        2
    );

    let doc = glb_json(&std::fs::read(&glb).unwrap());
    for (k, q) in qs.iter().enumerate() {
        let fk = ok(&["fk", ur5.to_str().unwrap(), "--q", q, "--format", "json"]);
        let fk: serde_json::Value = serde_json::from_slice(&fk.stdout).unwrap();
        let tip = node_world(&doc, k + 1, "tool0");
        for r in 0..4 {
            for c in 0..4 {
                let want = fk["matrix"][r][c].as_f64().unwrap();
                assert!(
                    (tip[r][c] - want).abs() < 1e-6,
                    "solution {k} [{r}][{c}]: {} vs {want}",
                    tip[r][c]
                );
            }
        }
    }
}

#[test]
fn unreadable_visual_falls_back_and_collisions_carry_contact_points() {
    let dir = tempfile::tempdir().unwrap();
    let arm = data("viewer/mesh_arm/urdf/mesh_arm.urdf");
    let html = dir.path().join("arm.html");
    ok(&[
        "view",
        arm.to_str().unwrap(),
        "--q",
        "0.5,-0.3,0.8",
        "--q",
        "0,1.2,0",
        "--collision",
        "-o",
        html.to_str().unwrap(),
    ]);
    let page = std::fs::read_to_string(&html).unwrap();
    // a link named `beam<script>` is data, escaped, never markup
    assert!(!page.contains("beam<script>"));
    let scene = page_scene(&page);
    let links = scene["robots"][0]["links"].as_array().unwrap();
    let hand = links.iter().find(|l| l["name"] == "hand").unwrap();
    assert_eq!(hand["fallback"], true);
    assert!(scene["notes"][0].as_str().unwrap().contains("hand.dae"));
    // the STL and OBJ were read: two file meshes after the three unit primitives
    assert_eq!(scene["meshes"].as_array().unwrap().len(), 5);
    let sols = scene["targets"][0]["solutions"].as_array().unwrap();
    assert_eq!(sols[0]["collision"].as_array().unwrap().len(), 0);
    let contacts = sols[1]["collision"].as_array().unwrap();
    assert_eq!(contacts[0]["a"], "base_link");
    assert_eq!(contacts[0]["b"], "beam<script>");
    assert!(contacts[0]["depth"].as_f64().unwrap() > 0.0);
    // the contact point lies on the base box (z from 0 to 0.1)
    let z = contacts[0]["on_a"][2].as_f64().unwrap();
    assert!((-1e-9..=0.1 + 1e-9).contains(&z), "{z}");
}

#[test]
fn solve_writes_one_scene_per_solution() {
    let dir = tempfile::tempdir().unwrap();
    let ur5 = data("cases/ur5/robot.urdf");
    let (html, glb) = (dir.path().join("s.html"), dir.path().join("s.glb"));
    let out = ok(&[
        "solve",
        ur5.to_str().unwrap(),
        "--xyz",
        "0.4,0.2,0.3",
        "--rpy",
        "3.14159,0,0",
        "--format",
        "json",
        "--html",
        html.to_str().unwrap(),
        "--gltf",
        glb.to_str().unwrap(),
    ]);
    let results: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let n = results["poses"][0]["solutions"].as_array().unwrap().len();
    assert!(n >= 2);
    let scene = page_scene(&std::fs::read_to_string(&html).unwrap());
    let target = &scene["targets"][0];
    assert_eq!(target["solutions"].as_array().unwrap().len(), n);
    assert!(target["pose"].is_array());
    assert!(target["solutions"][0]["sigma_min"].as_f64().unwrap() > 0.0);
    let doc = glb_json(&std::fs::read(&glb).unwrap());
    assert_eq!(doc["scenes"].as_array().unwrap().len(), n + 1);
}

#[test]
fn outputs_follow_the_output_file_rules() {
    let dir = tempfile::tempdir().unwrap();
    let ur5 = data("cases/ur5/robot.urdf");
    let out = modik(&["view", ur5.to_str().unwrap()]);
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("nothing to write"));
    let html = dir.path().join("v.html");
    std::fs::write(&html, "keep").unwrap();
    let out = modik(&["view", ur5.to_str().unwrap(), "-o", html.to_str().unwrap()]);
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("--force"));
    assert_eq!(std::fs::read_to_string(&html).unwrap(), "keep");
    let out = modik(&[
        "view",
        ur5.to_str().unwrap(),
        "-o",
        dir.path().to_str().unwrap(),
    ]);
    assert!(!out.status.success());
    let same = html.to_str().unwrap();
    let out = modik(&[
        "view",
        ur5.to_str().unwrap(),
        "-o",
        same,
        "--gltf",
        same,
        "--force",
    ]);
    assert!(String::from_utf8_lossy(&out.stderr).contains("same file"));
}

/// `a` and `b` equal, numbers to 1e-9 (relative, or absolute near zero).
fn assert_close(a: &serde_json::Value, b: &serde_json::Value, at: &str) {
    use serde_json::Value as V;
    match (a, b) {
        (V::Number(x), V::Number(y)) => {
            let (x, y) = (x.as_f64().unwrap(), y.as_f64().unwrap());
            assert!((x - y).abs() <= 1e-9 * x.abs().max(1.0), "{at}: {x} vs {y}");
        }
        (V::Array(x), V::Array(y)) => {
            assert_eq!(x.len(), y.len(), "{at}: lengths");
            for (i, (x, y)) in x.iter().zip(y).enumerate() {
                assert_close(x, y, &format!("{at}[{i}]"));
            }
        }
        (V::Object(x), V::Object(y)) => {
            assert_eq!(
                x.keys().collect::<Vec<_>>(),
                y.keys().collect::<Vec<_>>(),
                "{at}: keys"
            );
            for (k, v) in x {
                assert_close(v, &y[k], &format!("{at}.{k}"));
            }
        }
        _ => assert_eq!(a, b, "{at}"),
    }
}

/// The plan page's samples at the task points are the plan's configurations, its times add
/// up the segment durations, and `view --plan` on the plan file draws the same paths.
#[test]
fn plan_page_animates_the_planned_paths_and_view_reads_the_plan_file() {
    let dir = tempfile::tempdir().unwrap();
    let puma = data("cases/puma560/robot.urdf");
    let targets = Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/puma_two_points.json");
    let (json, html, glb) = (
        dir.path().join("plan.json"),
        dir.path().join("plan.html"),
        dir.path().join("plan.glb"),
    );
    ok(&[
        "plan",
        puma.to_str().unwrap(),
        "--targets",
        targets.to_str().unwrap(),
        "--samples",
        "10",
        "--out",
        json.to_str().unwrap(),
        "--html",
        html.to_str().unwrap(),
        "--gltf",
        glb.to_str().unwrap(),
    ]);
    let plan: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    let scene = page_scene(&std::fs::read_to_string(&html).unwrap());
    let paths = scene["plan"]["paths"].as_array().unwrap();
    assert_eq!(paths[0]["name"], "optimal");
    assert_eq!(paths[1]["name"], "worst");
    assert_eq!(paths[0]["cost"], plan["cost"]);
    assert!(scene["targets"].as_array().unwrap().is_empty());
    let total: f64 = plan["segments"]
        .as_array()
        .unwrap()
        .iter()
        .map(|s| s["duration"].as_f64().unwrap())
        .sum();
    let times = paths[0]["time"].as_array().unwrap();
    // 2 points: one move of 10 intermediate samples and both ends
    assert_eq!(times.len(), 12);
    assert!((times.last().unwrap().as_f64().unwrap() - total).abs() < 1e-12);
    let (first, last) = (&paths[0]["q"][0], &paths[0]["q"][11]);
    for k in 0..6 {
        assert!((first[k].as_f64().unwrap() - plan["path"][0][k].as_f64().unwrap()).abs() < 1e-12);
        assert!((last[k].as_f64().unwrap() - plan["path"][1][k].as_f64().unwrap()).abs() < 1e-9);
    }
    assert_eq!(paths[0]["tau"].as_array().unwrap().len(), 12);
    assert_eq!(paths[0]["power"].as_array().unwrap().len(), 12);
    let doc = glb_json(&std::fs::read(&glb).unwrap());
    let names: Vec<&str> = doc["animations"]
        .as_array()
        .unwrap()
        .iter()
        .map(|a| a["name"].as_str().unwrap())
        .collect();
    assert_eq!(names, ["optimal", "worst"]);

    let again = dir.path().join("again.html");
    ok(&[
        "view",
        puma.to_str().unwrap(),
        "--plan",
        json.to_str().unwrap(),
        "-o",
        again.to_str().unwrap(),
    ]);
    let viewed = page_scene(&std::fs::read_to_string(&again).unwrap());
    // the same up to the last bit that reading the plan file's decimals may change
    assert_close(&viewed["plan"], &scene["plan"], "plan");

    // a plan of another robot is refused, naming the file
    let ur5 = data("cases/ur5/robot.urdf");
    let out = modik(&[
        "view",
        ur5.to_str().unwrap(),
        "--plan",
        json.to_str().unwrap(),
        "-o",
        dir.path().join("x.html").to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("plan.json") && err.contains("joints"), "{err}");
}

/// The sweep page ranks the --top KCs with their heat-map rows from the tables, and opens
/// each exported KC at every task point with the solutions `modik solve` finds there;
/// `view --sweep` on the folder writes the same scene.
#[test]
fn sweep_page_opens_the_top_kcs_at_every_task_point() {
    let dir = tempfile::tempdir().unwrap();
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let task = root.join("crates/sweep/data/reach_positions.json");
    let out = dir.path().join("s");
    let html = dir.path().join("sweep.html");
    ok(&[
        "sweep",
        "--targets",
        task.to_str().unwrap(),
        "--catalog",
        root.join("modules/wmrr.ron").to_str().unwrap(),
        "--inventory",
        root.join("crates/sweep/data/arm3_inventory.ron")
            .to_str()
            .unwrap(),
        "--limit",
        "12",
        "--top",
        "4",
        "--export-top",
        "4",
        "--acm-samples",
        "200",
        "--deterministic-timings",
        "--out",
        out.to_str().unwrap(),
        "--html",
        html.to_str().unwrap(),
    ]);
    let scene = page_scene(&std::fs::read_to_string(&html).unwrap());
    let kcs = scene["sweep"]["kcs"].as_array().unwrap();
    assert_eq!(kcs.len(), 4);
    let points = modik_sweep::read_points(&out.join("points.parquet")).unwrap();
    let n_points = scene["sweep"]["points"].as_array().unwrap().len();
    assert_eq!(n_points, 5);
    for (rank, kc) in kcs.iter().enumerate() {
        assert_eq!(kc["rank"], rank + 1);
        let id: u64 = kc["name"].as_str().unwrap()[1..].parse().unwrap();
        let targets = kc["targets"].as_array().unwrap();
        assert_eq!(targets.len(), n_points);
        for (p, cell) in kc["per_point"].as_array().unwrap().iter().enumerate() {
            let row = points
                .iter()
                .find(|r| r.kc == id && r.point == p as u32)
                .unwrap();
            assert_eq!(cell.as_u64().unwrap(), u64::from(row.collision_free));
            // the page's solutions are those of the sweep's count, and its collision-free
            // ones are the heat map's
            let t = &scene["targets"][targets[p].as_u64().unwrap() as usize];
            let sols = t["solutions"].as_array().unwrap();
            assert_eq!(sols.len(), row.solutions as usize, "a{id:06} point {p}");
            let free = sols
                .iter()
                .filter(|s| s["collision"].as_array().is_some_and(Vec::is_empty))
                .count();
            assert_eq!(free, row.collision_free as usize, "a{id:06} point {p}");
        }
    }
    let viewed = sweep_page(&out, &dir.path().join("again.html"));
    assert_eq!(viewed["sweep"], scene["sweep"]);
    assert_eq!(viewed["targets"], scene["targets"]);
}

/// A one-degree-redundant pose: the page's families are the results' families, each a run
/// of the target's solutions.
#[test]
fn self_motion_families_reach_the_page() {
    let dir = tempfile::tempdir().unwrap();
    let iiwa = data("robots/iiwa14.urdf");
    let fk = ok(&[
        "fk",
        iiwa.to_str().unwrap(),
        "--q",
        "0.3,0.5,-0.4,-1.2,0.6,0.9,0.2",
        "--format",
        "json",
    ]);
    let fk: serde_json::Value = serde_json::from_slice(&fk.stdout).unwrap();
    let targets = dir.path().join("t.json");
    std::fs::write(
        &targets,
        serde_json::json!({"poses": [{"matrix": fk["matrix"]}]}).to_string(),
    )
    .unwrap();
    let (results, html) = (dir.path().join("r.json"), dir.path().join("f.html"));
    ok(&[
        "solve",
        iiwa.to_str().unwrap(),
        "--targets",
        targets.to_str().unwrap(),
        "--out",
        results.to_str().unwrap(),
        "--html",
        html.to_str().unwrap(),
    ]);
    let results: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&results).unwrap()).unwrap();
    let want = results["poses"][0]["families"].as_array().unwrap();
    assert!(want.len() > 1, "{} families", want.len());
    let scene = page_scene(&std::fs::read_to_string(&html).unwrap());
    let target = &scene["targets"][0];
    let got = target["families"].as_array().unwrap();
    assert_eq!(got.len(), want.len());
    let n = target["solutions"].as_array().unwrap().len();
    for (g, w) in got.iter().zip(want) {
        assert_eq!(g["first"], w["first"]);
        assert_eq!(g["samples"], w["samples"]);
        assert_eq!(g["kind"], w["kind"]);
        assert!(g["first"].as_u64().unwrap() + g["samples"].as_u64().unwrap() <= n as u64);
        // the curve: one elbow position per sample, the same for every sample's solution
        let curve = g["curve"].as_array().unwrap();
        assert_eq!(curve.len() as u64, g["samples"].as_u64().unwrap());
    }
    // all samples keep the tip on the target while the elbow moves: the curve is no point
    let c = got[0]["curve"].as_array().unwrap();
    if c.len() > 2 {
        let d: f64 = (0..3)
            .map(|k| c[0][k].as_f64().unwrap() - c[c.len() - 1][k].as_f64().unwrap())
            .map(|x| x * x)
            .sum();
        assert!(d.sqrt() > 1e-4 || got[0]["kind"] == "loop", "{d}");
    }
    // `view --solutions` reads them from the results file
    let again = dir.path().join("again.html");
    ok(&[
        "view",
        iiwa.to_str().unwrap(),
        "--solutions",
        dir.path().join("r.json").to_str().unwrap(),
        "-o",
        again.to_str().unwrap(),
    ]);
    let viewed = page_scene(&std::fs::read_to_string(&again).unwrap());
    assert_close(
        &viewed["targets"][0]["families"],
        &target["families"],
        "families",
    );
}

/// A merged sweep's page ranks the merged top KCs and opens them, rebuilt from the catalog
/// and inventory the shards read; once the inventory has changed they do not open, and the
/// page says why. A shard refuses --html before its work, and its folder is not a page.
#[test]
fn merged_sweep_page_ranks_the_merged_kcs() {
    let dir = tempfile::tempdir().unwrap();
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let task = root.join("crates/sweep/data/reach_positions.json");
    let inventory = dir.path().join("inventory.ron");
    std::fs::copy(
        root.join("crates/sweep/data/arm3_inventory.ron"),
        &inventory,
    )
    .unwrap();
    let shard = |i: &str, extra: &[&str]| {
        let out = dir.path().join(format!("shard{i}"));
        let mut args = vec![
            "sweep".to_string(),
            "--targets".into(),
            task.display().to_string(),
            "--catalog".into(),
            root.join("modules/wmrr.ron").display().to_string(),
            "--inventory".into(),
            inventory.display().to_string(),
            "--limit".into(),
            "8".into(),
            "--chunk-size".into(),
            "4".into(),
            "--acm-samples".into(),
            "200".into(),
            "--shard-index".into(),
            i.into(),
            "--shard-count".into(),
            "2".into(),
            "--out".into(),
            out.display().to_string(),
        ];
        args.extend(extra.iter().map(|s| s.to_string()));
        let refs: Vec<&str> = args.iter().map(String::as_str).collect();
        (modik(&refs), out)
    };
    let page = dir.path().join("shard.html");
    let (refused, out0) = shard("0", &["--html", page.to_str().unwrap()]);
    assert_eq!(refused.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&refused.stderr).contains("sweep-merge"));
    assert!(!out0.exists() && !page.exists());
    let (a, out0) = shard("0", &[]);
    let (b, out1) = shard("1", &[]);
    assert!(a.status.success() && b.status.success());
    let shard_page = modik(&[
        "view",
        "--sweep",
        out0.to_str().unwrap(),
        "-o",
        page.to_str().unwrap(),
    ]);
    assert_eq!(shard_page.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&shard_page.stderr).contains("shard 0 of 2"));

    let merged = dir.path().join("merged");
    let html = dir.path().join("merged.html");
    ok(&[
        "sweep-merge",
        merged.to_str().unwrap(),
        out0.to_str().unwrap(),
        out1.to_str().unwrap(),
        "--html",
        html.to_str().unwrap(),
    ]);
    let scene = page_scene(&std::fs::read_to_string(&html).unwrap());
    let mut kcs = modik_sweep::read_kcs(&merged.join("kcs.parquet"), true).unwrap();
    kcs.sort_by_key(|k| k.rank);
    let shown = scene["sweep"]["kcs"].as_array().unwrap();
    assert_eq!(shown.len(), kcs.len().min(20));
    for (s, k) in shown.iter().zip(&kcs) {
        assert_eq!(s["name"], format!("a{:06}", k.kc));
        assert!(!s["robot"].is_null(), "{s}");
    }
    assert_eq!(scene["robots"].as_array().unwrap().len(), shown.len());
    assert!(!scene["notes"].to_string().contains("--export-top"));
    // the inventory changed: the KC ids may name other assemblies now, so none opens
    std::fs::write(
        &inventory,
        r#"{ "base": 1, "rot": 2, "pivot": 2, "link_200": 1, "link_300": 1, "tool": 1 }"#,
    )
    .unwrap();
    let scene = sweep_page(&merged, &dir.path().join("again.html"));
    for s in scene["sweep"]["kcs"].as_array().unwrap() {
        assert!(s["robot"].is_null() && s["targets"].as_array().unwrap().is_empty());
    }
    assert!(scene["robots"].as_array().unwrap().is_empty());
    let notes = scene["notes"].to_string();
    assert!(notes.contains("changed since the sweep"), "{notes}");
    assert!(notes.contains("--export-top"), "{notes}");
}
