//! The IK cache key: an exact, normalised description of a chain's kinematics.
//!
//! Two chains have the same forward kinematics for every joint vector when their joint
//! screws and their tip pose at q = 0 agree (the product-of-exponentials form
//! `T(q) = e^{ξ₁q₁}···e^{ξₙqₙ}·M`). The key stores, per joint, its kind, limits, unit axis
//! direction ω in the base frame and — for rotations — the point of the axis line closest
//! to the base origin (a point on the line that does not depend on where the URDF put the
//! joint frame), then M; every number is rounded to [`KEY_RESOLUTION`]. So assemblies that
//! differ in clocking symmetries, in where along a rotation axis a link sits, or in
//! geometry only, share one key; the cache solves each key once per task point.
//!
//! The IK is solved on the *canonical chain* built from the key itself
//! ([`ChainKey::canonical_chain`]), so a key's solutions depend on the key alone — not on
//! which assembly met it first, the thread, the shard or the resume point.

use std::f64::consts::TAU;

use modik_kinematics::nalgebra::{
    Isometry3, Matrix3, Rotation3, Translation3, Unit, UnitQuaternion, Vector3,
};
use modik_kinematics::{Chain, Joint, JointKind};
use sha2::{Digest, Sha256};

use crate::Real;

/// Resolution of the key's numbers: metres, radians and direction cosines are rounded to
/// integer multiples of this.
pub const KEY_RESOLUTION: Real = 1e-9;

/// Numbers per joint in the key: kind, lower, upper, ω (3), point (3).
const PER_JOINT: usize = 9;

/// The normalised kinematics of a chain (see the module docs). Equality is exact equality
/// of the rounded numbers.
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
pub struct ChainKey {
    words: Box<[i64]>,
}

fn quantise(x: Real) -> i64 {
    // |x| ≤ 1e6 (MAX_MAGNITUDE) → |x / 1e-9| ≤ 1e15 < 2⁶³
    (x / KEY_RESOLUTION).round() as i64
}

fn value(w: i64) -> Real {
    w as Real * KEY_RESOLUTION
}

fn kind_code(k: JointKind) -> i64 {
    match k {
        JointKind::Revolute => 0,
        JointKind::Continuous => 1,
        JointKind::Prismatic => 2,
    }
}

impl ChainKey {
    /// The key of `chain`.
    #[must_use]
    pub fn of(chain: &Chain) -> ChainKey {
        ChainKey::with_tip_turn(chain, false).0
    }

    /// The key of `chain` with the tip turned about the last joint's axis line to a
    /// canonical angle, and the turn δ: `chain`'s FK at q is the key's at q with `q_n − δ`,
    /// so a solution `q` of the key's chain is one of `chain` with `q_n + δ`. Only for a
    /// rotational last joint with a full turn of range (any `q_n + δ` has an in-range
    /// value); otherwise the key of [`ChainKey::of`] and δ = 0. Assemblies that differ in
    /// the clocking of a tool (or of link modules) mounted along the last joint's axis then
    /// share a key.
    pub(crate) fn of_tip_turned(chain: &Chain) -> (ChainKey, Real) {
        ChainKey::with_tip_turn(chain, true)
    }

    fn with_tip_turn(chain: &Chain, turn: bool) -> (ChainKey, Real) {
        let mut words = Vec::with_capacity(PER_JOINT * chain.dof() + 12);
        let mut last_axis = None;
        // q = 0: every joint motion is the identity, the frames are the origins' product
        let mut frame = Isometry3::identity();
        for j in chain.joints() {
            frame *= j.origin;
            let w = frame.rotation * j.axis.into_inner();
            let p = match j.kind {
                JointKind::Prismatic => Vector3::zeros(),
                _ => {
                    let o = frame.translation.vector;
                    o - w * w.dot(&o)
                }
            };
            words.push(kind_code(j.kind));
            words.push(quantise(j.lower));
            words.push(quantise(j.upper));
            words.extend(w.iter().map(|&x| quantise(x)));
            words.extend(p.iter().map(|&x| quantise(x)));
            let full_turn = j.kind == JointKind::Continuous
                || (j.kind == JointKind::Revolute && j.upper - j.lower >= TAU);
            last_axis = full_turn.then_some((w, p));
        }
        let mut m = frame * chain.tip_offset();
        let mut delta = 0.0;
        if let (true, Some((w, p))) = (turn, last_axis) {
            delta = canonical_turn(&m, &w, &p);
            let r = UnitQuaternion::from_axis_angle(&Unit::new_unchecked(w), delta);
            m = Isometry3::from_parts(
                Translation3::from(r * (m.translation.vector - p) + p),
                r * m.rotation,
            );
        }
        let r = m.rotation.to_rotation_matrix();
        words.extend(r.matrix().iter().map(|&x| quantise(x)));
        words.extend(m.translation.vector.iter().map(|&x| quantise(x)));
        (
            ChainKey {
                words: words.into_boxed_slice(),
            },
            delta,
        )
    }

    /// Number of joints.
    #[must_use]
    pub fn dof(&self) -> usize {
        (self.words.len() - 12) / PER_JOINT
    }

    /// A stable 64-bit identity of the key (the first 8 bytes of its SHA-256): the "KC
    /// identity" in the per-point seeds, the same on every machine and run.
    #[must_use]
    pub fn id(&self) -> u64 {
        let mut h = Sha256::new();
        for w in &self.words {
            h.update(w.to_le_bytes());
        }
        let d = h.finalize();
        u64::from_le_bytes(d[..8].try_into().expect("SHA-256 has 32 bytes"))
    }

    /// The chain whose kinematics the key describes: joint frames at the axis points with
    /// the base's orientation, so that FK is exactly the product of exponentials of the
    /// key's screws. Joints are named `q1`, `q2`, … .
    #[must_use]
    pub fn canonical_chain(&self) -> Chain {
        let n = self.dof();
        let mut joints = Vec::with_capacity(n);
        let mut prev = Vector3::zeros();
        for i in 0..n {
            let w = &self.words[PER_JOINT * i..PER_JOINT * (i + 1)];
            let kind = match w[0] {
                0 => JointKind::Revolute,
                1 => JointKind::Continuous,
                _ => JointKind::Prismatic,
            };
            let axis = Unit::new_normalize(Vector3::new(value(w[3]), value(w[4]), value(w[5])));
            let p = Vector3::new(value(w[6]), value(w[7]), value(w[8]));
            // prismatic joints carry no point: keep the frame where it is
            let p = if kind == JointKind::Prismatic {
                prev
            } else {
                p
            };
            joints.push(Joint {
                name: format!("q{}", i + 1),
                kind,
                axis,
                origin: Isometry3::from_parts(
                    Translation3::from(p - prev),
                    UnitQuaternion::identity(),
                ),
                lower: value(w[1]),
                upper: value(w[2]),
                effort: 0.0,
                velocity: 0.0,
                child_link: format!("l{}", i + 1),
            });
            prev = p;
        }
        let t = &self.words[PER_JOINT * n..];
        let r = Matrix3::from_iterator(t[..9].iter().map(|&x| value(x)));
        let rot = UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(r));
        let rot = UnitQuaternion::new_normalize(rot.into_inner());
        let m = Isometry3::from_parts(
            Translation3::new(value(t[9]), value(t[10]), value(t[11])),
            rot,
        );
        let tip = Isometry3::from_parts(Translation3::from(-prev), UnitQuaternion::identity()) * m;
        Chain::from_parts("canonical", "base", "tip", joints, tip, Vec::new())
    }
}

/// The turn δ about the line (ω = `w`, through `p`) that brings the tip pose `m` to its
/// canonical angle: the part of the tip offset from the line (or, for a tip on the line, of
/// the tip's x or y axis) perpendicular to ω turned onto a fixed direction `u ⊥ ω`.
fn canonical_turn(m: &Isometry3<Real>, w: &Vector3<Real>, p: &Vector3<Real>) -> Real {
    let perp = |v: Vector3<Real>| v - w * w.dot(&v);
    // u: ω × the coordinate axis least aligned with ω (never parallel to it)
    let least = (0..3)
        .min_by(|&a, &b| w[a].abs().total_cmp(&w[b].abs()))
        .expect("three axes");
    let u = w.cross(&Vector3::ith(least, 1.0)).normalize();
    let v = [
        perp(m.translation.vector - p),
        perp(m.rotation * Vector3::x()),
        perp(m.rotation * Vector3::y()),
    ]
    .into_iter()
    .find(|v| v.norm() > 1e-6)
    .expect("the tip's x and y axes cannot both be parallel to ω");
    -w.dot(&u.cross(&v)).atan2(u.dot(&v))
}

/// The seed of (key, task point) in a run with seed `seed`: a hash of the three, so a
/// point's IK does not depend on the order, thread, shard or resume point that reached it.
#[must_use]
pub fn point_seed(seed: u64, key_id: u64, point: u32) -> u64 {
    let mut h = Sha256::new();
    h.update(b"modik-sweep point seed");
    h.update(seed.to_le_bytes());
    h.update(key_id.to_le_bytes());
    h.update(point.to_le_bytes());
    let d = h.finalize();
    u64::from_le_bytes(d[..8].try_into().expect("SHA-256 has 32 bytes"))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Three joints (revolute, revolute, prismatic) with rotated origins and a rotated tool,
    /// written from a table rather than by hand.
    fn urdf() -> String {
        let joints = [
            ("revolute", "0 0 0.3", "0.1 0 0", "0 0 1", "-3", "3"),
            ("revolute", "0.1 0.2 0.4", "0 0.5 0.2", "0 1 0", "-2", "2"),
            ("prismatic", "0.3 0 0", "0 0 0.4", "1 0 0", "0", "0.5"),
        ];
        let mut s = String::from(r#"<robot name="r"><link name="l0"/>"#);
        for (i, (kind, xyz, rpy, axis, lo, hi)) in joints.iter().enumerate() {
            s += &format!(
                r#"<link name="l{n}"/><joint name="j{n}" type="{kind}"><parent link="l{i}"/>
                <child link="l{n}"/><origin xyz="{xyz}" rpy="{rpy}"/><axis xyz="{axis}"/>
                <limit lower="{lo}" upper="{hi}" effort="1" velocity="1"/></joint>"#,
                n = i + 1
            );
        }
        s + r#"<link name="t"/><joint name="t" type="fixed"><parent link="l3"/><child link="t"/>
          <origin xyz="0.05 0.1 0.2" rpy="0.3 0.2 0.1"/></joint></robot>"#
    }

    #[test]
    fn canonical_chain_has_the_same_fk_and_key() {
        let chain = Chain::from_urdf_str(&urdf(), None, None).unwrap();
        let key = ChainKey::of(&chain);
        let canon = key.canonical_chain();
        assert_eq!(ChainKey::of(&canon), key);
        for q in [[0.0, 0.0, 0.0], [0.4, -1.2, 0.3], [2.9, 1.9, 0.01]] {
            let a = chain.fk(&q).unwrap();
            let b = canon.fk(&q).unwrap();
            assert!((a.translation.vector - b.translation.vector).norm() < 1e-8);
            assert!(a.rotation.angle_to(&b.rotation) < 1e-8);
        }
    }

    fn two_joints(z1: f64, z2: f64, upper2: f64) -> Chain {
        Chain::from_urdf_str(
            &format!(
                r#"<robot name="r"><link name="b"/><link name="l1"/><link name="l2"/>
                <joint name="j1" type="revolute"><parent link="b"/><child link="l1"/>
                  <origin xyz="0 0 {z1}"/><axis xyz="0 0 1"/>
                  <limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
                <joint name="j2" type="revolute"><parent link="l1"/><child link="l2"/>
                  <origin xyz="0.2 0 {z2}"/><axis xyz="0 1 0"/>
                  <limit lower="-2" upper="{upper2}" effort="1" velocity="1"/></joint></robot>"#
            ),
            None,
            None,
        )
        .unwrap()
    }

    #[test]
    fn sliding_a_frame_along_its_rotation_axis_keeps_the_key() {
        // j1 turns about z: its frame at z = 0.3 or 0.1 (j2 placed back at z = 0.7) is the
        // same kinematics, as two link modules swapped around a rot module are
        let a = two_joints(0.3, 0.4, 2.0);
        let b = two_joints(0.1, 0.6, 2.0);
        assert_eq!(ChainKey::of(&a), ChainKey::of(&b));
        assert_eq!(ChainKey::of(&a).id(), ChainKey::of(&b).id());
        // j2 elsewhere, or other limits: another key
        assert_ne!(ChainKey::of(&a), ChainKey::of(&two_joints(0.3, 0.5, 2.0)));
        let c = two_joints(0.3, 0.4, 2.5);
        assert_ne!(ChainKey::of(&a), ChainKey::of(&c));
        assert_ne!(ChainKey::of(&a).id(), ChainKey::of(&c).id());
    }

    /// Two revolute joints (the last over a full turn, about its z) and a tool turned by
    /// `turn` about that z, `off` m off that axis (0: the tool frame's origin on it).
    fn turned_tool(turn: Real, off: Real) -> Chain {
        let tool = Isometry3::rotation(Vector3::z() * turn)
            * Isometry3::from_parts(
                Translation3::new(off, off / 2.0, 0.2),
                UnitQuaternion::from_euler_angles(0.3, -0.2, 0.4),
            );
        let (r, p, y) = tool.rotation.euler_angles();
        let t = tool.translation.vector;
        Chain::from_urdf_str(
            &format!(
                r#"<robot name="r"><link name="b"/><link name="l1"/><link name="l2"/>
                <link name="t"/>
                <joint name="j1" type="revolute"><parent link="b"/><child link="l1"/>
                  <origin xyz="0 0 0.3"/><axis xyz="0 1 0"/>
                  <limit lower="-2" upper="2" effort="1" velocity="1"/></joint>
                <joint name="j2" type="revolute"><parent link="l1"/><child link="l2"/>
                  <origin xyz="0.2 0 0.4" rpy="0.5 0 0"/><axis xyz="0 0 1"/>
                  <limit lower="-3.14159265359" upper="3.14159265359" effort="1" velocity="1"/>
                </joint>
                <joint name="t" type="fixed"><parent link="l2"/><child link="t"/>
                  <origin xyz="{} {} {}" rpy="{r} {p} {y}"/></joint></robot>"#,
                t.x, t.y, t.z
            ),
            None,
            None,
        )
        .unwrap()
    }

    #[test]
    fn a_tool_turned_about_the_last_axis_shares_the_turned_key() {
        for off in [0.1, 0.0] {
            let (key, _) = ChainKey::of_tip_turned(&turned_tool(0.0, off));
            let canon = key.canonical_chain();
            for turn in [0.7, 2.0, -2.5, 3.1] {
                let chain = turned_tool(turn, off);
                assert_ne!(ChainKey::of(&chain), ChainKey::of(&turned_tool(0.0, off)));
                let (k, delta) = ChainKey::of_tip_turned(&chain);
                assert_eq!(k, key, "turn {turn} off {off}");
                // the key's chain at q is the KC at q with the last angle plus δ
                for q in [[0.3, -1.0], [-1.5, 2.9], [1.9, -3.0]] {
                    let a = canon.fk(&q).unwrap();
                    let b = chain.fk(&[q[0], q[1] + delta]).unwrap();
                    assert!((a.translation.vector - b.translation.vector).norm() < 1e-9);
                    assert!(
                        a.rotation.angle_to(&b.rotation) < 1e-9,
                        "turn {turn} q {q:?}"
                    );
                }
            }
        }
        // a last joint without a full turn keeps the tool where it is
        let narrow = two_joints(0.3, 0.4, 2.0);
        assert_eq!(
            ChainKey::of_tip_turned(&narrow),
            (ChainKey::of(&narrow), 0.0)
        );
    }

    #[test]
    fn point_seeds_differ_by_each_argument() {
        let s = point_seed(1, 2, 3);
        assert_ne!(s, point_seed(2, 2, 3));
        assert_ne!(s, point_seed(1, 3, 3));
        assert_ne!(s, point_seed(1, 2, 4));
        assert_eq!(s, point_seed(1, 2, 3));
    }
}
