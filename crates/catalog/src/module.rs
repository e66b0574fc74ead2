//! Module descriptions as catalog files write them: bodies, joints, connectors and their
//! interfaces. Checked and turned into derived data by [`module_data`](crate::module_data).

use std::fmt;

use nalgebra::Matrix3;
use serde::{Deserialize, Serialize};

use crate::Real;
use crate::geometry::{Geometry, Pose};

/// The most orientations a `Discrete(n)` clocking may have: 0.1° steps. The enumeration
/// tries every step of every connection.
pub const MAX_CLOCKING_STEPS: u32 = 3600;

/// What a module is for; enumeration rules and the closed-form count use it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum Role {
    /// Fixed to the world; only ever the root of an assembly.
    Base,
    /// Carries the one joint of the module.
    Joint,
    /// A rigid link (straight or bent).
    Link,
    /// An end effector or tool flange; carries the tool frame.
    Tool,
}

/// Mass properties of a body: mass, centre of mass and inertia about the centre of mass.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Inertia {
    /// I_xx (kg·m²).
    pub ixx: Real,
    /// I_yy (kg·m²).
    pub iyy: Real,
    /// I_zz (kg·m²).
    pub izz: Real,
    /// I_xy (kg·m², default 0).
    #[serde(default)]
    pub ixy: Real,
    /// I_xz (kg·m², default 0).
    #[serde(default)]
    pub ixz: Real,
    /// I_yz (kg·m², default 0).
    #[serde(default)]
    pub iyz: Real,
}

impl Inertia {
    /// The symmetric 3×3 tensor.
    #[must_use]
    pub fn matrix(&self) -> Matrix3<Real> {
        Matrix3::new(
            self.ixx, self.ixy, self.ixz, self.ixy, self.iyy, self.iyz, self.ixz, self.iyz,
            self.izz,
        )
    }

    /// From a (symmetrised) tensor.
    #[must_use]
    pub fn from_matrix(m: &Matrix3<Real>) -> Inertia {
        let s = (m + m.transpose()) * 0.5;
        Inertia {
            ixx: s[(0, 0)],
            iyy: s[(1, 1)],
            izz: s[(2, 2)],
            ixy: s[(0, 1)],
            ixz: s[(0, 2)],
            iyz: s[(1, 2)],
        }
    }
}

/// One rigid body of a module.
///
/// When `com` or `inertia` is omitted, it is computed from the collision shapes as a
/// uniform-density solid of the given mass (shapes treated as disjoint; meshes then need
/// explicit values). This keeps hand-written catalogs consistent when a dimension changes.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Body {
    /// Body name, unique within the module.
    pub name: String,
    /// Mass (kg, > 0).
    pub mass: Real,
    /// Centre of mass in the body frame (m); default: from the collision shapes.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub com: Option<[Real; 3]>,
    /// Inertia about the centre of mass, body axes; default: from the collision shapes.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub inertia: Option<Inertia>,
    /// Visual shapes.
    #[serde(default)]
    pub visual: Vec<Geometry>,
    /// Collision shapes (default: the visual shapes).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub collision: Option<Vec<Geometry>>,
}

impl Body {
    /// Collision shapes: the explicit list, or the visual shapes when none is given.
    #[must_use]
    pub fn collision_shapes(&self) -> &[Geometry] {
        self.collision.as_deref().unwrap_or(&self.visual)
    }
}

/// Revolute, continuous or prismatic.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum JointType {
    /// Rotation within `[lower, upper]` (rad).
    Revolute,
    /// Unlimited rotation.
    Continuous,
    /// Translation within `[lower, upper]` (m).
    Prismatic,
}

impl JointType {
    /// The URDF spelling.
    #[must_use]
    pub fn urdf_name(self) -> &'static str {
        match self {
            JointType::Revolute => "revolute",
            JointType::Continuous => "continuous",
            JointType::Prismatic => "prismatic",
        }
    }

    /// `R` for rotational joints, `P` for prismatic ones.
    #[must_use]
    pub fn letter(self) -> char {
        match self {
            JointType::Prismatic => 'P',
            _ => 'R',
        }
    }
}

/// The one joint of a module. It moves the module's second body relative to its first.
///
/// As in URDF, the second body's frame is the joint frame: at q = 0 it sits at `origin` in
/// the first body's frame, and `axis` is expressed in it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ModuleJoint {
    /// Joint type.
    #[serde(rename = "type")]
    pub kind: JointType,
    /// Pose of the second body (the joint frame) in the first body at q = 0.
    pub origin: Pose,
    /// Joint axis in the joint frame (normalised on load; default +z).
    #[serde(default = "z_axis")]
    pub axis: [Real; 3],
    /// Lower limit (rad or m; ignored for continuous joints).
    #[serde(default)]
    pub lower: Real,
    /// Upper limit (rad or m; ignored for continuous joints).
    #[serde(default)]
    pub upper: Real,
    /// Effort limit (N·m or N).
    pub effort: Real,
    /// Velocity limit (rad/s or m/s).
    pub velocity: Real,
}

fn z_axis() -> [Real; 3] {
    [0.0, 0.0, 1.0]
}

/// A mechanical interface standard: connectors mate only within the same family and size.
#[derive(Debug, Clone, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Interface {
    /// Family name, e.g. `"wmrr"`.
    pub family: String,
    /// Size within the family, e.g. the flange diameter in mm.
    pub size: u32,
}

impl fmt::Display for Interface {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}/{}", self.family, self.size)
    }
}

/// Which connectors fit together: male with female, hermaphrodite with hermaphrodite.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum Polarity {
    /// Mates with female.
    Male,
    /// Mates with male.
    Female,
    /// Mates with hermaphrodite.
    Hermaphrodite,
}

impl Polarity {
    /// Whether a connector of this polarity mates with one of `other`.
    #[must_use]
    pub fn fits(self, other: Polarity) -> bool {
        matches!(
            (self, other),
            (Polarity::Male, Polarity::Female)
                | (Polarity::Female, Polarity::Male)
                | (Polarity::Hermaphrodite, Polarity::Hermaphrodite)
        )
    }
}

impl fmt::Display for Polarity {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Polarity::Male => "male",
            Polarity::Female => "female",
            Polarity::Hermaphrodite => "hermaphrodite",
        })
    }
}

/// In how many orientations about its z axis a connector can be mated.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum Clocking {
    /// One orientation: the keying x axes coincide.
    Fixed,
    /// `n` orientations, 2π/n apart.
    Discrete(u32),
    /// Any angle.
    Continuous,
}

impl Clocking {
    /// The clocking of a mating between connectors with clockings `self` and `other`: the
    /// angles both allow. Two discrete patterns of n and m orientations share gcd(n, m);
    /// a continuous connector adopts the other's pattern.
    #[must_use]
    pub fn combine(self, other: Clocking) -> Clocking {
        match (self, other) {
            (Clocking::Fixed, _) | (_, Clocking::Fixed) => Clocking::Fixed,
            (Clocking::Continuous, c) | (c, Clocking::Continuous) => c,
            (Clocking::Discrete(a), Clocking::Discrete(b)) => match gcd(a, b) {
                1 => Clocking::Fixed,
                g => Clocking::Discrete(g),
            },
        }
    }

    /// Number of discrete orientations; `None` for continuous.
    #[must_use]
    pub fn steps(self) -> Option<u32> {
        match self {
            Clocking::Fixed => Some(1),
            Clocking::Discrete(n) => Some(n),
            Clocking::Continuous => None,
        }
    }
}

impl fmt::Display for Clocking {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Clocking::Fixed => f.write_str("fixed"),
            Clocking::Discrete(n) => write!(f, "{n} discrete orientations"),
            Clocking::Continuous => f.write_str("continuous"),
        }
    }
}

fn gcd(a: u32, b: u32) -> u32 {
    if b == 0 { a } else { gcd(b, a % b) }
}

/// A place where another module attaches.
///
/// Its frame sits on the mating face: +z points out of the body, +x is the keying
/// reference that clocking turns are measured from.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Connector {
    /// Connector name, unique within the module.
    pub name: String,
    /// The body it sits on.
    pub body: String,
    /// Connector frame in the body frame.
    pub frame: Pose,
    /// Interface standard.
    pub interface: Interface,
    /// Polarity.
    pub polarity: Polarity,
    /// Possible orientations about z.
    pub clocking: Clocking,
}

/// A frame on a body, e.g. a tool centre point.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BodyFrame {
    /// The body it is fixed to.
    pub body: String,
    /// Its pose in the body frame.
    pub pose: Pose,
}

/// One module of a kit: one or two bodies, at most one joint, and connectors.
///
/// A module with a joint has exactly two bodies (the joint moves the second relative to the
/// first); a module without one has exactly one body. Extra rigid parts of a body are
/// extra shapes of that body.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Module {
    /// Module name, unique within the catalog.
    pub name: String,
    /// What the module is, for people.
    #[serde(default)]
    pub description: String,
    /// Base, joint, link or tool.
    pub role: Role,
    /// The bodies; the first body's frame is the module frame.
    pub bodies: Vec<Body>,
    /// The joint, if any.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub joint: Option<ModuleJoint>,
    /// The connectors.
    pub connectors: Vec<Connector>,
    /// Tool centre point, exported as the URDF tool frame when the module ends a chain.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tool_frame: Option<BodyFrame>,
    /// Rigid motions of the module frame (at q = 0) that map the module onto itself:
    /// geometry, mass properties, joint axis (same direction) and connectors (same
    /// interface, polarity and clocking). Generators are enough; the group is closed on
    /// load and every element is checked. Assemblies that differ only by such a motion are
    /// the same physical robot.
    #[serde(default)]
    pub symmetries: Vec<Pose>,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn clocking_combination() {
        assert_eq!(
            Clocking::Discrete(4).combine(Clocking::Discrete(6)),
            Clocking::Discrete(2)
        );
        assert_eq!(
            Clocking::Discrete(4).combine(Clocking::Discrete(3)),
            Clocking::Fixed
        );
        assert_eq!(
            Clocking::Continuous.combine(Clocking::Discrete(8)),
            Clocking::Discrete(8)
        );
        assert_eq!(
            Clocking::Continuous.combine(Clocking::Continuous),
            Clocking::Continuous
        );
        assert_eq!(
            Clocking::Fixed.combine(Clocking::Continuous),
            Clocking::Fixed
        );
    }

    #[test]
    fn polarity_fits() {
        use Polarity::*;
        assert!(Male.fits(Female) && Female.fits(Male) && Hermaphrodite.fits(Hermaphrodite));
        assert!(!Male.fits(Male) && !Female.fits(Female) && !Male.fits(Hermaphrodite));
    }
}
