//! The canonical geometric subproblems of IK-Geo (Elias & Wen, "IK-Geo: Unified Robot
//! Inverse Kinematics Using Subproblem Decomposition", 2022/2024), one file each.
//!
//! `R(k, θ)` is the rotation by θ about the unit axis `k` (through the origin). Each
//! subproblem returns *every* solution together with a [`Kind`]: exact, least-squares (no
//! exact solution; the returned angles minimise the subproblem's residual and the caller
//! must verify them), or infinitely many (one angle is free; the returned values take it
//! at 0 and the caller samples it).
//!
//! | | equation | solutions |
//! |---|---|---|
//! | [`sp1`] | `R(k, θ)·p1 = p2` | 1 |
//! | [`sp2`] | `R(k1, θ1)·p1 = R(k2, θ2)·p2` | ≤ 2 |
//! | [`sp3`] | `‖R(k, θ)·p1 − p2‖ = d` | ≤ 2 |
//! | [`sp4`] | `hᵀ·R(k, θ)·p = d` | ≤ 2 |
//! | [`sp5`] | `p0 + R(k1, θ1)·p1 = R(k2, θ2)·(p2 + R(k3, θ3)·p3)` | ≤ 4 |
//! | [`sp6`] | two equations `Σ hᵢᵀ·R(kᵢ, θ)·pᵢ = d` in two angles | ≤ 4 |
//!
//! Every equation here is linear in `(sin θ, cos θ)` of each angle, which is how all of
//! them are solved: SP1 by `atan2`, SP3/SP4 as `a·sin θ + b·cos θ = c`, SP5 and SP6 as two
//! linear equations in two unit vectors (a degree-2 trigonometric polynomial, a quartic in
//! the tangent half-angle, see [`roots`]).

use arrayvec::ArrayVec;
use nalgebra::{Matrix3, Vector3};

use crate::Real;

pub mod roots;
mod sp1;
mod sp2;
mod sp3;
mod sp4;
mod sp5;
mod sp6;

pub use sp1::sp1;
pub use sp2::sp2;
pub use sp3::sp3;
pub use sp4::{sp4, trig1};
pub use sp5::sp5;
pub use sp6::{sp6, sp6_linear};

/// Relative size below which a length or a sine counts as zero in the degeneracy tests of
/// the subproblems (a vector on a rotation axis, parallel axes). Near-singular poses 1e-6
/// rad from a singularity are far above it; exactly singular ones (FK of a singular joint
/// vector) sit at rounding level, far below it.
pub const DEGENERATE: Real = 1e-9;

/// Least-squares answers whose residual exceeds this share of the problem's scale are
/// dropped instead of returned: no Newton polish could turn them into solutions.
pub const LS_KEEP: Real = 1e-4;

/// How a subproblem's answer relates to its equation.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    /// The returned angles solve the equation (up to rounding).
    Exact,
    /// No exact solution: the angles minimise the residual, or the set is empty when even
    /// that residual is large ([`LS_KEEP`]).
    LeastSquares,
    /// Infinitely many solutions: angle number `free` (0-based) is arbitrary; the returned
    /// values take it at 0.
    Infinite {
        /// Which output angle is free.
        free: u8,
    },
}

/// Solutions of a subproblem: at most `N` values of type `T` and their [`Kind`].
#[derive(Debug, Clone, PartialEq)]
pub struct Solutions<T, const N: usize> {
    /// The solutions.
    pub values: ArrayVec<T, N>,
    /// Exact, least-squares or infinitely many.
    pub kind: Kind,
}

impl<T, const N: usize> Solutions<T, N> {
    pub(crate) fn new(kind: Kind) -> Self {
        Solutions {
            values: ArrayVec::new(),
            kind,
        }
    }

    pub(crate) fn one(value: T, kind: Kind) -> Self {
        let mut s = Solutions::new(kind);
        s.values.push(value);
        s
    }

    /// Whether no solution was returned.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.values.is_empty()
    }
}

/// `R(k, θ)` by Rodrigues' formula (`k` unit).
#[must_use]
pub fn rot(k: &Vector3<Real>, theta: Real) -> Matrix3<Real> {
    let (s, c) = modik_kinematics::sin_cos(theta);
    rot_sin_cos(k, s, c)
}

/// [`rot`] by the angle whose sine and cosine are `s` and `c`.
#[inline]
pub(crate) fn rot_sin_cos(k: &Vector3<Real>, s: Real, c: Real) -> Matrix3<Real> {
    // Rodrigues with [k]×² = k·kᵀ − I for a unit k: c·I + s·[k]× + (1 − c)·k·kᵀ
    let t = 1.0 - c;
    let (x, y, z) = (k.x, k.y, k.z);
    Matrix3::new(
        c + t * x * x,
        t * x * y - s * z,
        t * x * z + s * y,
        t * x * y + s * z,
        c + t * y * y,
        t * y * z - s * x,
        t * x * z - s * y,
        t * y * z + s * x,
        c + t * z * z,
    )
}

/// Coefficients `(a, b, c)` with `hᵀ·R(k, θ)·p = a·sin θ + b·cos θ + c`.
#[inline]
pub(crate) fn linear_form(h: &Vector3<Real>, k: &Vector3<Real>, p: &Vector3<Real>) -> [Real; 3] {
    let along = k * k.dot(p);
    [h.dot(&k.cross(p)), h.dot(&(p - along)), h.dot(&along)]
}

#[cfg(test)]
pub(crate) mod test_util {
    use super::*;
    use rand::{RngExt, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    pub(crate) fn rng(seed: u64) -> ChaCha8Rng {
        ChaCha8Rng::seed_from_u64(seed)
    }

    pub(crate) fn vec3(r: &mut ChaCha8Rng) -> Vector3<Real> {
        Vector3::new(
            r.random_range(-1.0..1.0),
            r.random_range(-1.0..1.0),
            r.random_range(-1.0..1.0),
        )
    }

    pub(crate) fn unit(r: &mut ChaCha8Rng) -> Vector3<Real> {
        loop {
            let v = vec3(r);
            if v.norm() > 0.2 {
                return v.normalize();
            }
        }
    }

    pub(crate) fn angle(r: &mut ChaCha8Rng) -> Real {
        r.random_range(-std::f64::consts::PI..std::f64::consts::PI)
    }

    /// Angle difference modulo 2π.
    pub(crate) fn dist(a: Real, b: Real) -> Real {
        let d = (a - b).rem_euclid(std::f64::consts::TAU);
        d.min(std::f64::consts::TAU - d)
    }
}

#[cfg(test)]
mod tests {
    use super::test_util::*;
    use super::*;

    #[test]
    fn rodrigues_matches_nalgebra() {
        let mut r = rng(1);
        for _ in 0..50 {
            let k = unit(&mut r);
            let t = angle(&mut r);
            let ours = rot(&k, t);
            let theirs = nalgebra::Rotation3::from_axis_angle(&nalgebra::Unit::new_unchecked(k), t);
            assert!((ours - theirs.matrix()).norm() < 1e-14);
        }
    }

    #[test]
    fn linear_form_is_the_rotation() {
        let mut r = rng(2);
        for _ in 0..50 {
            let (h, k, p) = (vec3(&mut r), unit(&mut r), vec3(&mut r));
            let t = angle(&mut r);
            let [a, b, c] = linear_form(&h, &k, &p);
            let lhs = h.dot(&(rot(&k, t) * p));
            assert!((lhs - (a * t.sin() + b * t.cos() + c)).abs() < 1e-14);
        }
    }
}
