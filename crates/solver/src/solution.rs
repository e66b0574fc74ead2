//! What a solve returns: solutions, local optima, run statistics; the identity test of two
//! joint vectors and the mapping of a joint vector into the limits.

use modik_kinematics::{Joint, JointKind, PoseError};
use serde::{Deserialize, Serialize};

use crate::Real;
use crate::cluster::wrap_pi;
use crate::problem::Problem;

/// Global solution or local optimum (`docs/architecture.md#units-and-conventions`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SolutionKind {
    /// Refinement reached both tolerances.
    Global,
    /// Refinement stalled above a tolerance.
    LocalOptimum,
}

/// One refined joint vector.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Solution {
    /// Full joint vector in chain order, inside the joint limits (revolute joints at their
    /// representative in [-π, π) when that is within limits).
    pub q: Vec<Real>,
    /// E_P and E_O at `q`, computed by FK.
    pub error: PoseError,
    /// Global or local.
    pub kind: SolutionKind,
    /// Smallest singular value of the free-joint Jacobian at `q`
    /// ([`Problem::sigma_min`]): distance from a singular configuration; branches with a
    /// larger value move the tip with smaller joint rates.
    pub sigma_min: Real,
    /// A singular solution: σ_min at or below [`SINGULAR_SIGMA`], a double root (two
    /// polished branches within the identity tolerance, reported once) or a sample of a
    /// singular family (see [`SolutionSet::continuum`]).
    pub singular: bool,
    /// Index into [`SolutionSet::families`] of the self-motion family this solution is a
    /// sample of; `None` outside the self-motion stage.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub family: Option<usize>,
}

/// Solutions with σ_min at or below this are flagged [`Solution::singular`].
pub const SINGULAR_SIGMA: Real = 1e-6;

/// Per-run statistics: the columns of the paper's Tables VI–IX and our own counters.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct RunStats {
    /// GA generations run.
    pub generations: usize,
    /// N_GA: niche centres after the two clusterings (or refinement starts from the GA).
    pub niches_ga: usize,
    /// N_NM: distinct global solutions after refinement.
    pub niches_nm: usize,
    /// E^P_GA: position error of the best niche centre before refinement (m); `None` when
    /// no GA ran (fast mode's default, multistart).
    pub ga_position_error: Option<Real>,
    /// E^O_GA: orientation error of that centre (rad); `None` when no GA ran.
    pub ga_orientation_error: Option<Real>,
    /// E^J: mean per-joint change refinement made to the centres that became solutions
    /// (rad; m for prismatic joints); `None` when no centre became a solution.
    pub joint_correction: Option<Real>,
    /// FK evaluations, GA and refinement (a Jacobian evaluation counts as one).
    pub fk_evaluations: u64,
    /// Refinement starts.
    pub refinements: usize,
    /// Converged refinements dropped because no representative lies within the limits.
    pub out_of_limits: usize,
    /// Refined points that met the tolerances but stalled above rounding level when
    /// polished, and were no root (near-misses in the valley of a near-singular pose).
    pub near_misses: usize,
    /// Wall time of the solve (s).
    pub seconds: Real,
}

/// Everything a solve found.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SolutionSet {
    /// Distinct global solutions, sorted by joint values.
    pub solutions: Vec<Solution>,
    /// The best distinct local optima (at most 8), best first.
    pub local_optima: Vec<Solution>,
    /// True when the problem is redundant (more free joints than task constraints) or the
    /// pose is singular with a family of solutions through it: the solutions are then
    /// samples of a continuum, not the complete set (the notes name a singular family).
    pub continuum: bool,
    /// What a user should know about this set, one sentence each (e.g. a GA size that was
    /// capped, a singular family).
    pub notes: Vec<String>,
    /// How the solutions were found: `"numeric"` or `"analytic:<family>"`.
    pub method: String,
    /// The closed form could not vouch that `solutions` is complete (analytic mode only;
    /// a note says why, and fast mode solves such a pose numerically). Such a set says
    /// nothing about reachability.
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub incomplete: bool,
    /// The self-motion families of a one-degree-redundant problem (7 free joints, full
    /// pose), each a connected component of the solution set within the limits; the
    /// solutions are then their samples, in order. Empty otherwise.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub families: Vec<crate::SelfMotionFamily>,
    /// Run statistics.
    pub stats: RunStats,
}

/// Whether joint vectors `a` and `b` of a chain with `joints` are the same configuration:
/// equal length, and every rotational joint within `same_angle` modulo 2π, every prismatic
/// joint within `same_distance`. The one identity test of the workspace (deduplication,
/// the known-basin exit of refinement, matching against ground truth).
#[must_use]
pub fn same_configuration(
    joints: &[Joint],
    a: &[Real],
    b: &[Real],
    same_angle: Real,
    same_distance: Real,
) -> bool {
    a.len() == b.len()
        && a.iter().zip(b).zip(joints).all(|((x, y), j)| {
            if j.kind.is_rotational() {
                wrap_pi(x - y).abs() <= same_angle
            } else {
                (x - y).abs() <= same_distance
            }
        })
}

/// Tolerance for a value that overshoots a limit by rounding only.
const LIMIT_SLACK: Real = 1e-9;

/// The in-limit representative of a full joint vector: revolute angles modulo 2π (the one
/// in [-π, π) when allowed, else the in-limit one nearest 0), continuous angles in [-π, π),
/// prismatic values as they are. `None` when some joint has no in-limit value.
#[must_use]
pub fn map_into_limits(problem: &Problem<'_>, q: &[Real]) -> Option<Vec<Real>> {
    // one allocation of the right size (collecting into `Option<Vec>` grows from empty)
    let mut out = Vec::with_capacity(q.len());
    for (&v, j) in q.iter().zip(problem.chain().joints()) {
        out.push(joint_into_limits(j, v)?);
    }
    Some(out)
}

/// [`map_into_limits`] in place for a full vector whose locked joints hold their values:
/// only the free joints are mapped (a lock is within its joint's limits). Returns whether
/// any value changed; `None` (and `q` partly mapped) when some joint has no in-limit value.
pub(crate) fn map_free_into_limits(problem: &Problem<'_>, q: &mut [Real]) -> Option<bool> {
    let joints = problem.chain().joints();
    let mut moved = false;
    for &i in problem.free_joints() {
        let v = joint_into_limits(&joints[i], q[i])?;
        moved |= v != q[i];
        q[i] = v;
    }
    Some(moved)
}

/// The in-limit representative of joint `j`'s value `v` ([`map_into_limits`]).
fn joint_into_limits(j: &Joint, v: Real) -> Option<Real> {
    use std::f64::consts::TAU;
    let (lo, hi) = (j.lower - LIMIT_SLACK, j.upper + LIMIT_SLACK);
    match j.kind {
        JointKind::Continuous => Some(wrap_pi(v)),
        JointKind::Prismatic => (lo..=hi).contains(&v).then(|| v.clamp(j.lower, j.upper)),
        JointKind::Revolute => {
            let w = wrap_pi(v);
            if (lo..=hi).contains(&w) {
                return Some(w.clamp(j.lower, j.upper));
            }
            let k_min = ((lo - w) / TAU).ceil() as i64;
            let k_max = ((hi - w) / TAU).floor() as i64;
            (k_min..=k_max)
                .map(|k| w + k as Real * TAU)
                .min_by(|a, b| a.abs().total_cmp(&b.abs()))
                .map(|v| v.clamp(j.lower, j.upper))
        }
    }
}

/// The seed of pose `index` in a run of many poses with seed `seed` (`modik solve --targets`,
/// the Python `ik_batch`): pose 0 uses the run seed itself, so a single-pose run reproduces a
/// [`solve`](crate::solve) with that seed; the others step by a large odd constant (a
/// bijection of the index), so no two poses of a run share a seed and the result does not
/// depend on which thread solved which pose.
#[must_use]
pub fn pose_seed(seed: u64, index: usize) -> u64 {
    seed.wrapping_add((index as u64).wrapping_mul(0xD1B5_4A32_D192_ED03))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_chains::two_r;
    use modik_kinematics::nalgebra::Vector3;

    #[test]
    fn revolute_values_map_to_their_in_limit_representative() {
        let chain = two_r();
        let problem = Problem::position_only(&chain, Vector3::new(1.0, 0.0, 0.0)).unwrap();
        let q = map_into_limits(&problem, &[0.5 + 4.0 * std::f64::consts::PI, -7.0]).unwrap();
        assert!((q[0] - 0.5).abs() < 1e-12);
        assert!((q[1] - (-7.0 + std::f64::consts::TAU)).abs() < 1e-12);
    }

    #[test]
    fn same_configuration_wraps_angles_and_compares_lengths() {
        let chain = two_r();
        let j = chain.joints();
        let tau = std::f64::consts::TAU;
        assert!(same_configuration(
            j,
            &[0.1, 3.1],
            &[0.1 + tau, 3.1 - tau],
            1e-9,
            1e-9
        ));
        assert!(!same_configuration(
            j,
            &[0.1, 0.2],
            &[0.1, 0.2 + 2e-4],
            1e-4,
            1e-6
        ));
        assert!(!same_configuration(j, &[0.1, 0.2], &[0.1], 1.0, 1.0));
    }

    #[test]
    fn pose_seeds_are_distinct_and_pose_zero_keeps_the_run_seed() {
        assert_eq!(pose_seed(7, 0), 7);
        let seeds: std::collections::HashSet<u64> = (0..1000).map(|i| pose_seed(7, i)).collect();
        assert_eq!(seeds.len(), 1000);
    }
}
