//! The task: target poses in the task frame, the robot base in that frame, obstacles.

use modik_collision::Obstacles;
use modik_kinematics::nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};
use modik_kinematics::{Chain, PoseError, pose_error};
use modik_solver::Problem;
use serde::Serialize;

use crate::Real;
use crate::error::{Error, Result};

/// Where the tip should be at one task point.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub enum Target {
    /// Position and orientation of the tip in the task frame.
    Pose(Isometry3<Real>),
    /// Position only (orientation free), in the task frame.
    Position(Vector3<Real>),
    /// Position and tool axis, the rotation about the axis free ([`Problem::axis`]).
    Axis {
        /// Tip position, task frame (m).
        position: Vector3<Real>,
        /// Direction the tool axis points along, task frame.
        axis: Vector3<Real>,
        /// The tool axis in the tip frame.
        tool: Vector3<Real>,
    },
}

impl Target {
    /// The target position (task frame).
    #[must_use]
    pub fn position(&self) -> Vector3<Real> {
        match self {
            Target::Pose(t) => t.translation.vector,
            Target::Position(p) | Target::Axis { position: p, .. } => *p,
        }
    }

    /// The IK problem of reaching this target (in `chain`'s base frame) with `chain`.
    pub fn problem<'a>(&self, chain: &'a Chain) -> modik_solver::Result<Problem<'a>> {
        match self {
            Target::Pose(t) => Problem::new(chain, *t),
            Target::Position(p) => Problem::position_only(chain, *p),
            Target::Axis {
                position,
                axis,
                tool,
            } => Problem::axis(chain, *position, *axis, *tool),
        }
    }

    /// E_P and E_O of the tip pose `pose` against this target: E_O is 0 for a position and
    /// the angle between the tool axis and the target axis for an axis target.
    #[must_use]
    pub fn error(&self, pose: &Isometry3<Real>) -> PoseError {
        match self {
            Target::Pose(t) => pose_error(t, pose),
            Target::Position(p) => PoseError {
                position: (pose.translation.vector - p).norm(),
                orientation: 0.0,
            },
            Target::Axis {
                position,
                axis,
                tool,
            } => {
                let along = pose.rotation * tool;
                PoseError {
                    position: (pose.translation.vector - position).norm(),
                    orientation: along.cross(axis).norm().atan2(along.dot(axis)),
                }
            }
        }
    }
}

/// One task point: a target and the joints held fixed there.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TaskPoint {
    /// The target.
    pub target: Target,
    /// Locked joints (joint name, rad or m), as in the targets file of `modik solve`. A KC
    /// that has no joint of that name solves the point without that lock: in a sweep over
    /// KCs of several sizes, "hold j7" concerns only the KCs with a j7.
    pub locks: Vec<(String, Real)>,
}

/// What a sweep asks of every KC: reach these task points, avoid these obstacles.
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct Task {
    /// The task points, in order (`point` in the tables is the index here).
    pub points: Vec<TaskPoint>,
    /// Pose of the robot base in the task frame (default: identity).
    pub base: Isometry3<Real>,
    /// Obstacles, in the task frame.
    pub obstacles: Obstacles,
}

impl Task {
    /// A task of `points` with the base at the task frame's origin and no obstacles.
    #[must_use]
    pub fn new(points: Vec<TaskPoint>) -> Task {
        Task {
            points,
            base: Isometry3::identity(),
            obstacles: Obstacles::default(),
        }
    }

    /// Checks what a sweep needs: at least one point, finite numbers.
    pub fn validate(&self) -> Result<()> {
        if self.points.is_empty() {
            return Err(Error::Invalid("the task has no points".into()));
        }
        if self.points.len() > u32::MAX as usize {
            return Err(Error::Invalid("the task has more than 2³² points".into()));
        }
        let finite = |v: &[Real]| v.iter().all(|x| x.is_finite());
        if !finite(self.base.translation.vector.as_slice())
            || !finite(self.base.rotation.coords.as_slice())
        {
            return Err(Error::Invalid(
                "the base pose has a non-finite entry".into(),
            ));
        }
        for (i, p) in self.points.iter().enumerate() {
            let ok = match &p.target {
                Target::Pose(t) => {
                    finite(t.translation.vector.as_slice()) && finite(t.rotation.coords.as_slice())
                }
                Target::Position(x) => finite(x.as_slice()),
                Target::Axis {
                    position,
                    axis,
                    tool,
                } => [position, axis, tool].iter().all(|v| finite(v.as_slice())),
            } && p.locks.iter().all(|(_, v)| v.is_finite());
            if !ok {
                return Err(Error::Invalid(format!(
                    "task point {i} has a non-finite entry"
                )));
            }
        }
        Ok(())
    }

    /// The target of point `i` in the robot's base frame.
    #[must_use]
    pub fn target_in_base(&self, i: usize) -> Target {
        let inv = self.base.inverse();
        match &self.points[i].target {
            Target::Pose(t) => Target::Pose(inv * t),
            Target::Position(p) => Target::Position(inv.transform_point(&(*p).into()).coords),
            Target::Axis {
                position,
                axis,
                tool,
            } => Target::Axis {
                position: inv.transform_point(&(*position).into()).coords,
                axis: inv.rotation * axis,
                tool: *tool,
            },
        }
    }

    /// The obstacles in the robot's base frame (the collision checker's frame).
    #[must_use]
    pub fn obstacles_in_base(&self) -> Obstacles {
        let inv = self.base.inverse();
        let mut out = self.obstacles.clone();
        for o in &mut out.obstacles {
            let pose = inv * o.pose();
            let t = pose.translation.vector;
            let (r, p, y) = pose.rotation.euler_angles();
            o.xyz = [t.x, t.y, t.z];
            o.rpy = [r, p, y];
        }
        out
    }
}

/// A base pose from `x, y, z` (m) and URDF roll, pitch, yaw (rad, extrinsic X-Y-Z).
#[must_use]
pub fn base_from_xyz_rpy(v: [Real; 6]) -> Isometry3<Real> {
    Isometry3::from_parts(
        Translation3::new(v[0], v[1], v[2]),
        UnitQuaternion::from_euler_angles(v[3], v[4], v[5]),
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use modik_collision::Obstacles;

    #[test]
    fn targets_and_obstacles_move_into_the_base_frame() {
        let base = base_from_xyz_rpy([1.0, 2.0, 0.5, 0.1, -0.2, 0.7]);
        let t = Isometry3::from_parts(
            Translation3::new(1.4, 2.1, 0.9),
            UnitQuaternion::from_euler_angles(0.3, 0.2, -0.4),
        );
        let mut task = Task::new(vec![TaskPoint {
            target: Target::Pose(t),
            locks: vec![],
        }]);
        task.base = base;
        task.obstacles = Obstacles::from_ron_str(
            "(obstacles: [(name: \"box\", shape: Box(size: (0.1, 0.2, 0.3)), xyz: (1.5, 2.0, 0.2), rpy: (0.2, 0.1, 0.3))])",
        )
        .unwrap();
        let Target::Pose(tb) = task.target_in_base(0) else {
            panic!("a pose")
        };
        assert!(((base * tb).translation.vector - t.translation.vector).norm() < 1e-12);
        assert!((base * tb).rotation.angle_to(&t.rotation) < 1e-12);
        let ob = task.obstacles_in_base();
        let back = base * ob.obstacles[0].pose();
        let orig = task.obstacles.obstacles[0].pose();
        assert!((back.translation.vector - orig.translation.vector).norm() < 1e-12);
        assert!(back.rotation.angle_to(&orig.rotation) < 1e-12);
    }

    #[test]
    fn empty_and_non_finite_tasks_are_refused() {
        assert!(Task::new(vec![]).validate().is_err());
        let p = TaskPoint {
            target: Target::Position(Vector3::new(0.0, Real::NAN, 0.0)),
            locks: vec![],
        };
        let e = Task::new(vec![p]).validate().unwrap_err().to_string();
        assert!(e.contains("point 0"), "{e}");
    }
}
