//! Pose error (paper eq. 5–7) and the IK objective (eq. 8–9).

use nalgebra::{Isometry3, UnitQuaternion};
use serde::{Deserialize, Serialize};

use crate::Real;
use crate::chain::Chain;

/// Position and orientation error of a pose against a target.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct PoseError {
    /// E_P = ‖P_t − P‖ (m), eq. 5.
    pub position: Real,
    /// E_O = α ∈ [0, π], the rotation angle of R_t·Rᵀ (rad), eq. 6–7.
    pub orientation: Real,
}

/// The rotation angle α ∈ [0, π] of a unit quaternion.
///
/// `2·atan2(‖v‖, |w|)` keeps full precision near zero, where `2·acos(w)` loses half the
/// digits (it could not resolve the 1e-6 rad refinement tolerance reliably).
#[inline]
#[must_use]
pub fn rotation_angle(q: &UnitQuaternion<Real>) -> Real {
    let q = q.quaternion();
    let (s, c) = (q.imag().norm(), q.w.abs());
    // near the identity (every FK check of a solution) atan(t) = t − t³/3 + … equals t to
    // within t²/3 ≤ 3e-17 relative, half an ulp: no libm call
    if s <= 1e-8 * c {
        return 2.0 * (s / c);
    }
    2.0 * s.atan2(c)
}

/// E_P and E_O of `actual` against `target` (eq. 5–7). Symmetric in its arguments.
#[inline]
#[must_use]
pub fn pose_error(target: &Isometry3<Real>, actual: &Isometry3<Real>) -> PoseError {
    PoseError {
        position: (target.translation.vector - actual.translation.vector).norm(),
        orientation: rotation_angle(&(target.rotation * actual.rotation.inverse())),
    }
}

/// The objective f = w_p·E_P + w_o·E_O of eq. 8 with the weights of eq. 9.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Objective {
    /// Position weight w_p (1).
    pub w_p: Real,
    /// Orientation weight w_o = √(λ_KC·‖P_d‖)/π, or 0 for position-only targets.
    pub w_o: Real,
}

impl Objective {
    /// Weights of eq. 9 for this chain and target: w_p = 1, w_o = √(λ_KC·‖P_d‖)/π with
    /// λ_KC = [`Chain::lambda_kc`] and ‖P_d‖ the target's distance from the base origin.
    #[must_use]
    pub fn for_target(chain: &Chain, target: &Isometry3<Real>) -> Objective {
        let pd = target.translation.vector.norm();
        Objective {
            w_p: 1.0,
            w_o: (chain.lambda_kc() * pd).sqrt() / std::f64::consts::PI,
        }
    }

    /// Position-only target: w_o = 0.
    #[must_use]
    pub fn position_only() -> Objective {
        Objective { w_p: 1.0, w_o: 0.0 }
    }

    /// f = w_p·E_P + w_o·E_O.
    #[inline]
    #[must_use]
    pub fn eval(&self, e: &PoseError) -> Real {
        self.w_p * e.position + self.w_o * e.orientation
    }

    /// F_limit = F_obj(T_t, I) of eq. 16: the objective of the base frame itself, an upper
    /// bound scale for the errors a posture can have.
    #[must_use]
    pub fn f_limit(&self, target: &Isometry3<Real>) -> Real {
        self.eval(&pose_error(target, &Isometry3::identity()))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Unit, Vector3};

    #[test]
    fn rotation_angle_near_the_identity_is_atan2_to_the_last_bits() {
        let axis = Unit::new_normalize(Vector3::new(0.3, -0.5, 0.8));
        for e in 4..=300 {
            let angle = 10f64.powf(-(e as f64) / 20.0);
            let q = UnitQuaternion::from_axis_angle(&axis, angle);
            let (s, c) = (q.quaternion().imag().norm(), q.quaternion().w.abs());
            let reference = 2.0 * s.atan2(c);
            let got = rotation_angle(&q);
            assert!(
                (got - reference).abs() <= 2.0 * f64::EPSILON * reference,
                "{angle:e}: {got:e} vs {reference:e}"
            );
            assert!(
                (got - angle).abs() <= 1e-15 * angle.max(1e-3),
                "{angle:e}: {got:e}"
            );
        }
    }
}
