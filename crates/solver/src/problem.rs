//! An IK problem: a chain, a target, the objective weights and optional joint locks.

use modik_kinematics::nalgebra::{
    DMatrix, Isometry3, Matrix6xX, Translation3, Unit, UnitQuaternion, Vector3,
};
use modik_kinematics::{Chain, JointKind, Objective, PoseError, pose_error};

use crate::Real;
use crate::error::{Error, Result};

/// Targets farther than this from the base (m) are rejected as input mistakes; the
/// kinematics crate bounds link lengths by the same magnitude.
pub const MAX_TARGET_DISTANCE: Real = 1e6;

/// The tool axis of an axis target ([`Problem::axis`]).
#[derive(Debug, Clone, Copy)]
struct ToolAxis {
    /// In the tip frame.
    tool: Unit<Vector3<Real>>,
    /// In the base frame.
    target: Unit<Vector3<Real>>,
    /// Two unit normals of `target`, normal to each other: the directions of the
    /// orientation constraints.
    normal: [Vector3<Real>; 2],
}

impl ToolAxis {
    fn new(tool: Unit<Vector3<Real>>, target: Unit<Vector3<Real>>) -> ToolAxis {
        // the coordinate axis farthest from `target` gives a well-conditioned normal
        let away = if target.x.abs() < 0.6 {
            Vector3::x()
        } else {
            Vector3::y()
        };
        let e1 = target.cross(&away).normalize();
        ToolAxis {
            tool,
            target,
            normal: [e1, target.cross(&e1)],
        }
    }
}

/// One IK problem. Borrows the chain, which stays shared and read-only.
///
/// The search runs over the *free* joints (those not locked); every solution is still a
/// full joint vector in chain order.
#[derive(Debug, Clone)]
pub struct Problem<'a> {
    chain: &'a Chain,
    target: Isometry3<Real>,
    position_only: bool,
    /// For an axis target: the tool axis, which must point along the target axis.
    axis: Option<ToolAxis>,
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
            axis: None,
            template: chain.mid_configuration(),
            free: (0..chain.dof()).collect(),
        })
    }

    /// Position-only target: w_o = 0, orientation free. With 4 free joints the solutions
    /// are self-motion families ([`solve`](crate::solve) adds a spherical wrist at the tip
    /// and solves a full pose, as for [`Problem::axis`]).
    pub fn position_only(chain: &'a Chain, position: Vector3<Real>) -> Result<Problem<'a>> {
        let mut p = Problem::new(
            chain,
            Isometry3::from_parts(Translation3::from(position), UnitQuaternion::identity()),
        )?;
        p.position_only = true;
        p.objective = Objective::position_only();
        Ok(p)
    }

    /// Axis target: the tip at `position` with its `tool_axis` (a direction in the tip
    /// frame, e.g. the approach axis `z`) pointing along `axis` (in the base frame); the
    /// rotation about the axis is free: five constraints, as for a drill, a welding torch
    /// or a spindle. The orientation error E_O is the angle between the two axes.
    ///
    /// [`solve`](crate::solve) answers it as the full pose of the chain with one more joint
    /// that turns the tip about the tool axis: a 6-joint chain then has one degree of
    /// redundancy, and its solutions are self-motion families.
    pub fn axis(
        chain: &'a Chain,
        position: Vector3<Real>,
        axis: Vector3<Real>,
        tool_axis: Vector3<Real>,
    ) -> Result<Problem<'a>> {
        let unit = |v: Vector3<Real>, what: &'static str| {
            let n = v.norm();
            if n.is_finite() && n > 1e-9 {
                Ok(Unit::new_unchecked(v / n))
            } else {
                Err(Error::BadAxis {
                    what,
                    axis: [v.x, v.y, v.z],
                })
            }
        };
        let tool = unit(tool_axis, "tool axis")?;
        let target = unit(axis, "target axis")?;
        let rotation = UnitQuaternion::rotation_between_axis(&tool, &target).unwrap_or_else(|| {
            // antiparallel: half a turn about any axis normal to the tool axis
            let normal = tool.cross(&Vector3::x());
            let normal = if normal.norm() > 0.5 {
                normal
            } else {
                tool.cross(&Vector3::y())
            };
            UnitQuaternion::from_axis_angle(&Unit::new_normalize(normal), std::f64::consts::PI)
        });
        let mut p = Problem::new(
            chain,
            Isometry3::from_parts(Translation3::from(position), rotation),
        )?;
        p.axis = Some(ToolAxis::new(tool, target));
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
        if let Some(a) = &mut p.axis {
            *a = ToolAxis::new(a.tool, target.rotation * a.tool);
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

    /// For an axis target ([`Problem::axis`]): the unit tool axis in the tip frame and the
    /// unit target axis in the base frame. The target pose ([`Problem::target`]) is then one
    /// pose that meets it: its rotation turns the tool axis onto the target axis.
    #[must_use]
    pub fn tool_axis(&self) -> Option<(Vector3<Real>, Vector3<Real>)> {
        self.axis
            .map(|a| (a.tool.into_inner(), a.target.into_inner()))
    }

    /// Number of task constraints: 6 for a pose, 5 for an axis target, 3 for a position.
    #[must_use]
    pub fn task_dim(&self) -> usize {
        match (self.position_only, self.axis.is_some()) {
            (true, _) => 3,
            (false, true) => 5,
            (false, false) => 6,
        }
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
        self.dim() > self.task_dim()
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

    /// Pose error of `pose` against the target (orientation ignored for position-only; for
    /// an axis target, the angle between the tool axis and the target axis).
    #[inline]
    #[must_use]
    pub fn error_of_pose(&self, pose: &Isometry3<Real>) -> PoseError {
        let mut e = pose_error(&self.target, pose);
        if self.position_only {
            e.orientation = 0.0;
        } else if let Some(a) = &self.axis {
            let tool = pose.rotation * a.tool.into_inner();
            e.orientation = tool.cross(&a.target).norm().atan2(tool.dot(&a.target));
        }
        e
    }

    /// The orientation residual at `pose`: the rotation vector from the tip's orientation
    /// to the target's, or for an axis target the smallest rotation turning the tool axis
    /// onto the target axis (none about the axis itself); its norm is E_O.
    pub(crate) fn orientation_residual(&self, pose: &Isometry3<Real>) -> Vector3<Real> {
        match &self.axis {
            None => (self.target.rotation * pose.rotation.inverse()).scaled_axis(),
            Some(a) => {
                let tool = pose.rotation * a.tool.into_inner();
                let normal = tool.cross(&a.target);
                let sin = normal.norm();
                let angle = sin.atan2(tool.dot(&a.target));
                if sin > 0.0 {
                    normal * (angle / sin)
                } else if angle > 0.0 {
                    // antiparallel: half a turn about a normal of the axis
                    a.normal[0] * angle
                } else {
                    Vector3::zeros()
                }
            }
        }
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
        self.project_axis(&mut jac);
        DMatrix::from_fn(self.task_dim(), self.free.len(), |r, c| {
            jac[(r, self.free[c])]
        })
    }

    /// For an axis target, turns the angular rows of `jac` into the rates about the two
    /// normals of the target axis (rows 3 and 4) and about the axis (row 5, which the target
    /// leaves free): the first five rows are then the task's Jacobian.
    fn project_axis(&self, jac: &mut Matrix6xX<Real>) {
        let Some(a) = &self.axis else { return };
        for mut c in jac.column_iter_mut() {
            let w = Vector3::new(c[3], c[4], c[5]);
            c[3] = a.normal[0].dot(&w);
            c[4] = a.normal[1].dot(&w);
            c[5] = a.target.dot(&w);
        }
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
        if self.axis.is_some() {
            let mut projected = jac.clone();
            self.project_axis(&mut projected);
            return modik_kinematics::gram_matrix(&projected, 5, &self.free);
        }
        modik_kinematics::gram_matrix(jac, self.task_dim(), &self.free)
    }

    /// [`Problem::sigma_min`] from the chain's full geometric Jacobian `jac` at `q`.
    pub(crate) fn sigma_min_of(&self, jac: &Matrix6xX<Real>) -> Real {
        if self.axis.is_some() {
            let mut projected = jac.clone();
            self.project_axis(&mut projected);
            return modik_kinematics::sigma_min(&projected, 5, &self.free);
        }
        modik_kinematics::sigma_min(jac, self.task_dim(), &self.free)
    }

    /// Objective f (eq. 8) at free values `x`; `full` is scratch of length dof.
    #[inline]
    pub fn fitness_at(&self, x: &[Real], full: &mut [Real]) -> Real {
        let e = self.error_at(x, full);
        self.objective.eval(&e)
    }
}
