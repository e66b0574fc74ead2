//! Subproblem 1: `R(k, θ)·p1 = p2` — circle and point.

use nalgebra::Vector3;

use super::{DEGENERATE, Kind, LS_KEEP, Solutions};
use crate::Real;

/// θ with `R(k, θ)·p1 = p2` (`k` unit).
///
/// Least-squares (the θ minimising `‖R(k, θ)·p1 − p2‖`) when `p1` and `p2` differ in
/// length or in height along `k`; infinitely many when `p1` (or `p2`) lies on the axis.
#[must_use]
pub fn sp1(k: &Vector3<Real>, p1: &Vector3<Real>, p2: &Vector3<Real>) -> Solutions<Real, 1> {
    let a = p1 - k * k.dot(p1);
    let b = p2 - k * k.dot(p2);
    let scale = p1.norm().max(p2.norm());
    let (na, nb) = (a.norm(), b.norm());
    let theta = k.dot(&a.cross(&b)).atan2(a.dot(&b));
    if na <= DEGENERATE * scale || nb <= DEGENERATE * scale {
        // a point on the axis: any θ when both are, none when only one is
        if (p1 - p2).norm() <= LS_KEEP * scale.max(Real::MIN_POSITIVE) {
            return Solutions::one(0.0, Kind::Infinite { free: 0 });
        }
        return Solutions::new(Kind::LeastSquares);
    }
    let miss = (na - nb).abs() + (k.dot(p1) - k.dot(p2)).abs();
    if miss > 1e-12 * scale {
        if miss > LS_KEEP * scale {
            return Solutions::new(Kind::LeastSquares);
        }
        return Solutions::one(theta, Kind::LeastSquares);
    }
    Solutions::one(theta, Kind::Exact)
}

#[cfg(test)]
mod tests {
    use super::super::rot;
    use super::super::test_util::*;
    use super::*;

    #[test]
    fn recovers_the_angle() {
        let mut r = rng(11);
        for _ in 0..200 {
            let (k, p1, t) = (unit(&mut r), vec3(&mut r), angle(&mut r));
            let s = sp1(&k, &p1, &(rot(&k, t) * p1));
            assert_eq!(s.kind, Kind::Exact);
            assert!(dist(s.values[0], t) < 1e-9, "{} vs {t}", s.values[0]);
        }
    }

    #[test]
    fn point_on_the_axis_is_infinite() {
        let k = Vector3::z();
        let s = sp1(
            &k,
            &Vector3::new(0.0, 0.0, 0.4),
            &Vector3::new(0.0, 0.0, 0.4),
        );
        assert_eq!(s.kind, Kind::Infinite { free: 0 });
    }

    #[test]
    fn unequal_lengths_are_least_squares() {
        let k = Vector3::z();
        let s = sp1(&k, &Vector3::x(), &Vector3::new(0.0, 1.00001, 0.0));
        assert_eq!(s.kind, Kind::LeastSquares);
        assert!(dist(s.values[0], std::f64::consts::FRAC_PI_2) < 1e-12);
        assert!(sp1(&k, &Vector3::x(), &Vector3::new(0.0, 2.0, 0.0)).is_empty());
    }
}
