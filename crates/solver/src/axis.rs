//! Axis targets (position and tool axis, the rotation about the axis free) solved as full
//! poses of the chain with one more joint: a rotation of the tip about the tool axis.
//!
//! If `q` puts the tool axis on the target axis, the tip's orientation is the target pose's
//! turned about the tool axis by some angle `θ`, and `(q, −θ)` reaches the target pose with
//! the extra joint; conversely every solution of the longer chain gives one of the axis
//! target by dropping its last value. The angle is unique modulo 2π, so the two solution sets
//! are the same (for a 6-joint chain: the same curves, the self-motion families), and every
//! stage — the closed forms, the self-motion tracing, the GA — runs unchanged on the longer
//! chain. Errors and σ_min are then computed again for the axis target itself.
//!
//! A position-only target of a four-joint chain is solved alike with three extra joints, a
//! spherical wrist at the tip, and a generic target orientation: any orientation is
//! reachable through the wrist, so the longer chain's solutions are the position's, with one
//! degree of redundancy.
//!
//! Most arms' tool axis is the line of their last joint: that joint then only spins the tool
//! about the axis, the longer chain's last two joints turn about one line, and its Jacobian
//! is singular everywhere. There the set is exact without tracing: every solution with the
//! last joint held (the longer chain's closed form or search, the roll taking its place)
//! is a family along which only the last joint moves, over its whole range.

use std::f64::consts::PI;

use modik_kinematics::nalgebra::{Isometry3, Unit, UnitQuaternion, Vector3};
use modik_kinematics::{Chain, Joint, JointKind};

use crate::Real;
use crate::cluster::wrap_pi;
use crate::error::Result;
use crate::problem::Problem;
use crate::self_motion::{FamilyEnd, FamilyKind, LimitSide, SelfMotionFamily, TracedFamily};
use crate::solution::{SINGULAR_SIGMA, Solution, SolutionKind, SolutionSet};

/// Name of the extra joint; a chain that has a joint of that name gets a numbered one.
const ROLL: &str = "tool_roll";
/// Names of the three extra joints of a position-only target (rotations about the tip's x,
/// y and z axes).
const WRIST: [&str; 3] = ["tool_wrist_x", "tool_wrist_y", "tool_wrist_z"];

/// The chain of a problem with extra joints after its last one that turn the tip: the
/// tool roll of an axis target, or a spherical wrist for a position-only target of a
/// four-joint chain (its one degree of redundancy then makes families too).
pub(crate) struct Rolled {
    chain: Chain,
    /// The last joint when it is free and turns about the tool axis.
    spin: Option<usize>,
}

/// A continuous joint turning the tip about `axis` (tip frame), named `name` or, if the
/// chain has that name, a numbered variant.
fn tip_joint(chain: &Chain, name: &str, axis: Vector3<Real>, origin: Isometry3<Real>) -> Joint {
    let taken = |n: &str| chain.joint_index(n).is_some();
    let name = std::iter::once(name.to_string())
        .chain((2..).map(|k| format!("{name}_{k}")))
        .find(|n| !taken(n))
        .expect("some numbered name is free");
    Joint {
        name,
        kind: JointKind::Continuous,
        axis: Unit::new_normalize(axis),
        origin,
        lower: -PI,
        upper: PI,
        effort: 0.0,
        velocity: 0.0,
        child_link: chain.tip_link().to_string(),
    }
}

impl Rolled {
    /// `None` unless `problem` has an axis target, or a position-only one with 4 free
    /// joints.
    pub(crate) fn of(problem: &Problem<'_>) -> Option<Rolled> {
        let wrist = problem.is_position_only() && problem.dim() == 4;
        // every solve asks: answer the common case before building anything
        if problem.tool_axis().is_none() && !wrist {
            return None;
        }
        let chain = problem.chain();
        let mut joints = chain.joints().to_vec();
        let tip = *chain.tip_offset();
        match problem.tool_axis() {
            Some((tool, _)) => joints.push(tip_joint(chain, ROLL, tool, tip)),
            None if wrist => {
                for (k, name) in WRIST.iter().enumerate() {
                    let origin = if k == 0 { tip } else { Isometry3::identity() };
                    joints.push(tip_joint(chain, name, Vector3::ith(k, 1.0), origin));
                }
            }
            None => return None,
        }
        let chain = Chain::from_parts(
            chain.name(),
            chain.base_link(),
            chain.tip_link(),
            joints,
            Isometry3::identity(),
            Vec::new(),
        );
        // the rolled chain's last two joints: the arm's last one and the roll
        let last = chain.dof() - 2;
        let spin = (problem.tool_axis().is_some()
            && problem.free_joints().last() == Some(&last)
            && crate::coaxial::coaxial(&chain.joints()[last], &chain.joints()[last + 1]).is_some())
        .then_some(last);
        Some(Rolled { chain, spin })
    }

    /// Solves `problem` as the full target pose of the rolled chain with `inner`, with the
    /// same locks, and maps the answer back: the roll dropped from every joint vector, the
    /// errors, σ_min and family lengths those of the axis target.
    pub(crate) fn solve(
        &self,
        problem: &Problem<'_>,
        max_step: Real,
        mut inner: impl FnMut(&Problem<'_>) -> Result<SolutionSet>,
    ) -> Result<SolutionSet> {
        let joints = problem.chain().joints();
        if problem.is_position_only() {
            // any orientation of the wrist's tip will do; a spherical wrist is singular on a
            // set of orientations of codimension 2, which a family of an arm whose axes line
            // up with the base frame can run through at the identity: a generic orientation
            // misses it, and another one is tried where a family still ends at a point that
            // is no singular point of the arm's own set
            let mut set = None;
            for attempt in 0..WRIST_TRIES {
                let target =
                    Isometry3::from_parts(problem.target().translation, generic_rotation(attempt));
                let mut rolled = Problem::new(&self.chain, target)?;
                for (i, v) in problem.locks() {
                    rolled = rolled.with_lock(&joints[i].name, v)?;
                }
                let projected = self.project(problem, inner(&rolled)?);
                let clean = !has_false_singular_end(&projected);
                set = Some(projected);
                if clean {
                    break;
                }
            }
            return Ok(set.expect("at least one attempt"));
        }
        let mut rolled = Problem::new(&self.chain, *problem.target())?;
        for (i, v) in problem.locks() {
            rolled = rolled.with_lock(&joints[i].name, v)?;
        }
        if let Some(last) = self.spin {
            let (lo, hi) = crate::coaxial::range(&joints[last]);
            rolled = rolled.with_lock(&joints[last].name, 0.5 * (lo + hi))?;
            let set = inner(&rolled)?;
            if !set.solutions.is_empty() && !set.continuum {
                return Ok(spun(problem, last, set, max_step));
            }
            let mut out = self.project(problem, set);
            if out.continuum && !out.solutions.is_empty() {
                // a continuum with the spinning joint held: the set is one dimension more,
                // and the held joint's value is no property of it
                out.families.clear();
                out.notes.retain(|n| !n.starts_with("self-motion:"));
                for s in &mut out.solutions {
                    s.family = None;
                }
                out.notes.insert(
                    0,
                    format!(
                        "axis target: the solutions form a continuum of more than one \
                         dimension (joint {} ({}) spins the tool about the axis on top of \
                         the chain's own redundancy); they are samples with it held at {}",
                        last + 1,
                        joints[last].name,
                        0.5 * (lo + hi)
                    ),
                );
            }
            return Ok(out);
        }
        let set = inner(&rolled)?;
        Ok(self.project(problem, set))
    }

    /// The answer for the rolled chain as the axis target's.
    fn project(&self, problem: &Problem<'_>, set: SolutionSet) -> SolutionSet {
        let dof = problem.chain().dof();
        let project = |s: &Solution| -> Solution {
            let q = s.q[..dof].to_vec();
            let error = problem.error_of_pose(&problem.chain().fk_unchecked(&q));
            let sigma_min = problem.sigma_min(&q);
            Solution {
                q,
                error,
                sigma_min,
                singular: s.singular || sigma_min <= SINGULAR_SIGMA,
                ..*s
            }
        };
        let solutions: Vec<Solution> = set.solutions.iter().map(project).collect();
        let mut families = set.families;
        for f in &mut families {
            let samples = &solutions[f.first..f.first + f.samples];
            let traced = TracedFamily {
                kind: f.kind,
                ends: Vec::new(),
                samples: samples.iter().map(|s| s.q.clone()).collect(),
                evaluated: Vec::new(),
            };
            (f.arclength, f.length) = traced.arclength(problem.chain());
            f.sigma_min = samples.iter().fold([Real::INFINITY, 0.0], |[lo, hi], s| {
                [lo.min(s.sigma_min), hi.max(s.sigma_min)]
            });
        }
        let extra: Vec<&str> = self.chain.joints()[dof..]
            .iter()
            .map(|j| j.name.as_str())
            .collect();
        let mut notes = set.notes;
        if notes.iter().any(|n| extra.iter().any(|e| n.contains(e))) {
            let how = match extra.len() {
                1 => format!(
                    "axis target: solved as a full pose with `{}`, a rotation of the tip about \
                     the tool axis, as one more joint",
                    extra[0]
                ),
                _ => format!(
                    "position-only target: solved as a full pose with `{}`, rotations of the \
                     tip about its axes, as three more joints",
                    extra.join("`, `")
                ),
            };
            notes.insert(0, how);
        }
        SolutionSet {
            solutions,
            local_optima: set.local_optima.iter().map(project).collect(),
            notes,
            families,
            ..set
        }
    }
}

/// Orientations of the wrist's tip tried for a position-only target.
const WRIST_TRIES: usize = 3;

/// A rotation with no special relation to the coordinate axes (golden-ratio angles), a
/// different one per `attempt`.
fn generic_rotation(attempt: usize) -> UnitQuaternion<Real> {
    let phi = 0.618_033_988_749_894_9 * (attempt as Real + 1.0);
    UnitQuaternion::from_euler_angles(1.0 + phi, 0.5 + 2.0 * phi, 0.25 + 3.0 * phi)
}

/// Whether a family of `set` ends as `singular` at a sample where the arm's own Jacobian is
/// well conditioned: a singular point of the extra joints, not of the set.
fn has_false_singular_end(set: &SolutionSet) -> bool {
    set.families.iter().any(|f| {
        let ends = [f.first, f.first + f.samples - 1];
        f.ends
            .iter()
            .zip(ends)
            .any(|(e, i)| *e == FamilyEnd::Singular && set.solutions[i].sigma_min > 1e-4)
    })
}

/// The families of an axis target whose tool axis is the line of the free `last` joint,
/// from the solutions `set` with that joint held: each solution with the joint over its
/// whole range, a loop for a joint that turns a full circle, else an arc between its limits.
fn spun(problem: &Problem<'_>, last: usize, set: SolutionSet, max_step: Real) -> SolutionSet {
    let chain = problem.chain();
    let joint = &chain.joints()[last];
    let (lo, hi) = crate::coaxial::range(joint);
    let periodic = crate::self_motion::is_periodic_joint(joint);
    let steps = ((hi - lo) / max_step).ceil().max(1.0) as usize;
    let width = (hi - lo) / steps as Real;
    let values: Vec<Real> = match periodic {
        true => (0..steps)
            .map(|k| wrap_pi(lo + k as Real * width))
            .collect(),
        false => (0..=steps).map(|k| lo + k as Real * width).collect(),
    };
    let (kind, ends) = match periodic {
        true => (FamilyKind::Loop, Vec::new()),
        false => {
            let end = |side| FamilyEnd::JointLimit {
                joint: joint.name.clone(),
                side,
            };
            (
                FamilyKind::Arc,
                vec![end(LimitSide::Lower), end(LimitSide::Upper)],
            )
        }
    };
    let mut solutions = Vec::with_capacity(set.solutions.len() * values.len());
    let mut families = Vec::with_capacity(set.solutions.len());
    let mut bases: Vec<Vec<Real>> = set
        .solutions
        .iter()
        .map(|s| s.q[..chain.dof()].to_vec())
        .collect();
    for b in &mut bases {
        b[last] = values[0];
    }
    bases.sort_by(|a, b| crate::self_motion::cmp_q(a, b));
    for (i, base) in bases.iter().enumerate() {
        let traced = TracedFamily {
            kind,
            ends: ends.clone(),
            samples: values
                .iter()
                .map(|&v| {
                    let mut q = base.clone();
                    q[last] = v;
                    q
                })
                .collect(),
            evaluated: Vec::new(),
        };
        let (arclength, length) = traced.arclength(chain);
        let first = solutions.len();
        let mut range = [Real::INFINITY, 0.0 as Real];
        for q in traced.samples {
            let sigma_min = problem.sigma_min(&q);
            range = [range[0].min(sigma_min), range[1].max(sigma_min)];
            solutions.push(Solution {
                error: problem.error_of_pose(&chain.fk_unchecked(&q)),
                q,
                kind: SolutionKind::Global,
                sigma_min,
                singular: sigma_min <= SINGULAR_SIGMA,
                family: Some(i),
            });
        }
        families.push(SelfMotionFamily {
            kind,
            ends: traced.ends,
            first,
            samples: values.len(),
            length,
            arclength,
            sigma_min: range,
            collision_free: Vec::new(),
        });
    }
    let mut notes = vec![format!(
        "axis target: the tool axis is the line of joint {} ({}), which spins the tool about \
         it: each of the {} solutions with it held is a family over its whole range",
        last + 1,
        joint.name,
        families.len()
    )];
    notes.extend(set.notes);
    SolutionSet {
        solutions,
        local_optima: Vec::new(),
        continuum: true,
        notes,
        families,
        ..set
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_rolled_chain_turns_the_tip_about_the_tool_axis() {
        let chain = crate::test_chains::two_r();
        let problem = Problem::axis(
            &chain,
            Vector3::new(1.0, 1.0, 0.0),
            Vector3::z(),
            Vector3::z(),
        )
        .unwrap();
        let rolled = Rolled::of(&problem).unwrap();
        assert_eq!(rolled.chain.dof(), 3);
        assert_eq!(rolled.chain.joints()[2].name, ROLL);
        let q = [0.3, -0.7];
        let tip = chain.fk_unchecked(&q);
        for roll in [-2.0, 0.0, 1.0] {
            let t = rolled.chain.fk_unchecked(&[q[0], q[1], roll]);
            assert!((t.translation.vector - tip.translation.vector).norm() < 1e-12);
            let z_tip = tip.rotation * Vector3::z();
            assert!((t.rotation * Vector3::z() - z_tip).norm() < 1e-12);
        }
    }
}
