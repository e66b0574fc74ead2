//! Every conversion between nalgebra (the rest of modik) and parry's glam-based math lives
//! here, so a change of either library touches one file.

use nalgebra::{Isometry3, Vector3};
#[cfg(test)]
use nalgebra::{Translation3, UnitQuaternion};
use parry3d_f64::math::{Pose, Rotation, Vector};

use crate::Real;

/// nalgebra isometry → parry pose.
#[inline]
pub(crate) fn pose_from_isometry(iso: &Isometry3<Real>) -> Pose {
    let q = iso.rotation.quaternion();
    let t = &iso.translation.vector;
    Pose::from_parts(
        Vector::new(t.x, t.y, t.z),
        Rotation::from_xyzw(q.i, q.j, q.k, q.w),
    )
}

/// parry pose → nalgebra isometry.
#[cfg(test)]
pub(crate) fn isometry_from_pose(pose: &Pose) -> Isometry3<Real> {
    let r = pose.rotation;
    let t = pose.translation;
    Isometry3::from_parts(
        Translation3::new(t.x, t.y, t.z),
        UnitQuaternion::new_normalize(nalgebra::Quaternion::new(r.w, r.x, r.y, r.z)),
    )
}

/// URDF cylinders (and capsules) lie along their frame's z axis with full `length`; parry's
/// lie along y with a half height. This is the frame change from the parry shape frame to the
/// URDF geometry frame: a +90° rotation about x, which maps parry's +y onto URDF's +z.
#[must_use]
pub(crate) fn urdf_z_from_parry_y() -> Isometry3<Real> {
    Isometry3::rotation(Vector3::x() * std::f64::consts::FRAC_PI_2)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pose_round_trip_is_exact_to_rounding() {
        let iso = Isometry3::from_parts(
            Translation3::new(0.1, -0.2, 0.3),
            UnitQuaternion::from_euler_angles(0.3, -1.1, 2.5),
        );
        let back = isometry_from_pose(&pose_from_isometry(&iso));
        assert!((back.translation.vector - iso.translation.vector).norm() < 1e-15);
        assert!(back.rotation.angle_to(&iso.rotation) < 1e-12);
    }

    #[test]
    fn points_transform_the_same_in_both_libraries() {
        let iso = Isometry3::from_parts(
            Translation3::new(0.4, 0.5, -0.6),
            UnitQuaternion::from_euler_angles(-0.7, 0.2, 1.9),
        );
        let p = nalgebra::Point3::new(0.3, -0.8, 0.25);
        let expected = iso * p;
        let got = pose_from_isometry(&iso) * Vector::new(p.x, p.y, p.z);
        let got = nalgebra::Point3::new(got.x, got.y, got.z);
        assert!((got - expected).norm() < 1e-14);
    }

    #[test]
    fn parry_y_axis_maps_to_urdf_z_axis() {
        let r = urdf_z_from_parry_y();
        let y = r * Vector3::y();
        assert!((y - Vector3::z()).norm() < 1e-15);
        // and the same through parry: a point on parry's +y lands on URDF's +z
        let p = pose_from_isometry(&r) * Vector::Y;
        assert!((p - Vector::Z).length() < 1e-15);
    }
}
