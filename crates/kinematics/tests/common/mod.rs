//! Loading the ground-truth cases of `tests/data/cases/` (shared by the integration tests).

#![allow(dead_code, unreachable_pub)] // each test binary uses a different subset

use std::path::PathBuf;

use modik_kinematics::Chain;
use modik_kinematics::nalgebra::Matrix4;

/// The four case robots of `tests/data/cases/index.json`.
pub const CASE_ROBOTS: [&str; 4] = ["puma560", "ur5", "gen6r", "arm4"];

/// One robot of the ground truth: its chain and every pose that has a generating joint vector.
#[derive(Debug)]
pub struct Case {
    pub robot: String,
    pub urdf_path: PathBuf,
    pub chain: Chain,
    pub joint_names: Vec<String>,
    pub joint_limits: Vec<[f64; 2]>,
    /// (pose index, q_generating, T) of every reachable pose.
    pub poses: Vec<(usize, Vec<f64>, Matrix4<f64>)>,
}

pub fn cases_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../tests/data/cases")
}

/// Loads `tests/data/cases/{robot}/`, building the chain between the case's base and tip links.
pub fn load_case(robot: &str) -> Case {
    let dir = cases_dir().join(robot);
    let text = std::fs::read_to_string(dir.join("cases.json"))
        .unwrap_or_else(|e| panic!("{robot}/cases.json: {e}"));
    let json: serde_json::Value = serde_json::from_str(&text).expect("cases.json is JSON");
    let urdf_path = dir.join(json["urdf"].as_str().expect("urdf field"));
    let urdf = std::fs::read_to_string(&urdf_path).expect("robot.urdf readable");
    let base = json["base_link"].as_str().expect("base_link");
    let tip = json["tip_link"].as_str().expect("tip_link");
    let chain = Chain::from_urdf_str(&urdf, Some(base), Some(tip))
        .unwrap_or_else(|e| panic!("{robot}: {e}"));
    let joint_names = serde_json::from_value(json["joint_names"].clone()).expect("joint_names");
    let joint_limits = serde_json::from_value(json["joint_limits"].clone()).expect("limits");
    let poses = json["poses"]
        .as_array()
        .expect("poses")
        .iter()
        .filter_map(|p| {
            let q: Vec<f64> = serde_json::from_value(p.get("q_generating")?.clone()).ok()?;
            let rows: Vec<Vec<f64>> = serde_json::from_value(p["T"].clone()).expect("T 4x4");
            assert_eq!(rows.len(), 4, "{robot}: T has 4 rows");
            let flat: Vec<f64> = rows.concat();
            let index = p["index"].as_u64().expect("index") as usize;
            Some((index, q, Matrix4::from_row_slice(&flat)))
        })
        .collect();
    Case {
        robot: robot.to_string(),
        urdf_path,
        chain,
        joint_names,
        joint_limits,
        poses,
    }
}

/// Largest absolute entry-wise difference of two matrices.
pub fn max_abs_diff(a: &Matrix4<f64>, b: &Matrix4<f64>) -> f64 {
    (a - b).abs().max()
}
