//! The serial chain model: joints in order, with fixed joints folded into their neighbours.

use nalgebra::{Isometry3, Translation3, Unit, UnitQuaternion, Vector3};
use serde::{Deserialize, Serialize};

use crate::Real;
use crate::compiled::Compiled;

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

/// One movable joint of a [`Chain`].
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

/// An immutable serial kinematic chain from a base link to a tip link.
///
/// Built once (usually by [`Chain::from_urdf`]) and shared read-only, e.g. across rayon
/// threads; algorithms take `&Chain` and write into caller-owned buffers.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(from = "ChainData")]
pub struct Chain {
    pub(crate) name: String,
    pub(crate) base: String,
    pub(crate) tip: String,
    pub(crate) joints: Vec<Joint>,
    /// Pose of the tip link in the last joint's moved frame.
    pub(crate) tip_offset: Isometry3<Real>,
    pub(crate) links: Vec<LinkFrame>,
    /// Derived from the fields above; rebuilt on deserialisation, never written.
    #[serde(skip_serializing)]
    pub(crate) compiled: Compiled,
}

/// The serialised form of a [`Chain`]: everything but the derived evaluation data.
#[derive(Deserialize)]
struct ChainData {
    name: String,
    base: String,
    tip: String,
    joints: Vec<Joint>,
    tip_offset: Isometry3<Real>,
    links: Vec<LinkFrame>,
}

impl From<ChainData> for Chain {
    fn from(d: ChainData) -> Chain {
        Chain::from_parts(d.name, d.base, d.tip, d.joints, d.tip_offset, d.links)
    }
}

impl Chain {
    /// Builds a chain directly from joints (used by tests and by the module catalog).
    ///
    /// `links` may be empty; then only the tip is reported by FK. Limits and axes are
    /// trusted: use [`Chain::from_urdf`] for untrusted input.
    #[must_use]
    pub fn from_parts(
        name: impl Into<String>,
        base: impl Into<String>,
        tip: impl Into<String>,
        joints: Vec<Joint>,
        tip_offset: Isometry3<Real>,
        links: Vec<LinkFrame>,
    ) -> Chain {
        let compiled = Compiled::new(&joints, &tip_offset, &links);
        Chain {
            name: name.into(),
            base: base.into(),
            tip: tip.into(),
            joints,
            tip_offset,
            links,
            compiled,
        }
    }

    /// Robot name from the URDF.
    #[must_use]
    pub fn name(&self) -> &str {
        &self.name
    }

    /// Base link name.
    #[must_use]
    pub fn base_link(&self) -> &str {
        &self.base
    }

    /// Tip link name.
    #[must_use]
    pub fn tip_link(&self) -> &str {
        &self.tip
    }

    /// Number of movable joints.
    #[must_use]
    pub fn dof(&self) -> usize {
        self.joints.len()
    }

    /// The movable joints, base to tip.
    #[must_use]
    pub fn joints(&self) -> &[Joint] {
        &self.joints
    }

    /// Pose of the tip link in the last joint's moved frame.
    #[must_use]
    pub fn tip_offset(&self) -> &Isometry3<Real> {
        &self.tip_offset
    }

    /// The links FK reports with [`Chain::link_poses`], in order (base first).
    #[must_use]
    pub fn links(&self) -> &[LinkFrame] {
        &self.links
    }

    /// Joint names, base to tip.
    #[must_use]
    pub fn joint_names(&self) -> Vec<&str> {
        self.joints.iter().map(|j| j.name.as_str()).collect()
    }

    /// Index of the joint with this name.
    #[must_use]
    pub fn joint_index(&self, name: &str) -> Option<usize> {
        self.joints.iter().position(|j| j.name == name)
    }

    /// Length of each link segment, base to tip: `n + 1` values.
    ///
    /// Segment `i < n` is the distance from the previous joint frame origin (the base link
    /// origin for `i = 0`) to joint `i`'s origin, i.e. `‖origin_i.translation‖` with fixed
    /// joints folded in. The last segment is the distance from the last joint's origin to
    /// the tip frame. Prismatic joints count at q = 0. Rotations of revolute joints do not
    /// move their own origin, so these lengths do not depend on the configuration.
    #[must_use]
    pub fn link_lengths(&self) -> Vec<Real> {
        self.joints
            .iter()
            .map(|j| j.origin.translation.vector.norm())
            .chain(std::iter::once(self.tip_offset.translation.vector.norm()))
            .collect()
    }

    /// λ_KC of paper eq. 9: the sum of [`Chain::link_lengths`] (metres).
    #[must_use]
    pub fn lambda_kc(&self) -> Real {
        self.link_lengths().iter().sum()
    }

    /// Mid-point of each joint's limits.
    #[must_use]
    pub fn mid_configuration(&self) -> Vec<Real> {
        self.joints
            .iter()
            .map(|j| 0.5 * (j.lower + j.upper))
            .collect()
    }

    /// Whether `q` lies within every joint's limits (with tolerance `tol`).
    #[must_use]
    pub fn within_limits(&self, q: &[Real], tol: Real) -> bool {
        q.len() == self.dof()
            && self
                .joints
                .iter()
                .zip(q)
                .all(|(j, &v)| v >= j.lower - tol && v <= j.upper + tol)
    }
}
