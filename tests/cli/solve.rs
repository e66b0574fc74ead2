//! End-to-end tests of `modik solve`: the built binary on the shared ground-truth cases.

use std::path::{Path, PathBuf};
use std::process::Output;

use modik_kinematics::nalgebra::{Isometry3, Matrix4, Rotation3, Translation3, UnitQuaternion};
use modik_kinematics::{Chain, pose_error};
use serde::{Deserialize, Serialize};
use serde_json::{Value, json};

use crate::util::{command, json_of, modik, puma, root, stderr, stdout};
use modik_kinematics::wrap_pi;

/// The results schema (`docs/formats.md#results-json`), strictly: any field it does not name is an error.
#[derive(Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
struct Results {
    robot: String,
    base: String,
    tip: String,
    joints: Vec<String>,
    mode: String,
    seed: u64,
    poses: Vec<PoseResult>,
}

#[derive(Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
struct PoseResult {
    index: usize,
    seconds: f64,
    solutions: Vec<Sol>,
    local_optima: Vec<Sol>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    continuum: Option<bool>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    note: Option<String>,
    method: String,
    stats: Stats,
}

#[derive(Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
struct Sol {
    q: Vec<f64>,
    position_error: f64,
    orientation_error: f64,
    sigma_min: f64,
    singular: bool,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    collision_free: Option<bool>,
}

#[derive(Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
struct Stats {
    generations: u64,
    niches_ga: u64,
    niches_nm: u64,
    ga_position_error: Option<f64>,
    ga_orientation_error: Option<f64>,
    joint_correction: Option<f64>,
    fk_evaluations: u64,
}

fn cases(robot: &str) -> Value {
    let path = root().join(format!("tests/data/cases/{robot}/cases.json"));
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

/// The first `n` poses of a case file that are reachable (or not), as its JSON objects
/// (a pose without the flag is reachable).
fn case_poses(cases: &Value, reachable: bool, n: usize) -> Vec<Value> {
    cases["poses"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|p| p["reachable"].as_bool().unwrap_or(true) == reachable)
        .take(n)
        .cloned()
        .collect()
}

fn solve(args: &[&str]) -> Output {
    let robot = puma();
    let mut all = vec!["solve", robot.as_str()];
    all.extend_from_slice(args);
    modik(&all)
}

/// `modik solve PUMA --targets FILE --format json`, parsed into the results schema.
fn solve_targets(file: &Path) -> Results {
    let v = json_of(&solve(&[
        "--targets",
        file.to_str().unwrap(),
        "--format",
        "json",
    ]));
    serde_json::from_value(v).unwrap()
}

fn same_solution(a: &[f64], b: &[f64], tol: f64) -> bool {
    a.iter().zip(b).all(|(x, y)| wrap_pi(x - y).abs() <= tol)
}

fn matrix_of(pose: &Value) -> [[f64; 4]; 4] {
    serde_json::from_value(pose["T"].clone()).unwrap()
}

fn isometry(m: &[[f64; 4]; 4]) -> Isometry3<f64> {
    let h = Matrix4::from_fn(|i, j| m[i][j]);
    let r = Rotation3::from_matrix(&h.fixed_view::<3, 3>(0, 0).into_owned());
    Isometry3::from_parts(
        Translation3::new(m[0][3], m[1][3], m[2][3]),
        UnitQuaternion::from_rotation_matrix(&r),
    )
}

/// Writes a targets file of the given case poses (as matrices) into `dir`.
fn targets_file(dir: &Path, poses: &[Value]) -> PathBuf {
    let file = dir.join("targets.json");
    let poses: Vec<Value> = poses.iter().map(|p| json!({ "matrix": p["T"] })).collect();
    std::fs::write(&file, json!({ "poses": poses }).to_string()).unwrap();
    file
}

/// `modik solve ROBOT --base … --tip … --targets FILE EXTRA… --format json` for a case robot
/// (`all`: its cases.json), parsed.
fn solve_case_targets(all: &Value, robot: &Path, file: &Path, extra: &[&str]) -> Value {
    let mut args = vec![
        "solve",
        robot.to_str().unwrap(),
        "--base",
        all["base_link"].as_str().unwrap(),
        "--tip",
        all["tip_link"].as_str().unwrap(),
        "--targets",
        file.to_str().unwrap(),
    ];
    args.extend_from_slice(extra);
    args.extend_from_slice(&["--format", "json"]);
    json_of(&modik(&args))
}

fn without_timing(mut v: Value) -> Value {
    for p in v["poses"].as_array_mut().unwrap() {
        p.as_object_mut().unwrap().remove("seconds");
    }
    v
}

#[test]
fn readme_pose_gives_eight_solutions_that_satisfy_fk_and_json_round_trips() {
    let out = solve(&[
        "--xyz",
        "0.5,0.2,0.3",
        "--rpy",
        "0,90,0",
        "--degrees",
        "--format",
        "json",
    ]);
    let value = json_of(&out);
    let results: Results = serde_json::from_value(value.clone()).expect("results schema");
    assert_eq!(serde_json::to_value(&results).unwrap(), value);
    assert_eq!(
        (
            results.robot.as_str(),
            results.base.as_str(),
            results.tip.as_str()
        ),
        ("puma560", "base_link", "tool0")
    );
    assert_eq!(results.joints.len(), 6);
    assert_eq!((results.mode.as_str(), results.seed), ("fast", 1));
    let pose = &results.poses[0];
    assert_eq!(pose.index, 0);
    assert_eq!(
        pose.solutions.len(),
        8,
        "README.md and docs/guide/solve.md show 8 solutions"
    );
    assert_eq!(pose.continuum, None);
    assert_eq!(pose.note, None);
    assert_eq!(pose.stats.niches_nm, 8);

    let chain =
        Chain::from_urdf_str(&std::fs::read_to_string(puma()).unwrap(), None, None).unwrap();
    let target = Isometry3::from_parts(
        Translation3::new(0.5, 0.2, 0.3),
        UnitQuaternion::from_euler_angles(0.0, 90f64.to_radians(), 0.0),
    );
    for s in &pose.solutions {
        let e = pose_error(&target, &chain.fk(&s.q).unwrap());
        assert!(e.position <= 1e-6 && e.orientation <= 1e-6, "{s:?}: {e:?}");
        // the reported errors are the FK errors
        assert!((e.position - s.position_error).abs() < 1e-9);
        assert!((e.orientation - s.orientation_error).abs() < 1e-9);
        // a regular pose: every branch well away from a singularity
        assert!(s.sigma_min > 1e-3 && !s.singular, "{s:?}");
        assert!(chain.within_limits(&s.q, 0.0));
    }
    for (i, a) in pose.solutions.iter().enumerate() {
        for b in &pose.solutions[i + 1..] {
            assert!(!same_solution(&a.q, &b.q, 1e-4), "duplicate {a:?}");
        }
    }
}

#[test]
fn recall_on_a_batch_of_puma_poses_from_a_targets_file() {
    let dir = tempfile::tempdir().unwrap();
    let all = cases("puma560");
    let poses: Vec<Value> = all["poses"].as_array().unwrap()[..10].to_vec();
    let file = targets_file(dir.path(), &poses);
    let results = solve_targets(&file);
    assert_eq!(results.poses.len(), poses.len());
    let chain =
        Chain::from_urdf_str(&std::fs::read_to_string(puma()).unwrap(), None, None).unwrap();
    let (mut found, mut total) = (0, 0);
    for (gt, res) in poses.iter().zip(&results.poses) {
        let target = isometry(&matrix_of(gt));
        for s in &res.solutions {
            let e = pose_error(&target, &chain.fk(&s.q).unwrap());
            assert!(e.position <= 1e-6 && e.orientation <= 1e-6);
        }
        for g in gt["solutions"].as_array().unwrap() {
            let g: Vec<f64> = serde_json::from_value(g.clone()).unwrap();
            total += 1;
            found += usize::from(res.solutions.iter().any(|s| same_solution(&s.q, &g, 1e-3)));
        }
    }
    assert_eq!(total, 80);
    let recall = found as f64 / total as f64;
    assert!(recall >= 0.95, "recall {found}/{total}");
}

#[test]
fn unreachable_pose_exits_zero_with_no_solutions_local_optima_and_a_note() {
    let dir = tempfile::tempdir().unwrap();
    let all = cases("puma560");
    let unreachable = case_poses(&all, false, 2);
    assert_eq!(unreachable.len(), 2);
    let file = targets_file(dir.path(), &unreachable);
    let results = solve_targets(&file);
    for p in &results.poses {
        assert!(p.solutions.is_empty());
        assert!(!p.local_optima.is_empty());
        let note = p.note.as_deref().expect("a note");
        assert!(note.contains("out of reach"), "{note}");
    }
    // a position far beyond the links' total length says so, in the table too
    let out = solve(&["--xyz", "3,0,0", "--format", "table"]);
    assert!(out.status.success(), "{}", stderr(&out));
    let table = stdout(&out);
    assert!(table.contains("0 solutions"), "{table}");
    assert!(table.contains("local optima (not solutions"), "{table}");
    assert!(
        table.contains("out of reach") && table.contains("links add up to"),
        "{table}"
    );
}

/// A planar 2R (links 0.5 m and 0.4 m) in `dir`.
fn planar_2r(dir: &Path) -> PathBuf {
    let joint = |name: &str, parent: &str, child: &str, x: f64| {
        format!(
            r#"<joint name="{name}" type="revolute"><parent link="{parent}"/><child link="{child}"/>
            <origin xyz="{x} 0 0"/><axis xyz="0 0 1"/>
            <limit lower="-3.14159" upper="3.14159" effort="1" velocity="1"/></joint>"#
        )
    };
    let urdf = format!(
        r#"<robot name="r2"><link name="b"/><link name="l1"/><link name="l2"/><link name="t"/>{}{}
        <joint name="t" type="fixed"><parent link="l2"/><child link="t"/><origin xyz="0.4 0 0"/>
        </joint></robot>"#,
        joint("j1", "b", "l1", 0.0),
        joint("j2", "l1", "l2", 0.5)
    );
    let path = dir.join("r2.urdf");
    std::fs::write(&path, urdf).unwrap();
    path
}

#[test]
fn a_pose_just_beyond_the_edge_is_not_called_out_of_reach() {
    // 3e-7 m beyond the stretched arm: refinement meets the 1e-6 tolerance, the polish shows
    // it is no root; the note must not claim the pose is clearly out of reach
    let dir = tempfile::tempdir().unwrap();
    let robot = planar_2r(dir.path());
    let pose = |xyz: &str| {
        let out = modik(&[
            "solve",
            robot.to_str().unwrap(),
            "--xyz",
            xyz,
            "--format",
            "json",
        ]);
        json_of(&out)["poses"][0].clone()
    };
    let p = pose("0.9000003,0,0");
    assert_eq!(p["solutions"].as_array().unwrap().len(), 0);
    let note = p["note"].as_str().unwrap();
    assert!(
        note.contains("near-misses") && note.contains("not clearly out of reach"),
        "{note}"
    );
    assert!(!note.contains("looks out of reach"), "{note}");
    // well beyond: out of reach, with the evidence
    let note = pose("0.95,0,0")["note"].as_str().unwrap().to_string();
    assert!(
        note.contains("looks out of reach") && note.contains("links add up to 0.900 m"),
        "{note}"
    );
}

#[test]
fn thread_count_does_not_change_the_results() {
    let dir = tempfile::tempdir().unwrap();
    let all = cases("gen6r");
    let poses: Vec<Value> = all["poses"].as_array().unwrap()[..6].to_vec();
    let file = targets_file(dir.path(), &poses);
    let robot = root().join("tests/data/cases/gen6r/robot.urdf");
    // the numeric search, which takes the seed (fast mode would solve the general 6R in
    // closed form)
    let params = dir.path().join("numeric.ron");
    std::fs::write(&params, "(fast: (analytic: false))").unwrap();
    let run = |threads: &str| {
        solve_case_targets(
            &all,
            &robot,
            &file,
            &[
                "--params",
                params.to_str().unwrap(),
                "--seed",
                "11",
                "--threads",
                threads,
            ],
        )
    };
    let one = without_timing(run("1"));
    assert_eq!(one["seed"], 11);
    assert!(one["poses"][0]["solutions"].as_array().unwrap().len() >= 2);
    assert_eq!(one, without_timing(run("2")));
}

#[test]
fn out_is_written_atomically_and_never_over_a_file_without_force() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("r.json");
    let f = file.to_str().unwrap();
    let args = [
        "--xyz",
        "0.5,0.2,0.3",
        "--rpy",
        "0,90,0",
        "--degrees",
        "--out",
        f,
    ];
    let first = solve(&args);
    assert!(first.status.success(), "{}", stderr(&first));
    // regression: with --out the whole table was printed too (12.7 MB for 300 poses);
    // without --format stdout gets a summary, on a terminal and on a pipe alike
    let summary = stdout(&first);
    assert!(
        summary.starts_with("puma560: 1 pose, 8 solutions") && summary.contains(f),
        "{summary}"
    );
    assert!(summary.lines().count() <= 3, "{summary}");
    let written = std::fs::read_to_string(&file).unwrap();
    let _: Results = serde_json::from_str(&written).unwrap();

    let again = solve(&args);
    assert!(!again.status.success());
    assert!(stderr(&again).contains("--force"), "{}", stderr(&again));
    assert_eq!(std::fs::read_to_string(&file).unwrap(), written);

    let mut forced = args.to_vec();
    forced.extend(["--force", "--seed", "2", "--format", "table"]);
    let out = solve(&forced);
    assert!(out.status.success(), "{}", stderr(&out));
    assert!(stdout(&out).contains("8 solutions"));
    let v: Value = serde_json::from_str(&std::fs::read_to_string(&file).unwrap()).unwrap();
    assert_eq!(v["seed"], 2);

    // a missing folder is found before solving, and nothing is written anywhere
    let missing = dir.path().join("no/such/r.json");
    let out = solve(&["--xyz", "0.5,0.2,0.3", "--out", missing.to_str().unwrap()]);
    assert!(!out.status.success());
    assert!(stderr(&out).contains("does not exist"), "{}", stderr(&out));
    let names: Vec<_> = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert_eq!(
        names,
        vec![std::ffi::OsString::from("r.json")],
        "no temporary files left"
    );
}

#[test]
fn each_bad_input_gives_one_clear_message_and_a_non_zero_exit() {
    let dir = tempfile::tempdir().unwrap();
    let write = |name: &str, text: &str| {
        let p = dir.path().join(name);
        std::fs::write(&p, text).unwrap();
        p.to_str().unwrap().to_string()
    };
    let zero_quat = write(
        "zq.json",
        r#"{"poses":[{"position":[0.5,0.2,0.3]},{"position":[0.5,0.2,0.3],"quaternion":[0,0,0,0]}]}"#,
    );
    let skew = write(
        "skew.json",
        r#"{"poses":[{"matrix":[[1,0,0,0.4],[0,1,0.001,0.1],[0,0,1,0.5],[0,0,0,1]]}]}"#,
    );
    let schema = write(
        "schema.json",
        r#"{"poses":[{"position":[0.5,0.2,0.3]},{"position":[0.5,0.2,0.3]},{"positon":[1,2,3]}]}"#,
    );
    let short = write("short.json", r#"{"poses":[{"position":[0.5,0.2]}]}"#);
    let huge = write("huge.json", r#"{"poses":[{"position":[0.5,1e999,0.3]}]}"#);
    let lock = write(
        "lock.json",
        r#"{"poses":[{"position":[0.5,0.2,0.3],"lock":{"joint9":0.1}}]}"#,
    );
    let cases: Vec<(Vec<&str>, &[&str])> = vec![
        (vec![], &["--xyz", "--targets", "Usage"]),
        (
            vec!["--xyz", "0.5,abc,0.3"],
            &["--xyz", "`abc` is not a number"],
        ),
        (vec!["--xyz", "0.5,0.2"], &["--xyz", "expected 3"]),
        (
            vec!["--xyz", "0.5,NaN,0.3"],
            &["--xyz", "not a finite number"],
        ),
        (vec!["--xyz", "0.5,inf,0.3"], &["not a finite number"]),
        (
            vec!["--xyz", "0.5,0.2,0.3", "--quat", "0,0,0,0"],
            &["--quat", "zero norm"],
        ),
        (
            vec!["--xyz", "0.5,0.2,0.3", "--quat", "2,0,0,0"],
            &["--quat", "not 1"],
        ),
        (
            vec!["--targets", &zero_quat],
            &["pose 1", "`quaternion`", "zero norm"],
        ),
        (
            vec!["--targets", &skew],
            &["pose 0", "`matrix`", "not a rigid transform"],
        ),
        (
            vec!["--targets", &schema],
            &["pose 2", "unknown field `positon`"],
        ),
        (
            vec!["--targets", &short],
            &["pose 0", "`position`", "expected 3 numbers"],
        ),
        (
            vec!["--targets", &huge],
            &["not valid JSON", "out of range"],
        ),
        (vec!["--targets", &lock], &["pose 0", "joint9"]),
        (
            vec!["--xyz", "0.5,0.2,0.3", "--tip", "nowhere"],
            &["unknown tip link `nowhere`"],
        ),
        (
            vec!["--xyz", "0.5,0.2,0.3", "--base", "link3", "--tip", "link1"],
            &["not reachable"],
        ),
        (
            vec!["--xyz", "0.5,0.2,0.3", "--threads", "0"],
            &["--threads", "at least 1"],
        ),
        (
            vec!["--xyz", "0.5,0.2,0.3", "--lock", "joint1=1e3"],
            &["joint1", "outside its limits"],
        ),
        (
            vec!["--xyz", "0.5,0.2,0.3", "--position-tol", "nan"],
            &["--position-tol"],
        ),
        (
            vec!["--xyz", "0.5,0.2,0.3", "--out", "/no/such/folder/r.json"],
            &["does not exist"],
        ),
        (
            vec!["--xyz", "0.5,0.2,0.3", "--picture", "/tmp/p.gif"],
            &[".svg or .png"],
        ),
    ];
    for (args, wanted) in cases {
        let out = solve(&args);
        let err = stderr(&out);
        assert!(!out.status.success(), "{args:?} succeeded");
        assert!(!err.contains("panicked"), "{args:?}: {err}");
        assert_eq!(stdout(&out), "", "{args:?} printed results");
        for w in wanted {
            assert!(err.contains(w), "{args:?}: `{w}` not in: {err}");
        }
    }
}

#[test]
fn position_only_targets_and_locks() {
    // position only: a 6-DOF arm has a continuum of solutions, reported as such
    let v = json_of(&solve(&["--xyz", "0.5,0.2,0.3", "--format", "json"]));
    let results: Results = serde_json::from_value(v).unwrap();
    let p = &results.poses[0];
    assert_eq!(p.continuum, Some(true));
    assert!(!p.solutions.is_empty());
    let chain =
        Chain::from_urdf_str(&std::fs::read_to_string(puma()).unwrap(), None, None).unwrap();
    for s in &p.solutions {
        let t = chain.fk(&s.q).unwrap().translation.vector;
        assert!((t - modik_kinematics::nalgebra::Vector3::new(0.5, 0.2, 0.3)).norm() <= 1e-6);
    }

    // a per-pose lock at a ground-truth value: the solutions keep it and include that one
    let dir = tempfile::tempdir().unwrap();
    let pose = cases("puma560")["poses"][3].clone();
    let gt: Vec<Vec<f64>> = serde_json::from_value(pose["solutions"].clone()).unwrap();
    let file = dir.path().join("lock.json");
    let targets = json!({"poses": [{"matrix": pose["T"], "lock": {"joint4": gt[0][3]}}]});
    std::fs::write(&file, targets.to_string()).unwrap();
    let results = solve_targets(&file);
    let sols = &results.poses[0].solutions;
    assert!(sols.iter().all(|s| (s.q[3] - gt[0][3]).abs() < 1e-12));
    assert!(
        sols.iter().any(|s| same_solution(&s.q, &gt[0], 1e-3)),
        "{sols:?}"
    );
    let target = isometry(&matrix_of(&pose));
    for s in sols {
        let e = pose_error(&target, &chain.fk(&s.q).unwrap());
        assert!(e.position <= 1e-6 && e.orientation <= 1e-6);
    }
}

#[test]
fn pictures_have_one_panel_per_solution_in_svg_and_png() {
    let dir = tempfile::tempdir().unwrap();
    let svg = dir.path().join("p.svg");
    let out = solve(&[
        "--xyz",
        "0.5,0.2,0.3",
        "--rpy",
        "0,90,0",
        "--degrees",
        "--picture",
        svg.to_str().unwrap(),
        "--format",
        "json",
    ]);
    let _ = json_of(&out);
    let text = std::fs::read_to_string(&svg).unwrap();
    assert!(text.starts_with("<svg") && text.trim_end().ends_with("</svg>"));
    for k in 1..=8 {
        assert!(text.contains(&format!("solution {k} of 8")), "panel {k}");
    }
    assert!(!text.contains("solution 9"));
    // every collision cylinder of the URDF is outlined in every panel
    let shapes = std::fs::read_to_string(puma())
        .unwrap()
        .matches("<collision>")
        .count();
    assert!(shapes > 8);
    assert_eq!(text.matches("<polygon").count(), 8 * shapes);

    let png = dir.path().join("p.png");
    let out = solve(&["--xyz", "0.5,0.2,0.3", "--picture", png.to_str().unwrap()]);
    assert!(out.status.success(), "{}", stderr(&out));
    let bytes = std::fs::read(&png).unwrap();
    assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n");
    let width = u32::from_be_bytes(bytes[16..20].try_into().unwrap());
    let height = u32::from_be_bytes(bytes[20..24].try_into().unwrap());
    assert!(width >= 700 && height >= 300, "{width}x{height}");
}

#[test]
fn collision_checking_marks_filters_and_names_obstacles() {
    let readme = ["--xyz", "0.5,0.2,0.3", "--rpy", "0,90,0", "--degrees"];
    let with = |extra: &[&str]| {
        let mut args = readme.to_vec();
        args.extend_from_slice(extra);
        args.extend(["--format", "json"]);
        let results: Results = serde_json::from_value(json_of(&solve(&args))).unwrap();
        results
    };
    // without checking, no collision_free field
    assert!(
        with(&[]).poses[0]
            .solutions
            .iter()
            .all(|s| s.collision_free.is_none())
    );

    let checked = with(&["--collision"]);
    let sols = &checked.poses[0].solutions;
    assert_eq!(sols.len(), 8);
    let urdf = modik_kinematics::urdf_rs::read_file(puma()).unwrap();
    let chain = Chain::from_urdf(&urdf, None, None).unwrap();
    let options = modik_collision::CollisionOptions {
        disable_never_colliding: false,
        ..Default::default()
    };
    let checker = modik_collision::CollisionChecker::new(&urdf, &chain, &options).unwrap();
    for s in sols {
        assert_eq!(
            s.collision_free,
            Some(checker.is_collision_free(&s.q).unwrap()),
            "{s:?}"
        );
    }

    let free = with(&["--collision-free-only"]);
    let kept: Vec<&Sol> = sols
        .iter()
        .filter(|s| s.collision_free == Some(true))
        .collect();
    assert_eq!(free.poses[0].solutions.iter().collect::<Vec<_>>(), kept);
    let dropped = sols.len() - kept.len();
    if dropped > 0 {
        let note = free.poses[0].note.as_deref().unwrap();
        assert!(
            note.contains(&format!("{dropped} of 8 solutions collide")),
            "{note}"
        );
    }

    // an obstacle around the target: the tool is inside it in every solution
    let dir = tempfile::tempdir().unwrap();
    let ron = dir.path().join("obstacles.ron");
    std::fs::write(
        &ron,
        r#"(obstacles: [(name: "ball", shape: Sphere(radius: 0.05), xyz: (0.5, 0.2, 0.3))])"#,
    )
    .unwrap();
    let ron = ron.to_str().unwrap();
    let blocked = with(&["--obstacles", ron]);
    assert!(
        blocked.poses[0]
            .solutions
            .iter()
            .all(|s| s.collision_free == Some(false))
    );
    let mut args = readme.to_vec();
    args.extend(["--obstacles", ron, "--format", "table"]);
    let table = stdout(&solve(&args));
    // the first contact is reported: self-collisions come first in check order
    assert_eq!(
        table.matches("x obstacle ball").count(),
        kept.len(),
        "{table}"
    );
    assert!(!table.contains("  free"), "{table}");
    let none = with(&["--obstacles", ron, "--collision-free-only"]);
    assert!(none.poses[0].solutions.is_empty());
    assert!(
        none.poses[0]
            .note
            .as_deref()
            .unwrap()
            .contains("8 of 8 solutions collide")
    );

    for (extra, wanted) in [
        (vec!["--safety-margin", "-0.1"], "--safety-margin"),
        (vec!["--obstacles", "/no/such.ron"], "/no/such.ron"),
    ] {
        let mut args = readme.to_vec();
        args.extend(extra);
        let out = solve(&args);
        assert!(!out.status.success());
        assert!(stderr(&out).contains(wanted), "{}", stderr(&out));
    }
}

#[test]
fn a_closed_stdout_pipe_ends_quietly() {
    let dir = tempfile::tempdir().unwrap();
    let poses: Vec<Value> = cases("puma560")["poses"].as_array().unwrap()[..4].to_vec();
    let file = targets_file(dir.path(), &poses);
    let mut child = command()
        .args(["solve", &puma(), "--targets"])
        .arg(&file)
        .args(["--format", "table"])
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    // like `modik solve … | head -0`: the reader is gone before anything is written
    drop(child.stdout.take());
    let out = child.wait_with_output().unwrap();
    assert!(out.status.success(), "{}", stderr(&out));
    assert!(!stderr(&out).contains("panicked"), "{}", stderr(&out));
}

/// Regression: `solve --collision` on a URDF copied out of its package tree could not
/// find the `package://` meshes that `collide` found; it now takes `--package-path` (and
/// `ROS_PACKAGE_PATH`) as `collide` does, and the error lists every folder tried.
#[test]
fn solve_collision_finds_package_meshes_of_a_urdf_outside_its_package() {
    let packages = root().join("crates/collision/tests/data");
    let original = packages.join("modik_collision_test/urdf/puma560_mesh.urdf");
    let dir = tempfile::tempdir().unwrap();
    let copy = dir.path().join("puma560_mesh.urdf");
    // every mesh as package://, none relative to the copy's folder
    let text = std::fs::read_to_string(&original)
        .unwrap()
        .replace("\"../meshes/", "\"package://modik_collision_test/meshes/");
    std::fs::write(&copy, text).unwrap();
    let run = |extra: &[&str], ros: Option<&Path>| {
        let mut cmd = command();
        cmd.args(["solve", copy.to_str().unwrap(), "--xyz", "0.5,0.2,0.3"])
            .args([
                "--rpy",
                "0,90,0",
                "--degrees",
                "--collision",
                "--acm-samples",
                "200",
            ])
            .args(["--format", "json"])
            .args(extra);
        if let Some(r) = ros {
            cmd.env("ROS_PACKAGE_PATH", r);
        }
        cmd.output().unwrap()
    };
    let lost = run(&[], None);
    assert!(!lost.status.success());
    let err = stderr(&lost);
    let tried = dir.path().join("modik_collision_test");
    assert!(
        err.contains("package `modik_collision_test` not found")
            && err.contains(tried.to_str().unwrap()),
        "{err}"
    );
    for found in [
        run(&["--package-path", packages.to_str().unwrap()], None),
        run(&[], Some(&packages)),
    ] {
        let v = json_of(&found);
        let sols = v["poses"][0]["solutions"].as_array().unwrap();
        assert!(!sols.is_empty());
        assert!(sols.iter().all(|s| s["collision_free"].is_boolean()), "{v}");
    }
    // the folder is checked even when no collision check runs
    let o = solve(&["--xyz", "0.5,0.2,0.3", "--package-path", "/no/such/folder"]);
    assert!(stderr(&o).contains("--package-path /no/such/folder: not a folder"));
}

/// Regression: the echoed target printed `-0.00°` for a roll that rounds to zero.
#[test]
fn echoed_pose_never_prints_negative_zero() {
    let o = solve(&[
        "--xyz",
        "0.5,-0.00001,0.3",
        "--rpy",
        "-0.0001,90,0",
        "--degrees",
        "--format",
        "table",
    ]);
    let text = stdout(&o);
    let line = text.lines().find(|l| l.starts_with("pose 0:")).unwrap();
    assert_eq!(
        line,
        "pose 0: xyz (0.5000, 0.0000, 0.3000) m, rpy (0.00°, 90.00°, 0.00°)"
    );
    assert!(!text.contains(" -0.000 "), "{text}");
}

/// Regression: a continuum pose drew 16 panels ("solution 1 of 187") without saying
/// the set is a continuum and the rest are left out.
#[test]
fn continuum_picture_says_it_is_a_continuum_and_how_many_are_left_out() {
    let dir = tempfile::tempdir().unwrap();
    let svg = dir.path().join("c.svg");
    // position only: three free joints more than constraints
    let o = solve(&[
        "--xyz",
        "0.5,0.2,0.3",
        "--picture",
        svg.to_str().unwrap(),
        "--format",
        "json",
    ]);
    let v = json_of(&o);
    assert_eq!(v["poses"][0]["continuum"], true);
    let n = v["poses"][0]["solutions"].as_array().unwrap().len();
    assert!(n > 16, "{n}");
    let text = std::fs::read_to_string(&svg).unwrap();
    assert!(
        text.contains(&format!("16 of the {n} samples drawn, {} left out", n - 16))
            && text.contains("a continuum"),
        "{text}"
    );
}

/// Regression: mesh arms were drawn as stick figures; each mesh collision element is
/// now the outline of its convex hull, and a mesh that cannot be found stops the run before
/// any solving, naming the paths tried.
#[test]
fn pictures_draw_mesh_geometry_and_missing_meshes_are_errors() {
    let urdf =
        root().join("crates/collision/tests/data/modik_collision_test/urdf/puma560_mesh.urdf");
    let text = std::fs::read_to_string(&urdf).unwrap();
    let meshes = text.matches("<collision>").count();
    assert!(meshes > 0 && text.contains("<mesh"));
    let dir = tempfile::tempdir().unwrap();
    let svg = dir.path().join("mesh.svg");
    let run = |robot: &Path| {
        command()
            .args(["solve", robot.to_str().unwrap()])
            .args([
                "--xyz",
                "0.5,0.2,0.3",
                "--rpy",
                "0,90,0",
                "--degrees",
                "--force",
            ])
            .arg("--picture")
            .arg(&svg)
            .output()
            .unwrap()
    };
    let o = run(&urdf);
    assert!(o.status.success(), "{}", stderr(&o));
    let picture = std::fs::read_to_string(&svg).unwrap();
    assert!(picture.contains("solution 8 of 8"), "{picture}");
    // every mesh link of every panel is an outline: 8 solutions × the collision elements
    assert_eq!(picture.matches("<polygon").count(), 8 * meshes, "{picture}");
    // the same robot copied away from its meshes
    let lost = dir.path().join("lost.urdf");
    std::fs::write(&lost, &text).unwrap();
    std::fs::remove_file(&svg).unwrap();
    let o = run(&lost);
    assert!(!o.status.success());
    let err = stderr(&o);
    assert!(
        err.contains("--picture") && err.contains("not found") && err.contains("lost.urdf"),
        "{err}"
    );
    assert!(!svg.exists(), "nothing is drawn or solved before the error");
}

/// The general 6R through the CLI: fast mode (the default) answers every ground-truth pose
/// in closed form with the true set; a module-kit KC with a joint locked is a 5R completed
/// by a virtual joint; `modik info` names both families.
#[test]
fn general_6r_and_a_5r_are_answered_in_closed_form() {
    let dir = tempfile::tempdir().unwrap();
    let all = cases("gen6r");
    let poses = case_poses(&all, true, 10);
    let file = targets_file(dir.path(), &poses);
    let robot = root().join("tests/data/cases/gen6r/robot.urdf");
    let v = solve_case_targets(&all, &robot, &file, &[]);
    for (gt, res) in poses.iter().zip(v["poses"].as_array().unwrap()) {
        assert_eq!(res["method"], "analytic:general-6r");
        let found: Vec<Vec<f64>> = res["solutions"]
            .as_array()
            .unwrap()
            .iter()
            .map(|s| serde_json::from_value(s["q"].clone()).unwrap())
            .collect();
        let truth = gt["solutions"].as_array().unwrap();
        assert_eq!(found.len(), truth.len());
        for g in truth {
            let g: Vec<f64> = serde_json::from_value(g.clone()).unwrap();
            assert!(found.iter().any(|s| same_solution(s, &g, 1e-6)), "{g:?}");
        }
    }
    let info = stdout(&modik(&["info", robot.to_str().unwrap()]));
    assert!(info.contains("analytic IK: general-6r"), "{info}");

    let kc = root().join("tests/data/robots/wmrr_a016005.urdf");
    let chain = Chain::from_urdf_str(&std::fs::read_to_string(&kc).unwrap(), None, None).unwrap();
    let t = chain
        .fk(&[0.4, 0.0, 1.1, -0.6, 0.8, 0.3])
        .unwrap()
        .to_homogeneous();
    let m: Vec<Vec<f64>> = (0..4)
        .map(|i| (0..4).map(|j| t[(i, j)]).collect())
        .collect();
    let file = dir.path().join("kc.json");
    std::fs::write(&file, json!({ "poses": [{ "matrix": m }] }).to_string()).unwrap();
    let v = json_of(&modik(&[
        "solve",
        kc.to_str().unwrap(),
        "--targets",
        file.to_str().unwrap(),
        "--lock",
        "j2=0",
        "--format",
        "json",
    ]));
    let pose = &v["poses"][0];
    assert_eq!(
        pose["method"],
        "analytic:3-parallel+2-intersecting+1-virtual"
    );
    let found: Vec<Vec<f64>> = pose["solutions"]
        .as_array()
        .unwrap()
        .iter()
        .map(|s| serde_json::from_value(s["q"].clone()).unwrap())
        .collect();
    assert!(
        found
            .iter()
            .any(|s| same_solution(s, &[0.4, 0.0, 1.1, -0.6, 0.8, 0.3], 1e-6)),
        "{found:?}"
    );
}

#[test]
fn windings_list_every_in_limit_lift() {
    let ur5 = "tests/data/cases/ur5/robot.urdf";
    let pose = [
        "solve",
        ur5,
        "--xyz",
        "0.4,0.2,0.3",
        "--rpy",
        "180,0,0",
        "--degrees",
    ];
    let classes = json_of(&modik(&[&pose[..], &["--format", "json"]].concat()));
    let lifted = json_of(&modik(
        &[&pose[..], &["--windings", "--format", "json"]].concat(),
    ));
    assert_eq!(lifted["windings"], true);
    let count = |v: &serde_json::Value| v["poses"][0]["solutions"].as_array().unwrap().len();
    // five of the UR5's six joints turn ±2π: two lifts each for a generic angle
    assert!(count(&classes) >= 4);
    assert!(
        count(&lifted) >= 16 * count(&classes),
        "{} lifts",
        count(&lifted)
    );
    for s in lifted["poses"][0]["solutions"].as_array().unwrap() {
        for (k, q) in s["q"].as_array().unwrap().iter().enumerate() {
            let limit = if k == 2 {
                std::f64::consts::PI
            } else {
                std::f64::consts::TAU
            };
            assert!(q.as_f64().unwrap().abs() <= limit + 1e-9);
        }
    }
}

/// An axis target (`--axis`, the roll about it free) of a 6-joint arm: self-motion families
/// of 6-joint vectors, each sample's tool axis on the target axis; a targets file says the
/// same with `"axis"`, and a zero axis is named.
#[test]
fn an_axis_target_gives_families_of_the_arm_s_joint_vectors() {
    let urdf = puma();
    let chain = Chain::from_urdf_str(&std::fs::read_to_string(&urdf).unwrap(), None, None).unwrap();
    let q0 = [0.4, -0.6, 0.9, 0.7, -1.1, 0.3];
    let tool = modik_kinematics::nalgebra::Vector3::new(0.0, 0.6, 0.8);
    let t = chain.fk(&q0).unwrap();
    let (p, axis) = (t.translation.vector, t.rotation * tool);
    let xyz = format!("{},{},{}", p.x, p.y, p.z);
    let along = format!("{},{},{}", axis.x, axis.y, axis.z);
    let args = [
        "solve",
        &urdf,
        "--xyz",
        &xyz,
        "--axis",
        &along,
        "--tool-axis",
        "0,0.6,0.8",
    ];
    let one = json_of(&modik(&[&args[..], &["--format", "json"]].concat()));
    let pose = &one["poses"][0];
    assert_eq!(pose["method"], "self-motion");
    assert_eq!(pose["continuum"], true);
    let families = pose["families"].as_array().unwrap();
    assert!(!families.is_empty());
    let solutions = pose["solutions"].as_array().unwrap();
    for s in solutions {
        let q: Vec<f64> = serde_json::from_value(s["q"].clone()).unwrap();
        assert_eq!(q.len(), 6);
        let at = chain.fk(&q).unwrap();
        assert!((at.translation.vector - p).norm() < 1e-9);
        let dir = at.rotation * tool.normalize();
        assert!(dir.cross(&axis).norm() < 1e-9 && dir.dot(&axis) > 0.0);
    }
    let table = stdout(&modik(&args));
    assert!(
        table.contains("roll free") && table.contains("self-motion families"),
        "{table}"
    );
    // the same target from a targets file
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("axis.json");
    let poses = json!({"poses": [{"position": [p.x, p.y, p.z], "axis": [axis.x, axis.y, axis.z],
        "tool_axis": [0.0, 0.6, 0.8]}]});
    std::fs::write(&file, poses.to_string()).unwrap();
    let from_file = json_of(&modik(&[
        "solve",
        &urdf,
        "--targets",
        file.to_str().unwrap(),
        "--format",
        "json",
    ]));
    assert_eq!(from_file["poses"][0]["families"], pose["families"]);
    crate::util::fails_with(
        &["solve", &urdf, "--xyz", &xyz, "--axis", "0,0,0"],
        &["--axis", "no direction"],
    );
}
