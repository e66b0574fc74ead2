//! Coaxial joints: rotational joints in a row that turn about one axis line.
//!
//! When joint `i+1` turns about the line of joint `i` (both rotational, key directions equal
//! up to a sign `s`, key axis points equal), joint `i` moves that line onto itself, so the
//! tip depends on `q_i + s·q_{i+1}` alone, for every q. Two `rot` modules stacked on a base
//! are such a pair. The chain's Jacobian is then rank-deficient everywhere: its solutions
//! form a continuum and σ_min is 0 at each of them, so the solver's root test (a remaining
//! Gauss–Newton step ‖r‖/σ_min below 1e-6) accepts none of them, and every restart of the
//! fast mode runs to the end.
//!
//! The sweep solves the *merged* chain instead — each run of coaxial joints one joint whose
//! angle is the signed sum, over the summed range — and maps each of its solutions back to
//! samples of the continuum: the signed sum of the run's joints but the last at the centres
//! of [`CONTINUUM_SAMPLES`] equal parts of its range, where the last joint has an in-range
//! angle for the rest (the midpoints of the feasible intervals when no centre is); joints
//! before the last share their sum at one fraction of their ranges.

use std::f64::consts::{PI, TAU};

use modik_kinematics::JointKind;

use crate::Real;
use crate::key::{ChainKey, PER_JOINT, kind_code, kind_of, quantise, value};

/// Samples of a run's continuum per solution of the merged chain (at most; fewer where the
/// joint limits cut the continuum).
pub const CONTINUUM_SAMPLES: usize = 8;

/// How far (in key units of 1e-9) two axis directions or points may differ and still be
/// one line: the key rounds each number on its own, so one line can differ by a unit.
const SAME_LINE: i64 = 10;

/// Copies of a joint's range searched for the feasible angles of a run's first joint: a
/// revolute range of more than 64 turns is cut there.
const MAX_TURNS: i64 = 64;

#[derive(Debug, Clone, Copy)]
struct Limits {
    kind: JointKind,
    lower: Real,
    upper: Real,
}

impl Limits {
    /// The angle `v` (mod 2π) within the limits: the one in [−π, π) when allowed, else the
    /// in-limit one nearest 0; `None` when no turn of `v` is in range.
    fn angle_in_range(self, v: Real) -> Option<Real> {
        let c = modik_solver::wrap_pi(v);
        if self.kind == JointKind::Continuous || (self.lower..=self.upper).contains(&c) {
            return Some(c);
        }
        // rounding of a value at a limit must not lose it
        let slack = 1e-12 * (1.0 + self.lower.abs().max(self.upper.abs()));
        let k_lo = ((self.lower - slack - c) / TAU).ceil();
        let k_hi = ((self.upper + slack - c) / TAU).floor();
        if k_lo > k_hi {
            return None;
        }
        let k = (-c / TAU).round().clamp(k_lo, k_hi);
        Some((c + TAU * k).clamp(self.lower, self.upper))
    }
}

/// A chain key's runs of coaxial joints and the key with each run merged.
#[derive(Debug)]
pub(crate) struct Coaxial {
    merged: ChainKey,
    /// Per merged joint: the original joints it stands for, each with the sign of its
    /// angle in the merged angle (the first +1).
    groups: Vec<Vec<(usize, Real)>>,
    limits: Vec<Limits>,
}

fn same(a: &[i64], b: &[i64], sign: i64) -> bool {
    a.iter()
        .zip(b)
        .all(|(x, y)| (x - sign * y).abs() <= SAME_LINE)
}

impl Coaxial {
    /// `None` when no two neighbouring joints are coaxial.
    pub(crate) fn of(key: &ChainKey) -> Option<Coaxial> {
        let n = key.dof();
        let rotational = |j: usize| kind_of(key.joint_words(j)[0]).is_rotational();
        let mut groups: Vec<Vec<(usize, Real)>> = Vec::new();
        for j in 0..n {
            let w = key.joint_words(j);
            // words: kind, lower, upper, ω (3..6), point (6..9)
            let sign = groups.last().and_then(|g| {
                let first = key.joint_words(g[0].0);
                let prev = g[g.len() - 1].0;
                if !(rotational(prev) && rotational(j) && same(&first[6..9], &w[6..9], 1)) {
                    return None;
                }
                [1, -1]
                    .into_iter()
                    .find(|&s| same(&first[3..6], &w[3..6], s))
            });
            match sign {
                Some(s) => groups
                    .last_mut()
                    .expect("a sign needs a group")
                    .push((j, s as Real)),
                None => groups.push(vec![(j, 1.0)]),
            }
        }
        if groups.len() == n {
            return None;
        }
        let limits: Vec<Limits> = (0..n)
            .map(|j| {
                let w = key.joint_words(j);
                Limits {
                    kind: kind_of(w[0]),
                    lower: value(w[1]),
                    upper: value(w[2]),
                }
            })
            .collect();
        let mut words = Vec::with_capacity(PER_JOINT * groups.len() + 12);
        for g in &groups {
            let first = key.joint_words(g[0].0);
            if g.len() == 1 {
                words.extend_from_slice(first);
                continue;
            }
            let (mut lo, mut hi, mut continuous) = (0.0, 0.0, false);
            for &(j, s) in g {
                let l = limits[j];
                continuous |= l.kind == JointKind::Continuous;
                if s > 0.0 {
                    lo += l.lower;
                    hi += l.upper;
                } else {
                    lo -= l.upper;
                    hi -= l.lower;
                }
            }
            // a sum that ranges over a full turn reaches every angle
            let (kind, lo, hi) = if continuous || hi - lo >= TAU {
                (JointKind::Continuous, -PI, PI)
            } else {
                (JointKind::Revolute, lo, hi)
            };
            words.extend([kind_code(kind), quantise(lo), quantise(hi)]);
            words.extend_from_slice(&first[3..]);
        }
        words.extend_from_slice(key.tip_words());
        Some(Coaxial {
            merged: ChainKey::from_words(words),
            groups,
            limits,
        })
    }

    /// The key with every run merged into one joint.
    pub(crate) fn merged(&self) -> &ChainKey {
        &self.merged
    }

    /// The merged joint that original joint `j` is, when it is in no run.
    pub(crate) fn merged_index(&self, j: usize) -> Option<usize> {
        self.groups.iter().position(|g| g.len() == 1 && g[0].0 == j)
    }

    /// The original joint vectors sampled from a joint vector of the merged chain.
    pub(crate) fn expand(&self, merged_q: &[Real]) -> Vec<Vec<Real>> {
        let mut out = vec![vec![0.0; self.limits.len()]];
        for (g, &theta) in self.groups.iter().zip(merged_q) {
            let splits = self.split(g, theta);
            out = out
                .iter()
                .flat_map(|q| {
                    splits.iter().map(move |s| {
                        let mut q = q.clone();
                        for &(j, v) in s {
                            q[j] = v;
                        }
                        q
                    })
                })
                .collect();
        }
        out
    }

    /// Values of the joints of group `g` whose signed sum is `theta` (mod 2π).
    fn split(&self, g: &[(usize, Real)], theta: Real) -> Vec<Vec<(usize, Real)>> {
        let Some((&(last, s), head)) = g.split_last().filter(|(_, h)| !h.is_empty()) else {
            return vec![vec![(g[0].0, theta)]];
        };
        // the head's signed sum x ranges over [lo, hi] without wrapping; the last joint
        // takes θ − x modulo 2π
        let (mut lo, mut hi) = (0.0, 0.0);
        for &(j, sj) in head {
            let l = self.limits[j];
            if sj > 0.0 {
                lo += l.lower;
                hi += l.upper;
            } else {
                lo -= l.upper;
                hi -= l.lower;
            }
        }
        let b = self.limits[last];
        let step = (hi - lo) / CONTINUUM_SAMPLES as Real;
        let mut values: Vec<Real> = (0..CONTINUUM_SAMPLES)
            .map(|k| lo + step * (k as Real + 0.5))
            .filter(|&x| b.angle_in_range(s * (theta - x)).is_some())
            .collect();
        if values.is_empty() && b.kind != JointKind::Continuous {
            // the last joint over [lb, ub] puts x in [xl, xl + (ub − lb)] (+ 2πk): where
            // those copies meet [lo, hi], the midpoint of each piece
            let width = b.upper - b.lower;
            let xl = if s > 0.0 {
                theta - b.upper
            } else {
                theta + b.lower
            };
            let start = xl + TAU * ((lo - xl - width) / TAU).ceil();
            values = (0..MAX_TURNS)
                .map(|k| start + TAU * k as Real)
                .take_while(|&x| x <= hi)
                .filter_map(|x| {
                    let (a, z) = (x.max(lo), (x + width).min(hi));
                    (a <= z).then_some(0.5 * (a + z))
                })
                .collect();
        }
        values
            .into_iter()
            .filter_map(|x| {
                let y = b.angle_in_range(s * (theta - x))?;
                let mut split: Vec<(usize, Real)> = if let [(j, _)] = head {
                    vec![(*j, x)]
                } else {
                    // every head joint at the same fraction of its range: their signed
                    // sum is x, each within its limits
                    let t = if hi > lo { (x - lo) / (hi - lo) } else { 0.0 };
                    head.iter()
                        .map(|&(j, sj)| {
                            let l = self.limits[j];
                            let v = if sj > 0.0 {
                                l.lower + t * (l.upper - l.lower)
                            } else {
                                l.upper - t * (l.upper - l.lower)
                            };
                            (j, v)
                        })
                        .collect()
                };
                split.push((last, y));
                Some(split)
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use modik_kinematics::Chain;

    use super::*;

    /// A chain from (axis, origin offset) pairs, all revolute in [lo, hi].
    fn chain(joints: &[([Real; 3], [Real; 3])], limits: &[(Real, Real)]) -> Chain {
        let mut s = String::from(r#"<robot name="r"><link name="l0"/>"#);
        for (i, ((axis, xyz), (lo, hi))) in joints.iter().zip(limits).enumerate() {
            s += &format!(
                r#"<link name="l{n}"/><joint name="j{n}" type="revolute"><parent link="l{i}"/>
                <child link="l{n}"/><origin xyz="{} {} {}"/><axis xyz="{} {} {}"/>
                <limit lower="{lo}" upper="{hi}" effort="1" velocity="1"/></joint>"#,
                xyz[0],
                xyz[1],
                xyz[2],
                axis[0],
                axis[1],
                axis[2],
                n = i + 1
            );
        }
        s += &format!(
            r#"<link name="t"/><joint name="t" type="fixed"><parent link="l{}"/>
            <child link="t"/><origin xyz="0.1 0.2 0.3" rpy="0.3 0.2 0.1"/></joint></robot>"#,
            joints.len()
        );
        Chain::from_urdf_str(&s, None, None).unwrap()
    }

    /// Joints as (axis, origin offset), and their limits.
    type Case = (Vec<([Real; 3], [Real; 3])>, Vec<(Real, Real)>);

    const Z: [Real; 3] = [0.0, 0.0, 1.0];
    const NZ: [Real; 3] = [0.0, 0.0, -1.0];
    const X: [Real; 3] = [1.0, 0.0, 0.0];

    #[test]
    fn coaxial_runs_merge_and_expand_to_the_same_fk() {
        let full = (-PI, PI);
        let cases: [Case; 4] = [
            // two stacked rotations about z (the base pair of the shipped inventory)
            (
                vec![
                    (Z, [0.0, 0.0, 0.1]),
                    (Z, [0.0, 0.0, 0.2]),
                    (X, [0.0, 0.1, 0.3]),
                ],
                vec![full, full, full],
            ),
            // opposite directions and narrow ranges: a difference, a revolute merged joint
            (
                vec![
                    (X, [0.0, 0.0, 0.1]),
                    (Z, [0.1, 0.0, 0.2]),
                    (NZ, [0.0, 0.0, 0.3]),
                ],
                vec![full, (-1.0, 0.5), (0.2, 1.4)],
            ),
            // three in a row, then a parallel but offset axis (not coaxial)
            (
                vec![
                    (Z, [0.0, 0.0, 0.1]),
                    (Z, [0.0, 0.0, 0.1]),
                    (Z, [0.0, 0.0, 0.2]),
                    (Z, [0.2, 0.0, 0.0]),
                ],
                vec![(-2.0, 2.0), (-0.3, 0.3), (-1.0, 1.0), full],
            ),
            // nothing coaxial
            (
                vec![(Z, [0.0, 0.0, 0.1]), (X, [0.0, 0.0, 0.2])],
                vec![full, full],
            ),
        ];
        for (i, (joints, limits)) in cases.iter().enumerate() {
            let chain = chain(joints, limits);
            let key = ChainKey::of(&chain);
            let Some(c) = Coaxial::of(&key) else {
                assert_eq!(i, 3, "case {i} has coaxial joints");
                continue;
            };
            assert_ne!(i, 3, "case 3 has no coaxial joints");
            let merged = c.merged().canonical_chain();
            assert_eq!(merged.dof(), c.groups.len());
            assert!(merged.dof() < chain.dof());
            for s in 0..22 {
                // merged angles spread over the merged limits, and at both ends
                let qm: Vec<Real> = merged
                    .joints()
                    .iter()
                    .enumerate()
                    .map(|(j, jt)| {
                        let u = match s {
                            20 => 1e-9,
                            21 => 1.0 - 1e-9,
                            _ => ((s * 7 + j * 3) as Real * 0.618 + 0.1).fract(),
                        };
                        jt.lower + u * (jt.upper - jt.lower)
                    })
                    .collect();
                let target = merged.fk(&qm).unwrap();
                let samples = c.expand(&qm);
                assert!(!samples.is_empty(), "case {i}: merged {qm:?} has no sample");
                assert!(samples.len() <= CONTINUUM_SAMPLES);
                for q in &samples {
                    assert!(
                        chain.within_limits(q, 1e-12),
                        "case {i}: {q:?} out of limits"
                    );
                    let p = chain.fk(q).unwrap();
                    let e = modik_kinematics::pose_error(&target, &p);
                    assert!(
                        e.position < 1e-9 && e.orientation < 1e-9,
                        "case {i}: {q:?} misses the merged pose by {e:?}"
                    );
                }
            }
        }
    }

    #[test]
    fn a_narrow_continuum_still_gets_a_sample() {
        // q1 ∈ [0, 0.01], q2 ∈ [0, 0.01]: a sum of 0.0198 leaves q1 ∈ [0.0098, 0.01], above
        // the grid's last centre (0.009375)
        let chain = chain(
            &[
                (Z, [0.0, 0.0, 0.1]),
                (Z, [0.0, 0.0, 0.2]),
                (X, [0.0, 0.1, 0.0]),
            ],
            &[(0.0, 0.01), (0.0, 0.01), (-PI, PI)],
        );
        let c = Coaxial::of(&ChainKey::of(&chain)).unwrap();
        let samples = c.expand(&[0.0198, 0.5]);
        assert_eq!(samples.len(), 1, "{samples:?}");
        assert!((samples[0][0] - 0.0099).abs() < 1e-12, "{samples:?}");
        assert!((samples[0][0] + samples[0][1] - 0.0198).abs() < 1e-12);
        assert!(chain.within_limits(&samples[0], 0.0));
        // outside the summed range nothing is feasible
        assert!(c.expand(&[0.03, 0.5]).is_empty());
    }
}
