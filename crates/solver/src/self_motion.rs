//! Self-motion of a chain with one degree of redundancy (7 free joints, full-pose target):
//! every connected component of the set of in-limit joint vectors that reach the target,
//! traced as an ordered curve of FK-exact samples.
//!
//! Method (see `docs/self-motion.md`):
//! 1. **Check grids.** The *check joints* are chosen (free joints whose locking leaves a
//!    closed-form 6R, cheapest family first). Each is locked at `grid` values (cell
//!    centres of its limits) and at its limits, every other bounded joint at its limits,
//!    and the locked 6R is solved in closed form ([`modik_analytic`]), every branch: the
//!    *roots* of that grid value.
//! 2. **Continuation.** From an unclaimed root, the curve is followed both ways by
//!    predictor–corrector continuation on arclength: the tangent is the null vector of the
//!    6×7 free Jacobian (oriented by the previous tangent), the corrector Newton's method on
//!    the pose residual with the pseudo-arclength row (Keller), so folds of any joint need
//!    no special treatment. The step adapts so that consecutive samples differ by at most
//!    `max_step` in every joint and the tangent turns by at most `max_turn`.
//! 3. **Ends.** A loop closes when the trace passes its start again; an arc ends where a
//!    joint reaches a limit (located exactly by Newton with that joint held at the limit),
//!    or at a singular point of the set (the sign of det[J; tᵀ], the oriented null vector,
//!    flips there), located by bisection.
//! 4. **Completeness check.** Wherever a trace crosses a grid value of a check joint, the
//!    crossing is polished with that joint held and matched to the closed-form roots of
//!    that value: each root is claimed by the family through it. Tracing repeats from
//!    unclaimed roots until none is left. A crossing that matches no root is counted
//!    ([`SelfMotion::unmatched`]): the closed form missed a branch there.
//!
//! Guarantee: with complete closed-form answers, every arc that ends at a joint limit and
//! every family that contains a grid value of a check joint in its range is found, exactly
//! once. A family missed touches no limit and its extent in every check joint lies strictly
//! between two of its grid values (an isola smaller than one grid cell, `(hi − lo)/grid`,
//! in all of them).

use modik_analytic::{Analytic, Options as AnalyticOptions};
use modik_kinematics::nalgebra::{Isometry3, Matrix6xX, SMatrix, SVector};
use modik_kinematics::{Chain, JointKind};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::Real;
use crate::cluster::wrap_pi;
use crate::error::{Error, Result};
use crate::problem::Problem;
use crate::refine::Refiner;

type V7 = SVector<Real, 7>;
type M6 = SMatrix<Real, 6, 6>;
type V6 = SVector<Real, 6>;
type J6 = SMatrix<Real, 6, 7>;

/// `b − a` with the `periodic` joints wrapped into [-π, π).
fn wrapped_diff(periodic: &[bool; 7], a: &V7, b: &V7) -> V7 {
    V7::from_fn(|k, _| {
        let d = b[k] - a[k];
        if periodic[k] { wrap_pi(d) } else { d }
    })
}

/// [J; tᵀ]: the free Jacobian with the pseudo-arclength row.
fn augmented(j: &J6, t: &V7) -> Lu7 {
    let mut a = [[0.0; 7]; 7];
    for (r, row) in a.iter_mut().enumerate().take(6) {
        for (c, v) in row.iter_mut().enumerate() {
            *v = j[(r, c)];
        }
    }
    for (c, v) in a[6].iter_mut().enumerate() {
        *v = t[c];
    }
    Lu7::new(a)
}

/// LU with partial pivoting of a 7×7 matrix in fixed arrays: a corrector step and a
/// tangent each factor one, and nalgebra's generic LU took a sixth of a trace's time.
struct Lu7 {
    /// L below the diagonal (unit diagonal implied), U on and above.
    lu: [[Real; 7]; 7],
    /// Row `i` of the factors is row `perm[i]` of the matrix.
    perm: [usize; 7],
    /// Determinant of the matrix (0 when a pivot is).
    det: Real,
}

impl Lu7 {
    fn new(mut a: [[Real; 7]; 7]) -> Lu7 {
        let mut perm: [usize; 7] = std::array::from_fn(|i| i);
        let mut det = 1.0;
        for c in 0..7 {
            let mut p = c;
            for r in c + 1..7 {
                if a[r][c].abs() > a[p][c].abs() {
                    p = r;
                }
            }
            if p != c {
                a.swap(p, c);
                perm.swap(p, c);
                det = -det;
            }
            let pivot = a[c][c];
            det *= pivot;
            if pivot == 0.0 {
                continue;
            }
            let inv = 1.0 / pivot;
            let row = a[c];
            for below in &mut a[c + 1..] {
                let l = below[c] * inv;
                below[c] = l;
                for (x, &u) in below.iter_mut().zip(&row).skip(c + 1) {
                    *x -= l * u;
                }
            }
        }
        Lu7 { lu: a, perm, det }
    }

    fn determinant(&self) -> Real {
        self.det
    }

    /// `A x = b`; `None` when `A` is singular or the answer not finite.
    fn solve(&self, b: &V7) -> Option<V7> {
        if self.det == 0.0 {
            return None;
        }
        let mut y = [0.0; 7];
        for i in 0..7 {
            let row = &self.lu[i];
            let v = b[self.perm[i]] - (0..i).map(|k| row[k] * y[k]).sum::<Real>();
            y[i] = v;
        }
        for i in (0..7).rev() {
            let row = &self.lu[i];
            let v = y[i] - (i + 1..7).map(|k| row[k] * y[k]).sum::<Real>();
            y[i] = v / row[i];
        }
        let x = V7::from(y);
        x.iter().all(|v| v.is_finite()).then_some(x)
    }
}

/// Newton stops, and a corrected point is accepted, once both residuals are below this (m,
/// rad): the samples' promised accuracy, which the second-order predictor reaches in one
/// or two steps.
const ACCEPTED: Real = 1e-10;
/// Newton iterations of one correction at most.
const MAX_NEWTON: usize = 8;
/// Smallest arclength step before a trace gives up (rad).
const MIN_STEP: Real = 1e-9;
/// A crossing and a closed-form root are one point when every joint agrees within this
/// (rad); both are polished to 1e-10 or better, so only near a fold of the locked 6R do
/// they differ by more than 1e-8.
const MATCH: Real = 1e-5;
/// A crossing interpolated between samples is a root when every joint agrees within this
/// (rad): the cubic Hermite error over a 0.02-rad step is ~1e-7, roots of distinct families
/// at one grid value lie farther apart except near a singular pose (then the crossing is
/// polished and matched within `MATCH`).
const INTERPOLATED: Real = 1e-4;
/// The fraction of `max_step` a step aims at.
const FILL: Real = 0.98;
/// Bisection steps locating a singular point.
const BISECT: usize = 30;

/// Options of the self-motion stage (`self_motion` in a `--params` RON file).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct SelfMotionParams {
    /// Trace families whenever the problem has one degree of redundancy (7 free joints and a
    /// full-pose target) (default: true). Off: fast mode samples the continuum numerically.
    pub enabled: bool,
    /// Largest change of any joint between consecutive samples, rad (m for prismatic
    /// joints) (default: 0.02).
    pub max_step: Real,
    /// Largest angle between the tangents at consecutive samples, rad (default: 0.25):
    /// more samples where a family curves.
    pub max_turn: Real,
    /// Grid values per check joint (default: 32).
    pub grid: usize,
    /// Names of the check joints; empty: every free joint whose locked 6R has a closed
    /// form other than the general 6R, else two general-6R ones (default: empty).
    pub check_joints: Vec<String>,
    /// Samples per pose at most; a trace that reaches it ends as `truncated`
    /// (default: 200000).
    pub max_samples: usize,
}

impl Default for SelfMotionParams {
    fn default() -> Self {
        SelfMotionParams {
            enabled: true,
            max_step: 0.02,
            max_turn: 0.25,
            grid: 32,
            check_joints: Vec::new(),
            max_samples: 200_000,
        }
    }
}

impl SelfMotionParams {
    /// Checks the ranges; names the field at fault.
    pub fn validate(&self) -> Result<()> {
        let bad = |field: &str, reason: &str| {
            Err(Error::InvalidParam {
                field: format!("self_motion.{field}"),
                reason: reason.to_string(),
            })
        };
        if !(self.max_step.is_finite() && self.max_step >= 1e-6 && self.max_step <= 1.0) {
            return bad("max_step", "must lie in [1e-6, 1]");
        }
        if !(self.max_turn.is_finite() && self.max_turn >= 0.01 && self.max_turn <= 1.0) {
            return bad("max_turn", "must lie in [0.01, 1]");
        }
        if !(2..=100_000).contains(&self.grid) {
            return bad("grid", "must lie in [2, 100000]");
        }
        if self.check_joints.len() > 7 {
            return bad("check_joints", "at most seven joints");
        }
        if !(1..=crate::MAX_COUNT * 10).contains(&self.max_samples) {
            return bad("max_samples", "must lie in [1, 10000000]");
        }
        Ok(())
    }
}

/// Which side of a joint's range.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum LimitSide {
    /// The lower limit.
    Lower,
    /// The upper limit.
    Upper,
}

/// How an arc ends.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum FamilyEnd {
    /// A joint reaches a limit.
    JointLimit {
        /// Joint name.
        joint: String,
        /// Which limit.
        side: LimitSide,
    },
    /// A singular point of the self-motion set, where the family meets another (or ends,
    /// for an isolated point).
    Singular,
    /// The sample budget ([`SelfMotionParams::max_samples`]) ran out.
    Truncated,
    /// The corrector failed at the smallest step (a cusp or a numerical failure).
    Stalled,
}

/// The shape of a family.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum FamilyKind {
    /// A closed loop: the last sample connects to the first.
    Loop,
    /// An arc with two named ends.
    Arc,
    /// A single isolated point.
    Point,
}

/// One connected component of the self-motion set within the joint limits.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SelfMotionFamily {
    /// Loop, arc or point.
    pub kind: FamilyKind,
    /// For an arc: how it ends at its first and at its last sample; empty otherwise.
    pub ends: Vec<FamilyEnd>,
    /// Index of its first sample in [`SolutionSet::solutions`](crate::SolutionSet); its
    /// samples are `first .. first + samples`, in order along the curve.
    pub first: usize,
    /// Number of samples.
    pub samples: usize,
    /// Joint-space length (Euclidean, rad; for a loop including the closing step).
    pub length: Real,
    /// Arclength of each sample from the first (rad): the family's parameter.
    pub arclength: Vec<Real>,
    /// Smallest and largest σ_min over the samples.
    pub sigma_min: [Real; 2],
    /// Collision-free parts as arclength intervals `[from, to]`; filled by the caller that
    /// checks collisions (`modik solve --collision`), empty otherwise.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub collision_free: Vec<[Real; 2]>,
}

/// The families of one pose, before they become solutions.
#[derive(Debug, Clone)]
pub struct SelfMotion {
    /// Families in canonical order (by their first sample).
    pub families: Vec<TracedFamily>,
    /// The check joints (chain indices).
    pub check_joints: Vec<usize>,
    /// The other bounded joints, solved at their limits only (chain indices).
    pub limit_joints: Vec<usize>,
    /// Closed-form roots over all grid values.
    pub roots: usize,
    /// Grid crossings of a trace that matched no closed-form root.
    pub unmatched: usize,
    /// Grid values whose closed form reported a continuum or could not vouch for
    /// completeness.
    pub doubtful_grid_values: usize,
    /// FK and Jacobian evaluations of the continuation.
    pub evaluations: u64,
}

/// One family with its samples (full joint vectors in chain order).
#[derive(Debug, Clone)]
pub struct TracedFamily {
    /// Loop, arc or point.
    pub kind: FamilyKind,
    /// Arc ends (first sample, last sample).
    pub ends: Vec<FamilyEnd>,
    /// Full joint vectors along the curve; periodic joints wrapped into [-π, π).
    pub samples: Vec<Vec<Real>>,
    /// Per sample, its pose error and σ_min Gram matrix when the tracing computed them.
    pub(crate) evaluated: Vec<Option<Evaluated>>,
}

impl TracedFamily {
    /// Cumulative Euclidean arclength per sample (wrapping periodic joints), and the total
    /// (with the closing step of a loop).
    #[must_use]
    pub fn arclength(&self, chain: &Chain) -> (Vec<Real>, Real) {
        let periodic: Vec<bool> = chain.joints().iter().map(is_periodic_joint).collect();
        let dist = |a: &[Real], b: &[Real]| {
            a.iter()
                .zip(b)
                .zip(&periodic)
                .map(|((x, y), &p)| {
                    let d = if p { wrap_pi(x - y) } else { x - y };
                    d * d
                })
                .sum::<Real>()
                .sqrt()
        };
        let mut s = Vec::with_capacity(self.samples.len());
        let mut acc = 0.0;
        for (i, q) in self.samples.iter().enumerate() {
            if i > 0 {
                acc += dist(&self.samples[i - 1], q);
            }
            s.push(acc);
        }
        if self.kind == FamilyKind::Loop && self.samples.len() > 1 {
            acc += dist(&self.samples[self.samples.len() - 1], &self.samples[0]);
        }
        (s, acc)
    }
}

/// Whether a joint turns exactly a full circle within its limits (continuous, or a revolute
/// range of 2π): its angle is then treated modulo 2π.
pub(crate) fn is_periodic_joint(j: &modik_kinematics::Joint) -> bool {
    match j.kind {
        JointKind::Continuous => true,
        JointKind::Revolute => (j.upper - j.lower - std::f64::consts::TAU).abs() <= 1e-6,
        JointKind::Prismatic => false,
    }
}

/// Whether `problem` is one the self-motion stage answers: 7 free joints and a full pose.
#[must_use]
pub fn applies(problem: &Problem<'_>) -> bool {
    problem.dim() == 7 && !problem.is_position_only()
}

/// Traces every self-motion family of `problem` (see the module docs for the method and
/// its guarantee); the closed form accepts roots within `refine`'s tolerances. `Ok(None)` when the problem does not apply ([`applies`]) or no free joint
/// leaves a closed-form 6R when locked.
pub fn trace_self_motion(
    problem: &Problem<'_>,
    params: &SelfMotionParams,
    refine: &crate::RefineParams,
) -> Result<Option<SelfMotion>> {
    params.validate()?;
    let analytic_opts = &AnalyticOptions {
        position_tol: refine.position_tol,
        orientation_tol: refine.orientation_tol,
        same_angle: refine.same_angle,
    };
    if !applies(problem) {
        return Ok(None);
    }
    let Some(checks) = check_joints(problem, params)? else {
        return Ok(None);
    };
    let chain = problem.chain();
    let free = problem.free_joints();
    let periodic: [bool; 7] = std::array::from_fn(|k| is_periodic_joint(&chain.joints()[free[k]]));
    // closed-form roots per check joint and grid value
    let mut grids: Vec<Grid> = checks
        .iter()
        .map(|&c| Grid::new(problem, c, params.grid, &periodic))
        .collect();
    // the other bounded joints at their two limits (a general 6R each, if nothing cheaper):
    // an arc that ends at one of their limits has a root there, however little the check
    // joints move along it
    grids.extend(
        (0..7)
            .filter(|k| !checks.contains(k) && !periodic[*k])
            .filter(|&k| {
                let mut locks = problem.locks();
                locks.push((free[k], chain.joints()[free[k]].lower));
                Analytic::try_new(chain, &locks).is_some()
            })
            .map(|k| Grid::limits(problem, k)),
    );
    let solved: Vec<Vec<Option<Vec<V7>>>> = grids
        .iter()
        .map(|g| {
            (0..g.values.len())
                .into_par_iter()
                .map(|j| roots_at(problem, g, j, analytic_opts, &periodic))
                .collect()
        })
        .collect();
    let doubtful = solved.iter().flatten().filter(|r| r.is_none()).count();
    let roots: Vec<Vec<Vec<V7>>> = solved
        .into_iter()
        .map(|g| g.into_iter().map(Option::unwrap_or_default).collect())
        .collect();
    let total_roots = roots.iter().flatten().map(Vec::len).sum();
    // claims[c][j][r]: the family that owns root r
    let mut claims: Vec<Vec<Vec<Option<usize>>>> = roots
        .iter()
        .map(|g| g.iter().map(|r| vec![None; r.len()]).collect())
        .collect();
    let mut tracer = Tracer::new(problem, params, &grids, &roots, periodic);
    let mut families: Vec<Walked> = Vec::new();
    let mut unmatched = 0;
    let mut budget = params.max_samples;
    for c in 0..grids.len() {
        for j in 0..roots[c].len() {
            for r in 0..roots[c][j].len() {
                if claims[c][j][r].is_some() {
                    continue;
                }
                let id = families.len();
                claims[c][j][r] = Some(id);
                let walked = tracer.family(roots[c][j][r], &mut budget);
                let mut owner = None;
                let mut mine = Vec::new();
                for x in &walked.crossings {
                    match x.root {
                        None => unmatched += 1,
                        Some(i) => match claims[x.check][x.grid][i] {
                            Some(f) if f != id => owner = owner.or(Some(f)),
                            _ => mine.push((x.check, x.grid, i)),
                        },
                    }
                }
                if let Some(owner) = owner {
                    // the seed lies on a family traced before, whose crossing here was
                    // missed: hand the seed to it rather than report the family twice
                    claims[c][j][r] = Some(owner);
                    continue;
                }
                for (cc, jj, i) in mine {
                    claims[cc][jj][i] = Some(id);
                }
                families.push(walked);
            }
        }
    }
    let mut out: Vec<TracedFamily> = families.into_iter().map(|w| tracer.finish(w)).collect();
    out.sort_by(|a, b| cmp_q(&a.samples[0], &b.samples[0]));
    Ok(Some(SelfMotion {
        families: out,
        check_joints: checks.iter().map(|&c| free[c]).collect(),
        limit_joints: grids[checks.len()..].iter().map(|g| free[g.k]).collect(),
        roots: total_roots,
        unmatched,
        doubtful_grid_values: doubtful,
        evaluations: tracer.evaluations,
    }))
}

/// Lexicographic order of joint vectors (total on finite values).
pub(crate) fn cmp_q(a: &[Real], b: &[Real]) -> std::cmp::Ordering {
    for (x, y) in a.iter().zip(b) {
        match x.total_cmp(y) {
            std::cmp::Ordering::Equal => {}
            o => return o,
        }
    }
    a.len().cmp(&b.len())
}

/// The check joints as positions in the free list: the named ones, else every free joint
/// whose locked 6R has a closed form other than the general 6R (microseconds each), in
/// chain order, or two general-6R ones when there is none. `None` when no joint gives a
/// closed form.
fn check_joints(problem: &Problem<'_>, params: &SelfMotionParams) -> Result<Option<Vec<usize>>> {
    let chain = problem.chain();
    let free = problem.free_joints();
    let locks = problem.locks();
    let locked_at = |k: usize| {
        let j = &chain.joints()[free[k]];
        let mut l = locks.clone();
        // a generic value inside the range: special values (0) may align axes
        let v = if is_periodic_joint(j) {
            0.3
        } else {
            j.lower + 0.37 * (j.upper - j.lower)
        };
        l.push((free[k], v));
        l
    };
    if !params.check_joints.is_empty() {
        let mut out = Vec::new();
        for name in &params.check_joints {
            let i = chain.joint_index(name).ok_or_else(|| Error::InvalidParam {
                field: "self_motion.check_joints".into(),
                reason: format!(
                    "unknown joint `{name}` (joints: {})",
                    chain.joint_names().join(", ")
                ),
            })?;
            let Some(k) = free.iter().position(|&f| f == i) else {
                return Err(Error::InvalidParam {
                    field: "self_motion.check_joints".into(),
                    reason: format!("joint `{name}` is locked"),
                });
            };
            if Analytic::try_new(chain, &locked_at(k)).is_none() {
                return Err(Error::InvalidParam {
                    field: "self_motion.check_joints".into(),
                    reason: format!("locking `{name}` leaves no closed-form 6R"),
                });
            }
            if !out.contains(&k) {
                out.push(k);
            }
        }
        return Ok(Some(out));
    }
    let mut ranked: Vec<(u8, usize)> = (0..free.len())
        .filter_map(|k| {
            let a = Analytic::try_new(chain, &locked_at(k))?;
            let general = a.family() == modik_analytic::Family::General6R;
            Some((u8::from(general), k))
        })
        .collect();
    ranked.sort();
    let cheap = ranked.iter().filter(|(general, _)| *general == 0).count();
    let take = if cheap > 0 { cheap } else { 2 };
    let picked: Vec<usize> = ranked.iter().take(take).map(|&(_, k)| k).collect();
    Ok((!picked.is_empty()).then_some(picked))
}

/// One check joint's grid.
struct Grid {
    /// Position of the joint in the free list.
    k: usize,
    /// Grid values: the `cells` cell centres of the range, then for a bounded joint its
    /// lower and upper limit (an arc ending at this joint's limit has a root there).
    values: Vec<Real>,
    cells: usize,
    /// Lower end and cell width.
    lo: Real,
    width: Real,
    periodic: bool,
}

impl Grid {
    fn new(problem: &Problem<'_>, k: usize, n: usize, periodic: &[bool; 7]) -> Grid {
        let j = &problem.chain().joints()[problem.free_joints()[k]];
        let (lo, hi) = if periodic[k] {
            (-std::f64::consts::PI, std::f64::consts::PI)
        } else {
            (j.lower, j.upper)
        };
        let width = (hi - lo) / n as Real;
        let mut values: Vec<Real> = (0..n).map(|i| lo + (i as Real + 0.5) * width).collect();
        if !periodic[k] {
            values.extend([lo, hi]);
        }
        Grid {
            k,
            values,
            cells: n,
            lo,
            width,
            periodic: periodic[k],
        }
    }

    /// The grid of a bounded joint that is no check joint: its two limits only, which no
    /// step crosses (an arc ends there).
    fn limits(problem: &Problem<'_>, k: usize) -> Grid {
        let j = &problem.chain().joints()[problem.free_joints()[k]];
        Grid {
            k,
            values: vec![j.lower, j.upper],
            cells: 0,
            lo: j.lower,
            width: j.upper - j.lower,
            periodic: false,
        }
    }

    /// Index of the grid value at a limit.
    fn limit_index(&self, side: LimitSide) -> usize {
        match side {
            LimitSide::Lower => self.cells,
            LimitSide::Upper => self.cells + 1,
        }
    }

    /// Grid values strictly crossed going from `a` to `b` (unwrapped), as (index, value
    /// in the unwrapped coordinate of `a`).
    fn crossed(&self, a: Real, b: Real, out: &mut Vec<(usize, Real)>) {
        out.clear();
        let n = self.cells as i64;
        // position in cells: value v sits at cell coordinate (v − lo)/width − 0.5
        let ca = (a - self.lo) / self.width - 0.5;
        let cb = (b - self.lo) / self.width - 0.5;
        let (from, to) = if ca < cb { (ca, cb) } else { (cb, ca) };
        let first = from.floor() as i64 + 1;
        let last = if to.fract() == 0.0 {
            to as i64
        } else {
            to.floor() as i64
        };
        for m in first..=last {
            // a crossing exactly at `a` is the previous step's
            let v = self.lo + (m as Real + 0.5) * self.width;
            if v == a {
                continue;
            }
            let idx = if self.periodic {
                m.rem_euclid(n)
            } else if (0..n).contains(&m) {
                m
            } else {
                continue;
            };
            out.push((idx as usize, v));
        }
    }
}

/// The closed-form roots of grid value `j` (free values, in limits, periodic joints
/// wrapped); `None` when the closed form reports a continuum or cannot vouch for them.
fn roots_at(
    problem: &Problem<'_>,
    grid: &Grid,
    j: usize,
    opts: &AnalyticOptions,
    periodic: &[bool; 7],
) -> Option<Vec<V7>> {
    let chain = problem.chain();
    let free = problem.free_joints();
    let mut locks = problem.locks();
    locks.push((free[grid.k], grid.values[j]));
    let analytic = Analytic::try_new(chain, &locks)?;
    let set = analytic.solve(problem.target(), opts).ok()?;
    let joints = chain.joints();
    let mut out: Vec<V7> = Vec::with_capacity(set.solutions.len());
    for s in &set.solutions {
        // every in-limit representative: a revolute range wider than 2π holds some angles
        // twice
        let mut reps: Vec<V7> = vec![V7::zeros()];
        for k in 0..7 {
            let j = &joints[free[k]];
            let v = s.q[free[k]];
            let values: Vec<Real> = if periodic[k] {
                vec![wrap_pi(v)]
            } else if j.kind == JointKind::Revolute {
                let w = wrap_pi(v);
                let tau = std::f64::consts::TAU;
                let slack = 1e-9;
                let k_min = ((j.lower - slack - w) / tau).ceil() as i64;
                let k_max = ((j.upper + slack - w) / tau).floor() as i64;
                (k_min..=k_max)
                    .map(|m| (w + m as Real * tau).clamp(j.lower, j.upper))
                    .collect()
            } else if v >= j.lower - 1e-9 && v <= j.upper + 1e-9 {
                vec![v.clamp(j.lower, j.upper)]
            } else {
                Vec::new()
            };
            reps = reps
                .iter()
                .flat_map(|r| {
                    values.iter().map(move |&v| {
                        let mut r = *r;
                        r[k] = v;
                        r
                    })
                })
                .collect();
        }
        out.extend(reps);
    }
    out.sort_by(|a, b| cmp_q(a.as_slice(), b.as_slice()));
    (set.continuum.is_none() && !set.incomplete).then_some(out)
}

/// A grid crossing of a trace: check joint, grid value and the closed-form root it is
/// (`None`: no root there).
struct Crossing {
    check: usize,
    grid: usize,
    root: Option<usize>,
}

/// How one direction of a trace stopped.
enum Stop {
    Closed,
    End(FamilyEnd),
}

/// A traced family before canonical orientation.
struct Walked {
    kind: FamilyKind,
    ends: Vec<FamilyEnd>,
    /// The samples, each with what its last corrector evaluation gave (none for seeds,
    /// limit exits and singular points, which are found otherwise).
    samples: Vec<(V7, Option<Evaluated>)>,
    crossings: Vec<Crossing>,
}

/// A sample's pose error and the Gram matrix of its σ_min.
#[derive(Debug, Clone)]
pub(crate) struct Evaluated {
    error: modik_kinematics::PoseError,
    gram: [[Real; 6]; 6],
}

/// Buffers and settings of the continuation.
struct Tracer<'p, 'a> {
    problem: &'p Problem<'a>,
    params: &'p SelfMotionParams,
    grids: &'p [Grid],
    /// Closed-form roots per check joint and grid value.
    roots: &'p [Vec<Vec<V7>>],
    periodic: [bool; 7],
    lo: V7,
    hi: V7,
    full: Vec<Real>,
    jac: Matrix6xX<Real>,
    crossed: Vec<(usize, Real)>,
    evaluations: u64,
    /// The tip pose of the last [`Tracer::eval`].
    pose: Isometry3<Real>,
}

impl<'p, 'a> Tracer<'p, 'a> {
    fn new(
        problem: &'p Problem<'a>,
        params: &'p SelfMotionParams,
        grids: &'p [Grid],
        roots: &'p [Vec<Vec<V7>>],
        periodic: [bool; 7],
    ) -> Tracer<'p, 'a> {
        let (lo, hi) = problem.limits();
        Tracer {
            problem,
            params,
            grids,
            roots,
            periodic,
            lo: V7::from_fn(|k, _| lo[k]),
            hi: V7::from_fn(|k, _| hi[k]),
            full: problem.full_buffer(),
            jac: Matrix6xX::zeros(problem.chain().dof()),
            crossed: Vec::new(),
            evaluations: 0,
            pose: Isometry3::identity(),
        }
    }

    /// `b − a` with periodic joints wrapped.
    fn diff(&self, a: &V7, b: &V7) -> V7 {
        wrapped_diff(&self.periodic, a, b)
    }

    fn dist_inf(&self, a: &V7, b: &V7) -> Real {
        self.diff(a, b).amax()
    }

    /// Residual and free Jacobian at `x`.
    fn eval(&mut self, x: &V7) -> (V6, J6) {
        self.evaluations += 1;
        self.problem.scatter(x.as_slice(), &mut self.full);
        let pose = self
            .problem
            .chain()
            .jacobian_unchecked(&self.full, &mut self.jac);
        let r = V6::from(Refiner::residual(self.problem, &pose));
        let free = self.problem.free_joints();
        let j = J6::from_fn(|row, c| self.jac[(row, free[c])]);
        self.pose = pose;
        (r, j)
    }

    fn converged(r: &V6, tol: Real) -> bool {
        r.fixed_rows::<3>(0).norm() <= tol && r.fixed_rows::<3>(3).norm() <= tol
    }

    /// Newton with the pseudo-arclength row `t·Δ = 0` from `x`: the root, the free
    /// Jacobian there, and the factors of the last step's [J; tᵀ] (none when `x` needed
    /// no step); the root's pose error and σ_min Gram matrix are then in `self.pose` and
    /// [`Tracer::evaluated`].
    fn correct(&mut self, mut x: V7, t: &V7) -> Option<(V7, J6, Option<Lu7>)> {
        let mut last = Real::INFINITY;
        let mut factors = None;
        for _ in 0..MAX_NEWTON {
            let (r, j) = self.eval(&x);
            let size = r.norm();
            if Self::converged(&r, ACCEPTED) {
                return Some((x, j, factors));
            }
            if size >= last * 0.9 && last < Real::INFINITY {
                return None;
            }
            last = size;
            let mut rhs = V7::zeros();
            rhs.fixed_rows_mut::<6>(0).copy_from(&r);
            let lu = augmented(&j, t);
            x += lu.solve(&rhs)?;
            factors = Some(lu);
        }
        None
    }

    /// The pose error at the last [`Tracer::eval`] and the σ_min Gram matrix of its free
    /// Jacobian `j`: what the sample there reports, without walking the chain again. The
    /// same numbers as [`Problem::error_of_pose`] and [`Problem::gram_of`] give.
    fn evaluated(&self, j: &J6) -> Evaluated {
        let mut gram = [[0.0; 6]; 6];
        for a in 0..6 {
            for b in 0..=a {
                let v: Real = (0..7).map(|c| j[(a, c)] * j[(b, c)]).sum();
                gram[a][b] = v;
                gram[b][a] = v;
            }
        }
        Evaluated {
            error: self.problem.error_of_pose(&self.pose),
            gram,
        }
    }

    /// The unit tangent of the set where the free Jacobian is `j`, oriented like `t_old`,
    /// and the sign of det[J; t_oldᵀ] (the orientation of the smooth null vector field
    /// relative to the travel).
    fn tangent(j: &J6, t_old: &V7) -> Option<(V7, bool)> {
        Self::tangent_of(&augmented(j, t_old))
    }

    /// [`Tracer::tangent`] from the factors of [J; t_oldᵀ].
    fn tangent_of(lu: &Lu7) -> Option<(V7, bool)> {
        let det = lu.determinant();
        let mut e = V7::zeros();
        e[6] = 1.0;
        let n = lu.solve(&e)?;
        let norm = n.norm();
        (norm.is_finite() && norm > 0.0 && det.is_finite()).then(|| (n / norm, det > 0.0))
    }

    /// The null vector of J at `x` by cofactors (the generalized cross product of J's rows):
    /// smooth in `x`, zero only where J loses rank.
    fn null_vector(&mut self, x: &V7) -> V7 {
        let (_, j) = self.eval(x);
        V7::from_fn(|i, _| {
            let minor = M6::from_fn(|r, c| j[(r, if c < i { c } else { c + 1 })]);
            let s = if i % 2 == 0 { 1.0 } else { -1.0 };
            s * minor.determinant()
        })
    }

    /// Newton on the other six joints with joint `k` held at `value`, from `x`.
    fn polish_held(&mut self, mut x: V7, k: usize, value: Real) -> Option<V7> {
        x[k] = value;
        let mut last = Real::INFINITY;
        for _ in 0..MAX_NEWTON + 4 {
            let (r, j) = self.eval(&x);
            let size = r.norm();
            if Self::converged(&r, ACCEPTED) {
                return Some(x);
            }
            if size >= last && last < Real::INFINITY {
                return None;
            }
            last = size;
            let a = M6::from_fn(|row, c| j[(row, if c < k { c } else { c + 1 })]);
            let d = a.lu().solve(&r)?;
            for c in 0..6 {
                x[if c < k { c } else { c + 1 }] += d[c];
            }
        }
        let (r, _) = self.eval(&x);
        Self::converged(&r, ACCEPTED).then_some(x)
    }

    /// Traces the family through the root `x0` both ways.
    fn family(&mut self, x0: V7, budget: &mut usize) -> Walked {
        let g = self.null_vector(&x0);
        let gn = g.norm();
        let (_, j0) = self.eval(&x0);
        let scale = j0.norm().max(1e-300);
        // |g| is a product of six singular values: relative to ‖J‖⁶ it measures how close
        // the seed is to a singular point of the set
        let ratio = gn / scale.powi(6);
        if ratio.is_nan() || ratio <= 1e-12 {
            return Walked {
                kind: FamilyKind::Point,
                ends: Vec::new(),
                samples: vec![(x0, None)],
                crossings: Vec::new(),
            };
        }
        let t0 = g / gn;
        let mut crossings = Vec::new();
        let (fwd, stop) = self.walk(x0, t0, true, budget, &mut crossings);
        if let Stop::Closed = stop {
            let mut samples = vec![(x0, None)];
            samples.extend(fwd);
            return Walked {
                kind: FamilyKind::Loop,
                ends: Vec::new(),
                samples,
                crossings,
            };
        }
        let Stop::End(end_fwd) = stop else {
            unreachable!()
        };
        let (bwd, stop) = self.walk(x0, -t0, false, budget, &mut crossings);
        let end_bwd = match stop {
            Stop::End(e) => e,
            Stop::Closed => FamilyEnd::Stalled,
        };
        let mut samples: Vec<(V7, Option<Evaluated>)> = bwd.into_iter().rev().collect();
        samples.push((x0, None));
        samples.extend(fwd);
        let kind = if samples.len() == 1 {
            FamilyKind::Point
        } else {
            FamilyKind::Arc
        };
        Walked {
            kind,
            ends: if kind == FamilyKind::Arc {
                vec![end_bwd, end_fwd]
            } else {
                Vec::new()
            },
            samples,
            crossings,
        }
    }

    /// One direction from `x0` along `t0`: the samples after `x0` and why it stopped.
    fn walk(
        &mut self,
        x0: V7,
        t0: V7,
        closing: bool,
        budget: &mut usize,
        crossings: &mut Vec<Crossing>,
    ) -> (Vec<(V7, Option<Evaluated>)>, Stop) {
        let max_step = self.params.max_step;
        let cos_turn = self.params.max_turn.cos();
        let cap = max_step * 7f64.sqrt();
        let mut out: Vec<(V7, Option<Evaluated>)> = Vec::new();
        let (mut x, mut t) = (x0, t0);
        let (_, j0) = self.eval(&x0);
        let Some((_, mut sign)) = Self::tangent(&j0, &t0) else {
            return (out, Stop::End(FamilyEnd::Stalled));
        };
        let mut h = max_step;
        let mut travelled = 0.0;
        // the curvature vector dt/ds of the last step: the predictor follows it, so the
        // corrector starts ~h³ instead of ~h² from the curve and needs a Newton step less
        let mut bend = V7::zeros();
        loop {
            if *budget == 0 {
                return (out, Stop::End(FamilyEnd::Truncated));
            }
            let mut hp = h.min(max_step / t.amax());
            // the curved predictor's own step within the bound with a margin: the corrected
            // point lands ~h³ from it, so it is not rejected for a step a hair too long (and
            // the step halved), which cost a quarter of the samples
            let reach = (t * hp + bend * (0.5 * hp * hp)).amax();
            if reach > FILL * max_step {
                hp *= FILL * max_step / reach;
            }
            if hp < MIN_STEP {
                return (out, Stop::End(FamilyEnd::Stalled));
            }
            let pred = x + t * hp + bend * (0.5 * hp * hp);
            let mut too_long = None;
            let accepted = self.correct(pred, &t).and_then(|(xn, jn, factors)| {
                let evaluated = self.evaluated(&jn);
                let step = self.diff(&x, &xn);
                // the corrector's last factors are of the Jacobian within ~1e-5 of `xn`: a
                // tangent as good for the next predictor, and the same orientation unless a
                // singular point lies that close (then the next step sees the sign change)
                let (tn, sn) = match &factors {
                    Some(lu) => Self::tangent_of(lu)?,
                    None => Self::tangent(&jn, &t)?,
                };
                let near = self.dist_inf(&pred, &xn) <= 0.25 * hp && tn.dot(&t) >= cos_turn;
                let long = step.amax();
                if near && long > max_step * (1.0 + 1e-9) {
                    too_long = Some(long);
                }
                (near && too_long.is_none()).then_some((xn, step, tn, sn, evaluated))
            });
            let Some((xn, step, tn, sn, evaluated)) = accepted else {
                h = match too_long {
                    // only the length was wrong: shorten to fit instead of halving
                    Some(long) => hp * (FILL * max_step / long).min(0.9),
                    None => hp * 0.5,
                };
                continue;
            };
            // a joint limit between x and xn
            if let Some((k, side, lambda)) = self.first_exit(&x, &step) {
                let value = match side {
                    LimitSide::Lower => self.lo[k],
                    LimitSide::Upper => self.hi[k],
                };
                let guess = x + step * lambda;
                let exit = self
                    .polish_held(guess, k, value)
                    .filter(|e| self.within(e, Some(k)) && self.dist_inf(&x, e) <= max_step);
                match exit {
                    Some(e) => {
                        self.record_crossings(&x, &e, None, crossings);
                        self.record_limit(k, side, &e, crossings);
                        out.push((e, None));
                        *budget = budget.saturating_sub(1);
                        let joint = self.problem.chain().joints()[self.problem.free_joints()[k]]
                            .name
                            .clone();
                        return (out, Stop::End(FamilyEnd::JointLimit { joint, side }));
                    }
                    None => {
                        h = hp * 0.5;
                        continue;
                    }
                }
            }
            if sn != sign {
                let p = self.locate_singular(&x, &t, hp, sign);
                self.record_crossings(&x, &p, None, crossings);
                out.push((p, None));
                *budget = budget.saturating_sub(1);
                return (out, Stop::End(FamilyEnd::Singular));
            }
            if closing && travelled > 2.0 * max_step && self.passes(&x, &step, &x0) {
                self.record_crossings(&x, &x0, None, crossings);
                return (out, Stop::Closed);
            }
            self.record_crossings(&x, &xn, Some((&t, &tn)), crossings);
            let s = step.norm();
            travelled += s;
            bend = if s > 0.0 { (tn - t) / s } else { V7::zeros() };
            out.push((xn, Some(evaluated)));
            *budget = budget.saturating_sub(1);
            x = xn;
            t = tn;
            sign = sn;
            h = (hp * 1.5).min(cap);
        }
    }

    /// Whether the step from `x` by `step` passes through `p` (within a tenth of the step).
    fn passes(&self, x: &V7, step: &V7, p: &V7) -> bool {
        let d = self.diff(x, p);
        let s2 = step.norm_squared();
        if s2 == 0.0 {
            return false;
        }
        let lambda = d.dot(step) / s2;
        (0.0..=1.0).contains(&lambda) && (d - step * lambda).norm() <= 0.1 * s2.sqrt()
    }

    /// Whether `x` is within the limits (joint `skip` not checked).
    fn within(&self, x: &V7, skip: Option<usize>) -> bool {
        (0..7).all(|k| {
            self.periodic[k]
                || Some(k) == skip
                || (x[k] >= self.lo[k] - 1e-9 && x[k] <= self.hi[k] + 1e-9)
        })
    }

    /// The first limit the segment from `x` by `step` leaves through: (joint, side,
    /// fraction of the step).
    fn first_exit(&self, x: &V7, step: &V7) -> Option<(usize, LimitSide, Real)> {
        let mut best: Option<(usize, LimitSide, Real)> = None;
        for k in 0..7 {
            if self.periodic[k] {
                continue;
            }
            let e = x[k] + step[k];
            let hit = if e > self.hi[k] {
                Some((LimitSide::Upper, (self.hi[k] - x[k]) / step[k]))
            } else if e < self.lo[k] {
                Some((LimitSide::Lower, (self.lo[k] - x[k]) / step[k]))
            } else {
                None
            };
            if let Some((side, lambda)) = hit {
                let lambda = lambda.clamp(0.0, 1.0);
                if best.is_none_or(|b| lambda < b.2) {
                    best = Some((k, side, lambda));
                }
            }
        }
        best
    }

    /// Bisects the arclength step from `x` for the point where the orientation sign
    /// leaves `sign`: the singular point of the set between `x` and the next sample.
    fn locate_singular(&mut self, x: &V7, t: &V7, h: Real, sign: bool) -> V7 {
        let (mut a, mut b) = (0.0, h);
        let mut best = *x;
        for _ in 0..BISECT {
            let m = 0.5 * (a + b);
            let same = self
                .correct(x + t * m, t)
                .and_then(|(p, j, _)| Some((p, Self::tangent(&j, t)?.1)));
            match same {
                Some((p, s)) if s == sign => {
                    a = m;
                    best = p;
                }
                _ => b = m,
            }
        }
        best
    }

    /// Records the end `e` of an arc at a limit of joint `k` as a crossing of that limit's
    /// grid value when `k` is a check joint.
    fn record_limit(&self, k: usize, side: LimitSide, e: &V7, out: &mut Vec<Crossing>) {
        let Some(ci) = self.grids.iter().position(|g| g.k == k) else {
            return;
        };
        let idx = self.grids[ci].limit_index(side);
        let root = self.roots[ci][idx]
            .iter()
            .enumerate()
            .map(|(i, r)| (i, self.dist_inf(r, e)))
            .filter(|&(_, d)| d <= MATCH)
            .min_by(|x, y| x.1.total_cmp(&y.1))
            .map(|(i, _)| i);
        out.push(Crossing {
            check: ci,
            grid: idx,
            root,
        });
    }

    /// Records the grid crossings of every check joint between the samples `a` and `b`
    /// (with their unit tangents when known): where the cubic Hermite curve through them
    /// meets the grid value, matched to the closed-form roots there; a point no root is
    /// near is polished with the joint held and matched again.
    fn record_crossings(
        &mut self,
        a: &V7,
        b: &V7,
        tangents: Option<(&V7, &V7)>,
        out: &mut Vec<Crossing>,
    ) {
        let step = self.diff(a, b);
        let chord = step.norm();
        let (roots, periodic) = (self.roots, self.periodic);
        for (ci, g) in self.grids.iter().enumerate() {
            let k = g.k;
            let mut crossed = std::mem::take(&mut self.crossed);
            g.crossed(a[k], a[k] + step[k], &mut crossed);
            for &(idx, v) in &crossed {
                let linear = (v - a[k]) / step[k];
                let guess = match tangents {
                    Some((ta, tb)) => {
                        let (ta, tb) = (ta * chord, tb * chord);
                        let at = |l: Real| {
                            let (l2, l3) = (l * l, l * l * l);
                            let h00 = 2.0 * l3 - 3.0 * l2 + 1.0;
                            let h10 = l3 - 2.0 * l2 + l;
                            let h01 = -2.0 * l3 + 3.0 * l2;
                            let h11 = l3 - l2;
                            a * h00 + ta * h10 + (a + step) * h01 + tb * h11
                        };
                        let slope = |l: Real| {
                            let l2 = l * l;
                            (6.0 * l2 - 6.0 * l) * a[k]
                                + (3.0 * l2 - 4.0 * l + 1.0) * ta[k]
                                + (-6.0 * l2 + 6.0 * l) * (a[k] + step[k])
                                + (3.0 * l2 - 2.0 * l) * tb[k]
                        };
                        let mut l = linear;
                        for _ in 0..4 {
                            let d = slope(l);
                            if d == 0.0 {
                                break;
                            }
                            l = (l - (at(l)[k] - v) / d).clamp(0.0, 1.0);
                        }
                        at(l)
                    }
                    None => a + step * linear,
                };
                let list = &roots[ci][idx];
                let near = |p: &V7, tol: Real| {
                    list.iter()
                        .enumerate()
                        .map(|(i, r)| (i, wrapped_diff(&periodic, r, p).amax()))
                        .filter(|&(_, d)| d <= tol)
                        .min_by(|x, y| x.1.total_cmp(&y.1))
                        .map(|(i, _)| i)
                };
                let root = near(&guess, INTERPOLATED).or_else(|| {
                    let mut p = self.polish_held(guess, k, v)?;
                    self.wrap(&mut p);
                    near(&p, MATCH)
                });
                out.push(Crossing {
                    check: ci,
                    grid: idx,
                    root,
                });
            }
            self.crossed = crossed;
        }
    }

    fn wrap(&self, x: &mut V7) {
        for k in 0..7 {
            if self.periodic[k] {
                x[k] = wrap_pi(x[k]);
            }
        }
    }

    /// Canonical form: full joint vectors, loops started at their smallest sample and run
    /// towards the smaller neighbour, arcs run from the smaller end.
    fn finish(&self, w: Walked) -> TracedFamily {
        let mut samples = w.samples;
        for (s, _) in &mut samples {
            self.wrap(s);
        }
        let mut ends = w.ends;
        let cmp = |a: &(V7, _), b: &(V7, _)| cmp_q(a.0.as_slice(), b.0.as_slice());
        match w.kind {
            FamilyKind::Loop => {
                let start = (0..samples.len())
                    .min_by(|&a, &b| cmp(&samples[a], &samples[b]))
                    .unwrap_or(0);
                samples.rotate_left(start);
                let n = samples.len();
                if n > 2 && cmp(&samples[n - 1], &samples[1]).is_lt() {
                    samples[1..].reverse();
                }
            }
            FamilyKind::Arc => {
                if cmp(&samples[samples.len() - 1], &samples[0]).is_lt() {
                    samples.reverse();
                    ends.reverse();
                }
            }
            FamilyKind::Point => {}
        }
        let template = self.problem.full_buffer();
        let (samples, evaluated) = samples
            .into_iter()
            .map(|(x, e)| {
                let mut q = template.clone();
                self.problem.scatter(x.as_slice(), &mut q);
                (q, e)
            })
            .unzip();
        TracedFamily {
            kind: w.kind,
            ends,
            samples,
            evaluated,
        }
    }
}

/// The self-motion stage inside a solve: the families of `problem` as a [`SolutionSet`]
/// whose solutions are the samples in family order; `Ok(None)` when the stage does not
/// apply or found no family (the caller then searches numerically).
pub(crate) fn solve_families(
    problem: &Problem<'_>,
    opts: &crate::SolveOptions,
) -> Result<Option<crate::SolutionSet>> {
    let Some(traced) = trace_self_motion(problem, &opts.self_motion, &opts.refine)? else {
        return Ok(None);
    };
    if traced.families.is_empty() {
        return Ok(None);
    }
    let chain = problem.chain();
    let mut solutions = Vec::new();
    let mut families = Vec::with_capacity(traced.families.len());
    let mut jac = Matrix6xX::zeros(chain.dof());
    for (i, f) in traced.families.iter().enumerate() {
        let (arclength, length) = f.arclength(chain);
        let first = solutions.len();
        let mut range = [Real::INFINITY, 0.0 as Real];
        // one walk per sample gives the pose (bit-identical to FK) and the Gram matrix of
        // its σ_min; the σ_min of all of them come at once (interleaved)
        let mut grams = Vec::with_capacity(f.samples.len());
        let mut size = 0;
        for (q, evaluated) in f.samples.iter().zip(&f.evaluated) {
            let (error, g) = match evaluated {
                Some(e) => (e.error, e.gram),
                None => {
                    let pose = chain.jacobian_unchecked(q, &mut jac);
                    (problem.error_of_pose(&pose), problem.gram_of(&jac).0)
                }
            };
            grams.push(g);
            size = 6;
            solutions.push(crate::Solution {
                q: q.clone(),
                error,
                kind: crate::SolutionKind::Global,
                sigma_min: Real::NAN,
                singular: false,
                family: Some(i),
            });
        }
        let fast = modik_kinematics::sigma_min_of_grams(&grams, size);
        for (s, fast) in solutions[first..].iter_mut().zip(fast) {
            // the SVD's value where the fast one is not accurate enough
            let sigma = fast.unwrap_or_else(|| problem.sigma_min_with(&s.q, &mut jac));
            s.sigma_min = sigma;
            s.singular = sigma <= crate::SINGULAR_SIGMA;
            range = [range[0].min(sigma), range[1].max(sigma)];
        }
        families.push(SelfMotionFamily {
            kind: f.kind,
            ends: f.ends.clone(),
            first,
            samples: f.samples.len(),
            length,
            arclength,
            sigma_min: range,
            collision_free: Vec::new(),
        });
    }
    let names = |joints: &[usize]| -> String {
        let names: Vec<&str> = joints
            .iter()
            .map(|&i| chain.joints()[i].name.as_str())
            .collect();
        names.join(", ")
    };
    let limits = match traced.limit_joints.is_empty() {
        true => String::new(),
        false => format!(" and at the limits of {}", names(&traced.limit_joints)),
    };
    let mut notes = vec![format!(
        "self-motion: {} famil{} traced with max step {} rad, checked against the closed form \
         at {} values of {}{limits}",
        families.len(),
        if families.len() == 1 { "y" } else { "ies" },
        opts.self_motion.max_step,
        opts.self_motion.grid,
        names(&traced.check_joints)
    )];
    if traced.unmatched > 0 {
        notes.push(format!(
            "self-motion: {} grid crossings matched no closed-form root (the closed form may \
             have missed branches there)",
            traced.unmatched
        ));
    }
    if traced.doubtful_grid_values > 0 {
        notes.push(format!(
            "self-motion: at {} grid values the closed form reported a continuum or could not \
             vouch for completeness",
            traced.doubtful_grid_values
        ));
    }
    if families
        .iter()
        .flat_map(|f| &f.ends)
        .any(|e| matches!(e, FamilyEnd::Truncated | FamilyEnd::Stalled))
    {
        notes.push(
            "self-motion: some trace stopped early (sample budget or corrector failure); \
             its family may be incomplete"
                .to_string(),
        );
    }
    let stats = crate::RunStats {
        niches_nm: solutions.len(),
        fk_evaluations: traced.evaluations,
        ..Default::default()
    };
    Ok(Some(crate::SolutionSet {
        solutions,
        local_optima: Vec::new(),
        continuum: true,
        notes,
        method: "self-motion".to_string(),
        incomplete: false,
        families,
        stats,
    }))
}

impl SelfMotionFamily {
    /// Sets [`SelfMotionFamily::collision_free`] from one flag per sample (`true`: collision
    /// free): each run of consecutive free samples becomes the arclength interval from its
    /// first to its last sample; on a loop, a run that reaches the last sample while the first
    /// is free ends at `length` (the run through the start is then two intervals).
    pub fn set_collision_free(&mut self, free: &[bool]) {
        debug_assert_eq!(free.len(), self.samples);
        self.collision_free.clear();
        let mut start: Option<usize> = None;
        for (i, &f) in free.iter().enumerate() {
            match (f, start) {
                (true, None) => start = Some(i),
                (false, Some(a)) => {
                    self.collision_free
                        .push([self.arclength[a], self.arclength[i - 1]]);
                    start = None;
                }
                _ => {}
            }
        }
        if let Some(a) = start {
            let end = match self.kind {
                FamilyKind::Loop if free.first() == Some(&true) => self.length,
                _ => self.arclength[free.len() - 1],
            };
            self.collision_free.push([self.arclength[a], end]);
        }
    }

    /// Keeps the samples with `keep[i]` (one flag per sample) and makes the family's samples
    /// start at `first`; returns how many were kept. The arclengths stay those of the full
    /// family.
    pub fn retain_samples(&mut self, keep: &[bool], first: usize) -> usize {
        debug_assert_eq!(keep.len(), self.samples);
        let arclength: Vec<Real> = self
            .arclength
            .iter()
            .zip(keep)
            .filter(|(_, k)| **k)
            .map(|(s, _)| *s)
            .collect();
        self.first = first;
        self.samples = arclength.len();
        self.arclength = arclength;
        self.samples
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn grid(periodic: bool) -> Grid {
        let (lo, hi) = if periodic {
            (-std::f64::consts::PI, std::f64::consts::PI)
        } else {
            (-1.0, 1.0)
        };
        let width = (hi - lo) / 4.0;
        Grid {
            k: 0,
            values: (0..4).map(|i| lo + (i as Real + 0.5) * width).collect(),
            cells: 4,
            lo,
            width,
            periodic,
        }
    }

    #[test]
    fn a_step_crosses_the_grid_values_between_its_ends_either_way() {
        let g = grid(false);
        let mut out = Vec::new();
        g.crossed(-0.8, 0.3, &mut out);
        assert_eq!(out.iter().map(|c| c.0).collect::<Vec<_>>(), [0, 1, 2]);
        g.crossed(0.3, -0.8, &mut out);
        assert_eq!(out.iter().map(|c| c.0).collect::<Vec<_>>(), [0, 1, 2]);
        // a step starting on a grid value does not cross it again
        g.crossed(-0.25, -0.1, &mut out);
        assert!(out.is_empty());
        g.crossed(-0.3, -0.25, &mut out);
        assert_eq!(out.iter().map(|c| c.0).collect::<Vec<_>>(), [1]);
        // a periodic joint crosses its grid through ±π, in unwrapped coordinates
        let p = grid(true);
        let top = std::f64::consts::PI - 0.1;
        p.crossed(top, top + 1.0, &mut out);
        assert_eq!(out.len(), 1);
        assert_eq!(out[0].0, 0);
        assert!((out[0].1 - (p.values[0] + std::f64::consts::TAU)).abs() < 1e-12);
    }

    #[test]
    fn collision_free_runs_become_arclength_intervals() {
        let mut f = SelfMotionFamily {
            kind: FamilyKind::Loop,
            ends: Vec::new(),
            first: 0,
            samples: 5,
            length: 5.0,
            arclength: vec![0.0, 1.0, 2.0, 3.0, 4.0],
            sigma_min: [0.1, 0.2],
            collision_free: Vec::new(),
        };
        f.set_collision_free(&[true, false, true, true, true]);
        assert_eq!(f.collision_free, [[0.0, 0.0], [2.0, 5.0]]);
        f.kind = FamilyKind::Arc;
        f.set_collision_free(&[true, false, true, true, true]);
        assert_eq!(f.collision_free, [[0.0, 0.0], [2.0, 4.0]]);
        assert_eq!(f.retain_samples(&[true, false, true, true, false], 7), 3);
        assert_eq!((f.first, f.arclength.clone()), (7, vec![0.0, 2.0, 3.0]));
    }

    #[test]
    fn parameters_out_of_range_are_named() {
        let p = SelfMotionParams {
            max_step: 0.0,
            ..SelfMotionParams::default()
        };
        assert!(
            p.validate()
                .unwrap_err()
                .to_string()
                .contains("self_motion.max_step")
        );
        let p = SelfMotionParams {
            grid: 1,
            ..SelfMotionParams::default()
        };
        assert!(
            p.validate()
                .unwrap_err()
                .to_string()
                .contains("self_motion.grid")
        );
        assert!(SelfMotionParams::default().validate().is_ok());
    }
}
