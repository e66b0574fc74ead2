//! Serial-chain kinematics for modik: URDF → [`Chain`], forward kinematics of the tip and of
//! every link, the geometric Jacobian and its smallest singular value ([`sigma_min`]), and
//! the pose error and objective of the reference paper (eq. 5–9).
//!
//! The model is immutable and `Send + Sync`; every evaluation writes into caller-owned
//! buffers, so one `Chain` serves any number of threads.
//!
//! ```
//! use modik_kinematics::{Chain, pose_error};
//! let urdf = r#"<robot name="r1">
//!   <link name="base"/><link name="l1"/>
//!   <joint name="j1" type="revolute">
//!     <parent link="base"/><child link="l1"/>
//!     <origin xyz="0 0 0.5" rpy="0 0 0"/><axis xyz="0 0 1"/>
//!     <limit lower="-3" upper="3" effort="1" velocity="1"/>
//!   </joint></robot>"#;
//! let chain = Chain::from_urdf_str(urdf, None, None)?;
//! let tip = chain.fk(&[0.3])?;
//! assert!((tip.translation.z - 0.5).abs() < 1e-12);
//! assert_eq!(pose_error(&tip, &tip).position, 0.0);
//! # Ok::<(), modik_kinematics::Error>(())
//! ```

mod angle;
mod chain;
mod compiled;
mod error;
mod fk;
mod from_urdf;
mod joint;
mod parse;
mod pose_error;
mod rigid;
mod sigma;

pub use angle::{sin_cos, wrap_pi};
pub use chain::Chain;
pub use compiled::Frame;
pub use error::{Error, Result};
pub use from_urdf::isometry_from_urdf_pose;
pub use joint::{Joint, JointKind, LinkFrame, Windings};
pub use parse::{MAX_XML_DEPTH, MAX_XML_ELEMENTS, parse_urdf};
pub use pose_error::{Objective, PoseError, pose_error, rotation_angle};
pub use rigid::{RIGID_TOL, isometry_from_matrix};
pub use sigma::{
    free_columns, gram_matrix, sigma_min, sigma_min_of_columns, sigma_min_of_columns_into,
    sigma_min_of_grams,
};

/// The one scalar type of modik.
pub type Real = f64;

/// The largest magnitude of any number that enters the model: URDF lengths (m), angles
/// (rad: `rpy`, limits), efforts and velocities — checked when the chain is built, as the
/// collision, catalog and CLI crates check their numbers against the same bound. (Axes are
/// directions: they are normalised, so only their finiteness matters.)
///
/// A thousand kilometres is far beyond any robot, yet small enough that squared pose errors
/// (the solver's objective) stay finite and f64 keeps micrometre resolution.
pub const MAX_MAGNITUDE: Real = 1e6;

/// Re-export so downstream crates use the same nalgebra version.
pub use nalgebra;
/// Re-export so downstream crates use the same urdf-rs version.
pub use urdf_rs;

#[cfg(test)]
mod tests {
    use super::*;
    fn assert_send_sync<T: Send + Sync>() {}
    #[test]
    fn chain_is_send_sync() {
        assert_send_sync::<Chain>();
        assert_send_sync::<Objective>();
    }
}
