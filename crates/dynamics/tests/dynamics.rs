//! Inverse dynamics against Pinocchio fixtures, hand-derived planar dynamics and the
//! Lagrangian identity τ = M(q)·q̈ + C(q, q̇)·q̇ + g(q); model errors and warnings.

use modik_dynamics::{
    Dynamics, Error, ModelOptions, RigidBody, Warning, gravity_torques, mass_matrix,
    potential_energy, rnea,
};
use modik_kinematics::nalgebra::{DMatrix, DVector, Isometry3, Matrix3, Unit, Vector3};
use modik_kinematics::{Chain, Joint, JointKind, urdf_rs};
use proptest::prelude::*;

const PUMA_URDF: &str = include_str!("../../../tests/data/cases/puma560/robot.urdf");
const UR5_URDF: &str = include_str!("../../../tests/data/cases/ur5/robot.urdf");
const PUMA_PIN: &str = include_str!("../../../tests/data/dynamics/pinocchio_puma560.json");
const UR5_PIN: &str = include_str!("../../../tests/data/dynamics/pinocchio_ur5.json");

fn model_of(urdf: &str, options: &ModelOptions) -> Result<(Chain, Dynamics), Error> {
    let robot = urdf_rs::read_from_string(urdf).expect("URDF parses");
    // the mixed chain has a sensor leaf beside its tip
    let tip = robot.links.iter().any(|l| l.name == "tip").then_some("tip");
    let chain = Chain::from_urdf(&robot, None, tip).expect("chain builds");
    Dynamics::from_urdf(&robot, &chain, options).map(|m| (chain, m))
}

fn model(urdf: &str) -> Dynamics {
    model_of(urdf, &ModelOptions::default())
        .expect("model builds")
        .1
}

fn vec_of(v: &serde_json::Value) -> Vec<f64> {
    serde_json::from_value(v.clone()).expect("number list")
}

/// |a − b| ≤ tol·max(‖b‖∞, 1) entry by entry.
fn assert_close(a: &[f64], b: &[f64], tol: f64, what: &str) {
    let scale = b.iter().fold(1.0_f64, |m, v| m.max(v.abs()));
    for (k, (x, y)) in a.iter().zip(b).enumerate() {
        assert!(
            (x - y).abs() <= tol * scale,
            "{what}[{k}]: {x} vs {y} (scale {scale})"
        );
    }
}

fn check_fixture(urdf: &str, fixture: &str) {
    let m = model(urdf);
    let fx: serde_json::Value = serde_json::from_str(fixture).expect("fixture parses");
    let names: Vec<String> = serde_json::from_value(fx["joints"].clone()).unwrap();
    let ours: Vec<&str> = m.joints().iter().map(|j| j.name.as_str()).collect();
    assert_eq!(names, ours, "fixture joints in chain order");
    assert_eq!(vec_of(&fx["gravity"]), m.gravity().to_vec());
    let mut data = m.data();
    let n = m.dof();
    let mut tau = vec![0.0; n];
    let mut mm = DMatrix::zeros(n, n);
    let samples = fx["samples"].as_array().unwrap();
    assert!(samples.len() >= 20);
    for (k, s) in samples.iter().enumerate() {
        let (q, qd, qdd) = (vec_of(&s["q"]), vec_of(&s["qd"]), vec_of(&s["qdd"]));
        rnea(&m, &mut data, &q, &qd, &qdd, &mut tau).unwrap();
        assert_close(&tau, &vec_of(&s["tau"]), 1e-9, &format!("sample {k} tau"));
        gravity_torques(&m, &mut data, &q, &mut tau).unwrap();
        assert_close(
            &tau,
            &vec_of(&s["gravity_tau"]),
            1e-9,
            &format!("sample {k} gravity"),
        );
        mass_matrix(&m, &mut data, &q, &mut mm).unwrap();
        let pin: Vec<Vec<f64>> = serde_json::from_value(s["mass_matrix"].clone()).unwrap();
        let flat: Vec<f64> = pin.concat();
        let ours: Vec<f64> = (0..n)
            .flat_map(|i| (0..n).map(move |j| (i, j)))
            .map(|(i, j)| mm[(i, j)])
            .collect();
        assert_close(&ours, &flat, 1e-9, &format!("sample {k} M"));
    }
}

#[test]
fn puma560_matches_pinocchio() {
    check_fixture(PUMA_URDF, PUMA_PIN);
}

#[test]
fn ur5_matches_pinocchio() {
    check_fixture(UR5_URDF, UR5_PIN);
}

/// Planar 2R in the vertical x-z plane (joints about y), point masses at the link ends:
/// the textbook closed form (e.g. Spong, Hutchinson & Vidyasagar, §7.3).
#[test]
fn planar_2r_matches_hand_derived_dynamics() {
    let (l1, l2, m1, m2, g) = (0.7, 0.5, 3.0, 1.5, 9.81);
    let urdf = format!(
        r#"<robot name="2r">
  <link name="base"/>
  <link name="a"><inertial><origin xyz="{l1} 0 0"/><mass value="{m1}"/>
    <inertia ixx="0" iyy="0" izz="0" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <link name="b"><inertial><origin xyz="{l2} 0 0"/><mass value="{m2}"/>
    <inertia ixx="0" iyy="0" izz="0" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <joint name="j1" type="continuous"><parent link="base"/><child link="a"/><axis xyz="0 -1 0"/></joint>
  <joint name="j2" type="continuous"><parent link="a"/><child link="b"/>
    <origin xyz="{l1} 0 0"/><axis xyz="0 -1 0"/></joint></robot>"#
    );
    // axis −y: positive q lifts the arm from +x towards +z, the textbook's planar angle
    let m = model(&urdf);
    let mut data = m.data();
    let mut tau = [0.0; 2];
    for (q1, q2, d1, d2, a1, a2) in [
        (0.3, -0.8, 1.1, -0.4, 2.0, 0.5),
        (-1.2, 2.1, -0.7, 1.9, -1.0, 3.0),
        (2.5, 0.1, 0.0, 0.0, 0.0, 0.0),
    ] {
        let (c1, c2, s2) = (f64::cos(q1), f64::cos(q2), f64::sin(q2));
        let c12 = f64::cos(q1 + q2);
        let m11 = m1 * l1 * l1 + m2 * (l1 * l1 + 2.0 * l1 * l2 * c2 + l2 * l2);
        let m12 = m2 * (l1 * l2 * c2 + l2 * l2);
        let m22 = m2 * l2 * l2;
        let h = -m2 * l1 * l2 * s2;
        let g1 = (m1 + m2) * g * l1 * c1 + m2 * g * l2 * c12;
        let g2 = m2 * g * l2 * c12;
        let t1 = m11 * a1 + m12 * a2 + h * (2.0 * d1 * d2 + d2 * d2) + g1;
        let t2 = m12 * a1 + m22 * a2 - h * d1 * d1 + g2;
        rnea(&m, &mut data, &[q1, q2], &[d1, d2], &[a1, a2], &mut tau).unwrap();
        assert_close(&tau, &[t1, t2], 1e-12, "2R tau");
        let mut mm = DMatrix::zeros(2, 2);
        mass_matrix(&m, &mut data, &[q1, q2], &mut mm).unwrap();
        assert_close(mm.as_slice(), &[m11, m12, m12, m22], 1e-12, "2R M");
    }
}

/// A chain with everything the model folds: a prismatic joint, an oblique axis, rotated
/// inertial frames, full inertia tensors, and a link behind a fixed joint.
const MIXED_URDF: &str = r#"<robot name="mixed">
  <link name="base"/>
  <link name="upper"><inertial><origin xyz="0.2 0.03 0.01" rpy="-0.4 0.1 1.2"/><mass value="2.5"/>
    <inertia ixx="0.02" iyy="0.03" izz="0.025" ixy="0.001" ixz="0.0" iyz="-0.002"/></inertial></link>
  <link name="sensor"><inertial><origin xyz="0.0 0.05 0.0" rpy="0.2 0.3 0.4"/><mass value="0.7"/>
    <inertia ixx="0.004" iyy="0.005" izz="0.006" ixy="0.0" ixz="0.0005" iyz="0.0"/></inertial></link>
  <link name="slider"><inertial><origin xyz="0.1 -0.05 0.2" rpy="0.3 -0.2 0.5"/><mass value="4"/>
    <inertia ixx="0.05" iyy="0.04" izz="0.03" ixy="0.002" ixz="-0.001" iyz="0.003"/></inertial></link>
  <link name="fore"><inertial><origin xyz="0.15 0 0.02"/><mass value="1.2"/>
    <inertia ixx="0.01" iyy="0.012" izz="0.008" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <joint name="shoulder" type="revolute"><parent link="base"/><child link="upper"/>
    <origin xyz="0.1 0.2 0.05" rpy="0 0.4 -0.3"/><axis xyz="0.3 -0.5 0.8"/>
    <limit lower="-3" upper="3" effort="100" velocity="2"/></joint>
  <joint name="mount" type="fixed"><parent link="upper"/><child link="sensor"/>
    <origin xyz="0.3 0 0" rpy="0 1.0 0.2"/></joint>
  <joint name="extend" type="prismatic"><parent link="upper"/><child link="slider"/>
    <origin xyz="0.4 0 0.1" rpy="0.1 0 0"/><axis xyz="0.6 0 0.8"/>
    <limit lower="-0.5" upper="0.5" effort="500" velocity="1"/></joint>
  <joint name="elbow" type="continuous"><parent link="slider"/><child link="fore"/>
    <origin xyz="0.4 0 0" rpy="0.2 0 0"/><axis xyz="1 0 0"/></joint>
  <joint name="tool" type="fixed"><parent link="fore"/><child link="tip"/>
    <origin xyz="0.3 0 0"/></joint>
  <link name="tip"/>
</robot>"#;

/// `C(q, q̇)·q̇ = Ṁ·q̇ − ½·∂(q̇ᵀMq̇)/∂q` and `g = ∂V/∂q`, by central differences of the CRBA
/// mass matrix and of the potential energy: independent of the RNEA recursion.
fn lagrangian_tau(m: &Dynamics, q: &[f64], qd: &[f64], qdd: &[f64]) -> Vec<f64> {
    let n = m.dof();
    let mut data = m.data();
    let mass = |q: &[f64]| {
        let mut mm = DMatrix::zeros(n, n);
        mass_matrix(m, &mut m.data(), q, &mut mm).unwrap();
        mm
    };
    let shifted =
        |dir: &[f64], h: f64| -> Vec<f64> { q.iter().zip(dir).map(|(a, d)| a + h * d).collect() };
    let h = 1e-5;
    let v = DVector::from_column_slice(qd);
    let m_dot = (mass(&shifted(qd, h)) - mass(&shifted(qd, -h))) / (2.0 * h);
    let mut tau = mass(q) * DVector::from_column_slice(qdd) + &m_dot * &v;
    for k in 0..n {
        let mut e = vec![0.0; n];
        e[k] = 1.0;
        let kin = |s: f64| (v.transpose() * mass(&shifted(&e, s)) * &v)[(0, 0)];
        let pot = |s: f64| potential_energy(m, &mut m.data(), &shifted(&e, s)).unwrap();
        tau[k] += -0.5 * (kin(h) - kin(-h)) / (2.0 * h) + (pot(h) - pot(-h)) / (2.0 * h);
    }
    let _ = potential_energy(m, &mut data, q).unwrap();
    tau.as_slice().to_vec()
}

fn arb_state(n: usize) -> impl Strategy<Value = (Vec<f64>, Vec<f64>, Vec<f64>)> {
    (
        prop::collection::vec(-3.0..3.0f64, n),
        prop::collection::vec(-2.0..2.0f64, n),
        prop::collection::vec(-5.0..5.0f64, n),
    )
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(24))]

    #[test]
    fn rnea_is_m_qdd_plus_c_qd_plus_g((q, qd, qdd) in arb_state(6), which in 0..3usize) {
        let urdf = [PUMA_URDF, UR5_URDF, MIXED_URDF][which];
        let m = model(urdf);
        let n = m.dof();
        let (q, qd, qdd) = (&q[..n], &qd[..n], &qdd[..n]);
        let mut tau = vec![0.0; n];
        rnea(&m, &mut m.data(), q, qd, qdd, &mut tau).unwrap();
        let expected = lagrangian_tau(&m, q, qd, qdd);
        let scale = expected.iter().fold(1.0_f64, |a, v| a.max(v.abs()));
        for (a, b) in tau.iter().zip(&expected) {
            prop_assert!((a - b).abs() <= 1e-6 * scale, "{tau:?} vs {expected:?}");
        }
        // M from CRBA is the slope of RNEA in q̈
        let mut mm = DMatrix::zeros(n, n);
        mass_matrix(&m, &mut m.data(), q, &mut mm).unwrap();
        let mut bias = vec![0.0; n];
        rnea(&m, &mut m.data(), q, qd, &vec![0.0; n], &mut bias).unwrap();
        let slope = mm * DVector::from_column_slice(qdd);
        for k in 0..n {
            prop_assert!((tau[k] - bias[k] - slope[k]).abs() <= 1e-10 * scale);
        }
    }
}

#[test]
fn fixed_links_fold_into_the_moving_body() {
    let (chain, m) = model_of(MIXED_URDF, &ModelOptions::default()).unwrap();
    assert_eq!(chain.dof(), 3);
    // the sensor rides on `upper`: masses add, the tip link (no inertial) adds nothing
    assert!((m.bodies()[0].mass - 3.2).abs() < 1e-15);
    assert!((m.moving_mass() - (3.2 + 4.0 + 1.2)).abs() < 1e-12);
    assert!(m.warnings().is_empty(), "{:?}", m.warnings());
}

#[test]
fn hand_built_model_equals_the_urdf_one() {
    // one pendulum body given directly
    let joint = Joint {
        name: "j".into(),
        kind: JointKind::Revolute,
        axis: Unit::new_normalize(Vector3::new(1.0, 1.0, 0.0)),
        origin: Isometry3::translation(0.0, 0.0, 0.2),
        lower: -3.0,
        upper: 3.0,
        effort: 10.0,
        velocity: 1.0,
        child_link: "l".into(),
    };
    let chain = Chain::from_parts("p", "b", "l", vec![joint], Isometry3::identity(), vec![]);
    let body = RigidBody {
        mass: 2.0,
        com: Vector3::new(0.0, 0.0, 0.5),
        inertia: Matrix3::from_diagonal(&Vector3::new(0.1, 0.1, 0.02)),
    };
    let m = Dynamics::new(&chain, vec![body], [0.0, 0.0, -9.81]).unwrap();
    let mut tau = [0.0];
    // about the axis (1,1,0)/√2 with the COM 0.5 m above: I = 0.1 + m·0.25
    rnea(&m, &mut m.data(), &[0.0], &[0.0], &[1.0], &mut tau).unwrap();
    assert!((tau[0] - (0.1 + 2.0 * 0.25)).abs() < 1e-12, "{tau:?}");
    let e = Dynamics::new(&chain, vec![], [0.0; 3]).unwrap_err();
    assert!(matches!(e, Error::DofMismatch { what: "bodies", .. }));
}

fn pendulum(inertial: &str, extra: &str) -> String {
    format!(
        r#"<robot name="p"><link name="base"/>
  <link name="arm">{inertial}</link>
  <joint name="j" type="revolute"><parent link="base"/><child link="arm"/><axis xyz="0 1 0"/>
    <limit lower="-1" upper="1" effort="5" velocity="1"/></joint>{extra}</robot>"#
    )
}

#[test]
fn bad_inertials_are_typed_errors_naming_the_link() {
    let err = |urdf: &str| model_of(urdf, &ModelOptions::default()).unwrap_err();
    let e = err(&pendulum("", ""));
    assert!(
        matches!(&e, Error::MissingInertial { link, joint, .. } if link == "arm" && joint == "j")
    );
    assert!(e.to_string().contains("--allow-missing-inertials"), "{e}");
    let lenient = ModelOptions {
        allow_missing_inertials: true,
        ..ModelOptions::default()
    };
    let (_, m) = model_of(&pendulum("", ""), &lenient).unwrap();
    assert!(matches!(&m.warnings()[0], Warning::MissingInertial { link, .. } if link == "arm"));
    assert!(m.warnings()[0].to_string().contains("massless"));

    let inertial = |mass: &str, ixx: &str, ixy: &str| {
        format!(
            r#"<inertial><mass value="{mass}"/><inertia ixx="{ixx}" iyy="1" izz="1" ixy="{ixy}" ixz="0" iyz="0"/></inertial>"#
        )
    };
    let e = err(&pendulum(&inertial("-1", "1", "0"), ""));
    assert!(matches!(&e, Error::NegativeMass { link, mass } if link == "arm" && *mass == -1.0));
    let e = err(&pendulum(&inertial("NaN", "1", "0"), ""));
    assert!(
        matches!(&e, Error::NonFinite { field: "mass", .. }),
        "{e:?}"
    );
    let e = err(&pendulum(&inertial("1", "1", "5"), ""));
    assert!(
        matches!(&e, Error::NotPositiveSemidefinite { link, moments } if link == "arm" && moments[0] < 0.0),
        "{e:?}"
    );
    assert!(e.to_string().contains("`arm`"));
    let e = err(&pendulum(&inertial("1e12", "1", "0"), ""));
    assert!(matches!(&e, Error::TooLarge { field: "mass", .. }), "{e:?}");

    // a branch off the chain is left out, said loudly
    let branch = r#"<link name="finger"/><joint name="f" type="prismatic"><parent link="arm"/>
      <child link="finger"/><axis xyz="1 0 0"/><limit lower="0" upper="1" effort="1" velocity="1"/></joint>"#;
    let robot = urdf_rs::read_from_string(&pendulum(&inertial("1", "1", "0"), branch)).unwrap();
    let chain = Chain::from_urdf(&robot, None, Some("arm")).unwrap();
    let m = Dynamics::from_urdf(&robot, &chain, &ModelOptions::default()).unwrap();
    assert!(
        matches!(&m.warnings()[0], Warning::BranchIgnored { joint, parent } if joint == "f" && parent == "arm")
    );
}

#[test]
fn puma_links_violating_the_triangle_inequality_are_warnings() {
    // link1: mass 0 and only iyy = 0.35; link3: 0.0125 + 0.066 < 0.086
    let m = model(PUMA_URDF);
    let links: Vec<&str> = m
        .warnings()
        .iter()
        .map(|w| match w {
            Warning::TriangleInequality { link, .. } => link.as_str(),
            other => panic!("{other}"),
        })
        .collect();
    assert_eq!(links, ["link1", "link3"]);
    assert!(m.warnings()[0].to_string().contains("triangle inequality"));
}

#[test]
fn arguments_are_checked() {
    let m = model(PUMA_URDF);
    let mut data = m.data();
    let mut tau = vec![0.0; 6];
    let z = [0.0; 6];
    let e = rnea(&m, &mut data, &z[..5], &z, &z, &mut tau).unwrap_err();
    assert_eq!(
        e,
        Error::DofMismatch {
            what: "q",
            expected: 6,
            got: 5
        }
    );
    let mut bad = z;
    bad[2] = f64::NAN;
    let e = rnea(&m, &mut data, &z, &bad, &z, &mut tau).unwrap_err();
    assert!(matches!(
        e,
        Error::NonFiniteInput {
            what: "qd",
            index: 2,
            ..
        }
    ));
    let other = model(&pendulum(
        r#"<inertial><mass value="1"/><inertia ixx="1" iyy="1" izz="1" ixy="0" ixz="0" iyz="0"/></inertial>"#,
        "",
    ));
    let e = rnea(&m, &mut other.data(), &z, &z, &z, &mut tau).unwrap_err();
    assert!(matches!(e, Error::DataMismatch { .. }));
    assert!(m.with_gravity([0.0, f64::INFINITY, 0.0]).is_err());
    // zero gravity: no torque at rest
    let still = m.with_gravity([0.0; 3]).unwrap();
    gravity_torques(&still, &mut data, &[0.3; 6], &mut tau).unwrap();
    assert!(tau.iter().all(|t| *t == 0.0));
}
