//! The one error type of the solver crate.

use thiserror::Error;

/// What can be wrong with a solve request. Unreachable targets are *not* errors: they give
/// an empty solution set with the best local optima.
#[derive(Debug, Error, Clone, PartialEq)]
#[non_exhaustive]
pub enum Error {
    /// The target pose has NaN/inf entries or a non-unit rotation.
    #[error("target pose is not finite")]
    NonFiniteTarget,
    /// The target position is farther than [`MAX_TARGET_DISTANCE`](crate::MAX_TARGET_DISTANCE)
    /// from the base: a unit mistake, not a robot.
    #[error("target position is {distance:e} m from the base (limit {limit:e} m)")]
    TargetTooFar {
        /// Its distance (m).
        distance: f64,
        /// The limit (m).
        limit: f64,
    },
    /// An axis of an axis target that is zero or not finite.
    #[error("the {what} {axis:?} is no direction (zero or not finite)")]
    BadAxis {
        /// `tool axis` or `target axis`.
        what: &'static str,
        /// The vector given.
        axis: [f64; 3],
    },
    /// The same joint locked twice.
    #[error("joint `{joint}` is locked twice ({first} and {second})")]
    LockedTwice {
        /// Joint name.
        joint: String,
        /// First value.
        first: f64,
        /// Second value.
        second: f64,
    },
    /// A lock names a joint the chain does not have.
    #[error("cannot lock unknown joint `{joint}` (joints: {known})")]
    UnknownLockJoint {
        /// The name given.
        joint: String,
        /// Comma-separated joint names of the chain.
        known: String,
    },
    /// A lock value outside the joint's limits or not finite.
    #[error("lock value {value} of joint `{joint}` is outside its limits [{lower}, {upper}]")]
    LockOutOfLimits {
        /// Joint name.
        joint: String,
        /// The value given.
        value: f64,
        /// Lower limit.
        lower: f64,
        /// Upper limit.
        upper: f64,
    },
    /// Every joint is locked: nothing to search.
    #[error("all {dof} joints are locked: nothing left to solve for")]
    AllJointsLocked {
        /// The chain's DOF.
        dof: usize,
    },
    /// A parameter outside its valid range.
    #[error("invalid solver parameter `{field}`: {reason}")]
    InvalidParam {
        /// Field path as in the RON options file (`ga.t_max`, `refine.max_iters`).
        field: String,
        /// What is wrong.
        reason: String,
    },
    /// `--mode analytic` on a chain that fits no closed-form family.
    #[error("no analytic solution: {reason}")]
    NotDecomposable {
        /// What the classification found.
        reason: String,
    },
    /// A kinematics error (wrapped).
    #[error(transparent)]
    Kinematics(#[from] modik_kinematics::Error),
}

/// Result alias of this crate.
pub type Result<T, E = Error> = std::result::Result<T, E>;
