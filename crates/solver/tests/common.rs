//! Ground-truth case loading shared by the solver tests.
#![allow(dead_code, unreachable_pub, missing_docs)]

use std::path::PathBuf;

use modik_kinematics::Chain;
use modik_kinematics::nalgebra::{
    Isometry3, Matrix3, Matrix4, Rotation3, Translation3, UnitQuaternion,
};
use modik_solver::wrap_pi;
use serde::Deserialize;

#[derive(Debug, Deserialize)]
pub struct Pose {
    pub index: usize,
    pub reachable: bool,
    #[serde(rename = "T")]
    pub t: [[f64; 4]; 4],
    #[serde(default)]
    pub solutions: Vec<Vec<f64>>,
}

#[derive(Debug, Deserialize)]
pub struct Cases {
    pub base_link: String,
    pub tip_link: String,
    pub poses: Vec<Pose>,
}

pub fn cases_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../tests/data/cases")
}

pub fn load(robot: &str) -> (Chain, Cases) {
    let dir = cases_dir().join(robot);
    let cases: Cases =
        serde_json::from_str(&std::fs::read_to_string(dir.join("cases.json")).unwrap()).unwrap();
    let urdf = std::fs::read_to_string(dir.join("robot.urdf")).unwrap();
    let chain = Chain::from_urdf_str(&urdf, Some(&cases.base_link), Some(&cases.tip_link)).unwrap();
    (chain, cases)
}

pub fn isometry(t: &[[f64; 4]; 4]) -> Isometry3<f64> {
    let m = Matrix4::from_fn(|r, c| t[r][c]);
    let rot: Matrix3<f64> = m.fixed_view::<3, 3>(0, 0).into_owned();
    let q = UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(rot));
    Isometry3::from_parts(Translation3::new(t[0][3], t[1][3], t[2][3]), q)
}

/// Ground-truth solutions matched by some found solution at 1e-3 rad per joint mod 2π.
pub fn matched(truth: &[Vec<f64>], found: &[Vec<f64>]) -> usize {
    truth
        .iter()
        .filter(|t| {
            found.iter().any(|f| {
                f.iter()
                    .zip(t.iter())
                    .all(|(a, b)| wrap_pi(a - b).abs() <= 1e-3)
            })
        })
        .count()
}
