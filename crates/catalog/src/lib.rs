//! Module catalogs for modular robots: modules with bodies, joints and connectors; assemblies
//! of modules; URDF export; and the enumeration of every distinct serial assembly an
//! inventory can build, labelled by kinematic class.
//!
//! - [`Catalog`]: validated [`Module`]s read from RON (`modules/wmrr.ron`).
//! - [`Assembly`] → [`AssembledRobot`]: parts connected at [`Connector`]s; two connectors
//!   mate when interface family and size match and polarities fit, and the child's
//!   connector frame is the parent's flipped about x, then turned about z by the clocking
//!   angle ([`mating_transform`]). Forward kinematics is computed directly from the modules.
//! - [`AssembledRobot::to_urdf_string`]: one URDF link per body, one joint per module joint,
//!   fixed joints for connections, a `tool0` link at the free end.
//! - [`Enumeration`]: an iterator over distinct assemblies of an [`Inventory`] under
//!   [`Rules`], with a closed-form count for WMRR-style catalogs (see [`enumerate`]).
//! - [`KinematicSignature`]: the kinematic class of a serial robot, to group and label.
//!
//! ```
//! use modik_catalog::{Assembly, Catalog};
//! let catalog = Catalog::from_file(concat!(env!("CARGO_MANIFEST_DIR"), "/../../modules/wmrr.ron"))?;
//! let arm = Assembly::serial("two_joints", [("base", 0), ("rot", 0), ("pivot", 0), ("link_200", 0), ("tool", 0)]);
//! let robot = arm.assemble(&catalog)?;
//! let urdf = robot.to_urdf_string();
//! assert!(urdf.contains(r#"<joint name="j2" type="revolute">"#));
//! assert_eq!(robot.to_urdf()?.joints.iter().filter(|j| j.name.starts_with('j')).count(), 2);
//! # Ok::<(), modik_catalog::Error>(())
//! ```

mod assembly;
mod catalog;
pub mod enumerate;
mod error;
mod geometry;
mod module;
mod module_data;
mod names;
mod signature;
mod urdf;

pub use assembly::{
    AssembledJoint, AssembledRobot, Assembly, AxisLine, Mount, Part, PlacedPart, Turn,
    load_assembly,
};
pub use catalog::Catalog;
pub use enumerate::{Candidate, Enumeration, Inventory, Rules, SerialPart};
pub use error::{Error, MatingMismatch, Result};
pub use geometry::{Geometry, Pose, Shape, mating_transform};
pub use module::{
    Body, BodyFrame, Clocking, Connector, Inertia, Interface, JointType, MAX_CLOCKING_STEPS,
    Module, ModuleJoint, Polarity, Role,
};
pub use signature::{KinematicSignature, LinkParameters, SIGNATURE_TOLERANCE};
pub use urdf::UrdfLink;

/// The scalar type, `f64` as modik-kinematics' `Real`: declared here because the catalog
/// depends on no kinematics crate (it emits URDF, which the kinematics crate reads).
pub type Real = f64;

/// The largest length (m) or joint limit (m or rad) a module may give: the exported URDF
/// must load, and `modik_kinematics::MAX_MAGNITUDE` is this bound (this crate does not
/// depend on the kinematics crate; a test checks that the two agree).
pub const MAX_MAGNITUDE: Real = 1e6;

/// Re-export so users build on the same nalgebra.
pub use nalgebra;
/// Re-export so users parse exported URDF with the same urdf-rs.
pub use urdf_rs;

/// RON options for every file the crate reads: `Some(..)` may be left out.
pub(crate) fn ron_options() -> ron::Options {
    ron::Options::default().with_default_extension(ron::extensions::Extensions::IMPLICIT_SOME)
}

/// Reads a whole catalog, assembly or inventory file through the bounded reader (regular
/// files only, the cap of its kind: see `modik_io::FileKind::cap`).
pub(crate) fn read_file(path: &std::path::Path, kind: modik_io::FileKind) -> Result<String> {
    modik_io::read_text(path, kind).map_err(|e| {
        let (path, source) = e.into_parts();
        Error::Io { path, source }
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    fn assert_send_sync<T: Send + Sync>() {}
    #[test]
    fn models_are_send_sync() {
        assert_send_sync::<Catalog>();
        assert_send_sync::<AssembledRobot<'static>>();
        assert_send_sync::<KinematicSignature>();
    }
}
