//! Subproblem 5: `p0 + R(k1, θ1)·p1 = R(k2, θ2)·(p2 + R(k3, θ3)·p3)` — three circles.

use nalgebra::{Matrix2x4, Vector2, Vector3};

use super::{Kind, Solutions, linear_form, sp1, sp6_linear};
use crate::Real;

/// (θ1, θ2, θ3) with `p0 + R(k1, θ1)·p1 = R(k2, θ2)·(p2 + R(k3, θ3)·p3)` (unit axes; `k2`
/// parallel to neither `k1` nor `k3`).
///
/// Write `v1 = p0 + R(k1, θ1)·p1` and `v3 = p2 + R(k3, θ3)·p3`. A rotation about `k2` maps
/// `v3` onto `v1` exactly when both have the same height along `k2` and the same length.
/// Both conditions are linear in `(sin, cos)` of θ1 and θ3, so (θ1, θ3) solve the core of
/// subproblem 6 (≤ 4 solutions) and θ2 is subproblem 1.
#[must_use]
pub fn sp5(
    p0: &Vector3<Real>,
    k1: &Vector3<Real>,
    p1: &Vector3<Real>,
    k2: &Vector3<Real>,
    p2: &Vector3<Real>,
    k3: &Vector3<Real>,
    p3: &Vector3<Real>,
) -> Solutions<[Real; 3], 4> {
    // k2ᵀv1 = k2ᵀv3
    let h1 = linear_form(k2, k1, p1);
    let h3 = linear_form(k2, k3, p3);
    // ‖v1‖² = ‖p0‖² + ‖p1‖² + 2·p0ᵀR(k1, θ1)p1, likewise for v3
    let n1 = linear_form(p0, k1, p1);
    let n3 = linear_form(p2, k3, p3);
    let a = Matrix2x4::new(
        h1[0],
        h1[1],
        -h3[0],
        -h3[1],
        2.0 * n1[0],
        2.0 * n1[1],
        -2.0 * n3[0],
        -2.0 * n3[1],
    );
    let b = Vector2::new(
        k2.dot(p2) + h3[2] - k2.dot(p0) - h1[2],
        p2.norm_squared() + p3.norm_squared() + 2.0 * n3[2]
            - p0.norm_squared()
            - p1.norm_squared()
            - 2.0 * n1[2],
    );
    let core = sp6_linear(&a, &b);
    let mut out = Solutions::new(core.kind);
    if let Kind::Infinite { free } = core.kind {
        // θ1 or θ3 free: report which, in this subproblem's numbering (θ2 is index 1)
        out.kind = Kind::Infinite {
            free: if free == 0 { 0 } else { 2 },
        };
    }
    for [t1, t3] in core.values {
        let v1 = p0 + super::rot(k1, t1) * p1;
        let v3 = p2 + super::rot(k3, t3) * p3;
        let s = sp1(k2, &v3, &v1);
        match s.kind {
            Kind::Infinite { .. } if out.kind == Kind::Exact => {
                out.kind = Kind::Infinite { free: 1 };
            }
            Kind::LeastSquares if out.kind == Kind::Exact => out.kind = Kind::LeastSquares,
            _ => {}
        }
        if let Some(&t2) = s.values.first() {
            out.values.push([t1, t2, t3]);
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
    fn random_three_circle_problems() {
        let mut r = rng(51);
        for _ in 0..300 {
            let (k1, k2, k3) = (unit(&mut r), unit(&mut r), unit(&mut r));
            let (p1, p2, p3) = (vec3(&mut r), vec3(&mut r), vec3(&mut r));
            let (t1, t2, t3) = (angle(&mut r), angle(&mut r), angle(&mut r));
            let rhs = rot(&k2, t2) * (p2 + rot(&k3, t3) * p3);
            let p0 = rhs - rot(&k1, t1) * p1;
            let s = sp5(&p0, &k1, &p1, &k2, &p2, &k3, &p3);
            assert!(
                s.values.iter().any(|v| dist(v[0], t1) < 1e-5
                    && dist(v[1], t2) < 1e-5
                    && dist(v[2], t3) < 1e-5),
                "({t1}, {t2}, {t3}) not in {s:?}"
            );
            for v in &s.values {
                let e = p0 + rot(&k1, v[0]) * p1 - rot(&k2, v[1]) * (p2 + rot(&k3, v[2]) * p3);
                assert!(e.norm() < 1e-7, "{e}");
            }
        }
    }
}
