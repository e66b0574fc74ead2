//! Frame conventions: URDF `rpy`, fixed joints folded into the chain (a tip behind fixed
//! joints, links hanging off the path), pose error properties and λ_KC.

mod common;

use std::f64::consts::PI;

use modik_kinematics::nalgebra::{
    Isometry3, Matrix3, Rotation3, Translation3, Unit, UnitQuaternion, Vector3,
};
use modik_kinematics::{Chain, Objective, isometry_from_urdf_pose, pose_error, urdf_rs};
use proptest::prelude::*;

fn rx(a: f64) -> Matrix3<f64> {
    let (s, c) = a.sin_cos();
    Matrix3::new(1.0, 0.0, 0.0, 0.0, c, -s, 0.0, s, c)
}
fn ry(a: f64) -> Matrix3<f64> {
    let (s, c) = a.sin_cos();
    Matrix3::new(c, 0.0, s, 0.0, 1.0, 0.0, -s, 0.0, c)
}
fn rz(a: f64) -> Matrix3<f64> {
    let (s, c) = a.sin_cos();
    Matrix3::new(c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0)
}

/// The URDF spec: roll about the fixed x axis, then pitch about fixed y, then yaw about fixed z.
fn urdf_rotation(r: f64, p: f64, y: f64) -> Matrix3<f64> {
    rz(y) * ry(p) * rx(r)
}

fn iso(xyz: [f64; 3], rpy: [f64; 3]) -> Isometry3<f64> {
    let rot = Rotation3::from_matrix_unchecked(urdf_rotation(rpy[0], rpy[1], rpy[2]));
    Isometry3::from_parts(
        Translation3::new(xyz[0], xyz[1], xyz[2]),
        UnitQuaternion::from_rotation_matrix(&rot),
    )
}

fn max_diff(a: &Isometry3<f64>, b: &Isometry3<f64>) -> f64 {
    (a.to_homogeneous() - b.to_homogeneous()).abs().max()
}

const RPY: [f64; 3] = [0.3, -0.5, 1.2];
const XYZ: [f64; 3] = [0.1, -0.2, 0.35];

#[test]
fn urdf_rpy_is_rz_ry_rx() {
    let pose = urdf_rs::Pose {
        xyz: urdf_rs::Vec3(XYZ),
        rpy: urdf_rs::Vec3(RPY),
    };
    let t = isometry_from_urdf_pose(&pose);
    let expected = urdf_rotation(RPY[0], RPY[1], RPY[2]);
    let got = t.rotation.to_rotation_matrix().into_inner();
    assert!(
        (got - expected).abs().max() < 1e-15,
        "got {got}, expected {expected}"
    );
    assert_eq!(t.translation.vector, Vector3::from(XYZ));
    // the intrinsic reading (Rx·Ry·Rz) differs for these angles, so the order is pinned
    assert!((got - rx(RPY[0]) * ry(RPY[1]) * rz(RPY[2])).abs().max() > 0.1);
}

#[test]
fn joint_origin_rpy_reaches_fk() {
    let urdf = format!(
        r#"<robot name="rpy"><link name="base"/><link name="l1"/>
        <joint name="j1" type="revolute"><parent link="base"/><child link="l1"/>
          <origin xyz="{} {} {}" rpy="{} {} {}"/><axis xyz="0 0 1"/>
          <limit lower="-3" upper="3" effort="1" velocity="1"/></joint></robot>"#,
        XYZ[0], XYZ[1], XYZ[2], RPY[0], RPY[1], RPY[2]
    );
    let chain = Chain::from_urdf_str(&urdf, None, None).unwrap();
    let origin = iso(XYZ, RPY);
    assert!(max_diff(&chain.fk(&[0.0]).unwrap(), &origin) < 1e-15);
    let q = 0.7;
    let motion = Isometry3::from_parts(
        Translation3::identity(),
        UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(rz(q))),
    );
    assert!(max_diff(&chain.fk(&[q]).unwrap(), &(origin * motion)) < 1e-15);
}

/// base -mount(fixed)-> plate -j1-> l1 -j2-> l2 -flange(fixed)-> flange -tool(fixed)-> tool,
/// plus a sensor fixed to l1 and a camera fixed to the sensor.
const FLANGED: &str = r#"<robot name="flanged">
  <link name="base"/><link name="plate"/><link name="l1"/><link name="l2"/>
  <link name="flange"/><link name="tool"/><link name="sensor"/><link name="camera"/>
  <joint name="mount" type="fixed"><parent link="base"/><child link="plate"/>
    <origin xyz="0 0 0.2" rpy="0 0 0.4"/></joint>
  <joint name="j1" type="revolute"><parent link="plate"/><child link="l1"/>
    <origin xyz="0 0 0.3" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
  <joint name="j2" type="revolute"><parent link="l1"/><child link="l2"/>
    <origin xyz="0.4 0 0" rpy="0.1 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-2" upper="2" effort="1" velocity="1"/></joint>
  <joint name="l2_flange" type="fixed"><parent link="l2"/><child link="flange"/>
    <origin xyz="0 0 0.1" rpy="0 0 0.5"/></joint>
  <joint name="flange_tool" type="fixed"><parent link="flange"/><child link="tool"/>
    <origin xyz="0.05 0 0.02" rpy="0.2 0 0"/></joint>
  <joint name="l1_sensor" type="fixed"><parent link="l1"/><child link="sensor"/>
    <origin xyz="0 0.1 0" rpy="0 0.3 0"/></joint>
  <joint name="sensor_camera" type="fixed"><parent link="sensor"/><child link="camera"/>
    <origin xyz="0.02 0 0" rpy="0 0 0"/></joint>
</robot>"#;

#[test]
fn tip_behind_fixed_joints() {
    let to_tool = Chain::from_urdf_str(FLANGED, None, Some("tool")).unwrap();
    let to_l2 = Chain::from_urdf_str(FLANGED, None, Some("l2")).unwrap();
    assert_eq!(to_tool.joint_names(), ["j1", "j2"]);
    let flange = iso([0.0, 0.0, 0.1], [0.0, 0.0, 0.5]);
    let tool = iso([0.05, 0.0, 0.02], [0.2, 0.0, 0.0]);
    assert!(max_diff(to_tool.tip_offset(), &(flange * tool)) < 1e-15);
    // the base mount is folded into the first joint's origin
    let mount = iso([0.0, 0.0, 0.2], [0.0, 0.0, 0.4]);
    let j1 = iso([0.0, 0.0, 0.3], [0.0; 3]);
    assert!(max_diff(&to_tool.joints()[0].origin, &(mount * j1)) < 1e-15);
    for q in [[0.0, 0.0], [0.3, -1.1], [-2.5, 1.9]] {
        let via_l2 = to_l2.fk(&q).unwrap() * flange * tool;
        assert!(
            max_diff(&to_tool.fk(&q).unwrap(), &via_l2) < 1e-14,
            "q = {q:?}"
        );
    }
}

#[test]
fn without_a_tip_the_fixed_branches_are_leaves() {
    let e = Chain::from_urdf_str(FLANGED, None, None).unwrap_err();
    assert_eq!(
        e,
        modik_kinematics::Error::MultipleLeaves {
            leaves: "tool, camera".into()
        }
    );
}

#[test]
fn link_poses_include_links_fixed_to_the_path() {
    let chain = Chain::from_urdf_str(FLANGED, None, Some("tool")).unwrap();
    let names: Vec<&str> = chain.links().iter().map(|l| l.name.as_str()).collect();
    for n in [
        "base", "plate", "l1", "l2", "flange", "tool", "sensor", "camera",
    ] {
        assert!(names.contains(&n), "{n} missing from {names:?}");
    }
    let q = [0.8, -0.6];
    let mut poses = vec![Isometry3::identity(); chain.links().len()];
    chain.link_poses(&q, &mut poses).unwrap();
    let pose = |n: &str| poses[names.iter().position(|m| *m == n).unwrap()];
    let seg = |n: &str| chain.links()[names.iter().position(|m| *m == n).unwrap()].segment;
    assert_eq!(seg("plate"), None);
    assert_eq!(seg("sensor"), Some(0));
    assert_eq!(seg("camera"), Some(0));
    assert_eq!(seg("tool"), Some(1));
    assert!(max_diff(&pose("plate"), &iso([0.0, 0.0, 0.2], [0.0, 0.0, 0.4])) < 1e-15);
    assert!(max_diff(&(pose("l2") * chain.tip_offset()), &chain.fk(&q).unwrap()) < 1e-14);
    assert!(max_diff(&pose("tool"), &chain.fk(&q).unwrap()) < 1e-14);
    let l1 = Chain::from_urdf_str(FLANGED, None, Some("l1"))
        .unwrap()
        .fk(&q[..1])
        .unwrap();
    let sensor = l1 * iso([0.0, 0.1, 0.0], [0.0, 0.3, 0.0]);
    assert!(max_diff(&pose("l1"), &l1) < 1e-14);
    assert!(max_diff(&pose("sensor"), &sensor) < 1e-14);
    assert!(max_diff(&pose("camera"), &(sensor * iso([0.02, 0.0, 0.0], [0.0; 3]))) < 1e-14);
    // a buffer of the wrong size is refused, not half-filled
    let mut short = vec![Isometry3::identity(); 3];
    assert!(chain.link_poses(&q, &mut short).is_err());
}

#[test]
fn continuous_joint_wraps_and_spans_minus_pi_to_pi() {
    let urdf = r#"<robot name="c"><link name="base"/><link name="l1"/>
      <joint name="spin" type="continuous"><parent link="base"/><child link="l1"/>
        <origin xyz="0.1 0 0" rpy="0 0 0"/><axis xyz="0 1 0"/></joint></robot>"#;
    let chain = Chain::from_urdf_str(urdf, None, None).unwrap();
    let j = &chain.joints()[0];
    assert_eq!((j.lower, j.upper), (-PI, PI));
    assert!(j.kind.is_rotational());
    let a = chain.fk(&[0.4]).unwrap();
    let b = chain.fk(&[0.4 + 2.0 * PI]).unwrap();
    assert!(max_diff(&a, &b) < 1e-14);
}

/// λ_KC of the PUMA 560 case: its joint origins are (URDF, metres) 0, 0.67183 (d1),
/// 0.4318 (a2), (0.0203, 0, 0.15005) (a3, d4 split by the DH frame), 0.4318 (d4), 0, and the
/// tool frame sits at the last joint origin.
#[test]
fn puma_lambda_kc_is_the_hand_sum_of_link_lengths() {
    let chain = common::load_case("puma560").chain;
    let by_hand = [
        0.0,
        0.6718299999999999,
        0.4318,
        (0.0203f64 * 0.0203 + 0.15005 * 0.15005).sqrt(),
        0.4318,
        0.0,
        0.0,
    ];
    let lengths = chain.link_lengths();
    assert_eq!(lengths.len(), 7);
    for (i, (got, want)) in lengths.iter().zip(by_hand).enumerate() {
        assert!((got - want).abs() < 1e-15, "segment {i}: {got} vs {want}");
    }
    let sum: f64 = by_hand.iter().sum();
    assert!(
        (chain.lambda_kc() - sum).abs() < 1e-14,
        "{} vs {sum}",
        chain.lambda_kc()
    );
    // eq. 9: w_o = √(λ_KC·‖P_d‖)/π
    let target = Isometry3::translation(0.3, 0.4, 0.0);
    let w = Objective::for_target(&chain, &target);
    assert_eq!(w.w_p, 1.0);
    assert!((w.w_o - (sum * 0.5).sqrt() / PI).abs() < 1e-15);
}

fn arb_rotation() -> impl Strategy<Value = UnitQuaternion<f64>> {
    (prop::array::uniform3(-1.0..1.0f64), 0.0..(2.0 * PI)).prop_filter_map(
        "axis too short",
        |(a, angle)| {
            let axis = Unit::try_new(Vector3::from(a), 1e-3)?;
            Some(UnitQuaternion::from_axis_angle(&axis, angle))
        },
    )
}

fn arb_pose() -> impl Strategy<Value = Isometry3<f64>> {
    (prop::array::uniform3(-2.0..2.0f64), arb_rotation())
        .prop_map(|(t, r)| Isometry3::from_parts(Translation3::from(Vector3::from(t)), r))
}

proptest! {
    #[test]
    fn pose_error_is_symmetric_and_in_range(a in arb_pose(), b in arb_pose()) {
        let ab = pose_error(&a, &b);
        let ba = pose_error(&b, &a);
        prop_assert!((ab.position - ba.position).abs() < 1e-15);
        prop_assert!((ab.orientation - ba.orientation).abs() < 1e-12);
        prop_assert!((0.0..=PI).contains(&ab.orientation), "{}", ab.orientation);
        let dp = (a.translation.vector - b.translation.vector).norm();
        prop_assert!((ab.position - dp).abs() < 1e-15);
        let same = pose_error(&a, &a);
        prop_assert!(same.position == 0.0 && same.orientation < 1e-15);
        // the same rotation written with the other quaternion sign has the same error
        let neg = UnitQuaternion::new_unchecked(-b.rotation.into_inner());
        let flipped = pose_error(&a, &Isometry3::from_parts(b.translation, neg));
        prop_assert!((flipped.orientation - ab.orientation).abs() < 1e-12);
    }

    #[test]
    fn orientation_error_is_the_relative_rotation_angle(
        a in arb_pose(),
        axis in prop::array::uniform3(-1.0..1.0f64),
        angle in 0.0..(2.0 * PI),
    ) {
        let Some(axis) = Unit::try_new(Vector3::from(axis), 1e-3) else { return Ok(()) };
        let b = Isometry3::from_parts(
            a.translation,
            UnitQuaternion::from_axis_angle(&axis, angle) * a.rotation,
        );
        let expected = if angle <= PI { angle } else { 2.0 * PI - angle };
        let e = pose_error(&a, &b).orientation;
        prop_assert!((e - expected).abs() < 1e-9, "{} vs {}", e, expected);
    }
}

#[test]
fn orientation_error_resolves_tiny_and_half_turn_angles() {
    let a = Isometry3::identity();
    for angle in [1e-9, 1e-6, PI - 1e-9, PI] {
        let b = Isometry3::rotation(Vector3::new(0.0, angle, 0.0));
        let e = pose_error(&a, &b).orientation;
        assert!((e - angle).abs() <= 1e-6 * angle, "{angle}: {e}");
    }
}

/// A serial URDF's joints in path order give, without the links, the chain `from_urdf`
/// gives; joints that are no path, or repeat a name, give `None`.
#[test]
fn the_chain_of_a_serial_path_of_joints_is_the_urdf_s() {
    let root = concat!(env!("CARGO_MANIFEST_DIR"), "/../../tests/data/cases");
    for robot in ["puma560", "ur5", "gen6r", "arm4"] {
        let text = std::fs::read_to_string(format!("{root}/{robot}/robot.urdf")).unwrap();
        let model = modik_kinematics::parse_urdf(&text).unwrap();
        let chain = Chain::from_urdf(&model, None, None).unwrap();
        // the joints in path order: from the root link down
        let mut path: Vec<urdf_rs::Joint> = Vec::new();
        let mut link = chain.base_link().to_string();
        while let Some(j) = model.joints.iter().find(|j| j.parent.link == link) {
            link = j.child.link.clone();
            path.push(j.clone());
        }
        assert_eq!(model.links.len(), path.len() + 1, "{robot} is serial");
        let direct = Chain::from_urdf_path(&model.name, &path).unwrap().unwrap();
        assert_eq!(direct, chain, "{robot}");
        let mut broken = path.clone();
        broken.swap(0, 1);
        assert!(
            Chain::from_urdf_path(&model.name, &broken).is_none(),
            "{robot}"
        );
        let mut repeated = path.clone();
        repeated[2].name = repeated[1].name.clone();
        assert!(
            Chain::from_urdf_path(&model.name, &repeated).is_none(),
            "{robot}"
        );
        assert!(Chain::from_urdf_path(&model.name, &[]).is_none());
        // bad numbers: the error `from_urdf` gives
        let mut bad = model.clone();
        bad.joints[1].origin.xyz.0[0] = f64::NAN;
        let path_of = |m: &urdf_rs::Robot| -> Vec<urdf_rs::Joint> {
            path.iter()
                .map(|p| m.joints.iter().find(|j| j.name == p.name).unwrap().clone())
                .collect()
        };
        let direct = Chain::from_urdf_path(&bad.name, &path_of(&bad)).unwrap();
        let parsed = Chain::from_urdf(&bad, None, None);
        assert_eq!(
            direct.unwrap_err().to_string(),
            parsed.unwrap_err().to_string(),
            "{robot}"
        );
    }
}
