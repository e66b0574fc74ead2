//! Subproblem 4: `hᵀ·R(k, θ)·p = d` — circle and plane; and the scalar equation
//! `a·sin θ + b·cos θ = c` every other subproblem reduces to.

use nalgebra::Vector3;

use super::{DEGENERATE, Kind, LS_KEEP, Solutions, linear_form};
use crate::Real;

/// θ with `a·sin θ + b·cos θ = c`; `scale` is the size of the terms (for the zero tests).
///
/// Two solutions (one when tangent); least-squares `θ = atan2(a, b)` (or its opposite) when
/// `|c|` exceeds `√(a² + b²)` by less than [`LS_KEEP`]·scale, none beyond; infinitely many
/// when `a`, `b` and `c` all vanish.
#[must_use]
pub fn trig1(a: Real, b: Real, c: Real, scale: Real) -> Solutions<Real, 2> {
    let r = a.hypot(b);
    let zero = DEGENERATE * scale;
    if r <= zero {
        if c.abs() <= 1e3 * zero {
            return Solutions::one(0.0, Kind::Infinite { free: 0 });
        }
        return Solutions::new(Kind::LeastSquares);
    }
    // a·sin θ + b·cos θ = r·cos(θ − φ)
    let phi = a.atan2(b);
    let ratio = c / r;
    if ratio.abs() > 1.0 {
        if c.abs() - r > LS_KEEP * scale {
            return Solutions::new(Kind::LeastSquares);
        }
        let t = if c > 0.0 {
            phi
        } else {
            phi + std::f64::consts::PI
        };
        return Solutions::one(t, Kind::LeastSquares);
    }
    let delta = ratio.acos();
    let mut s = Solutions::new(Kind::Exact);
    s.values.push(phi + delta);
    if delta > 0.0 {
        s.values.push(phi - delta);
    }
    s
}

/// θ with `hᵀ·R(k, θ)·p = d` (`k` unit): the plane `hᵀx = d` cut by the circle `p` sweeps
/// about `k`. Infinitely many when the circle lies in the plane (e.g. `p` on the axis).
#[must_use]
pub fn sp4(h: &Vector3<Real>, k: &Vector3<Real>, p: &Vector3<Real>, d: Real) -> Solutions<Real, 2> {
    let [a, b, c] = linear_form(h, k, p);
    trig1(a, b, d - c, h.norm() * p.norm() + d.abs())
}

#[cfg(test)]
mod tests {
    use super::super::rot;
    use super::super::test_util::*;
    use super::*;

    #[test]
    fn finds_the_generating_angle_among_two() {
        let mut r = rng(41);
        for _ in 0..200 {
            let (h, k, p, t) = (vec3(&mut r), unit(&mut r), vec3(&mut r), angle(&mut r));
            let d = h.dot(&(rot(&k, t) * p));
            let s = sp4(&h, &k, &p, d);
            assert!(
                s.values.iter().any(|&v| dist(v, t) < 1e-7),
                "{t} not in {s:?}"
            );
            for &v in &s.values {
                assert!((h.dot(&(rot(&k, v) * p)) - d).abs() < 1e-10);
            }
        }
    }

    #[test]
    fn tangent_plane_gives_one_solution() {
        // the circle of x about z touches the plane y = 1 at θ = π/2
        let s = sp4(&Vector3::y(), &Vector3::z(), &Vector3::x(), 1.0);
        assert_eq!(s.values.len(), 1);
        assert!(dist(s.values[0], std::f64::consts::FRAC_PI_2) < 1e-7);
    }

    #[test]
    fn circle_in_the_plane_is_infinite_and_far_plane_empty() {
        let s = sp4(&Vector3::z(), &Vector3::z(), &Vector3::x(), 0.0);
        assert_eq!(s.kind, Kind::Infinite { free: 0 });
        let far = sp4(&Vector3::y(), &Vector3::z(), &Vector3::x(), 2.0);
        assert!(far.is_empty() && far.kind == Kind::LeastSquares);
    }
}
