//! The geometric Jacobian against central finite differences of FK, and FK and link poses
//! against the plain joint-by-joint product of the public joint data, as properties over
//! random in-limit configurations of the four case robots and of a mixed chain (prismatic
//! and continuous joints, general axes, fixed joints in between).

mod common;

use std::sync::LazyLock;

use common::{CASE_ROBOTS, load_case};
use modik_kinematics::nalgebra::{Isometry3, Matrix6xX, Vector3};
use modik_kinematics::{Chain, Real};
use proptest::prelude::*;

/// Revolute, prismatic and continuous joints about non-axis-aligned axes, with fixed joints
/// folded in before, between and after them.
const MIXED_URDF: &str = r#"<robot name="mixed">
  <link name="base"/><link name="plate"/><link name="l1"/><link name="l2"/><link name="l3"/>
  <link name="l4"/><link name="flange"/><link name="tool"/>
  <joint name="mount" type="fixed"><parent link="base"/><child link="plate"/>
    <origin xyz="0.1 -0.05 0.2" rpy="0.1 0.2 0.3"/></joint>
  <joint name="j1" type="revolute"><parent link="plate"/><child link="l1"/>
    <origin xyz="0 0 0.3" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
  <joint name="j2" type="prismatic"><parent link="l1"/><child link="l2"/>
    <origin xyz="0.2 0 0" rpy="0.5 0 0"/><axis xyz="1 1 0"/>
    <limit lower="-0.3" upper="0.4" effort="1" velocity="1"/></joint>
  <joint name="j3" type="continuous"><parent link="l2"/><child link="l3"/>
    <origin xyz="0 0.25 0.1" rpy="0 -0.7 0.2"/><axis xyz="0.3 -0.4 0.866"/></joint>
  <joint name="j4" type="revolute"><parent link="l3"/><child link="l4"/>
    <origin xyz="0.15 0 0.05" rpy="1.2 0.3 -0.4"/><axis xyz="0 0 -1"/>
    <limit lower="-2" upper="2" effort="1" velocity="1"/></joint>
  <joint name="j4_flange" type="fixed"><parent link="l4"/><child link="flange"/>
    <origin xyz="0 0 0.08" rpy="0 0 0.5"/></joint>
  <joint name="flange_tool" type="fixed"><parent link="flange"/><child link="tool"/>
    <origin xyz="0.02 0.01 0.12" rpy="0.3 0 0"/></joint>
</robot>"#;

static CHAINS: LazyLock<Vec<(String, Chain)>> = LazyLock::new(|| {
    let mut v: Vec<(String, Chain)> = CASE_ROBOTS
        .iter()
        .map(|r| (r.to_string(), load_case(r).chain))
        .collect();
    v.push((
        "mixed".to_string(),
        Chain::from_urdf_str(MIXED_URDF, None, None).expect("mixed chain"),
    ));
    v
});

/// Finite-difference step: central differences are O(h²) accurate, rounding is O(ε/h).
const H: Real = 1e-6;
const TOL: Real = 1e-7;

fn fd_jacobian(chain: &Chain, q: &[Real]) -> Matrix6xX<Real> {
    let mut fd = Matrix6xX::zeros(chain.dof());
    let mut qp = q.to_vec();
    let mut qm = q.to_vec();
    for i in 0..chain.dof() {
        qp[i] = q[i] + H;
        qm[i] = q[i] - H;
        let tp = chain.fk(&qp).unwrap();
        let tm = chain.fk(&qm).unwrap();
        let lin: Vector3<Real> = (tp.translation.vector - tm.translation.vector) / (2.0 * H);
        // R(q+h)·R(q-h)ᵀ = exp([ω]× 2h) for the base-frame angular velocity ω.
        let ang: Vector3<Real> = (tp.rotation * tm.rotation.inverse()).scaled_axis() / (2.0 * H);
        fd.fixed_view_mut::<3, 1>(0, i).copy_from(&lin);
        fd.fixed_view_mut::<3, 1>(3, i).copy_from(&ang);
        qp[i] = q[i];
        qm[i] = q[i];
    }
    fd
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(512))]

    #[test]
    fn jacobian_matches_finite_differences(
        which in 0..CASE_ROBOTS.len() + 1,
        u in prop::collection::vec(0.0..1.0f64, 6),
    ) {
        let (name, chain) = &CHAINS[which];
        // keep h away from the limits so q ± h stays meaningful
        let q = q_in_limits(chain, &u, 1e-3);
        let mut jac = Matrix6xX::zeros(chain.dof());
        let tip = chain.jacobian(&q, &mut jac).unwrap();
        prop_assert_eq!(tip, chain.fk(&q).unwrap());
        let fd = fd_jacobian(chain, &q);
        let err = (&jac - &fd).abs().max();
        prop_assert!(err <= TOL, "{}: |J - J_fd|_max = {:e} at q = {:?}\nJ = {}\nJ_fd = {}",
            name, err, q, jac, fd);
    }
}

/// The joint vector at fractions `u` ∈ [0, 1] of each joint's range, `margin` inside it.
fn q_in_limits(chain: &Chain, u: &[f64], margin: Real) -> Vec<Real> {
    chain
        .joints()
        .iter()
        .zip(u)
        .map(|(j, &t)| j.lower + margin + t * (j.range() - 2.0 * margin))
        .collect()
}

/// FK the slow, obvious way: `origin_1·motion_1(q_1)·…·origin_n·motion_n(q_n)·tip_offset`, and
/// the frame after each joint.
fn reference_frames(chain: &Chain, q: &[Real]) -> (Vec<Isometry3<Real>>, Isometry3<Real>) {
    let mut t = Isometry3::identity();
    let mut frames = Vec::new();
    for (j, &v) in chain.joints().iter().zip(q) {
        t = t * j.origin * j.motion(v);
        frames.push(t);
    }
    (frames, t * chain.tip_offset())
}

fn max_diff(a: &Isometry3<Real>, b: &Isometry3<Real>) -> Real {
    (a.to_homogeneous() - b.to_homogeneous()).abs().max()
}

proptest! {
    #[test]
    fn fk_and_link_poses_match_the_joint_by_joint_product(
        which in 0..CASE_ROBOTS.len() + 1,
        u in prop::collection::vec(0.0..1.0f64, 6),
    ) {
        let (name, chain) = &CHAINS[which];
        let q = q_in_limits(chain, &u, 0.0);
        let (frames, tip) = reference_frames(chain, &q);
        let fk = chain.fk(&q).unwrap();
        prop_assert!(max_diff(&fk, &tip) < 1e-12, "{}: fk {} vs {}", name, fk, tip);
        prop_assert_eq!(fk, chain.fk_unchecked(&q));
        let mut poses = vec![Isometry3::identity(); chain.links().len()];
        chain.link_poses(&q, &mut poses).unwrap();
        for (l, p) in chain.links().iter().zip(&poses) {
            let expected = match l.segment {
                None => l.offset,
                Some(i) => frames[i] * l.offset,
            };
            prop_assert!(max_diff(p, &expected) < 1e-12, "{}: link {}", name, l.name);
        }
    }
}

/// A chain survives a serde round trip: its derived evaluation data is rebuilt, not lost.
/// (serde_json's default float parsing may be off by one ulp, hence the tolerance.)
#[test]
fn chain_serde_round_trip_keeps_fk() {
    for (name, chain) in CHAINS.iter() {
        let json = serde_json::to_string(chain).unwrap();
        let back: Chain = serde_json::from_str(&json).unwrap();
        assert_eq!(back.joint_names(), chain.joint_names(), "{name}");
        assert_eq!(back.links().len(), chain.links().len(), "{name}");
        let q: Vec<Real> = chain
            .joints()
            .iter()
            .map(|j| j.lower + 0.3 * j.range())
            .collect();
        let err = max_diff(&back.fk(&q).unwrap(), &chain.fk(&q).unwrap());
        assert!(err < 1e-14, "{name}: {err:e}");
    }
}

/// A prismatic joint contributes its axis to the linear rows and nothing to the angular ones.
#[test]
fn prismatic_column_is_pure_translation_along_the_axis() {
    let chain = &CHAINS.last().unwrap().1;
    let q = [0.4, 0.1, -1.0, 0.7];
    let mut jac = Matrix6xX::zeros(4);
    chain.jacobian(&q, &mut jac).unwrap();
    let col = jac.column(1);
    assert!((col.fixed_rows::<3>(0).norm() - 1.0).abs() < 1e-12);
    assert!(col.fixed_rows::<3>(3).norm() < 1e-15);
}
