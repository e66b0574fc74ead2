//! Forward kinematics and the geometric Jacobian. Nothing here allocates (link poses of
//! chains with more than `MAX_STACK_DOF` joints use one scratch vector).
//!
//! All evaluation runs on the chain's precomputed form (see `compiled.rs`): one rigid
//! product of rotation matrices and one sin/cos per joint.

use nalgebra::{Isometry3, Matrix6xX, Vector3};

use crate::Real;
use crate::chain::Chain;
use crate::compiled::{Frame, then};
use crate::error::{Error, Result};

/// Chains up to this DOF compute link poses without touching the heap.
const MAX_STACK_DOF: usize = 16;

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
        let f = self.compiled.walk(q, |_, _, _| {});
        then(&f, &self.compiled.tip).to_isometry()
    }

    /// Pose of every link of [`Chain::links`] in the base frame, written into `out`
    /// (`out.len()` must be `links().len()`, else [`Error::BufferSize`]).
    pub fn link_poses(&self, q: &[Real], out: &mut [Isometry3<Real>]) -> Result<()> {
        self.check_q(q)?;
        if out.len() != self.links.len() {
            return Err(Error::BufferSize {
                buffer: "link poses",
                expected: self.links.len(),
                got: out.len(),
            });
        }
        let n = self.dof();
        let mut stack = [Frame::IDENTITY; MAX_STACK_DOF];
        let mut heap;
        let frames: &mut [Frame] = if n <= MAX_STACK_DOF {
            &mut stack[..n]
        } else {
            heap = vec![Frame::IDENTITY; n];
            &mut heap
        };
        // links are stored base first, then the path, then fixed descendants in any segment
        // order: keep every joint frame and look them up.
        self.compiled.walk(q, |i, _, after| frames[i] = *after);
        for ((l, offset), o) in self
            .links
            .iter()
            .zip(&self.compiled.links)
            .zip(out.iter_mut())
        {
            *o = match l.segment {
                None => l.offset,
                Some(i) => then(&frames[i], offset).to_isometry(),
            };
        }
        Ok(())
    }

    /// The geometric Jacobian of the tip (6×n, base frame, rows: linear velocity then
    /// angular velocity) written into `jac`; returns the tip pose.
    ///
    /// `jac` must have [`Chain::dof`] columns, else [`Error::BufferSize`].
    pub fn jacobian(&self, q: &[Real], jac: &mut Matrix6xX<Real>) -> Result<Isometry3<Real>> {
        self.check_q(q)?;
        if jac.ncols() != self.dof() {
            return Err(Error::BufferSize {
                buffer: "Jacobian columns",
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
        let f = self.compiled.walk(q, |i, before, _| {
            // the joint axis in the base frame, and its origin parked in the linear rows
            // until the tip position is known
            let mut col = jac.column_mut(i);
            col.fixed_rows_mut::<3>(0).copy_from(&before.t);
            col.fixed_rows_mut::<3>(3).copy_from(&before.z_axis());
        });
        let tip = then(&f, &self.compiled.tip);
        for (i, j) in self.compiled.joints.iter().enumerate() {
            let mut col = jac.column_mut(i);
            let z: Vector3<Real> = col.fixed_rows::<3>(3).into_owned();
            if j.prismatic {
                col.fixed_rows_mut::<3>(0).copy_from(&z);
                col.fixed_rows_mut::<3>(3).fill(0.0);
            } else {
                let p: Vector3<Real> = col.fixed_rows::<3>(0).into_owned();
                col.fixed_rows_mut::<3>(0).copy_from(&z.cross(&(tip.t - p)));
            }
        }
        tip.to_isometry()
    }
}
