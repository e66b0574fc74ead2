//! The chain rewritten for fast evaluation: rotation matrices instead of quaternions, and
//! every joint turned into a motion about (or along) its local z axis.
//!
//! For joint `i` with unit axis `a_i` pick a rotation `A_i` with `A_i·e_z = a_i`. Then
//! `Rot(a_i, q) = A_i·Rz(q)·A_iᵀ`, and the frames `F'_i = F_i·A_i` satisfy
//! `F'_i = F'_{i-1}·O'_i·Rz(q_i)` with `O'_i = A_{i-1}ᵀ·O_i·A_i`. So FK needs one rigid
//! product and one sin/cos per joint, and `Rz` only mixes two columns. For axis-aligned axes
//! `A_i` is a signed permutation, so no rounding enters.

use nalgebra::{Isometry3, Matrix3, Quaternion, Translation3, UnitQuaternion, Vector3};

use crate::Real;
use crate::joint::{Joint, JointKind, LinkFrame};

/// A rigid transform as a rotation matrix and a translation: `x ↦ r·x + t`. Cheaper to
/// apply and compose than a quaternion isometry, so FK and the closed-form solvers work in
/// it.
///
/// ```
/// use modik_kinematics::Frame;
/// use modik_kinematics::nalgebra::{Isometry3, Vector3};
/// let a = Frame::from_isometry(&Isometry3::new(Vector3::new(0.1, 0.2, 0.3), Vector3::z() * 0.5));
/// let x = Vector3::new(1.0, 2.0, 3.0);
/// assert!((a.inverse().apply(&a.apply(&x)) - x).norm() < 1e-15);
/// assert!((a.mul(&a.inverse()).t).norm() < 1e-15);
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Frame {
    /// The rotation matrix.
    pub r: Matrix3<Real>,
    /// The translation.
    pub t: Vector3<Real>,
}

impl Frame {
    /// The identity transform.
    pub const IDENTITY: Frame = Frame {
        r: Matrix3::new(1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0),
        t: Vector3::new(0.0, 0.0, 0.0),
    };

    /// The transform of an isometry.
    #[must_use]
    pub fn from_isometry(iso: &Isometry3<Real>) -> Frame {
        Frame {
            r: iso.rotation.to_rotation_matrix().into_inner(),
            t: iso.translation.vector,
        }
    }

    /// This transform as an isometry (the rotation as a unit quaternion).
    #[inline]
    #[must_use]
    pub fn to_isometry(self) -> Isometry3<Real> {
        Isometry3::from_parts(Translation3::from(self.t), quaternion_of(&self.r))
    }

    /// The composition `self · o` (first `o`, then `self`).
    #[inline(always)]
    #[must_use]
    pub fn mul(&self, o: &Frame) -> Frame {
        Frame {
            r: self.r * o.r,
            t: self.t + self.r * o.t,
        }
    }

    /// The image `r·x + t` of a point.
    #[inline]
    #[must_use]
    pub fn apply(&self, x: &Vector3<Real>) -> Vector3<Real> {
        self.r * x + self.t
    }

    /// The inverse transform (`rᵀ`, `−rᵀ·t`).
    #[inline]
    #[must_use]
    pub fn inverse(&self) -> Frame {
        let rt = self.r.transpose();
        Frame {
            r: rt,
            t: -(rt * self.t),
        }
    }

    /// `self · Rz(angle)` given `(sin, cos)` of the angle: only columns 0 and 1 change.
    #[inline(always)]
    pub(crate) fn rotate_z(&mut self, s: Real, c: Real) {
        let x = self.r.column(0).into_owned();
        let y = self.r.column(1).into_owned();
        self.r.set_column(0, &(x * c + y * s));
        self.r.set_column(1, &(y * c - x * s));
    }

    /// `self · Tz(d)`.
    #[inline(always)]
    pub(crate) fn translate_z(&mut self, d: Real) {
        self.t += self.r.column(2) * d;
    }

    #[inline(always)]
    pub(crate) fn z_axis(&self) -> Vector3<Real> {
        self.r.column(2).into_owned()
    }

    /// This frame moved by joint value `q` about or along its z axis.
    #[inline(always)]
    pub(crate) fn apply_motion(&mut self, prismatic: bool, q: Real) {
        if prismatic {
            self.translate_z(q);
        } else {
            let (s, c) = crate::sin_cos(q);
            self.rotate_z(s, c);
        }
    }
}

/// The unit quaternion of a rotation matrix: nalgebra's `from_rotation_matrix` (w from the
/// trace when it is positive, else the component of the largest diagonal entry, so the
/// square root never takes a small argument) with one reciprocal instead of three divisions.
#[inline]
fn quaternion_of(m: &Matrix3<Real>) -> UnitQuaternion<Real> {
    let (m00, m11, m22) = (m[(0, 0)], m[(1, 1)], m[(2, 2)]);
    let tr = m00 + m11 + m22;
    let q = if tr > 0.0 {
        let s = (tr + 1.0).sqrt() * 2.0;
        let inv = 1.0 / s;
        Quaternion::new(
            0.25 * s,
            (m[(2, 1)] - m[(1, 2)]) * inv,
            (m[(0, 2)] - m[(2, 0)]) * inv,
            (m[(1, 0)] - m[(0, 1)]) * inv,
        )
    } else if m00 > m11 && m00 > m22 {
        let s = (1.0 + m00 - m11 - m22).sqrt() * 2.0;
        let inv = 1.0 / s;
        Quaternion::new(
            (m[(2, 1)] - m[(1, 2)]) * inv,
            0.25 * s,
            (m[(0, 1)] + m[(1, 0)]) * inv,
            (m[(0, 2)] + m[(2, 0)]) * inv,
        )
    } else if m11 > m22 {
        let s = (1.0 + m11 - m00 - m22).sqrt() * 2.0;
        let inv = 1.0 / s;
        Quaternion::new(
            (m[(0, 2)] - m[(2, 0)]) * inv,
            (m[(0, 1)] + m[(1, 0)]) * inv,
            0.25 * s,
            (m[(1, 2)] + m[(2, 1)]) * inv,
        )
    } else {
        let s = (1.0 + m22 - m00 - m11).sqrt() * 2.0;
        let inv = 1.0 / s;
        Quaternion::new(
            (m[(1, 0)] - m[(0, 1)]) * inv,
            (m[(0, 2)] + m[(2, 0)]) * inv,
            (m[(1, 2)] + m[(2, 1)]) * inv,
            0.25 * s,
        )
    };
    UnitQuaternion::new_unchecked(q)
}

/// A rotation taking `e_z` to the unit vector `a`: the columns are an orthonormal basis
/// `(x, a × x, a)` with `x` built from the coordinate axis least aligned with `a`.
fn basis_with_z(a: &Vector3<Real>) -> Matrix3<Real> {
    let k = a.iamin();
    let e = Vector3::ith(k, 1.0);
    let x = (e - a * a.dot(&e)).normalize();
    let y = a.cross(&x);
    Matrix3::from_columns(&[x, y, *a])
}

/// A rotation that permutes and negates axes: column `c` of `R·P` is `sign[c]·R[:, col[c]]`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct SignedPermutation {
    col: [usize; 3],
    sign: [Real; 3],
}

/// Entries this close to 0 or ±1 count as exact when recognising a signed permutation: the
/// noise of `cos(π/2)` and of the quaternion round trip is ~1e-16, while a deliberately
/// inexact angle such as `1.57079632679` is off by 5e-12 and stays a general rotation.
const EXACT_TOL: Real = 1e-14;

impl SignedPermutation {
    /// Recognises rotations made of quarter turns (the joint frames of DH-style and modular
    /// robots); returns the snapped exact matrix too.
    fn recognise(m: &Matrix3<Real>) -> Option<(SignedPermutation, Matrix3<Real>)> {
        let mut col = [0; 3];
        let mut sign = [0.0; 3];
        let mut exact = Matrix3::zeros();
        let mut rows_used = [false; 3];
        for c in 0..3 {
            let mut found = None;
            for k in 0..3 {
                let v = m[(k, c)];
                if (v.abs() - 1.0).abs() <= EXACT_TOL {
                    found = Some((k, v.signum()));
                } else if v.abs() > EXACT_TOL {
                    return None;
                }
            }
            let (k, sg) = found?;
            if std::mem::replace(&mut rows_used[k], true) {
                return None;
            }
            col[c] = k;
            sign[c] = sg;
            exact[(k, c)] = sg;
        }
        Some((SignedPermutation { col, sign }, exact))
    }
}

/// One joint of the compiled chain.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct CompiledJoint {
    /// `O'_i = A_{i-1}ᵀ·O_i·A_i`.
    pub(crate) origin: Frame,
    /// `Some` when the rotation of `origin` is a signed permutation: then `f·origin` needs no
    /// rotation product.
    pub(crate) quarter_turns: Option<SignedPermutation>,
    pub(crate) prismatic: bool,
}

impl CompiledJoint {
    /// `f·origin`.
    #[inline(always)]
    pub(crate) fn after(&self, f: &Frame) -> Frame {
        let t = f.t + f.r * self.origin.t;
        match &self.quarter_turns {
            Some(p) => {
                let c = |i: usize| f.r.column(p.col[i]) * p.sign[i];
                Frame {
                    r: Matrix3::from_columns(&[c(0), c(1), c(2)]),
                    t,
                }
            }
            None => Frame {
                r: f.r * self.origin.r,
                t,
            },
        }
    }
}

/// Precomputed evaluation data of a [`Chain`](crate::Chain); derived from its public fields.
///
/// Offsets that are exactly the identity (tool frames at the last joint, path links) are
/// `None`, so evaluation skips their products.
#[derive(Clone, PartialEq)]
pub(crate) struct Compiled {
    pub(crate) joints: Vec<CompiledJoint>,
    /// `A_{n-1}ᵀ·tip_offset`.
    pub(crate) tip: Option<Frame>,
    /// Per [`LinkFrame`]: `A_iᵀ·offset` for segment `i`, the offset itself for the base.
    pub(crate) links: Vec<Option<Frame>>,
}

/// `f·offset`, skipping an identity offset.
#[inline(always)]
pub(crate) fn then(f: &Frame, offset: &Option<Frame>) -> Frame {
    match offset {
        Some(o) => f.mul(o),
        None => *f,
    }
}

impl Compiled {
    /// Runs FK over the joints, calling `visit(i, before, after)` with joint `i`'s frame
    /// before and after its motion; returns the last joint's moved frame (identity for no
    /// joints).
    #[inline(always)]
    pub(crate) fn walk(&self, q: &[Real], mut visit: impl FnMut(usize, &Frame, &Frame)) -> Frame {
        let mut f = Frame::IDENTITY;
        for (i, (j, &v)) in self.joints.iter().zip(q).enumerate() {
            // the base frame is the identity: start from the first origin, not a product
            let before = if i == 0 { j.origin } else { j.after(&f) };
            f = before;
            f.apply_motion(j.prismatic, v);
            visit(i, &before, &f);
        }
        f
    }
}

impl std::fmt::Debug for Compiled {
    // derived data: printing it again would only repeat the chain in another form
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Compiled").finish_non_exhaustive()
    }
}

impl Compiled {
    pub(crate) fn new(joints: &[Joint], tip_offset: &Isometry3<Real>, links: &[LinkFrame]) -> Self {
        let bases: Vec<Matrix3<Real>> = joints
            .iter()
            .map(|j| basis_with_z(&j.axis.into_inner()))
            .collect();
        let mut prev_t = Matrix3::identity();
        let compiled_joints = joints
            .iter()
            .zip(&bases)
            .map(|(j, a)| {
                let o = Frame::from_isometry(&j.origin);
                let mut origin = Frame {
                    r: prev_t * o.r * a,
                    t: prev_t * o.t,
                };
                prev_t = a.transpose();
                let quarter_turns = SignedPermutation::recognise(&origin.r).map(|(p, exact)| {
                    origin.r = exact;
                    p
                });
                CompiledJoint {
                    origin,
                    quarter_turns,
                    prismatic: j.kind == JointKind::Prismatic,
                }
            })
            .collect();
        let undo = |seg: Option<usize>, f: Frame| match seg.and_then(|i| bases.get(i)) {
            Some(a) => Frame {
                r: a.transpose() * f.r,
                t: a.transpose() * f.t,
            },
            None => f,
        };
        let non_identity = |f: Frame| (f != Frame::IDENTITY).then_some(f);
        let tip = non_identity(undo(
            joints.len().checked_sub(1),
            Frame::from_isometry(tip_offset),
        ));
        let links = links
            .iter()
            .map(|l| non_identity(undo(l.segment, Frame::from_isometry(&l.offset))))
            .collect();
        Compiled {
            joints: compiled_joints,
            tip,
            links,
        }
    }
}

#[cfg(test)]
mod tests {
    use crate::Chain;

    #[test]
    fn quarter_turn_origins_are_recognised_and_others_not() {
        let urdf = r#"<robot name="q"><link name="b"/><link name="l1"/><link name="l2"/>
          <link name="l3"/><link name="l4"/>
          <joint name="j1" type="revolute"><parent link="b"/><child link="l1"/>
            <origin xyz="0 0 0.1" rpy="1.5707963267948966 0 0"/><axis xyz="0 0 1"/>
            <limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
          <joint name="j2" type="revolute"><parent link="l1"/><child link="l2"/>
            <origin xyz="0.2 0 0" rpy="-1.5707963267948966 0 3.141592653589793"/>
            <axis xyz="0 -1 0"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
          <joint name="j3" type="revolute"><parent link="l2"/><child link="l3"/>
            <origin xyz="0 0 0" rpy="0 1.57079632679 0"/><axis xyz="0 0 1"/>
            <limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
          <joint name="j4" type="revolute"><parent link="l3"/><child link="l4"/>
            <origin xyz="0 0 0" rpy="0 0 0.3"/><axis xyz="0 0 1"/>
            <limit lower="-1" upper="1" effort="1" velocity="1"/></joint></robot>"#;
        let chain = Chain::from_urdf_str(urdf, None, None).unwrap();
        let kinds: Vec<bool> = chain
            .compiled
            .joints
            .iter()
            .map(|j| j.quarter_turns.is_some())
            .collect();
        assert_eq!(kinds, [true, true, false, false]);
    }
}
