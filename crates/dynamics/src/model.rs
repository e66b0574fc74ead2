//! The dynamics model: a [`Chain`] with the mass properties of the body each joint moves.
//!
//! Every body frame is turned so that its joint moves about (or along) its local z axis, as
//! the kinematics crate does for FK: for joint `i` with unit axis `a_i` pick `A_i` with
//! `A_i·e_z = a_i`; then the body frame `F'_i = F_i·A_i` follows its parent by
//! `F'_i = F'_{i-1}·O'_i·Rz(q_i)` (or `·Tz(q_i)`), `O'_i = A_{i-1}ᵀ·O_i·A_i`. The recursions
//! then touch only the z components of the joint motion, and for axis-aligned axes `A_i` is
//! a signed permutation, so no rounding enters.

use std::collections::HashMap;
use std::fmt;

use modik_kinematics::nalgebra::{Matrix3, SymmetricEigen, Vector3};
use modik_kinematics::{Chain, JointKind, isometry_from_urdf_pose, urdf_rs};
use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};
use crate::{MAX_INERTIAL, Real};

/// Mass properties of one rigid body.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct RigidBody {
    /// Mass (kg).
    pub mass: Real,
    /// Centre of mass in the body frame (m).
    pub com: Vector3<Real>,
    /// Inertia tensor about the centre of mass, in body-frame axes (kg·m²).
    pub inertia: Matrix3<Real>,
}

impl RigidBody {
    /// A massless body.
    pub const ZERO: RigidBody = RigidBody {
        mass: 0.0,
        com: Vector3::new(0.0, 0.0, 0.0),
        inertia: Matrix3::new(0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0),
    };

    /// A point mass at `com`.
    #[must_use]
    pub fn point(mass: Real, com: Vector3<Real>) -> RigidBody {
        RigidBody {
            mass,
            com,
            inertia: Matrix3::zeros(),
        }
    }

    /// Inertia tensor about the body-frame origin (parallel-axis theorem).
    #[must_use]
    pub fn inertia_at_origin(&self) -> Matrix3<Real> {
        self.inertia + parallel_axis(self.mass, &self.com)
    }

    /// The union of two bodies expressed in the same frame.
    #[must_use]
    pub fn combined(&self, other: &RigidBody) -> RigidBody {
        let mass = self.mass + other.mass;
        let origin = self.inertia_at_origin() + other.inertia_at_origin();
        if mass == 0.0 {
            // massless parts: only their rotational inertia adds up
            return RigidBody {
                mass,
                com: Vector3::zeros(),
                inertia: origin,
            };
        }
        let com = (self.com * self.mass + other.com * other.mass) / mass;
        RigidBody {
            mass,
            com,
            inertia: origin - parallel_axis(mass, &com),
        }
    }

    /// The same body seen from a frame in which this body's frame has rotation `r` and
    /// origin `t`.
    #[must_use]
    pub fn transformed(&self, r: &Matrix3<Real>, t: &Vector3<Real>) -> RigidBody {
        RigidBody {
            mass: self.mass,
            com: r * self.com + t,
            inertia: r * self.inertia * r.transpose(),
        }
    }
}

/// `m·(|c|²·1 − c·cᵀ)`: the inertia of a point mass `m` at `c` about the origin.
pub(crate) fn parallel_axis(m: Real, c: &Vector3<Real>) -> Matrix3<Real> {
    (Matrix3::identity() * c.norm_squared() - c * c.transpose()) * m
}

/// How to build a [`Dynamics`] model from a URDF.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct ModelOptions {
    /// Gravitational acceleration in the base frame, m/s² (default: (0, 0, −9.81)).
    pub gravity: [Real; 3],
    /// Treat a moving body without `<inertial>` as massless instead of failing (default:
    /// false). Each such body is reported as [`Warning::MissingInertial`].
    pub allow_missing_inertials: bool,
}

impl Default for ModelOptions {
    fn default() -> ModelOptions {
        ModelOptions {
            gravity: [0.0, 0.0, -9.81],
            allow_missing_inertials: false,
        }
    }
}

/// Something about the model that is legal but deserves saying: the CLI prints these.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum Warning {
    /// A moving body without mass properties, treated as massless
    /// ([`ModelOptions::allow_missing_inertials`]).
    MissingInertial {
        /// The joint that moves it.
        joint: String,
        /// Its link.
        link: String,
    },
    /// Principal moments that violate the triangle inequality (each moment ≤ the sum of the
    /// other two): physically impossible, but common in published models.
    TriangleInequality {
        /// The link.
        link: String,
        /// Principal moments, ascending.
        moments: [Real; 3],
    },
    /// A moving joint branching off the chain (a gripper finger, a second arm): the bodies
    /// behind it are not part of the model.
    BranchIgnored {
        /// The joint off the chain.
        joint: String,
        /// The chain link it hangs from.
        parent: String,
    },
}

impl fmt::Display for Warning {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Warning::MissingInertial { joint, link } => write!(
                f,
                "link `{link}` (moved by joint `{joint}`) has no <inertial>: treated as massless"
            ),
            Warning::TriangleInequality { link, moments } => write!(
                f,
                "link `{link}`: principal moments {moments:?} kg·m² violate the triangle \
                 inequality (no real body has them); used as given"
            ),
            Warning::BranchIgnored { joint, parent } => write!(
                f,
                "joint `{joint}` branches off the chain at link `{parent}`: the bodies behind \
                 it are left out of the dynamics"
            ),
        }
    }
}

/// One body of the compiled model, in its z-axis frame `F'_i`.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Body {
    /// Rotation of `O'_i` (parent' ← joint frame').
    pub(crate) rot: Matrix3<Real>,
    /// Translation of `O'_i` (in the parent' frame).
    pub(crate) trans: Vector3<Real>,
    pub(crate) prismatic: bool,
    pub(crate) mass: Real,
    /// Centre of mass in `F'_i`.
    pub(crate) com: Vector3<Real>,
    /// Inertia about the centre of mass, `F'_i` axes.
    pub(crate) inertia: Matrix3<Real>,
}

/// What the trajectory and cost code needs to know of a joint.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct JointInfo {
    /// URDF joint name.
    pub name: String,
    /// Revolute, continuous or prismatic.
    pub kind: JointKind,
    /// URDF effort limit (N·m or N); 0: none given.
    pub effort: Real,
    /// URDF velocity limit (rad/s or m/s); 0: none given.
    pub velocity: Real,
    /// The link the joint moves.
    pub child_link: String,
}

/// The immutable dynamics model of a serial chain (Pinocchio's `Model`): joint frames and
/// the mass properties of every moving body. Evaluations write into a [`DynamicsData`].
///
/// [`DynamicsData`]: crate::DynamicsData
#[derive(Debug, Clone, PartialEq)]
pub struct Dynamics {
    pub(crate) bodies: Vec<Body>,
    pub(crate) rigid: Vec<RigidBody>,
    pub(crate) joints: Vec<JointInfo>,
    pub(crate) gravity: Vector3<Real>,
    pub(crate) warnings: Vec<Warning>,
}

/// A rotation `A` with `A·e_z = a`, exact (a signed permutation) for axis-aligned axes.
fn axis_frame(a: &Vector3<Real>) -> Matrix3<Real> {
    let helper = if a.x.abs() < 0.9 {
        Vector3::x()
    } else {
        Vector3::y()
    };
    let x = helper.cross(a).normalize();
    let y = a.cross(&x);
    Matrix3::from_columns(&[x, y, *a])
}

fn check_gravity(g: [Real; 3]) -> Result<Vector3<Real>> {
    if g.iter().any(|v| !v.is_finite() || v.abs() > MAX_INERTIAL) {
        return Err(Error::BadGravity { gravity: g });
    }
    Ok(Vector3::from(g))
}

impl Dynamics {
    /// The model of `chain` with the given mass properties of each moving body, expressed in
    /// the joint's moved frame (the URDF frame of the joint's child link).
    pub fn new(chain: &Chain, bodies: Vec<RigidBody>, gravity: [Real; 3]) -> Result<Dynamics> {
        if bodies.len() != chain.dof() {
            return Err(Error::DofMismatch {
                what: "bodies",
                expected: chain.dof(),
                got: bodies.len(),
            });
        }
        for (b, j) in bodies.iter().zip(chain.joints()) {
            let link = || j.child_link.clone();
            if !b.mass.is_finite() {
                return Err(Error::NonFinite {
                    link: link(),
                    field: "mass",
                });
            }
            if b.mass < 0.0 {
                return Err(Error::NegativeMass {
                    link: link(),
                    mass: b.mass,
                });
            }
            if b.com.iter().chain(b.inertia.iter()).any(|v| !v.is_finite()) {
                return Err(Error::NonFinite {
                    link: link(),
                    field: "inertia",
                });
            }
        }
        let gravity = check_gravity(gravity)?;
        let mut compiled = Vec::with_capacity(bodies.len());
        let mut prev = Matrix3::identity();
        for (b, j) in bodies.iter().zip(chain.joints()) {
            let a = axis_frame(&j.axis.into_inner());
            let o_rot = j.origin.rotation.to_rotation_matrix().into_inner();
            let at = a.transpose();
            compiled.push(Body {
                rot: prev.transpose() * o_rot * a,
                trans: prev.transpose() * j.origin.translation.vector,
                prismatic: j.kind == JointKind::Prismatic,
                mass: b.mass,
                com: at * b.com,
                inertia: at * b.inertia * a,
            });
            prev = a;
        }
        Ok(Dynamics {
            bodies: compiled,
            rigid: bodies,
            joints: chain
                .joints()
                .iter()
                .map(|j| JointInfo {
                    name: j.name.clone(),
                    kind: j.kind,
                    effort: j.effort,
                    velocity: j.velocity,
                    child_link: j.child_link.clone(),
                })
                .collect(),
            gravity,
            warnings: Vec::new(),
        })
    }

    /// The model of `chain` from the `<inertial>` elements of its URDF.
    ///
    /// Each joint's body is its child link plus every link fixed to it (the links
    /// [`Chain::links`] places in that segment), their inertials combined. Links fixed to the
    /// base do not move and are ignored. A body none of whose links has an inertial is
    /// [`Error::MissingInertial`] unless [`ModelOptions::allow_missing_inertials`] — urdf-rs
    /// reads a missing `<inertial>` as all zeros, so an explicit all-zero inertial counts as
    /// missing too. Tensors violating the triangle inequality and joints branching off the
    /// chain are [`Warning`]s ([`Dynamics::warnings`]).
    pub fn from_urdf(
        robot: &urdf_rs::Robot,
        chain: &Chain,
        options: &ModelOptions,
    ) -> Result<Dynamics> {
        let by_name: HashMap<&str, &urdf_rs::Link> =
            robot.links.iter().map(|l| (l.name.as_str(), l)).collect();
        let n = chain.dof();
        let mut bodies = vec![RigidBody::ZERO; n];
        let mut has_inertial = vec![false; n];
        let mut members: Vec<Vec<&str>> = vec![Vec::new(); n];
        let mut warnings = Vec::new();
        for lf in chain.links() {
            let Some(seg) = lf.segment else { continue };
            let link = by_name
                .get(lf.name.as_str())
                .ok_or_else(|| Error::UnknownLink {
                    link: lf.name.clone(),
                })?;
            members[seg].push(&link.name);
            let Some(body) = link_body(link, &mut warnings)? else {
                continue;
            };
            let r = lf.offset.rotation.to_rotation_matrix().into_inner();
            let part = body.transformed(&r, &lf.offset.translation.vector);
            bodies[seg] = bodies[seg].combined(&part);
            has_inertial[seg] = true;
        }
        for (i, j) in chain.joints().iter().enumerate() {
            if has_inertial[i] {
                continue;
            }
            if !options.allow_missing_inertials {
                return Err(Error::MissingInertial {
                    joint: j.name.clone(),
                    link: j.child_link.clone(),
                    fixed_links: members[i]
                        .iter()
                        .filter(|l| **l != j.child_link)
                        .copied()
                        .collect::<Vec<_>>()
                        .join(", "),
                });
            }
            warnings.push(Warning::MissingInertial {
                joint: j.name.clone(),
                link: j.child_link.clone(),
            });
        }
        let moving: Vec<&str> = chain
            .links()
            .iter()
            .filter(|l| l.segment.is_some())
            .map(|l| l.name.as_str())
            .collect();
        let in_chain = |l: &str| chain.links().iter().any(|c| c.name == l);
        for uj in &robot.joints {
            if moving.contains(&uj.parent.link.as_str())
                && !in_chain(&uj.child.link)
                && uj.joint_type != urdf_rs::JointType::Fixed
            {
                warnings.push(Warning::BranchIgnored {
                    joint: uj.name.clone(),
                    parent: uj.parent.link.clone(),
                });
            }
        }
        let mut model = Dynamics::new(chain, bodies, options.gravity)?;
        model.warnings = warnings;
        Ok(model)
    }

    /// Number of joints (and moving bodies).
    #[must_use]
    pub fn dof(&self) -> usize {
        self.bodies.len()
    }

    /// The joints, base to tip.
    #[must_use]
    pub fn joints(&self) -> &[JointInfo] {
        &self.joints
    }

    /// Mass properties of each moving body in its joint's moved frame.
    #[must_use]
    pub fn bodies(&self) -> &[RigidBody] {
        &self.rigid
    }

    /// Total mass of the moving bodies (kg).
    #[must_use]
    pub fn moving_mass(&self) -> Real {
        self.rigid.iter().map(|b| b.mass).sum()
    }

    /// Gravity in the base frame (m/s²).
    #[must_use]
    pub fn gravity(&self) -> [Real; 3] {
        self.gravity.into()
    }

    /// The same model under another gravity vector (e.g. zero for velocity terms alone).
    pub fn with_gravity(&self, gravity: [Real; 3]) -> Result<Dynamics> {
        Ok(Dynamics {
            gravity: check_gravity(gravity)?,
            ..self.clone()
        })
    }

    /// What was legal but odd about the URDF: say it to the user.
    #[must_use]
    pub fn warnings(&self) -> &[Warning] {
        &self.warnings
    }
}

/// The mass properties of one link in its own frame, validated; `None` when it has none
/// (urdf-rs's all-zero default).
fn link_body(link: &urdf_rs::Link, warnings: &mut Vec<Warning>) -> Result<Option<RigidBody>> {
    let inertial = &link.inertial;
    let name = || link.name.clone();
    let i = &inertial.inertia;
    let entries = [i.ixx, i.ixy, i.ixz, i.iyy, i.iyz, i.izz];
    let mass = inertial.mass.value;
    if mass == 0.0 && entries.iter().all(|v| *v == 0.0) {
        return Ok(None);
    }
    for (field, values) in [
        ("mass", &[mass][..]),
        ("origin xyz", &inertial.origin.xyz.0[..]),
        ("origin rpy", &inertial.origin.rpy.0[..]),
        ("inertia", &entries[..]),
    ] {
        if values.iter().any(|v| !v.is_finite()) {
            return Err(Error::NonFinite {
                link: name(),
                field,
            });
        }
        // angles are taken modulo 2π by the rotation: any finite value will do
        let bounded = field != "origin rpy";
        if let Some(&value) = values.iter().find(|v| bounded && v.abs() > MAX_INERTIAL) {
            return Err(Error::TooLarge {
                link: name(),
                field,
                value,
            });
        }
    }
    if mass < 0.0 {
        return Err(Error::NegativeMass { link: name(), mass });
    }
    let tensor = Matrix3::new(
        i.ixx, i.ixy, i.ixz, //
        i.ixy, i.iyy, i.iyz, //
        i.ixz, i.iyz, i.izz,
    );
    let mut moments: [Real; 3] = SymmetricEigen::new(tensor).eigenvalues.into();
    moments.sort_by(Real::total_cmp);
    // eigenvalues of a PSD tensor given to 6 digits can come out at −1e-17
    let tol = 1e-9 * moments[2].abs().max(moments[0].abs());
    if moments[0] < -tol {
        return Err(Error::NotPositiveSemidefinite {
            link: name(),
            moments,
        });
    }
    if moments[2] > moments[0] + moments[1] + tol {
        warnings.push(Warning::TriangleInequality {
            link: name(),
            moments,
        });
    }
    let pose = isometry_from_urdf_pose(&inertial.origin);
    let r = pose.rotation.to_rotation_matrix().into_inner();
    Ok(Some(RigidBody {
        mass,
        com: pose.translation.vector,
        inertia: r * tensor * r.transpose(),
    }))
}
