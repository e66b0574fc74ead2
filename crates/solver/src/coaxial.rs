//! Coaxial joints: free rotational joints in a row that turn about one axis line.
//!
//! When joint `b` follows joint `a` and turns about `a`'s line (directions equal up to a
//! sign `s`, the lines the same), the two rotations commute and compose, so the tip depends
//! on `q_a + s·q_b` alone, for every q (two `rot` modules stacked on a base). The Jacobian is
//! then rank-deficient everywhere, σ_min is 0 at every solution and the root test of
//! refinement (a remaining Gauss–Newton step ‖r‖/σ_min) can accept none of them. The chain
//! with each run merged into one joint over the summed range is an ordinary chain: it is
//! solved instead, and each of its solutions stands for a continuum of the original chain,
//! reported as [`SAMPLES`] spread samples, `continuum: true` and a note naming the joints.

use std::cell::RefCell;
use std::f64::consts::{PI, TAU};
use std::rc::Rc;

use modik_kinematics::nalgebra::Isometry3;
use modik_kinematics::{Chain, Joint, JointKind};

use crate::Real;
use crate::cluster::wrap_pi;
use crate::error::Result;
use crate::problem::Problem;
use crate::singular_family::SAMPLES;
use crate::solution::{Solution, SolutionSet};

/// Two axis lines are one when their directions differ by at most this (sine of the angle)
/// and the second's point lies this close (m) to the first line: the classification
/// tolerance of the analytic path.
const SAME_LINE: Real = 1e-9;
/// Candidate splits of a run's angle scanned per solution for the in-limit ones.
const SCAN: usize = 1024;

/// One joint of the merged chain: the original joints it stands for, with the sign of each
/// one's angle in the merged angle (the first +1).
struct Group {
    members: Vec<(usize, Real)>,
}

/// A chain's runs of coaxial free joints and the chain with each run merged.
pub(crate) struct Merged {
    chain: Chain,
    groups: Vec<Group>,
}

/// How many merged chains each thread keeps ([`Merged::cached`]).
const CACHED: usize = 8;

/// The key of a merged chain: the chain's identity and its free joints.
type MergedKey = (u64, Vec<usize>);

thread_local! {
    /// The merged chains of the last [`CACHED`] chains this thread solved.
    static MERGED: RefCell<Vec<(MergedKey, Rc<Merged>)>> = const { RefCell::new(Vec::new()) };
}

impl Merged {
    /// [`Merged::of`], kept per thread for the last [`CACHED`] chains (a chain is immutable,
    /// so its identity and free joints fix the answer): a sweep solves one KC's chain at
    /// several task points, and a merged chain built anew is a new chain, which the closed
    /// form would classify anew.
    pub(crate) fn cached(problem: &Problem<'_>) -> Option<Rc<Merged>> {
        if !Merged::any(problem) {
            return None;
        }
        let key = (problem.chain().id(), problem.free_joints().to_vec());
        if let Some(m) = MERGED.with_borrow(|cache| {
            cache
                .iter()
                .find(|(k, _)| *k == key)
                .map(|(_, m)| Rc::clone(m))
        }) {
            return Some(m);
        }
        let m = Rc::new(Merged::of(problem)?);
        MERGED.with_borrow_mut(|cache| {
            if cache.len() == CACHED {
                cache.remove(0);
            }
            cache.push((key, Rc::clone(&m)));
        });
        Some(m)
    }

    /// Whether two neighbouring free joints of `problem` are coaxial: the common case
    /// (no), checked without building the groups, since every solve asks.
    fn any(problem: &Problem<'_>) -> bool {
        let joints = problem.chain().joints();
        let free = problem.free_joints();
        (1..joints.len()).any(|j| {
            free.contains(&j)
                && free.contains(&(j - 1))
                && coaxial(&joints[j - 1], &joints[j]).is_some()
        })
    }

    /// `None` when no two neighbouring free joints of `problem` are coaxial.
    pub(crate) fn of(problem: &Problem<'_>) -> Option<Merged> {
        if !Merged::any(problem) {
            return None;
        }
        let chain = problem.chain();
        let joints = chain.joints();
        let free = problem.free_joints();
        let mut groups: Vec<Group> = Vec::new();
        let mut sign_to_first = 1.0;
        for j in 0..joints.len() {
            let joins = j > 0 && free.contains(&j) && free.contains(&(j - 1));
            match joins.then(|| coaxial(&joints[j - 1], &joints[j])).flatten() {
                Some(s) => {
                    sign_to_first *= s;
                    let run = groups.last_mut().expect("joint j − 1 has a group");
                    run.members.push((j, sign_to_first));
                }
                None => {
                    sign_to_first = 1.0;
                    groups.push(Group {
                        members: vec![(j, 1.0)],
                    });
                }
            }
        }
        if groups.len() == joints.len() {
            return None;
        }
        Some(Merged {
            chain: merged_chain(chain, &groups),
            groups,
        })
    }

    /// The merged chain's joints, named after the first joint of each run.
    #[cfg(test)]
    pub(crate) fn chain(&self) -> &Chain {
        &self.chain
    }

    /// Solves `problem` on the merged chain with `inner` and maps the answer back: every
    /// solution of the merged chain becomes up to [`SAMPLES`] samples of its continuum.
    pub(crate) fn solve(
        &self,
        problem: &Problem<'_>,
        inner: impl FnOnce(&Problem<'_>) -> Result<SolutionSet>,
    ) -> Result<SolutionSet> {
        let target = *problem.target();
        let mut merged = if problem.is_position_only() {
            Problem::position_only(&self.chain, target.translation.vector)?
        } else {
            Problem::new(&self.chain, target)?
        };
        let joints = problem.chain().joints();
        for (i, v) in problem.locks() {
            merged = merged.with_lock(&joints[i].name, v)?;
        }
        let set = inner(&merged)?;
        let expand = |s: &Solution, n: usize| -> Vec<Solution> {
            self.split(problem, &s.q, n)
                .into_iter()
                .map(|q| {
                    let error = problem.error_of_pose(&problem.chain().fk_unchecked(&q));
                    Solution { q, error, ..*s }
                })
                .collect()
        };
        let mut solutions: Vec<Solution> = set
            .solutions
            .iter()
            .flat_map(|s| expand(s, SAMPLES))
            .collect();
        solutions.sort_by(|a, b| {
            a.q.iter()
                .zip(&b.q)
                .map(|(x, y)| x.total_cmp(y))
                .find(|o| o.is_ne())
                .unwrap_or(std::cmp::Ordering::Equal)
        });
        let local_optima: Vec<Solution> =
            set.local_optima.iter().flat_map(|s| expand(s, 1)).collect();
        // the sentence only where there is something it is about (a sweep asks most poses
        // of such KCs in vain)
        let mut notes = Vec::with_capacity(set.notes.len() + 1);
        if !(solutions.is_empty() && local_optima.is_empty()) {
            notes.push(self.cause(problem, SAMPLES));
        }
        notes.extend(set.notes);
        Ok(SolutionSet {
            families: Vec::new(),
            solutions,
            local_optima,
            continuum: true,
            notes,
            method: set.method,
            incomplete: set.incomplete,
            stats: set.stats,
        })
    }

    /// The sentence naming the runs.
    fn cause(&self, problem: &Problem<'_>, samples: usize) -> String {
        let joints = problem.chain().joints();
        let runs: Vec<String> = self
            .groups
            .iter()
            .filter(|g| g.members.len() > 1)
            .map(|g| {
                let names: Vec<String> = g
                    .members
                    .iter()
                    .map(|&(j, _)| format!("{} ({})", j + 1, joints[j].name))
                    .collect();
                let sum: Vec<String> = g
                    .members
                    .iter()
                    .enumerate()
                    .map(|(k, &(j, s))| match (k, s > 0.0) {
                        (0, _) => format!("q{}", j + 1),
                        (_, true) => format!(" + q{}", j + 1),
                        (_, false) => format!(" − q{}", j + 1),
                    })
                    .collect();
                format!(
                    "joints {} turn about one line ({} constant)",
                    names.join(" and "),
                    sum.concat()
                )
            })
            .collect();
        format!(
            "{}: every solution is a continuum, {samples} samples of each are listed",
            runs.join("; ")
        )
    }

    /// Up to `n` in-limit joint vectors of the original chain for the merged vector `qm`,
    /// spread along each run's continuum: the joints of a run but its last at one fraction
    /// of their ranges, the last taking the rest of the merged angle.
    fn split(&self, problem: &Problem<'_>, qm: &[Real], n: usize) -> Vec<Vec<Real>> {
        let joints = problem.chain().joints();
        // per run, the feasible fractions (the scan), then n spread among them
        let mut per_run: Vec<Vec<Vec<(usize, Real)>>> = Vec::new();
        for (g, &theta) in self.groups.iter().zip(qm) {
            if g.members.len() == 1 {
                per_run.push(vec![vec![(g.members[0].0, theta)]]);
                continue;
            }
            let (last, s_last) = *g.members.last().unwrap();
            let feasible: Vec<Vec<(usize, Real)>> = (0..SCAN)
                .filter_map(|k| {
                    let t = (k as Real + 0.5) / SCAN as Real;
                    let mut rest = theta;
                    let mut values = Vec::with_capacity(g.members.len());
                    for &(j, s) in &g.members[..g.members.len() - 1] {
                        let (lo, hi) = range(&joints[j]);
                        let v = lo + t * (hi - lo);
                        rest -= s * v;
                        values.push((j, v));
                    }
                    values.push((last, in_limits(&joints[last], s_last * rest)?));
                    Some(values)
                })
                .collect();
            if feasible.is_empty() {
                return Vec::new();
            }
            let m = n.min(feasible.len());
            per_run.push(
                (0..m)
                    .map(|i| feasible[(2 * i + 1) * feasible.len() / (2 * m)].clone())
                    .collect(),
            );
        }
        // the k-th sample of every run together (runs are independent continua)
        let count = per_run.iter().map(Vec::len).max().unwrap_or(0);
        (0..count)
            .map(|k| {
                let mut q = vec![0.0; joints.len()];
                for run in &per_run {
                    for &(j, v) in &run[k.min(run.len() - 1)] {
                        q[j] = v;
                    }
                }
                q
            })
            .collect()
    }
}

/// The sign `s` with which `b`'s angle adds to `a`'s when `b` turns about `a`'s line.
pub(crate) fn coaxial(a: &Joint, b: &Joint) -> Option<Real> {
    if !(a.kind.is_rotational() && b.kind.is_rotational()) {
        return None;
    }
    // in a's moved frame (a's rotation maps its own line onto itself): a's line is through
    // the origin along a's axis; b's through b's origin along b's axis
    let wa = a.axis.into_inner();
    let wb = b.origin.rotation * b.axis.into_inner();
    let p = b.origin.translation.vector;
    let off_line = (p - wa * wa.dot(&p)).norm();
    (wa.cross(&wb).norm() <= SAME_LINE && off_line <= SAME_LINE).then(|| wa.dot(&wb).signum())
}

/// A rotational joint's range, [-π, π) for a continuous one.
pub(crate) fn range(j: &Joint) -> (Real, Real) {
    match j.kind {
        JointKind::Continuous => (-PI, PI),
        _ => (j.lower, j.upper),
    }
}

/// The in-limit representative of angle `v` for joint `j` (the one in [-π, π) when
/// allowed, else the one nearest 0), `None` when no turn of `v` is within the limits.
fn in_limits(j: &Joint, v: Real) -> Option<Real> {
    let w = wrap_pi(v);
    if j.kind == JointKind::Continuous {
        return Some(w);
    }
    let slack = 1e-9;
    if (j.lower - slack..=j.upper + slack).contains(&w) {
        return Some(w.clamp(j.lower, j.upper));
    }
    let k_min = ((j.lower - slack - w) / TAU).ceil() as i64;
    let k_max = ((j.upper + slack - w) / TAU).floor() as i64;
    (k_min..=k_max)
        .map(|k| w + k as Real * TAU)
        .min_by(|x, y| x.abs().total_cmp(&y.abs()))
        .map(|x| x.clamp(j.lower, j.upper))
}

/// The chain with each group merged into its first joint: the summed range (continuous
/// when it spans a full turn), the other members' origins folded into what follows them
/// (at angle 0 they are fixed transforms, and their turning is the first joint's).
fn merged_chain(chain: &Chain, groups: &[Group]) -> Chain {
    let joints = chain.joints();
    let mut out: Vec<Joint> = Vec::with_capacity(groups.len());
    let mut carry: Option<Isometry3<Real>> = None;
    for g in groups {
        let (first, _) = g.members[0];
        let mut joint = joints[first].clone();
        if let Some(c) = carry.take() {
            joint.origin = c * joint.origin;
        }
        if g.members.len() > 1 {
            let (mut lo, mut hi) = (0.0, 0.0);
            for &(j, s) in &g.members {
                let (l, h) = range(&joints[j]);
                if s > 0.0 {
                    (lo, hi) = (lo + l, hi + h);
                } else {
                    (lo, hi) = (lo - h, hi - l);
                }
            }
            if hi - lo >= TAU {
                joint.kind = JointKind::Continuous;
                (joint.lower, joint.upper) = (-PI, PI);
            } else {
                joint.kind = JointKind::Revolute;
                (joint.lower, joint.upper) = (lo, hi);
            }
            let rest = g.members[1..]
                .iter()
                .fold(Isometry3::identity(), |acc, &(j, _)| acc * joints[j].origin);
            carry = Some(rest);
        }
        out.push(joint);
    }
    let tip = carry.map_or(*chain.tip_offset(), |c| c * chain.tip_offset());
    Chain::from_parts(
        chain.name(),
        chain.base_link(),
        chain.tip_link(),
        out,
        tip,
        Vec::new(),
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use modik_kinematics::nalgebra::{Translation3, Unit, UnitQuaternion, Vector3};

    fn joint(name: &str, xyz: [Real; 3], rpy: [Real; 3], axis: [Real; 3], lim: Real) -> Joint {
        Joint {
            name: name.into(),
            kind: JointKind::Revolute,
            axis: Unit::new_normalize(Vector3::from(axis)),
            origin: Isometry3::from_parts(
                Translation3::from(Vector3::from(xyz)),
                UnitQuaternion::from_euler_angles(rpy[0], rpy[1], rpy[2]),
            ),
            lower: -lim,
            upper: lim,
            effort: 0.0,
            velocity: 0.0,
            child_link: format!("{name}_link"),
        }
    }

    /// A 6R whose joints 1–2 are coaxial (j2's axis flipped: opposite sign) and 4–5 too.
    fn chain() -> Chain {
        let joints = vec![
            joint("j1", [0.0, 0.0, 0.2], [0.0, 0.0, 0.0], [0.0, 0.0, 1.0], PI),
            joint("j2", [0.0, 0.0, 0.15], [PI, 0.0, 0.3], [0.0, 0.0, 1.0], 2.0),
            joint("j3", [0.1, 0.0, 0.1], [0.0, 0.4, 0.0], [1.0, 0.0, 0.0], PI),
            joint("j4", [0.0, 0.3, 0.0], [0.2, 0.0, 0.0], [0.0, 1.0, 0.0], PI),
            joint("j5", [0.0, 0.25, 0.0], [0.0, 0.0, 0.0], [0.0, 1.0, 0.0], PI),
            joint("j6", [0.0, 0.1, 0.05], [0.0, 0.3, 0.0], [0.0, 0.0, 1.0], PI),
        ];
        let tip = Isometry3::translation(0.02, 0.0, 0.08);
        Chain::from_parts("c", "base", "tip", joints, tip, Vec::new())
    }

    #[test]
    fn a_chain_s_merged_chain_is_kept_per_chain_and_free_joints() {
        let chain = chain();
        let problem = Problem::new(&chain, Isometry3::identity()).unwrap();
        let other_pose = Problem::new(&chain, Isometry3::translation(0.1, 0.0, 0.3)).unwrap();
        let a = Merged::cached(&problem).expect("coaxial runs");
        // another pose of the same chain: the same merged chain, so the same classification
        let b = Merged::cached(&other_pose).expect("coaxial runs");
        assert!(Rc::ptr_eq(&a, &b));
        assert_eq!(a.chain().id(), b.chain().id());
        // other free joints or another chain (an equal one built again): a merged chain of
        // their own
        let locked = problem.clone().with_lock("j5", 0.2).unwrap();
        let c = Merged::cached(&locked).expect("j1, j2 still coaxial");
        assert!(!Rc::ptr_eq(&a, &c));
        // j1–j2 merged; the locked j5 stays a joint of its own
        assert_eq!(c.chain().dof(), 5);
        let again = super::tests::chain();
        let d = Merged::cached(&Problem::new(&again, Isometry3::identity()).unwrap()).unwrap();
        assert!(!Rc::ptr_eq(&a, &d));
        // a chain without coaxial neighbours has none, cached or not
        let fully = problem
            .with_lock("j2", 0.0)
            .unwrap()
            .with_lock("j5", 0.0)
            .unwrap();
        assert!(Merged::cached(&fully).is_none() && Merged::of(&fully).is_none());
    }

    #[test]
    fn runs_merge_to_a_chain_with_the_same_fk() {
        let chain = chain();
        let problem = Problem::new(&chain, Isometry3::identity()).unwrap();
        let m = Merged::of(&problem).expect("coaxial runs");
        assert_eq!(m.chain().dof(), 4);
        assert_eq!(m.groups[0].members, vec![(0, 1.0), (1, -1.0)]);
        assert_eq!(m.groups[2].members, vec![(3, 1.0), (4, 1.0)]);
        for q in [
            [0.3, -1.1, 0.7, 0.2, -2.5, 1.0],
            [2.9, 1.9, -0.4, 3.0, 3.0, -3.1],
        ] {
            let qm = [q[0] - q[1], q[2], q[3] + q[4], q[5]];
            let (a, b) = (chain.fk(&q).unwrap(), m.chain().fk(&qm).unwrap());
            assert!((a.translation.vector - b.translation.vector).norm() < 1e-12);
            assert!(a.rotation.angle_to(&b.rotation) < 1e-12);
            // and every split of the merged vector has that FK too
            let splits = m.split(&problem, &qm, SAMPLES);
            assert_eq!(splits.len(), SAMPLES);
            for s in splits {
                assert!(chain.within_limits(&s, 1e-12));
                let c = chain.fk(&s).unwrap();
                assert!((a.translation.vector - c.translation.vector).norm() < 1e-12);
                assert!(a.rotation.angle_to(&c.rotation) < 1e-12);
            }
        }
    }

    #[test]
    fn summed_ranges_and_locks_decide_what_merges() {
        let chain = chain();
        let problem = Problem::new(&chain, Isometry3::identity()).unwrap();
        let m = Merged::of(&problem).unwrap();
        // j1 ∈ [−π, π] and −j2 ∈ [−2, 2]: more than a full turn
        assert_eq!(m.chain().joints()[0].kind, JointKind::Continuous);
        // a lock on one joint of a run leaves its partner alone
        let locked = Problem::new(&chain, Isometry3::identity())
            .unwrap()
            .with_lock("j2", 0.5)
            .unwrap()
            .with_lock("j5", 0.1)
            .unwrap();
        assert!(Merged::of(&locked).is_none());
    }

    #[test]
    fn a_narrow_range_still_gets_samples_in_limits() {
        let mut joints = chain().joints().to_vec();
        joints[0].lower = -0.1;
        joints[0].upper = 0.1;
        joints[1].lower = 0.0;
        joints[1].upper = 0.05;
        let chain = Chain::from_parts("c", "b", "t", joints, Isometry3::identity(), Vec::new());
        let problem = Problem::new(&chain, Isometry3::identity()).unwrap();
        let m = Merged::of(&problem).unwrap();
        let j = &m.chain().joints()[0];
        assert_eq!(j.kind, JointKind::Revolute);
        assert!((j.lower + 0.15).abs() < 1e-15 && (j.upper - 0.1).abs() < 1e-15);
        let splits = m.split(&problem, &[0.08, 0.0, 0.0, 0.0], SAMPLES);
        assert!(!splits.is_empty());
        for s in &splits {
            assert!((s[0] - s[1] - 0.08).abs() < 1e-12, "{s:?}");
            assert!(chain.within_limits(s, 1e-12));
        }
    }
}
