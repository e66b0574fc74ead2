//! The serial chain model: joints in order, with fixed joints folded into their neighbours.

use nalgebra::Isometry3;
use serde::{Deserialize, Serialize};

use crate::Real;
use crate::compiled::Compiled;
use crate::joint::{Joint, LinkFrame};

/// An immutable serial kinematic chain from a base link to a tip link.
///
/// Built once (usually by [`Chain::from_urdf`]) and shared read-only, e.g. across rayon
/// threads; algorithms take `&Chain` and write into caller-owned buffers.
#[derive(Debug, Clone, Serialize, Deserialize)]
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
    /// See [`Chain::id`].
    #[serde(skip_serializing)]
    id: u64,
}

/// Equal models: the identity ([`Chain::id`]) is not compared.
impl PartialEq for Chain {
    fn eq(&self, other: &Chain) -> bool {
        self.name == other.name
            && self.base == other.base
            && self.tip == other.tip
            && self.joints == other.joints
            && self.tip_offset == other.tip_offset
            && self.links == other.links
    }
}

/// The next [`Chain::id`].
static NEXT_ID: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(0);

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
            id: NEXT_ID.fetch_add(1, std::sync::atomic::Ordering::Relaxed),
        }
    }

    /// An identity for caches of what is derived from the model (e.g. its closed-form
    /// classification): the same for a chain and its clones, which cannot differ since a
    /// chain is immutable, and distinct for every chain built, in this process.
    #[must_use]
    pub fn id(&self) -> u64 {
        self.id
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
        // the lengths in `link_lengths`' order, summed as it would be, without its vector
        self.joints
            .iter()
            .map(|j| j.origin.translation.vector.norm())
            .chain(std::iter::once(self.tip_offset.translation.vector.norm()))
            .sum()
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
