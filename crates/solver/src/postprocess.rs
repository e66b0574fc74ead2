//! The paper's post-processing of a finished GA (section 6): filtering (6.1) and
//! subtractive clustering twice (6.2). Refinement (6.3) is `refine.rs`.

use crate::Real;
use crate::cluster::{subtractive_clustering, wrap_2pi, wrap_pi};
use crate::niching::Niching;
use crate::problem::Problem;

/// Section 6.1: the customers whose fitness is ≤ ε = `filter_mu`·F_limit, as rows. An
/// unreachable target may leave none; the businessmen are then the rows.
#[must_use]
pub(crate) fn filter(ga: &Niching<'_, '_>, filter_mu: Real) -> Vec<Real> {
    let eps = filter_mu * ga.f_limit();
    let pts: Vec<Real> = ga
        .customers()
        .chunks(ga.dim())
        .zip(ga.customer_fitness())
        .filter(|&(_, &f)| f <= eps)
        .flat_map(|(x, _)| x.iter().copied())
        .collect();
    if pts.is_empty() {
        ga.businessmen().to_vec()
    } else {
        pts
    }
}

/// Section 6.2: subtractive clustering with angles in [-π, π], then again on the centres
/// mapped to [0, 2π) so that niches split by the ±π seam merge. Returns centre rows
/// (wrapped into [-π, π)).
#[must_use]
pub(crate) fn cluster_twice(problem: &Problem<'_>, pts: &[Real], r_cluster: Real) -> Vec<Real> {
    let m = problem.dim();
    let joints = problem.chain().joints();
    let free = problem.free_joints();
    let rot: Vec<bool> = free
        .iter()
        .map(|&i| joints[i].kind.is_rotational())
        .collect();
    let radius: Vec<Real> = free
        .iter()
        .map(|&i| {
            let j = &joints[i];
            if j.kind.is_rotational() {
                r_cluster * std::f64::consts::TAU
            } else {
                r_cluster * (j.upper - j.lower).max(1e-9)
            }
        })
        .collect();
    let mut wrapped: Vec<Real> = pts.to_vec();
    for row in wrapped.chunks_mut(m) {
        for (v, &r) in row.iter_mut().zip(&rot) {
            if r {
                *v = wrap_pi(*v);
            }
        }
    }
    let first = subtractive_clustering(&wrapped, m, &radius);
    let mut seam: Vec<Real> = Vec::with_capacity(first.len() * m);
    for &c in &first {
        for (k, &r) in rot.iter().enumerate() {
            let v = wrapped[c * m + k];
            seam.push(if r { wrap_2pi(v) } else { v });
        }
    }
    let second = subtractive_clustering(&seam, m, &radius);
    second
        .iter()
        .flat_map(|&c| wrapped[first[c] * m..(first[c] + 1) * m].iter().copied())
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_chains::two_r;
    use modik_kinematics::nalgebra::Vector3;

    #[test]
    fn clustering_merges_a_niche_split_by_the_pi_seam() {
        let chain = two_r();
        let problem = Problem::position_only(&chain, Vector3::new(1.0, 0.0, 0.0)).unwrap();
        use std::f64::consts::PI;
        let pts = [PI - 0.01, 0.3, -PI + 0.02, 0.31, PI - 0.03, 0.29, 0.0, -1.0];
        let centres = cluster_twice(&problem, &pts, 0.0796);
        assert_eq!(centres.len() / 2, 2, "{centres:?}");
        // a single pass in [-π, π] alone keeps the seam niche split
        let radius = [0.0796 * std::f64::consts::TAU; 2];
        assert_eq!(subtractive_clustering(&pts, 2, &radius).len(), 3);
    }
}
