//! The parts of a chain: joints (how each moves) and the link frames FK reports. Plain data
//! shared by the chain model and its compiled evaluation form.

use nalgebra::{Isometry3, Translation3, Unit, UnitQuaternion, Vector3};
use serde::{Deserialize, Serialize};

use crate::Real;

/// How a joint moves.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum JointKind {
    /// Rotation about the axis within `[lower, upper]`.
    Revolute,
    /// Unlimited rotation; its search range is `[-π, π]` and values wrap.
    Continuous,
    /// Translation along the axis within `[lower, upper]`.
    Prismatic,
}

impl JointKind {
    /// True for revolute and continuous joints, whose values are angles compared modulo 2π.
    #[must_use]
    pub fn is_rotational(self) -> bool {
        !matches!(self, JointKind::Prismatic)
    }

    /// The URDF spelling of the kind.
    #[must_use]
    pub fn as_str(self) -> &'static str {
        match self {
            JointKind::Revolute => "revolute",
            JointKind::Continuous => "continuous",
            JointKind::Prismatic => "prismatic",
        }
    }
}

/// One movable joint of a [`Chain`](crate::Chain).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Joint {
    /// URDF joint name.
    pub name: String,
    /// Revolute, continuous or prismatic.
    pub kind: JointKind,
    /// Unit axis in the joint frame.
    pub axis: Unit<Vector3<Real>>,
    /// Pose of the joint frame in the previous joint's moved frame (or in the base link for
    /// the first joint), with every fixed joint in between folded in.
    pub origin: Isometry3<Real>,
    /// Lower limit (rad or m). `-π` for continuous joints.
    pub lower: Real,
    /// Upper limit (rad or m). `π` for continuous joints.
    pub upper: Real,
    /// URDF effort limit (N·m or N); 0 when the URDF gives none.
    pub effort: Real,
    /// URDF velocity limit (rad/s or m/s); 0 when the URDF gives none.
    pub velocity: Real,
    /// The link this joint moves.
    pub child_link: String,
}

impl Joint {
    /// The joint's motion for value `q`: a rotation about or a translation along the axis.
    #[inline]
    #[must_use]
    pub fn motion(&self, q: Real) -> Isometry3<Real> {
        match self.kind {
            JointKind::Prismatic => Isometry3::from_parts(
                Translation3::from(self.axis.into_inner() * q),
                UnitQuaternion::identity(),
            ),
            _ => Isometry3::from_parts(
                Translation3::identity(),
                UnitQuaternion::from_axis_angle(&self.axis, q),
            ),
        }
    }

    /// Width of the limit interval.
    #[must_use]
    pub fn range(&self) -> Real {
        self.upper - self.lower
    }
}

/// A link whose pose FK reports: rigidly attached to the base or to a joint's moved frame.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LinkFrame {
    /// URDF link name.
    pub name: String,
    /// `None` for links fixed to the base link; `Some(i)` for links moved by joint `i`.
    pub segment: Option<usize>,
    /// Pose of the link in its segment frame (base link, or joint `i`'s moved frame).
    pub offset: Isometry3<Real>,
}
