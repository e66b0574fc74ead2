//! The broad phase: every shape is enclosed in a capsule (a segment swept by a sphere), and
//! two shapes whose capsules are farther apart than the margin cannot collide. Capsules hug
//! the long, thin links of arms far better than spheres or world-aligned boxes, and the
//! segment–segment distance is a few dozen flops.

use parry3d_f64::math::Vector;
use parry3d_f64::shape::Shape;

use crate::Real;

/// A capsule enclosing a shape, in the shape's frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Capsule {
    pub(crate) a: Vector,
    pub(crate) b: Vector,
    pub(crate) radius: Real,
}

/// The capsule of a box with these half extents centred at `center`: its longest axis, swept
/// by the half diagonal of the other two (every point of the box is that close to the axis).
fn box_capsule(center: Vector, half: Vector) -> Capsule {
    let h = [half.x, half.y, half.z];
    let long = (0..3).max_by(|&i, &j| h[i].total_cmp(&h[j])).unwrap_or(0);
    let mut axis = Vector::ZERO;
    axis[long] = h[long];
    let radius = (0..3)
        .filter(|&i| i != long)
        .map(|i| h[i] * h[i])
        .sum::<Real>()
        .sqrt();
    Capsule {
        a: center - axis,
        b: center + axis,
        radius,
    }
}

/// The enclosing capsule of a parry shape: exact for cylinders (whose capsule adds only the
/// caps), capsules and balls; from the box (or local AABB) otherwise.
pub(crate) fn enclosing_capsule(shape: &dyn Shape) -> Capsule {
    if let Some(c) = shape.as_cylinder() {
        let h = Vector::new(0.0, c.half_height, 0.0);
        return Capsule {
            a: -h,
            b: h,
            radius: c.radius,
        };
    }
    if let Some(c) = shape.as_capsule() {
        return Capsule {
            a: c.segment.a,
            b: c.segment.b,
            radius: c.radius,
        };
    }
    if let Some(b) = shape.as_ball() {
        return Capsule {
            a: Vector::ZERO,
            b: Vector::ZERO,
            radius: b.radius,
        };
    }
    if let Some(c) = shape.as_cuboid() {
        return box_capsule(Vector::ZERO, c.half_extents);
    }
    let aabb = shape.compute_local_aabb();
    box_capsule((aabb.mins + aabb.maxs) * 0.5, (aabb.maxs - aabb.mins) * 0.5)
}

/// Squared distance between segments `p1q1` and `p2q2` (Ericson, Real-Time Collision
/// Detection, 5.1.9), degenerate segments included.
#[inline]
pub(crate) fn segment_distance_squared(p1: Vector, q1: Vector, p2: Vector, q2: Vector) -> Real {
    const EPS: Real = 1e-18;
    let d1 = q1 - p1;
    let d2 = q2 - p2;
    let r = p1 - p2;
    let a = d1.dot(d1);
    let e = d2.dot(d2);
    let f = d2.dot(r);
    let (s, t);
    if a <= EPS && e <= EPS {
        return r.dot(r);
    }
    if a <= EPS {
        s = 0.0;
        t = (f / e).clamp(0.0, 1.0);
    } else {
        let c = d1.dot(r);
        if e <= EPS {
            t = 0.0;
            s = (-c / a).clamp(0.0, 1.0);
        } else {
            let b = d1.dot(d2);
            let denom = a * e - b * b;
            let mut s0 = if denom > EPS {
                ((b * f - c * e) / denom).clamp(0.0, 1.0)
            } else {
                0.0
            };
            let mut t0 = (b * s0 + f) / e;
            if t0 < 0.0 {
                t0 = 0.0;
                s0 = (-c / a).clamp(0.0, 1.0);
            } else if t0 > 1.0 {
                t0 = 1.0;
                s0 = ((b - c) / a).clamp(0.0, 1.0);
            }
            s = s0;
            t = t0;
        }
    }
    let c1 = p1 + d1 * s;
    let c2 = p2 + d2 * t;
    (c1 - c2).length_squared()
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn brute(p1: Vector, q1: Vector, p2: Vector, q2: Vector) -> Real {
        let n = 400;
        let mut best = Real::INFINITY;
        for i in 0..=n {
            let x = p1 + (q1 - p1) * (i as Real / n as Real);
            // closest point on the second segment to x, exactly
            let d = q2 - p2;
            let t = if d.length_squared() > 0.0 {
                ((x - p2).dot(d) / d.length_squared()).clamp(0.0, 1.0)
            } else {
                0.0
            };
            best = best.min((x - (p2 + d * t)).length());
        }
        best
    }

    fn v() -> impl Strategy<Value = Vector> {
        (-1.0..1.0f64, -1.0..1.0f64, -1.0..1.0f64).prop_map(|(x, y, z)| Vector::new(x, y, z))
    }

    proptest! {
        #[test]
        fn segment_distance_matches_dense_sampling(p1 in v(), q1 in v(), p2 in v(), q2 in v()) {
            let got = segment_distance_squared(p1, q1, p2, q2).sqrt();
            let want = brute(p1, q1, p2, q2);
            // sampling the first segment every 1/400 over-estimates by at most half a step
            prop_assert!(got <= want + 1e-12, "{got} > {want}");
            prop_assert!(want - got <= 0.5 * (q1 - p1).length() / 400.0 + 1e-12, "{got} vs {want}");
        }
    }

    #[test]
    fn parallel_and_degenerate_segments() {
        let o = Vector::ZERO;
        let x = Vector::X;
        let up = Vector::new(0.0, 1.0, 0.0);
        assert!((segment_distance_squared(o, x, up, up + x) - 1.0).abs() < 1e-15);
        assert!((segment_distance_squared(o, o, up, up) - 1.0).abs() < 1e-15);
        assert!(
            (segment_distance_squared(
                o,
                x,
                Vector::new(2.0, 0.0, 0.0),
                Vector::new(2.0, 0.0, 0.0)
            ) - 1.0)
                .abs()
                < 1e-15
        );
    }

    #[test]
    fn box_capsule_contains_corners() {
        let half = Vector::new(0.1, 0.4, 0.2);
        let c = box_capsule(Vector::new(1.0, 0.0, 0.0), half);
        for sx in [-1.0, 1.0] {
            for sy in [-1.0, 1.0] {
                for sz in [-1.0, 1.0] {
                    let p = Vector::new(1.0 + sx * half.x, sy * half.y, sz * half.z);
                    let d = segment_distance_squared(p, p, c.a, c.b).sqrt();
                    assert!(d <= c.radius + 1e-15, "corner {p:?} at {d} > {}", c.radius);
                }
            }
        }
        assert_eq!(c.a.y, -0.4);
    }
}
