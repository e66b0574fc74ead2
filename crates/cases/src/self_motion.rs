//! Dense self-motion ground truth of one-degree-redundant chains (7 joints, full pose),
//! independent of the solver's continuation: joints are held in turn on a fine grid and
//! the remaining 6R is solved in closed form at every value (`modik-analytic`, every branch,
//! Newton-polished); every in-limit root is a point of the set. Where the roots of two
//! neighbouring grid values do not pair up within `link` (a branch moves fast while the
//! held joint barely does, folds back, or leaves the limits), the grid is refined between
//! them until they do or the interval is [`MIN_WIDTH`] narrow. Points within `link`
//! (max-norm, rad) of each other are joined (union–find), and the components are the
//! families. A family with a point within `link` of a joint limit touches it (an arc),
//! else it is a loop. Several held joints fill each other's gaps: where one folds, the
//! others move.

use std::collections::HashMap;

use modik_analytic::{Analytic, Family, Options};
use modik_kinematics::nalgebra::Isometry3;
use modik_kinematics::wrap_pi;
use modik_kinematics::{Chain, JointKind, Real};

/// One family of the truth.
#[derive(Debug, Clone)]
pub struct TruthFamily {
    /// Indices into the points.
    pub members: Vec<usize>,
    /// (joint index, `"lower"` | `"upper"`) of the limits it touches; empty for a loop.
    pub limits: Vec<(usize, &'static str)>,
}

/// The dense sampling of one pose and its families.
#[derive(Debug, Clone)]
pub struct DenseSelfMotion {
    /// Every in-limit root found (full joint vectors, periodic joints wrapped).
    pub points: Vec<Vec<Real>>,
    /// Connected components, ordered by their smallest point.
    pub families: Vec<TruthFamily>,
}

/// Samples the self-motion of `pose` with each joint of `held` on a grid of spacing at most
/// `spacing` and joins points within `link`.
#[must_use]
pub fn dense_self_motion(
    chain: &Chain,
    pose: &Isometry3<Real>,
    held: &[usize],
    spacing: Real,
    link: Real,
) -> DenseSelfMotion {
    let points = dense(chain, pose, held, spacing, link);
    let families = components(chain, &points, link);
    DenseSelfMotion { points, families }
}

/// The joints whose holding leaves a closed-form 6R other than the general one (cheap to
/// solve), completed by general-6R ones up to `at_least`.
#[must_use]
pub fn held_joints(chain: &Chain, at_least: usize) -> Vec<usize> {
    let mut ranked: Vec<(bool, usize)> = (0..chain.dof())
        .filter_map(|k| {
            let j = &chain.joints()[k];
            let v = j.lower + 0.37 * (j.upper - j.lower);
            let a = Analytic::new(chain, &[(k, v)]).ok()?;
            Some((a.family() == Family::General6R, k))
        })
        .collect();
    ranked.sort();
    let cheap = ranked.iter().filter(|(general, _)| !general).count();
    ranked
        .into_iter()
        .take(cheap.max(at_least))
        .map(|(_, k)| k)
        .collect()
}

/// Whether a joint turns exactly a full circle (continuous, or a revolute range of 2π).
#[must_use]
pub fn periodic(j: &modik_kinematics::Joint) -> bool {
    j.kind == JointKind::Continuous
        || (j.kind == JointKind::Revolute
            && (j.upper - j.lower - std::f64::consts::TAU).abs() <= 1e-6)
}

/// Every in-limit root of the 6R left by holding each joint of `held` on its grid, the grid
/// refined where it is too coarse: between two neighbouring values whose roots do not pair
/// up within `link` (a branch moves fast there, folds back, or leaves the limits) the middle
/// value is solved too, down to intervals of [`MIN_WIDTH`].
fn dense(
    chain: &Chain,
    pose: &Isometry3<Real>,
    held: &[usize],
    spacing: Real,
    link: Real,
) -> Vec<Vec<Real>> {
    let joints = chain.joints();
    let per: Vec<bool> = joints.iter().map(periodic).collect();
    let mut out = Vec::new();
    for &k in held {
        let j = &joints[k];
        let (lo, hi) = if per[k] {
            (-std::f64::consts::PI, std::f64::consts::PI)
        } else {
            (j.lower, j.upper)
        };
        let n = ((hi - lo) / spacing).ceil() as usize;
        let values: Vec<Real> = (0..n)
            .map(|i| lo + (i as Real + 0.5) * (hi - lo) / n as Real)
            .collect();
        let roots: Vec<Vec<Vec<Real>>> = values
            .iter()
            .map(|&t| roots_at(chain, pose, k, t))
            .collect();
        let pairs = if per[k] { n } else { n.saturating_sub(1) };
        for i in 0..pairs {
            let (a, b) = (
                values[i],
                values[(i + 1) % n] + if i + 1 == n { hi - lo } else { 0.0 },
            );
            refine(
                chain,
                pose,
                k,
                (a, &roots[i]),
                (b, &roots[(i + 1) % n]),
                link,
                &per,
                &mut out,
            );
        }
        out.extend(roots.into_iter().flatten());
    }
    out
}

/// Intervals of the held joint narrower than this (rad) are not split further: a branch
/// that still finds no partner folds back or leaves the limits inside it.
pub const MIN_WIDTH: Real = 1e-9;

/// The roots at the middle values of `[a, b]` (recursively) while the roots at its ends do
/// not pair up within `link`.
#[allow(clippy::too_many_arguments)]
fn refine(
    chain: &Chain,
    pose: &Isometry3<Real>,
    k: usize,
    (a, ra): (Real, &[Vec<Real>]),
    (b, rb): (Real, &[Vec<Real>]),
    link: Real,
    per: &[bool],
    out: &mut Vec<Vec<Real>>,
) {
    let near = |p: &Vec<Real>, q: &Vec<Real>| max_dist(per, p, q) <= link;
    let paired =
        |xs: &[Vec<Real>], ys: &[Vec<Real>]| xs.iter().all(|x| ys.iter().any(|y| near(x, y)));
    if b - a <= MIN_WIDTH || (paired(ra, rb) && paired(rb, ra)) {
        return;
    }
    let m = 0.5 * (a + b);
    let rm = roots_at(chain, pose, k, m);
    refine(chain, pose, k, (a, ra), (m, &rm), link, per, out);
    refine(chain, pose, k, (m, &rm), (b, rb), link, per, out);
    out.extend(rm);
}

/// Max-norm distance of two joint vectors, the `per`iodic joints modulo 2π.
#[must_use]
pub fn max_dist(per: &[bool], a: &[Real], b: &[Real]) -> Real {
    a.iter()
        .zip(b)
        .zip(per)
        .map(|((x, y), &p)| {
            if p {
                wrap_pi(x - y).abs()
            } else {
                (x - y).abs()
            }
        })
        .fold(0.0, Real::max)
}

/// The in-limit roots of the 6R left by holding joint `k` at `t` (periodic joints wrapped).
fn roots_at(chain: &Chain, pose: &Isometry3<Real>, k: usize, t: Real) -> Vec<Vec<Real>> {
    let joints = chain.joints();
    let Ok(a) = Analytic::new(chain, &[(k, t)]) else {
        return Vec::new();
    };
    let Ok(set) = a.solve(pose, &Options::default()) else {
        return Vec::new();
    };
    let mut out = Vec::new();
    for s in &set.solutions {
        let mut q = s.q.clone();
        let mut ok = true;
        for (v, jj) in q.iter_mut().zip(joints) {
            if periodic(jj) {
                *v = wrap_pi(*v);
                continue;
            }
            // the in-limit representative (these robots' ranges are below 2π)
            let w = wrap_pi(*v);
            let cand = [w, w - std::f64::consts::TAU, w + std::f64::consts::TAU];
            match cand
                .iter()
                .find(|c| **c >= jj.lower - 1e-9 && **c <= jj.upper + 1e-9)
            {
                Some(c) => *v = c.clamp(jj.lower, jj.upper),
                None => ok = false,
            }
        }
        if ok {
            out.push(q);
        }
    }
    out
}

fn find(parent: &mut [usize], mut i: usize) -> usize {
    while parent[i] != i {
        parent[i] = parent[parent[i]];
        i = parent[i];
    }
    i
}

/// Connected components of `points` at distance `link`, ordered by their smallest point.
fn components(chain: &Chain, points: &[Vec<Real>], link: Real) -> Vec<TruthFamily> {
    let joints = chain.joints();
    let per: Vec<bool> = joints.iter().map(periodic).collect();
    let dist = |a: &[Real], b: &[Real]| max_dist(&per, a, b);
    // sweep along joint 0 (with wrapped copies when it is periodic)
    let mut order: Vec<(Real, usize)> = points.iter().enumerate().map(|(i, p)| (p[0], i)).collect();
    if per[0] {
        let extra: Vec<(Real, usize)> = order
            .iter()
            .filter(|(v, _)| *v > std::f64::consts::PI - link)
            .map(|&(v, i)| (v - std::f64::consts::TAU, i))
            .collect();
        order.extend(extra);
    }
    order.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut parent: Vec<usize> = (0..points.len()).collect();
    for a in 0..order.len() {
        for b in a + 1..order.len() {
            if order[b].0 - order[a].0 > link {
                break;
            }
            let (i, j) = (order[a].1, order[b].1);
            if dist(&points[i], &points[j]) <= link {
                let (ri, rj) = (find(&mut parent, i), find(&mut parent, j));
                if ri != rj {
                    parent[ri.max(rj)] = ri.min(rj);
                }
            }
        }
    }
    let mut groups: HashMap<usize, Vec<usize>> = HashMap::new();
    for i in 0..points.len() {
        let r = find(&mut parent, i);
        groups.entry(r).or_default().push(i);
    }
    let mut comps: Vec<TruthFamily> = groups
        .into_values()
        .map(|members| {
            let mut limits = Vec::new();
            for (k, j) in joints.iter().enumerate() {
                if per[k] {
                    continue;
                }
                if members.iter().any(|&i| points[i][k] - j.lower <= link) {
                    limits.push((k, "lower"));
                }
                if members.iter().any(|&i| j.upper - points[i][k] <= link) {
                    limits.push((k, "upper"));
                }
            }
            TruthFamily { members, limits }
        })
        .collect();
    let smallest = |c: &TruthFamily| {
        c.members
            .iter()
            .map(|&i| &points[i])
            .min_by(|a, b| cmp(a, b))
            .cloned()
            .unwrap_or_default()
    };
    comps.sort_by(|a, b| cmp(&smallest(a), &smallest(b)));
    comps
}

/// Lexicographic order of joint vectors.
#[must_use]
pub fn cmp(a: &[Real], b: &[Real]) -> std::cmp::Ordering {
    for (x, y) in a.iter().zip(b) {
        match x.total_cmp(y) {
            std::cmp::Ordering::Equal => {}
            o => return o,
        }
    }
    std::cmp::Ordering::Equal
}

/// One point per `cell`-wide cell (the smallest in lexicographic order), rounded to 1e-5.
#[must_use]
pub fn thin(points: &[&Vec<Real>], cell: Real) -> Vec<Vec<Real>> {
    let mut seen: HashMap<Vec<i64>, ()> = HashMap::new();
    let mut sorted: Vec<&Vec<Real>> = points.to_vec();
    sorted.sort_by(|a, b| cmp(a, b));
    let mut out = Vec::new();
    for p in sorted {
        let key: Vec<i64> = p.iter().map(|v| (v / cell).floor() as i64).collect();
        if seen.insert(key, ()).is_none() {
            out.push(p.iter().map(|v| (v * 1e5).round() / 1e5).collect());
        }
    }
    out
}
