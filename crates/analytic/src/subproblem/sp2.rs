//! Subproblem 2: `R(k1, θ1)·p1 = R(k2, θ2)·p2` — two circles.

use nalgebra::Vector3;

use super::{DEGENERATE, Kind, LS_KEEP, Solutions, sp1};
use crate::Real;

/// (θ1, θ2) with `R(k1, θ1)·p1 = R(k2, θ2)·p2` (`k1`, `k2` unit, not parallel).
///
/// The common point `v` lies on both circles: `k1ᵀv = k1ᵀp1`, `k2ᵀv = k2ᵀp2`, `‖v‖ = ‖p1‖`,
/// so `v = α·k1 + β·k2 ± γ·(k1 × k2)`: two solutions, one at tangency, least-squares
/// (γ = 0) when the circles miss each other narrowly. Infinitely many when `p1` lies on
/// `k1` (θ1 free, `free: 0`) or `p2` on `k2` (`free: 1`).
#[must_use]
pub fn sp2(
    k1: &Vector3<Real>,
    p1: &Vector3<Real>,
    k2: &Vector3<Real>,
    p2: &Vector3<Real>,
) -> Solutions<[Real; 2], 2> {
    let scale = p1.norm().max(p2.norm());
    let zero = DEGENERATE * scale;
    let on1 = (p1 - k1 * k1.dot(p1)).norm() <= zero;
    let on2 = (p2 - k2 * k2.dot(p2)).norm() <= zero;
    if on1 || on2 {
        // one side is a point: the other angle is subproblem 1, the point's angle free
        let (free, s) = if on1 {
            (0, sp1(k2, p2, p1))
        } else {
            (1, sp1(k1, p1, p2))
        };
        let mut out = Solutions::new(Kind::Infinite { free });
        if let Kind::Infinite { .. } = s.kind {
            // both are points on their axes: both angles free (the caller samples one)
            out.values.push([0.0, 0.0]);
            return out;
        }
        for &t in &s.values {
            out.values.push(if on1 { [0.0, t] } else { [t, 0.0] });
        }
        if s.kind == Kind::LeastSquares {
            out.kind = Kind::LeastSquares;
        }
        return out;
    }
    let c = k1.dot(k2);
    let sin2 = 1.0 - c * c;
    let (a1, a2) = (k1.dot(p1), k2.dot(p2));
    // [1 c; c 1]·[α; β] = [a1; a2]
    let alpha = (a1 - c * a2) / sin2;
    let beta = (a2 - c * a1) / sin2;
    let base = k1 * alpha + k2 * beta;
    let n = k1.cross(k2);
    let r2 = 0.5 * (p1.norm_squared() + p2.norm_squared());
    let g2 = (r2 - base.norm_squared()) / sin2;
    let lengths_differ = (p1.norm() - p2.norm()).abs() > 1e-12 * scale;
    let mut out = Solutions::new(if lengths_differ {
        Kind::LeastSquares
    } else {
        Kind::Exact
    });
    let gammas: [Real; 2] = if g2 >= 0.0 {
        let g = g2.sqrt();
        [g, -g]
    } else if -g2 <= LS_KEEP * scale * scale {
        out.kind = Kind::LeastSquares;
        [0.0, 0.0]
    } else {
        out.kind = Kind::LeastSquares;
        return out;
    };
    for (i, g) in gammas.into_iter().enumerate() {
        if i == 1 && g == gammas[0] {
            break;
        }
        let v = base + n * g;
        let t1 = sp1(k1, p1, &v);
        let t2 = sp1(k2, p2, &v);
        if let (Some(&x), Some(&y)) = (t1.values.first(), t2.values.first()) {
            out.values.push([x, y]);
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::super::rot;
    use super::super::test_util::*;
    use super::*;

    #[test]
    fn both_circle_intersections() {
        let mut r = rng(21);
        for _ in 0..200 {
            let (k1, k2, p1) = (unit(&mut r), unit(&mut r), vec3(&mut r));
            let (t1, t2) = (angle(&mut r), angle(&mut r));
            // p2 chosen so that (t1, t2) solves it
            let p2 = rot(&k2, -t2) * (rot(&k1, t1) * p1);
            let s = sp2(&k1, &p1, &k2, &p2);
            assert!(
                s.values
                    .iter()
                    .any(|v| dist(v[0], t1) < 1e-6 && dist(v[1], t2) < 1e-6),
                "({t1}, {t2}) not in {s:?}"
            );
            for v in &s.values {
                let e = rot(&k1, v[0]) * p1 - rot(&k2, v[1]) * p2;
                assert!(e.norm() < 1e-8, "{e}");
            }
        }
    }

    #[test]
    fn point_on_first_axis_frees_the_first_angle() {
        let k1 = Vector3::z();
        let k2 = Vector3::x();
        let p1 = Vector3::new(0.0, 0.0, 1.0);
        let p2 = Vector3::new(0.0, 1.0, 0.0);
        let s = sp2(&k1, &p1, &k2, &p2);
        assert_eq!(s.kind, Kind::Infinite { free: 0 });
        let v = s.values[0];
        assert!((rot(&k2, v[1]) * p2 - p1).norm() < 1e-12);
    }
}
