//! Poses and shapes as catalog files write them, and the mating transform.

use nalgebra::{Isometry3, Matrix3, Translation3, UnitQuaternion, Vector3};
use serde::{Deserialize, Serialize};

use crate::{MAX_MAGNITUDE, Real};

/// A rigid transform as written in RON: translation `xyz` (m) and URDF-style roll-pitch-yaw
/// (extrinsic X-Y-Z), given either in radians (`rpy`) or in degrees (`rpy_deg`), not both.
///
/// Every field may be omitted: `()` is the identity, `(xyz: (0, 0, 0.1))` a translation,
/// `(rpy_deg: (180, 0, 0))` a flip about x.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Pose {
    /// Translation in metres (default: zero).
    #[serde(default)]
    pub xyz: [Real; 3],
    /// Roll, pitch, yaw in radians (default: zero).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rpy: Option<[Real; 3]>,
    /// Roll, pitch, yaw in degrees, for hand-written files (default: zero).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rpy_deg: Option<[Real; 3]>,
}

impl Pose {
    /// The identity.
    pub const IDENTITY: Pose = Pose {
        xyz: [0.0; 3],
        rpy: None,
        rpy_deg: None,
    };

    /// Roll, pitch, yaw in radians, whichever way they were written; `Err` names the problem.
    pub(crate) fn rpy_radians(&self) -> Result<[Real; 3], String> {
        match (self.rpy, self.rpy_deg) {
            (Some(_), Some(_)) => Err("a pose gives both `rpy` and `rpy_deg`".into()),
            (Some(r), None) => Ok(r),
            (None, Some(d)) => Ok(d.map(Real::to_radians)),
            (None, None) => Ok([0.0; 3]),
        }
    }

    /// Checks that the numbers are finite and at most one rotation is given.
    pub(crate) fn check(&self) -> Result<(), String> {
        let rpy = self.rpy_radians()?;
        if !self.xyz.iter().chain(&rpy).all(|v| v.is_finite()) {
            Err(format!(
                "pose has a non-finite number (xyz {:?}, rpy {:?})",
                self.xyz, rpy
            ))
        } else if self.xyz.iter().any(|v| v.abs() > MAX_MAGNITUDE) {
            Err(format!(
                "pose xyz {:?} is beyond ±{MAX_MAGNITUDE:e} m",
                self.xyz
            ))
        } else if rpy.iter().any(|v| v.abs() > MAX_MAGNITUDE) {
            // finite, but the sine of 1e308 rad is noise
            Err(format!("pose rpy {rpy:?} is beyond ±{MAX_MAGNITUDE:e} rad"))
        } else {
            Ok(())
        }
    }

    /// The transform. Catalog loading rejects poses that give both `rpy` and `rpy_deg`;
    /// here such a pose counts as unrotated.
    #[must_use]
    pub fn isometry(&self) -> Isometry3<Real> {
        let [r, p, y] = self.rpy_radians().unwrap_or([0.0; 3]);
        let [x, yy, z] = self.xyz;
        Isometry3::from_parts(
            Translation3::new(x, yy, z),
            UnitQuaternion::from_euler_angles(r, p, y),
        )
    }
}

/// A primitive or mesh shape in its own frame (URDF conventions: boxes centred, cylinders
/// centred and along z with full `length`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub enum Shape {
    /// A box with edge lengths `size` (m).
    Box {
        /// Edge lengths along x, y, z (m).
        size: [Real; 3],
    },
    /// A solid cylinder along z.
    Cylinder {
        /// Radius (m).
        radius: Real,
        /// Full length along z (m).
        length: Real,
    },
    /// A sphere.
    Sphere {
        /// Radius (m).
        radius: Real,
    },
    /// A mesh file, copied into the URDF as given.
    Mesh {
        /// Path or `package://` URI.
        filename: String,
        /// Scale per axis (default: 1 1 1).
        #[serde(default = "unit_scale")]
        scale: [Real; 3],
    },
}

fn unit_scale() -> [Real; 3] {
    [1.0; 3]
}

impl Shape {
    /// Checks that sizes are finite and positive.
    pub(crate) fn check(&self) -> Result<(), String> {
        let dims: Vec<Real> = match self {
            Shape::Box { size } => size.to_vec(),
            Shape::Cylinder { radius, length } => vec![*radius, *length],
            Shape::Sphere { radius } => vec![*radius],
            Shape::Mesh { scale, filename } => {
                if filename.is_empty() {
                    return Err("mesh with an empty file name".into());
                }
                scale.to_vec()
            }
        };
        if !dims.iter().all(|v| v.is_finite() && *v > 0.0) {
            Err(format!(
                "shape {self:?} has a size that is not finite and positive"
            ))
        } else if dims.iter().any(|v| *v > MAX_MAGNITUDE) {
            Err(format!(
                "shape {self:?} has a size beyond {MAX_MAGNITUDE:e} m"
            ))
        } else {
            Ok(())
        }
    }

    /// Volume (m³), `None` for meshes (their volume is not known without reading them).
    #[must_use]
    pub fn volume(&self) -> Option<Real> {
        match self {
            Shape::Box { size } => Some(size[0] * size[1] * size[2]),
            Shape::Cylinder { radius, length } => {
                Some(std::f64::consts::PI * radius * radius * length)
            }
            Shape::Sphere { radius } => Some(4.0 / 3.0 * std::f64::consts::PI * radius.powi(3)),
            Shape::Mesh { .. } => None,
        }
    }

    /// Inertia tensor about the shape's centre in its own frame for `mass` kg of uniform
    /// density; `None` for meshes.
    #[must_use]
    pub fn inertia(&self, mass: Real) -> Option<Matrix3<Real>> {
        let m = mass;
        match self {
            Shape::Box { size: [a, b, c] } => Some(Matrix3::from_diagonal(&Vector3::new(
                m * (b * b + c * c) / 12.0,
                m * (a * a + c * c) / 12.0,
                m * (a * a + b * b) / 12.0,
            ))),
            Shape::Cylinder {
                radius: r,
                length: h,
            } => {
                let side = m * (3.0 * r * r + h * h) / 12.0;
                Some(Matrix3::from_diagonal(&Vector3::new(
                    side,
                    side,
                    m * r * r / 2.0,
                )))
            }
            Shape::Sphere { radius: r } => Some(Matrix3::identity() * (0.4 * m * r * r)),
            Shape::Mesh { .. } => None,
        }
    }

    /// Whether the rigid motion `t` (in the shape's frame) maps the shape onto itself.
    ///
    /// Meshes are only invariant under the identity, since their content is not read.
    #[must_use]
    pub fn is_invariant_under(&self, t: &Isometry3<Real>, tol: Real) -> bool {
        if t.translation.vector.norm() > tol {
            return false;
        }
        let r = t.rotation.to_rotation_matrix().into_inner();
        match self {
            Shape::Sphere { .. } => true,
            // the axis must map to ±z; any rotation about it is fine
            Shape::Cylinder { .. } => (r[(2, 2)].abs() - 1.0).abs() <= tol,
            Shape::Box { size } => {
                // a signed permutation that only swaps edges of equal length
                (0..3).all(|col| {
                    (0..3).any(|row| {
                        (r[(row, col)].abs() - 1.0).abs() <= tol
                            && (size[row] - size[col]).abs() <= tol
                    })
                })
            }
            Shape::Mesh { .. } => (r - Matrix3::identity()).norm() <= tol,
        }
    }
}

/// A shape placed in a body frame.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Geometry {
    /// Pose of the shape's frame in the body frame (default: identity).
    #[serde(default)]
    pub origin: Pose,
    /// The shape.
    pub shape: Shape,
}

/// The transform from a parent connector frame to the mated child connector frame: a flip
/// about x (so the two +z axes point at each other and the keying +x axes coincide), then
/// the clocking turn `angle` about the new z.
#[must_use]
pub fn mating_transform(angle: Real) -> Isometry3<Real> {
    let flip = UnitQuaternion::from_axis_angle(&Vector3::x_axis(), std::f64::consts::PI);
    let turn = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), angle);
    Isometry3::from_parts(Translation3::identity(), flip * turn)
}

/// Whether two transforms are equal within `tol` (translation in m, rotation matrix entries).
#[must_use]
pub(crate) fn isometries_close(a: &Isometry3<Real>, b: &Isometry3<Real>, tol: Real) -> bool {
    (a.translation.vector - b.translation.vector).norm() <= tol
        && (a.rotation.to_rotation_matrix().into_inner()
            - b.rotation.to_rotation_matrix().into_inner())
        .norm()
            <= tol
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    #[test]
    fn rpy_deg_and_rpy_agree() {
        let a = Pose {
            xyz: [0.1, -0.2, 0.3],
            rpy: Some([0.3, -0.4, 1.1]),
            rpy_deg: None,
        };
        let b = Pose {
            xyz: [0.1, -0.2, 0.3],
            rpy: None,
            rpy_deg: Some([
                0.3f64.to_degrees(),
                (-0.4f64).to_degrees(),
                1.1f64.to_degrees(),
            ]),
        };
        assert!(isometries_close(&a.isometry(), &b.isometry(), 1e-12));
        let both = Pose {
            rpy: Some([0.0; 3]),
            rpy_deg: Some([0.0; 3]),
            ..Pose::IDENTITY
        };
        assert!(both.check().is_err());
    }

    #[test]
    fn box_symmetry_respects_edge_lengths() {
        let b = Shape::Box {
            size: [0.1, 0.1, 0.3],
        };
        let quarter_z = Isometry3::rotation(Vector3::z() * std::f64::consts::FRAC_PI_2);
        let quarter_x = Isometry3::rotation(Vector3::x() * std::f64::consts::FRAC_PI_2);
        assert!(b.is_invariant_under(&quarter_z, 1e-9));
        assert!(!b.is_invariant_under(&quarter_x, 1e-9));
        let cyl = Shape::Cylinder {
            radius: 0.1,
            length: 0.2,
        };
        assert!(cyl.is_invariant_under(&Isometry3::rotation(Vector3::z() * 0.37), 1e-9));
        assert!(!cyl.is_invariant_under(&quarter_x, 1e-9));
        assert!(cyl.is_invariant_under(
            &Isometry3::rotation(Vector3::x() * std::f64::consts::PI),
            1e-9
        ));
    }

    proptest! {
        /// Mated connector frames: same origin, opposite z, keying x turned by the angle.
        #[test]
        fn mating_flips_z_and_turns_x(angle in -7.0f64..7.0) {
            let t = mating_transform(angle);
            let z = t.rotation * Vector3::z();
            let x = t.rotation * Vector3::x();
            prop_assert!((z + Vector3::z()).norm() < 1e-12);
            prop_assert!((x - Vector3::new(angle.cos(), -angle.sin(), 0.0)).norm() < 1e-12);
            prop_assert!(t.translation.vector.norm() == 0.0);
            // mating is symmetric: the child sees the parent through the same kind of transform
            let back = t.inverse();
            prop_assert!(isometries_close(&back, &mating_transform(angle), 1e-12));
        }
    }
}
