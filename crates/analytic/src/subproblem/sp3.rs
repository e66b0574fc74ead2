//! Subproblem 3: `‖R(k, θ)·p1 − p2‖ = d` — circle and sphere.

use nalgebra::Vector3;

use super::{Solutions, sp4};
use crate::Real;

/// θ with `‖R(k, θ)·p1 − p2‖ = d` (`k` unit, `d ≥ 0`).
///
/// Squaring gives `p2ᵀ·R(k, θ)·p1 = (‖p1‖² + ‖p2‖² − d²)/2`, subproblem 4 with `h = p2`:
/// two solutions, one at tangency (an elbow stretched straight), least-squares just beyond.
#[must_use]
pub fn sp3(
    k: &Vector3<Real>,
    p1: &Vector3<Real>,
    p2: &Vector3<Real>,
    d: Real,
) -> Solutions<Real, 2> {
    let rhs = 0.5 * (p1.norm_squared() + p2.norm_squared() - d * d);
    sp4(p2, k, p1, rhs)
}

#[cfg(test)]
mod tests {
    use super::super::test_util::*;
    use super::super::{Kind, rot};
    use super::*;

    #[test]
    fn both_solutions_have_the_distance() {
        let mut r = rng(31);
        for _ in 0..200 {
            let (k, p1, p2, t) = (unit(&mut r), vec3(&mut r), vec3(&mut r), angle(&mut r));
            let d = (rot(&k, t) * p1 - p2).norm();
            let s = sp3(&k, &p1, &p2, d);
            assert!(
                s.values.iter().any(|&v| dist(v, t) < 1e-6),
                "{t} not in {s:?}"
            );
            for &v in &s.values {
                assert!(((rot(&k, v) * p1 - p2).norm() - d).abs() < 1e-9);
            }
        }
    }

    #[test]
    fn out_of_reach_is_empty() {
        let s = sp3(
            &Vector3::z(),
            &Vector3::x(),
            &Vector3::new(3.0, 0.0, 0.0),
            0.5,
        );
        assert!(s.is_empty() && s.kind == Kind::LeastSquares);
    }
}
