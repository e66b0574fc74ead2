//! End-to-end tests of `modik plan` and `modik torque`.

use std::path::Path;

use serde_json::Value;

use crate::util::{json_of, modik, stderr};

const PUMA: &str = "tests/data/cases/puma560/robot.urdf";
const TWO_POINTS: &str = "examples/puma_two_points.json";

#[test]
fn torque_json_is_the_gravity_torque_at_rest() {
    let out = modik(&["torque", PUMA, "--q", "0,0,0,0,0,0", "--format", "json"]);
    let v = json_of(&out);
    let tau: Vec<f64> = serde_json::from_value(v["tau"].clone()).unwrap();
    // Pinocchio 4.1 on the same URDF (tests/data/dynamics): 37.48366665, 0.24892875
    assert!((tau[1] - 37.48366665).abs() < 1e-9 && (tau[2] - 0.24892875).abs() < 1e-9);
    assert!(stderr(&out).contains("triangle inequality"));
    // no gravity, no motion: nothing to hold
    let v = json_of(&modik(&[
        "torque",
        PUMA,
        "--q",
        "0,1,0,0,0,0",
        "--gravity",
        "0,0,0",
        "--format",
        "json",
    ]));
    assert!(
        v["tau"]
            .as_array()
            .unwrap()
            .iter()
            .all(|t| t.as_f64() == Some(0.0))
    );
    let out = modik(&["torque", PUMA, "--q", "0,0,0,0,0,0", "--qd", "1,2"]);
    assert!(!out.status.success());
    assert!(stderr(&out).contains("--qd") && stderr(&out).contains("expected 6"));
}

#[test]
fn torque_without_inertials_names_the_link() {
    let dir = tempfile::tempdir().unwrap();
    let urdf = dir.path().join("bare.urdf");
    std::fs::write(
        &urdf,
        r#"<robot name="bare"><link name="base"/><link name="arm"/>
  <joint name="j" type="revolute"><parent link="base"/><child link="arm"/><axis xyz="0 0 1"/>
  <limit lower="-1" upper="1" effort="1" velocity="1"/></joint></robot>"#,
    )
    .unwrap();
    let u = urdf.to_str().unwrap();
    let out = modik(&["torque", u, "--q", "0"]);
    assert_eq!(out.status.code(), Some(1));
    let e = stderr(&out);
    assert!(
        e.contains("bare.urdf") && e.contains("`arm`") && e.contains("no <inertial>"),
        "{e}"
    );
    let out = modik(&["torque", u, "--q", "0", "--allow-missing-inertials"]);
    assert!(out.status.success());
    assert!(stderr(&out).contains("treated as massless"));
}

#[test]
fn plan_json_has_the_optimum_matrix_and_agrees_with_exhaustive_search() {
    let dir = tempfile::tempdir().unwrap();
    let out_file = dir.path().join("plan.json");
    let plot = dir.path().join("plot.svg");
    let out = modik(&[
        "plan",
        PUMA,
        "--targets",
        TWO_POINTS,
        "--samples",
        "20",
        "--exhaustive",
        "--format",
        "json",
        "--out",
        out_file.to_str().unwrap(),
        "--plot",
        plot.to_str().unwrap(),
    ]);
    let v = json_of(&out);
    let file: Value = serde_json::from_str(&std::fs::read_to_string(&out_file).unwrap()).unwrap();
    assert_eq!(v["cost"], file["cost"]);
    let cost = v["cost"].as_f64().unwrap();
    assert_eq!(v["exhaustive"]["cost"].as_f64(), Some(cost));
    assert_eq!(v["exhaustive"]["paths"], 64);
    // the optimum is the smallest entry of the 8×8 matrix, and it is the chosen pairing
    let m: Vec<Vec<f64>> = serde_json::from_value(v["matrix"].clone()).unwrap();
    assert_eq!(m.len(), 8);
    let min = m.iter().flatten().fold(f64::INFINITY, |a, b| a.min(*b));
    let max = m.iter().flatten().fold(0.0f64, |a, b| a.max(*b));
    assert_eq!(min, cost);
    assert_eq!(v["worst"]["cost"].as_f64(), Some(max));
    let b: Vec<usize> = serde_json::from_value(v["branches"].clone()).unwrap();
    assert_eq!(m[b[0]][b[1]], cost);
    // the path is the chosen solutions, and each solves its pose (same solver as `solve`)
    let path: Vec<Vec<f64>> = serde_json::from_value(v["path"].clone()).unwrap();
    for (i, q) in path.iter().enumerate() {
        let sols: Vec<Vec<f64>> =
            serde_json::from_value(v["points"][i]["solutions"].clone()).unwrap();
        assert_eq!(&sols[b[i]], q);
    }
    // segment costs per joint add up to the total
    let seg = &v["segments"][0];
    let per_joint: f64 = seg["joints"]
        .as_array()
        .unwrap()
        .iter()
        .map(|j| j["energy"].as_f64().unwrap())
        .sum();
    assert!((per_joint - cost).abs() < 1e-9 * cost);
    assert_eq!(seg["joints"][0]["name"], "joint1");
    let svg = std::fs::read_to_string(&plot).unwrap();
    assert_eq!(svg.matches("<polyline").count(), 2 * 2 * 6);
}

#[test]
fn plan_reports_effort_violations_of_a_fast_move() {
    let v = json_of(&modik(&[
        "plan",
        PUMA,
        "--targets",
        TWO_POINTS,
        "--duration",
        "0.3",
        "--samples",
        "20",
        "--cost",
        "max-torque",
        "--format",
        "json",
    ]));
    let viol = v["segments"][0]["effort_violations"].as_array().unwrap();
    assert!(v["effort_violations"].as_u64().unwrap() > 0);
    for x in viol {
        assert_eq!(x["limit"], 100.0);
        assert!(x["peak"].as_f64().unwrap() > 100.0);
    }
    assert_eq!(v["cost_kind"], "max-torque");
    assert_eq!(v["duration_policy"], "fixed");
}

#[test]
fn plan_with_start_and_given_branches() {
    let out = modik(&[
        "plan",
        PUMA,
        "--targets",
        TWO_POINTS,
        "--start",
        "0,-90,180,0,0,0",
        "--degrees",
        "--branches",
        "1,1",
        "--samples",
        "10",
        "--format",
        "json",
    ]);
    let v = json_of(&out);
    assert_eq!(v["segments"].as_array().unwrap().len(), 2);
    assert!(v["segments"][0]["from_point"].is_null());
    assert!(v.get("matrix").is_none());
    let given = v["given"]["cost"].as_f64().unwrap();
    assert!(given >= v["cost"].as_f64().unwrap());
    assert_eq!(v["given"]["branches"], serde_json::json!([0, 0]));
}

#[test]
fn an_unreachable_point_is_named_and_nothing_is_written() {
    let dir = tempfile::tempdir().unwrap();
    let targets = dir.path().join("t.json");
    std::fs::write(
        &targets,
        r#"{"poses": [{"position": [0.45, 0.25, 0.35], "quaternion": [0, 1, 0, 0]},
                     {"position": [3.0, 0.0, 0.5], "quaternion": [0, 1, 0, 0]}]}"#,
    )
    .unwrap();
    let out_file = dir.path().join("plan.json");
    let out = modik(&[
        "plan",
        PUMA,
        "--targets",
        targets.to_str().unwrap(),
        "--out",
        out_file.to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(1));
    let e = stderr(&out);
    assert!(
        e.contains("pose 1") && e.contains("no IK solution") && e.contains("t.json"),
        "{e}"
    );
    assert!(!Path::new(&out_file).exists());
}

#[test]
fn bad_plan_arguments_are_errors_before_any_work() {
    for (args, needle) in [
        (vec!["--duration", "-1"], "--duration"),
        (vec!["--samples", "0"], "--samples"),
        (vec!["--start", "1,2"], "expected 6"),
        (vec!["--start", "0,0,0,0,0,9"], "outside its limits"),
        (vec!["--branches", "1"], "--branches"),
        (vec!["--branches", "0,1"], "not a solution number"),
        (vec!["--plot", "x.gif"], ".svg or .png"),
        (vec!["--gravity", "0,0"], "--gravity"),
    ] {
        let mut all = vec!["plan", PUMA, "--targets", TWO_POINTS];
        all.extend(args.iter());
        let out = modik(&all);
        assert_eq!(out.status.code(), Some(1), "{args:?}");
        assert!(stderr(&out).contains(needle), "{args:?}: {}", stderr(&out));
    }
    let dir = tempfile::tempdir().unwrap();
    let one = dir.path().join("one.json");
    std::fs::write(&one, r#"{"poses": [{"position": [0.45, 0.25, 0.35]}]}"#).unwrap();
    let out = modik(&["plan", PUMA, "--targets", one.to_str().unwrap()]);
    assert!(stderr(&out).contains("two task points"), "{}", stderr(&out));
    let out = modik(&["plan", PUMA, "--targets", "missing.json"]);
    assert!(stderr(&out).contains("missing.json"));
}

#[test]
fn plan_is_the_same_for_any_thread_count_and_collision_checks_run() {
    let run = |threads: &str, extra: &[&str]| {
        let mut args = vec![
            "plan",
            PUMA,
            "--targets",
            TWO_POINTS,
            "--samples",
            "8",
            "--threads",
            threads,
            "--format",
            "json",
        ];
        args.extend(extra);
        json_of(&modik(&args))
    };
    let (a, b) = (run("1", &[]), run("2", &[]));
    for key in ["cost", "path", "branches", "matrix", "segments", "worst"] {
        assert_eq!(a[key], b[key], "{key}");
    }
    let c = run("2", &["--collision"]);
    for p in c["points"].as_array().unwrap() {
        let kept = p["solutions"].as_array().unwrap().len();
        let dropped = p["collisions_dropped"].as_u64().unwrap() as usize;
        assert_eq!(kept + dropped, 8);
    }
    // the chosen segment is feasible: its samples were checked and are collision free
    assert!(c["segments"][0]["cost"].as_f64().is_some());
}

/// The distance of the planner's nearest-lift rule: Σ|Δq|.
fn moved(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| (x - y).abs()).sum()
}

#[test]
fn plan_with_windings_moves_to_the_nearest_lift_of_each_chosen_solution() {
    let dir = tempfile::tempdir().unwrap();
    let targets = dir.path().join("ur5.json");
    std::fs::write(
        &targets,
        r#"{ "poses": [
  { "position": [0.4, 0.2, 0.3], "quaternion": [0.0, 1.0, 0.0, 0.0] },
  { "position": [0.3, -0.3, 0.4], "quaternion": [0.0, 1.0, 0.0, 0.0] }
] }"#,
    )
    .unwrap();
    let ur5 = "tests/data/cases/ur5/robot.urdf";
    let t = targets.to_str().unwrap();
    // a start near +2π on the first and last joints: the nearest lifts are not the
    // representatives in [-π, π)
    let start = "6.0,-1.5,1.0,-1.0,1.5,5.5";
    let base = [
        "plan",
        ur5,
        "--targets",
        t,
        "--start",
        start,
        "--samples",
        "8",
    ];
    let plain = json_of(&modik(&[&base[..], &["--format", "json"]].concat()));
    let v = json_of(&modik(
        &[&base[..], &["--windings", "--format", "json"]].concat(),
    ));
    assert_eq!(v["windings"], true);
    assert!(plain.get("windings").is_none());
    let tau = std::f64::consts::TAU;
    let same_class = |a: &[f64], b: &[f64]| {
        a.iter()
            .zip(b)
            .all(|(x, y)| ((x - y) / tau - ((x - y) / tau).round()).abs() < 1e-9)
    };
    let mut from: Vec<f64> = start.split(',').map(|x| x.parse().unwrap()).collect();
    for i in 0..2 {
        let lifts: Vec<Vec<f64>> =
            serde_json::from_value(v["points"][i]["solutions"].clone()).unwrap();
        let classes: Vec<Vec<f64>> =
            serde_json::from_value(plain["points"][i]["solutions"].clone()).unwrap();
        assert!(lifts.len() > 4 * classes.len(), "{} lifts", lifts.len());
        for c in &classes {
            assert!(lifts.iter().any(|l| same_class(l, c)));
        }
        let chosen = &lifts[v["branches"][i].as_u64().unwrap() as usize];
        // no other lift of the chosen solution is nearer to where the arm was
        let d = moved(&from, chosen);
        for l in lifts.iter().filter(|l| same_class(l, chosen)) {
            assert!(moved(&from, l) >= d - 1e-12);
        }
        from = chosen.clone();
    }
}

/// A 7-DOF arm without a lock: each task point's solutions are self-motion families, and the
/// plan runs over them in two passes (the families sampled, then refined around the first
/// optimum) instead of over every pairing of thousands of samples.
#[test]
fn plan_over_self_motion_families_chooses_samples_of_them() {
    let dir = tempfile::tempdir().unwrap();
    let iiwa = "tests/data/robots/iiwa14.urdf";
    let qs = [
        "0.3,0.5,0.2,-1.2,0.4,0.8,0.1",
        "0.1,0.7,-0.2,-1.0,0.2,0.6,0.3",
    ];
    let matrices: Vec<Value> = qs
        .iter()
        .map(|q| json_of(&modik(&["fk", iiwa, "--q", q, "--format", "json"]))["matrix"].clone())
        .collect();
    let targets = dir.path().join("iiwa.json");
    let poses: Vec<Value> = matrices
        .iter()
        .map(|m| serde_json::json!({ "matrix": m }))
        .collect();
    std::fs::write(&targets, serde_json::json!({ "poses": poses }).to_string()).unwrap();
    let t = targets.to_str().unwrap();
    let plan = |threads: &str| {
        let out = modik(&[
            "plan",
            iiwa,
            "--targets",
            t,
            "--samples",
            "10",
            "--threads",
            threads,
            "--format",
            "json",
        ]);
        assert!(out.status.success(), "{}", stderr(&out));
        json_of(&out)
    };
    let v = plan("2");
    for (i, p) in v["points"].as_array().unwrap().iter().enumerate() {
        let all = p["family_samples"].as_u64().expect("a point on families");
        let planned = p["solutions"].as_array().unwrap().len() as u64;
        assert!(
            planned > 20 && 4 * planned < all,
            "point {i}: {planned} of {all}"
        );
        // the chosen configuration reaches the task point
        let q: Vec<f64> = serde_json::from_value(v["path"][i].clone()).unwrap();
        let q: Vec<String> = q.iter().map(f64::to_string).collect();
        let fk = json_of(&modik(&[
            "fk",
            iiwa,
            "--q",
            &q.join(","),
            "--format",
            "json",
        ]));
        let (a, b) = (&fk["matrix"], &matrices[i]);
        for r in 0..4 {
            for c in 0..4 {
                let d = a[r][c].as_f64().unwrap() - b[r][c].as_f64().unwrap();
                assert!(d.abs() < 1e-6, "point {i}: FK of the path is off by {d}");
            }
        }
    }
    assert!(v["cost"].as_f64().unwrap() < v["worst"]["cost"].as_f64().unwrap());
    // the same plan for any thread count
    let one = plan("1");
    assert_eq!(one["path"], v["path"]);
    assert_eq!(one["cost"], v["cost"]);
    // branch indices are not known before the plan chooses among the samples
    let out = modik(&["plan", iiwa, "--targets", t, "--branches", "1,1"]);
    assert_eq!(out.status.code(), Some(1));
    assert!(
        stderr(&out).contains("self-motion families"),
        "{}",
        stderr(&out)
    );
}

/// Axis targets (`"axis"` in the targets file): a 6-joint arm's solutions are families, the
/// plan chooses samples of them, and the chosen configurations put the tool axis on the
/// target axis.
#[test]
fn plan_over_axis_targets_keeps_the_tool_axis_on_the_target_axis() {
    let dir = tempfile::tempdir().unwrap();
    let urdf = crate::util::puma();
    let chain = modik_kinematics::Chain::from_urdf_str(
        &std::fs::read_to_string(&urdf).unwrap(),
        None,
        None,
    )
    .unwrap();
    let qs = [
        [0.4, -0.6, 0.9, 0.7, -1.1, 0.3],
        [0.5, -0.5, 0.8, 0.6, -1.0, 0.4],
    ];
    let tool = modik_kinematics::nalgebra::Vector3::new(0.0, 0.6, 0.8);
    let goals: Vec<_> = qs
        .iter()
        .map(|q| {
            let t = chain.fk(q).unwrap();
            (t.translation.vector, t.rotation * tool)
        })
        .collect();
    let poses: Vec<Value> = goals
        .iter()
        .map(|(p, a)| {
            serde_json::json!({"position": [p.x, p.y, p.z], "axis": [a.x, a.y, a.z],
                "tool_axis": [tool.x, tool.y, tool.z]})
        })
        .collect();
    let targets = dir.path().join("axis.json");
    std::fs::write(&targets, serde_json::json!({ "poses": poses }).to_string()).unwrap();
    let out = modik(&[
        "plan",
        &urdf,
        "--targets",
        targets.to_str().unwrap(),
        "--samples",
        "10",
        "--format",
        "json",
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    let v = json_of(&out);
    for (i, (p, a)) in goals.iter().enumerate() {
        assert!(
            v["points"][i]["family_samples"].as_u64().is_some(),
            "point {i} on families"
        );
        let q: Vec<f64> = serde_json::from_value(v["path"][i].clone()).unwrap();
        let t = chain.fk(&q).unwrap();
        assert!((t.translation.vector - p).norm() < 1e-9);
        assert!(
            (t.rotation * tool - a).norm() < 1e-9,
            "point {i}: the tool axis is off"
        );
    }
}
