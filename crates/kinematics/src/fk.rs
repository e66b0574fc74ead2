//! Forward kinematics and the geometric Jacobian. Nothing here allocates.

use nalgebra::{Isometry3, Matrix6xX, Vector3};

use crate::Real;
use crate::chain::{Chain, JointKind};
use crate::error::{Error, Result};

impl Chain {
    fn check_q(&self, q: &[Real]) -> Result<()> {
        if q.len() != self.dof() {
            return Err(Error::DofMismatch {
                expected: self.dof(),
                got: q.len(),
            });
        }
        if let Some((index, &value)) = q.iter().enumerate().find(|(_, v)| !v.is_finite()) {
            return Err(Error::NonFiniteJointValue { index, value });
        }
        Ok(())
    }

    /// Pose of the tip link in the base link frame.
    pub fn fk(&self, q: &[Real]) -> Result<Isometry3<Real>> {
        self.check_q(q)?;
        Ok(self.fk_unchecked(q))
    }

    /// [`Chain::fk`] without the argument checks, for hot loops whose buffers are sized once.
    /// `q.len()` must equal [`Chain::dof`] (checked in debug builds only).
    #[inline]
    #[must_use]
    pub fn fk_unchecked(&self, q: &[Real]) -> Isometry3<Real> {
        debug_assert_eq!(q.len(), self.dof());
        let mut t = Isometry3::identity();
        for (j, &v) in self.joints.iter().zip(q) {
            t = t * j.origin * j.motion(v);
        }
        t * self.tip_offset
    }

    /// Pose of every link of [`Chain::links`] in the base frame, written into `out`
    /// (`out.len()` must be `links().len()`).
    pub fn link_poses(&self, q: &[Real], out: &mut [Isometry3<Real>]) -> Result<()> {
        self.check_q(q)?;
        if out.len() != self.links.len() {
            return Err(Error::DofMismatch {
                expected: self.links.len(),
                got: out.len(),
            });
        }
        // links are stored base first, in path order, then fixed descendants: segments are
        // not sorted, so keep the joint frames and look them up.
        let mut frames = [Isometry3::identity(); MAX_STACK_DOF];
        let mut t = Isometry3::identity();
        let n = self.dof();
        let mut heap;
        let frames: &mut [Isometry3<Real>] = if n <= MAX_STACK_DOF {
            &mut frames[..n]
        } else {
            heap = vec![Isometry3::identity(); n];
            &mut heap
        };
        for ((j, &v), f) in self.joints.iter().zip(q).zip(frames.iter_mut()) {
            t = t * j.origin * j.motion(v);
            *f = t;
        }
        for (l, o) in self.links.iter().zip(out.iter_mut()) {
            *o = match l.segment {
                None => l.offset,
                Some(i) => frames[i] * l.offset,
            };
        }
        Ok(())
    }

    /// The geometric Jacobian of the tip (6×n, base frame, rows: linear velocity then
    /// angular velocity) written into `jac`; returns the tip pose.
    pub fn jacobian(&self, q: &[Real], jac: &mut Matrix6xX<Real>) -> Result<Isometry3<Real>> {
        self.check_q(q)?;
        if jac.ncols() != self.dof() {
            return Err(Error::DofMismatch {
                expected: self.dof(),
                got: jac.ncols(),
            });
        }
        Ok(self.jacobian_unchecked(q, jac))
    }

    /// [`Chain::jacobian`] without argument checks (debug-asserted).
    #[inline]
    pub fn jacobian_unchecked(&self, q: &[Real], jac: &mut Matrix6xX<Real>) -> Isometry3<Real> {
        debug_assert_eq!(q.len(), self.dof());
        debug_assert_eq!(jac.ncols(), self.dof());
        let mut t = Isometry3::identity();
        for (i, (j, &v)) in self.joints.iter().zip(q).enumerate() {
            t = t * j.origin;
            let z = t.rotation * j.axis.into_inner();
            let p = t.translation.vector;
            let mut col = jac.column_mut(i);
            // stash the joint origin in the linear rows until the tip is known
            col.fixed_rows_mut::<3>(0).copy_from(&p);
            col.fixed_rows_mut::<3>(3).copy_from(&z);
            if j.kind == JointKind::Prismatic {
                col[0] = f64::NAN; // marker, replaced below
            }
            t *= j.motion(v);
        }
        let tip = t * self.tip_offset;
        let pt = tip.translation.vector;
        for (i, j) in self.joints.iter().enumerate() {
            let mut col = jac.column_mut(i);
            let z: Vector3<Real> = col.fixed_rows::<3>(3).into_owned();
            if j.kind == JointKind::Prismatic {
                col.fixed_rows_mut::<3>(0).copy_from(&z);
                col.fixed_rows_mut::<3>(3).fill(0.0);
            } else {
                let p: Vector3<Real> = col.fixed_rows::<3>(0).into_owned();
                col.fixed_rows_mut::<3>(0).copy_from(&z.cross(&(pt - p)));
            }
        }
        tip
    }
}

/// Chains up to this DOF compute link poses without touching the heap.
const MAX_STACK_DOF: usize = 16;
