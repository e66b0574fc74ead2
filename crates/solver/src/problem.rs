//! An IK problem: a chain, a target, the objective weights and optional joint locks.

use modik_kinematics::nalgebra::{
    DMatrix, Isometry3, Matrix6xX, Translation3, UnitQuaternion, Vector3,
};
use modik_kinematics::{Chain, JointKind, Objective, PoseError, pose_error};

use crate::Real;
use crate::error::{Error, Result};

/// Targets farther than this from the base (m) are rejected as input mistakes; the
/// kinematics crate bounds link lengths by the same magnitude.
pub const MAX_TARGET_DISTANCE: Real = 1e6;

/// One IK problem. Borrows the chain, which stays shared and read-only.
///
/// The search runs over the *free* joints (those not locked); every solution is still a
/// full joint vector in chain order.
#[derive(Debug, Clone)]
pub struct Problem<'a> {
    chain: &'a Chain,
    target: Isometry3<Real>,
    position_only: bool,
    objective: Objective,
    /// Full joint vector with locked values in place (free entries are overwritten).
    template: Vec<Real>,
    free: Vec<usize>,
}

impl<'a> Problem<'a> {
    /// Full-pose target (position and orientation) with the weights of eq. 9.
    pub fn new(chain: &'a Chain, target: Isometry3<Real>) -> Result<Problem<'a>> {
        let finite = target.translation.vector.iter().all(|v| v.is_finite())
            && target.rotation.coords.iter().all(|v| v.is_finite());
        if !finite {
            return Err(Error::NonFiniteTarget);
        }
        let distance = target.translation.vector.norm();
        if distance > MAX_TARGET_DISTANCE {
            return Err(Error::TargetTooFar {
                distance,
                limit: MAX_TARGET_DISTANCE,
            });
        }
        Ok(Problem {
            chain,
            objective: Objective::for_target(chain, &target),
            target,
            position_only: false,
            template: chain.mid_configuration(),
            free: (0..chain.dof()).collect(),
        })
    }

    /// Position-only target: w_o = 0, orientation free.
    pub fn position_only(chain: &'a Chain, position: Vector3<Real>) -> Result<Problem<'a>> {
        let mut p = Problem::new(
            chain,
            Isometry3::from_parts(Translation3::from(position), UnitQuaternion::identity()),
        )?;
        p.position_only = true;
        p.objective = Objective::position_only();
        Ok(p)
    }

    /// Holds `joint` at `value` (rad or m); the search runs over the other joints.
    pub fn with_lock(mut self, joint: &str, value: Real) -> Result<Problem<'a>> {
        let i = self
            .chain
            .joint_index(joint)
            .ok_or_else(|| Error::UnknownLockJoint {
                joint: joint.to_string(),
                known: self.chain.joint_names().join(", "),
            })?;
        if !self.free.contains(&i) {
            return Err(Error::LockedTwice {
                joint: joint.to_string(),
                first: self.template[i],
                second: value,
            });
        }
        let j = &self.chain.joints()[i];
        let in_limits = value.is_finite()
            && (j.kind == JointKind::Continuous || (value >= j.lower && value <= j.upper));
        if !in_limits {
            return Err(Error::LockOutOfLimits {
                joint: joint.to_string(),
                value,
                lower: j.lower,
                upper: j.upper,
            });
        }
        self.template[i] = value;
        self.free.retain(|&f| f != i);
        if self.free.is_empty() {
            return Err(Error::AllJointsLocked {
                dof: self.chain.dof(),
            });
        }
        Ok(self)
    }

    /// The same problem (chain, locks, position-only or full pose) for another target of a
    /// checked one: the intermediate targets of a continuation.
    pub(crate) fn retargeted(&self, target: Isometry3<Real>) -> Problem<'a> {
        let mut p = self.clone();
        p.target = target;
        if !self.position_only {
            p.objective = Objective::for_target(self.chain, &target);
        }
        p
    }

    /// The chain.
    #[must_use]
    pub fn chain(&self) -> &'a Chain {
        self.chain
    }

    /// The target pose (identity rotation for position-only targets).
    #[must_use]
    pub fn target(&self) -> &Isometry3<Real> {
        &self.target
    }

    /// Whether the orientation is free.
    #[must_use]
    pub fn is_position_only(&self) -> bool {
        self.position_only
    }

    /// The objective weights (eq. 9).
    #[must_use]
    pub fn objective(&self) -> &Objective {
        &self.objective
    }

    /// Indices (in chain order) of the joints the search runs over.
    #[must_use]
    pub fn free_joints(&self) -> &[usize] {
        &self.free
    }

    /// Locked joints as (index, value).
    #[must_use]
    pub fn locks(&self) -> Vec<(usize, Real)> {
        self.locked().collect()
    }

    /// [`Problem::locks`] without the allocation, for the collector's per-solution loop.
    pub(crate) fn locked(&self) -> impl Iterator<Item = (usize, Real)> + '_ {
        let n = if self.free.len() < self.template.len() {
            self.template.len()
        } else {
            0
        };
        (0..n)
            .filter(|i| !self.free.contains(i))
            .map(|i| (i, self.template[i]))
    }

    /// Dimension of the search space.
    #[must_use]
    pub fn dim(&self) -> usize {
        self.free.len()
    }

    /// Whether the solution set is a continuum: more free joints than task constraints.
    #[must_use]
    pub fn is_redundant(&self) -> bool {
        self.dim() > if self.position_only { 3 } else { 6 }
    }

    /// F_limit = F_obj(T_t, I) (eq. 16).
    #[must_use]
    pub fn f_limit(&self) -> Real {
        self.objective.f_limit(&self.target)
    }

    /// The limit box of the free joints, (lower, upper) in free-joint order (continuous
    /// joints: [-π, π]).
    #[must_use]
    pub fn limits(&self) -> (Vec<Real>, Vec<Real>) {
        let joints = self.chain.joints();
        self.free
            .iter()
            .map(|&i| (joints[i].lower, joints[i].upper))
            .unzip()
    }

    /// A full joint-vector buffer with the locked values set.
    #[must_use]
    pub fn full_buffer(&self) -> Vec<Real> {
        self.template.clone()
    }

    /// Writes the free values `x` into the full vector `full`.
    #[inline]
    pub fn scatter(&self, x: &[Real], full: &mut [Real]) {
        debug_assert_eq!(x.len(), self.free.len());
        for (&i, &v) in self.free.iter().zip(x) {
            full[i] = v;
        }
    }

    /// The free part of a full vector.
    #[must_use]
    pub fn gather(&self, full: &[Real]) -> Vec<Real> {
        self.free.iter().map(|&i| full[i]).collect()
    }

    /// Pose error of `pose` against the target (orientation ignored for position-only).
    #[inline]
    #[must_use]
    pub fn error_of_pose(&self, pose: &Isometry3<Real>) -> PoseError {
        let mut e = pose_error(&self.target, pose);
        if self.position_only {
            e.orientation = 0.0;
        }
        e
    }

    /// Pose error at free values `x`; `full` is scratch of length dof.
    #[inline]
    pub fn error_at(&self, x: &[Real], full: &mut [Real]) -> PoseError {
        self.scatter(x, full);
        self.error_of_pose(&self.chain.fk_unchecked(full))
    }

    /// The free-joint Jacobian at the full joint vector `q`: the geometric Jacobian's rows
    /// (linear velocity of the tip in m/rad, angular velocity; only the 3 linear rows for a
    /// position-only target) and the columns of the free joints.
    #[must_use]
    pub fn free_jacobian(&self, q: &[Real]) -> DMatrix<Real> {
        let mut jac = Matrix6xX::zeros(self.chain.dof());
        let _ = self.chain.jacobian_unchecked(q, &mut jac);
        let rows = if self.position_only { 3 } else { 6 };
        DMatrix::from_fn(rows, self.free.len(), |r, c| jac[(r, self.free[c])])
    }

    /// σ_min: the smallest singular value of [`Problem::free_jacobian`] at `q` (the
    /// min(rows, free joints)-th), 0 at a singular configuration. Relative error ≤ 1e-8
    /// against an SVD, and the SVD's own value below 2e-3 or at a condition number above
    /// 10³ (see [`modik_kinematics::sigma_min`]).
    #[must_use]
    pub fn sigma_min(&self, q: &[Real]) -> Real {
        self.sigma_min_with(q, &mut Matrix6xX::zeros(self.chain.dof()))
    }

    /// [`Problem::sigma_min`] with a Jacobian buffer of dof columns.
    pub(crate) fn sigma_min_with(&self, q: &[Real], jac: &mut Matrix6xX<Real>) -> Real {
        let _ = self.chain.jacobian_unchecked(q, jac);
        self.sigma_min_of(jac)
    }

    /// The Gram matrix of [`Problem::sigma_min`] from the chain's full geometric Jacobian
    /// `jac` ([`modik_kinematics::gram_matrix`]).
    pub(crate) fn gram_of(&self, jac: &Matrix6xX<Real>) -> ([[Real; 6]; 6], usize) {
        let rows = if self.position_only { 3 } else { 6 };
        modik_kinematics::gram_matrix(jac, rows, &self.free)
    }

    /// [`Problem::sigma_min`] from the chain's full geometric Jacobian `jac` at `q`.
    pub(crate) fn sigma_min_of(&self, jac: &Matrix6xX<Real>) -> Real {
        let rows = if self.position_only { 3 } else { 6 };
        modik_kinematics::sigma_min(jac, rows, &self.free)
    }

    /// Objective f (eq. 8) at free values `x`; `full` is scratch of length dof.
    #[inline]
    pub fn fitness_at(&self, x: &[Real], full: &mut [Real]) -> Real {
        let e = self.error_at(x, full);
        self.objective.eval(&e)
    }
}
