//! Simulated binary crossover with joint limits (paper section 5.2, eq. 17–23).

use rand::RngExt;

use crate::Real;

/// The probability that SBX's expansion ratio is ≤ `beta` for distribution index `eta`:
/// 0.5·β^(η+1) for β ≤ 1, 1 − 0.5·β^−(η+1) above.
fn beta_cdf(beta: Real, eta: Real) -> Real {
    if beta <= 1.0 {
        0.5 * beta.powf(eta + 1.0)
    } else {
        1.0 - 0.5 * beta.powf(-(eta + 1.0))
    }
}

/// Eq. 18: expansion ratio β from a uniform number `u` ∈ [0, 1).
fn beta_of(u: Real, eta: Real) -> Real {
    if u <= 0.5 {
        (2.0 * u).powf(1.0 / (eta + 1.0))
    } else {
        (1.0 / (2.0 * (1.0 - u))).powf(1.0 / (eta + 1.0))
    }
}

/// Crosses one variable of two parents within `[lo, hi]` (eq. 19–23), returning the two
/// children.
///
/// Eq. 19–20 bound β by β_limit; eq. 21 rescales u so that β ≤ β_limit. A child lies at
/// mid ± β·|P1 − P2|/2, so the paper's bound is conservative by a factor of 2: children
/// stay within half the distance from the parents' mean to the nearer limit. We keep the
/// paper's bound. The printed eq. 21,
/// k = 1/(1 − 0.5/β_limit^(η+1)), is the inverse of the SBX CDF at β_limit for β_limit ≥ 1;
/// for β_limit < 1 (parents close to a limit) it would turn negative, so we use the CDF
/// itself, u ← u·CDF(β_limit), which agrees with the paper where the paper's formula is
/// defined.
pub fn sbx_pair(p1: Real, p2: Real, lo: Real, hi: Real, eta: Real, u: Real) -> (Real, Real) {
    let d = (p1 - p2).abs();
    if d < 1e-14 {
        return (p1, p2);
    }
    let mid = 0.5 * (p1 + p2);
    let beta_l = (mid - lo) / d;
    let beta_h = (hi - mid) / d;
    let beta_limit = beta_l.min(beta_h).max(0.0);
    let u = u * beta_cdf(beta_limit, eta);
    let beta = beta_of(u, eta).min(beta_limit);
    let c1 = 0.5 * ((1.0 + beta) * p1 + (1.0 - beta) * p2);
    let c2 = 0.5 * ((1.0 - beta) * p1 + (1.0 + beta) * p2);
    // guard the last ulp: β ≤ β_limit keeps children in range up to rounding
    (c1.clamp(lo, hi), c2.clamp(lo, hi))
}

/// SBX of two parent vectors on `l` randomly chosen variables (the rest is copied), writing
/// the children into `c1` and `c2`. `lo`/`hi` are the per-variable bounds.
#[allow(clippy::too_many_arguments)]
pub fn sbx<R: rand::Rng>(
    p1: &[Real],
    p2: &[Real],
    c1: &mut [Real],
    c2: &mut [Real],
    lo: &[Real],
    hi: &[Real],
    l: usize,
    eta: Real,
    rng: &mut R,
) {
    let m = p1.len();
    c1.copy_from_slice(p1);
    c2.copy_from_slice(p2);
    // choose l distinct variables by partial Fisher–Yates over a small stack index array
    let mut idx = [0usize; 64];
    let m_stack = m.min(64);
    for (i, v) in idx.iter_mut().enumerate().take(m_stack) {
        *v = i;
    }
    for k in 0..l.min(m_stack) {
        let r = rng.random_range(k..m_stack);
        idx.swap(k, r);
        let i = idx[k];
        let u: Real = rng.random();
        let (a, b) = sbx_pair(p1[i], p2[i], lo[i], hi[i], eta, u);
        c1[i] = a;
        c2[i] = b;
    }
}
