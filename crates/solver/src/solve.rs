//! The three solve modes and the post-processing of section 6: filtering, subtractive
//! clustering twice, refinement, classification, mapping into limits, deduplication.

use std::time::Instant;

use modik_kinematics::{JointKind, PoseError};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::Real;
use crate::cluster::{subtractive_clustering, wrap_2pi, wrap_pi};
use crate::error::Result;
use crate::niching::Niching;
use crate::params::{GaParams, Mode, RefineParams, SolveOptions};
use crate::problem::Problem;
use crate::refine::{Refined, Refiner};

/// Global solution or local optimum (DESIGN.md).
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
}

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
    /// True when the problem is redundant (more free joints than task constraints): the
    /// solutions are then distinct samples of a continuum, not the complete set.
    pub continuum: bool,
    /// Run statistics.
    pub stats: RunStats,
}

const MAX_LOCAL_OPTIMA: usize = 8;
/// Local optima closer than this (rad or m per joint) are one optimum: refinement stalls
/// short of the exact stationary point.
const SAME_LOCAL: Real = 1e-2;

/// Finds all IK solutions of `problem`.
///
/// * [`Mode::Paper`]: Table V GA to termination (eq. 16), filter by ε, cluster in [-π, π]
///   then [0, 2π), refine every centre.
/// * [`Mode::Fast`]: optionally a GA at a fraction of Table V's populations for a few
///   generations whose businessmen are the first starts (off by default, see
///   [`FastParams`](crate::FastParams)), then refinement from random starts until no new
///   solution has appeared for `patience` starts and as many again as the last one took.
/// * [`Mode::Multistart`]: refinement from uniformly random starts only, within an FK budget.
///
/// The same problem, options and seed give the same result on any number of threads.
pub fn solve(problem: &Problem<'_>, opts: &SolveOptions) -> Result<SolutionSet> {
    let start = Instant::now();
    let ga_params = opts.ga.clone().unwrap_or_default().resolve(problem.dim());
    opts.validate()?;
    ga_params.validate()?;
    let mut out = Collector::new(problem, &opts.refine);
    match opts.mode {
        Mode::Paper => run_paper(problem, ga_params, opts, &mut out),
        Mode::Fast => run_fast(problem, ga_params, opts, &mut out),
        Mode::Multistart => run_multistart(problem, opts, &mut out),
    }
    let mut set = out.finish();
    set.stats.seconds = start.elapsed().as_secs_f64();
    Ok(set)
}

fn run_paper(
    problem: &Problem<'_>,
    params: GaParams,
    opts: &SolveOptions,
    out: &mut Collector<'_>,
) {
    let eps = params.filter_mu * problem.f_limit();
    let r_cluster = params.r_cluster;
    let mut ga = Niching::new(problem, params, opts.seed);
    ga.run();
    out.stats.generations = ga.generation();
    out.stats.fk_evaluations += ga.fk_evaluations();
    // 6.1 filtering; an unreachable target may leave nothing, then the businessmen seed
    let m = ga.dim();
    let mut pts: Vec<Real> = ga
        .customers()
        .chunks(m)
        .zip(ga.customer_fitness())
        .filter(|&(_, &f)| f <= eps)
        .flat_map(|(x, _)| x.iter().copied())
        .collect();
    if pts.is_empty() {
        pts = ga.businessmen().to_vec();
    }
    let centres = cluster_twice(problem, &pts, r_cluster);
    out.refine_centres(problem, &centres, &opts.refine);
}

fn run_fast(problem: &Problem<'_>, params: GaParams, opts: &SolveOptions, out: &mut Collector<'_>) {
    let fast = &opts.fast;
    let m = problem.dim();
    let mut refiner = Refiner::new(problem);
    let mut seq = StartSequence::default();

    // a small niching GA for a few generations: its businessmen are spread ≥ d_min apart
    // over the low-error regions, so they seed refinement in distinct basins
    if fast.generations > 0 {
        let scale = fast.population_scale;
        let b = ((params.businessmen as Real * scale).round() as usize).max(4);
        let c = ((params.customers as Real * scale).round() as usize)
            .max(4 * m)
            .max(2 * b);
        let small = GaParams {
            businessmen: b,
            customers: c,
            n_limit: 3 * b,
            t_max: params.t_max.min(fast.generations * 4),
            ..params
        };
        let mut ga = Niching::new(problem, small, opts.seed);
        ga.run_for(fast.generations);
        out.stats.generations = ga.generation();
        out.stats.fk_evaluations += ga.fk_evaluations();
        let mut order: Vec<usize> = (0..b).collect();
        let f = ga.businessman_fitness();
        order.sort_by(|&i, &j| f[i].total_cmp(&f[j]));
        out.stats.niches_ga = b;
        let mut full = problem.full_buffer();
        let budget = fast.max_fk_evaluations.unwrap_or(u64::MAX);
        for &k in &order {
            if out.stats.fk_evaluations >= budget {
                break;
            }
            let x = &ga.businessmen()[k * m..(k + 1) * m];
            let before = problem.error_at(x, &mut full);
            seq.start(&mut refiner, problem, x, Some(before), opts, out);
        }
    }

    // completion: random restarts until no new solution for `patience` starts and for as
    // many starts again as it took to find the last one (a rare basin found late is a sign
    // that more may be left)
    let mut rng = ChaCha8Rng::seed_from_u64(opts.seed ^ 0x9E37_79B9_7F4A_7C15);
    let (lo, hi) = limits(problem);
    let mut x = vec![0.0; m];
    let mut completion = 0usize;
    let budget = fast.max_fk_evaluations.unwrap_or(u64::MAX);
    while completion < fast.max_starts
        && out.stats.fk_evaluations < budget
        && (completion < fast.min_starts
            || seq.since_new < fast.patience.max(seq.last_new)
            || out.unseen_mass(seq.starts) > fast.unseen_mass)
    {
        for k in 0..m {
            x[k] = rng.random_range(lo[k]..=hi[k]);
        }
        seq.start(&mut refiner, problem, &x, None, opts, out);
        completion += 1;
    }
}

/// Counts refinement starts for the completion rule.
#[derive(Debug, Default)]
struct StartSequence {
    starts: usize,
    since_new: usize,
    last_new: usize,
}

impl StartSequence {
    /// One refinement start; `centre` is the start's error when it is a GA niche centre.
    fn start(
        &mut self,
        refiner: &mut Refiner,
        problem: &Problem<'_>,
        x: &[Real],
        centre: Option<PoseError>,
        opts: &SolveOptions,
        out: &mut Collector<'_>,
    ) {
        let r = refiner.refine_avoiding(problem, x, &opts.refine, out.known());
        self.starts += 1;
        let new = match centre {
            Some(before) => out.add_centre(x, before, &r),
            None => out.add(&r),
        };
        if new {
            self.since_new = 0;
            self.last_new = self.starts;
        } else {
            self.since_new += 1;
        }
    }
}

fn run_multistart(problem: &Problem<'_>, opts: &SolveOptions, out: &mut Collector<'_>) {
    let m = problem.dim();
    let budget = opts.multistart_fk_budget;
    let mut rng = ChaCha8Rng::seed_from_u64(opts.seed);
    let (lo, hi) = limits(problem);
    let mut refiner = Refiner::new(problem);
    let mut x = vec![0.0; m];
    let mut starts = 0usize;
    loop {
        let done = match budget {
            Some(b) => out.stats.fk_evaluations >= b,
            None => starts >= 200,
        };
        if done {
            break;
        }
        for k in 0..m {
            x[k] = rng.random_range(lo[k]..=hi[k]);
        }
        let r = refiner.refine(problem, &x, &opts.refine);
        out.add(&r);
        starts += 1;
    }
}

/// The limit box of the free joints (continuous joints: [-π, π]).
fn limits(problem: &Problem<'_>) -> (Vec<Real>, Vec<Real>) {
    let joints = problem.chain().joints();
    problem
        .free_joints()
        .iter()
        .map(|&i| (joints[i].lower, joints[i].upper))
        .unzip()
}

/// Section 6.2: subtractive clustering with angles in [-π, π], then again on the centres
/// mapped to [0, 2π) so that niches split by the ±π seam merge. Returns centre rows
/// (wrapped into [-π, π)).
fn cluster_twice(problem: &Problem<'_>, pts: &[Real], r_cluster: Real) -> Vec<Real> {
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

/// Gathers refined results into deduplicated, in-limit solution lists.
struct Collector<'a> {
    problem: &'a Problem<'a>,
    params: &'a RefineParams,
    solutions: Vec<Solution>,
    local: Vec<Solution>,
    /// Per entry of `local`: reached by abandoned starts only (not a stationary point).
    local_abandoned: Vec<bool>,
    known: Vec<Vec<Real>>,
    /// How many starts reached each known solution.
    hits: Vec<usize>,
    stats: RunStats,
    /// Sum and count of E^J over converged centres.
    correction: (Real, usize),
    /// Objective of the best niche centre so far (its errors are E_GA).
    best_centre: Real,
    full: Vec<Real>,
}

impl<'a> Collector<'a> {
    fn new(problem: &'a Problem<'a>, params: &'a RefineParams) -> Collector<'a> {
        Collector {
            problem,
            params,
            solutions: Vec::new(),
            local: Vec::new(),
            local_abandoned: Vec::new(),
            known: Vec::new(),
            hits: Vec::new(),
            stats: RunStats::default(),
            correction: (0.0, 0),
            best_centre: Real::INFINITY,
            full: problem.full_buffer(),
        }
    }

    /// Refines every centre (in parallel, results in centre order) and records the
    /// paper's before/after columns.
    fn refine_centres(&mut self, problem: &Problem<'_>, centres: &[Real], params: &RefineParams) {
        let m = problem.dim();
        let results: Vec<(PoseError, Refined)> = centres
            .par_chunks(m)
            .with_min_len(8)
            .map_init(
                || (Refiner::new(problem), problem.full_buffer()),
                |(refiner, full), x| {
                    (
                        problem.error_at(x, full),
                        refiner.refine(problem, x, params),
                    )
                },
            )
            .collect();
        self.stats.niches_ga = results.len();
        for ((before, r), x) in results.iter().zip(centres.chunks(m)) {
            self.stats.fk_evaluations += 1;
            self.add_centre(x, *before, r);
        }
    }

    /// [`Collector::add`] for a start at a GA niche centre: also records the paper's
    /// before-refinement errors E_GA and the joint correction E^J.
    fn add_centre(&mut self, x0: &[Real], before: PoseError, r: &Refined) -> bool {
        // E_GA is the error pair of the single best centre by the objective, not two minima
        let f = self.problem.objective().eval(&before);
        if f < self.best_centre {
            self.best_centre = f;
            self.stats.ga_position_error = Some(before.position);
            self.stats.ga_orientation_error = Some(before.orientation);
        }
        if r.converged {
            let joints = self.problem.chain().joints();
            let d: Real = self
                .problem
                .free_joints()
                .iter()
                .zip(r.x.iter().zip(x0))
                .map(|(&i, (a, b))| {
                    if joints[i].kind.is_rotational() {
                        wrap_pi(a - b).abs()
                    } else {
                        (a - b).abs()
                    }
                })
                .sum();
            self.correction.0 += d / x0.len() as Real;
            self.correction.1 += 1;
        }
        self.add(r)
    }

    /// Good–Turing estimate of the chance that one more start finds a new solution: the
    /// share of starts whose solution no other start has reached.
    fn unseen_mass(&self, starts: usize) -> Real {
        let singletons = self.hits.iter().filter(|&&h| h == 1).count();
        singletons as Real / starts.max(1) as Real
    }

    /// The global solutions so far (full joint vectors).
    fn known(&self) -> &[Vec<Real>] {
        &self.known
    }

    /// Adds one refinement; true when it is a new global solution.
    fn add(&mut self, r: &Refined) -> bool {
        self.stats.refinements += 1;
        self.stats.fk_evaluations += r.fk_evals;
        if let Some(i) = r.duplicate_of {
            self.hits[i] += 1;
            return false;
        }
        self.problem.scatter(&r.x, &mut self.full);
        let Some(mut q) = map_into_limits(self.problem, &self.full) else {
            if r.converged {
                self.stats.out_of_limits += 1;
            }
            return false;
        };
        // locked joints keep the value the user gave, not a wrapped equivalent
        for (i, v) in self.problem.locks() {
            q[i] = v;
        }
        let error = self
            .problem
            .error_of_pose(&self.problem.chain().fk_unchecked(&q));
        let converged = error.position <= self.params.position_tol
            && error.orientation <= self.params.orientation_tol;
        let kind = if converged {
            SolutionKind::Global
        } else {
            SolutionKind::LocalOptimum
        };
        let sol = Solution { q, error, kind };
        if converged {
            let (ang, dist) = (self.params.same_angle, self.params.same_distance);
            let q = sol.q.clone();
            match insert_distinct(self.problem, &mut self.solutions, sol, ang, dist) {
                None => {
                    self.known.push(q);
                    self.hits.push(1);
                    true
                }
                Some(i) => {
                    self.hits[i] += 1;
                    false
                }
            }
        } else {
            match insert_distinct(self.problem, &mut self.local, sol, SAME_LOCAL, SAME_LOCAL) {
                None => self.local_abandoned.push(r.abandoned),
                Some(i) => self.local_abandoned[i] &= r.abandoned,
            }
            false
        }
    }

    fn finish(mut self) -> SolutionSet {
        let objective = *self.problem.objective();
        let score = |s: &Solution| objective.eval(&s.error);
        if self.solutions.is_empty() {
            // nothing reached the target: polish the best candidates into true local optima
            let mut order: Vec<usize> = (0..self.local.len()).collect();
            order.sort_by(|&a, &b| score(&self.local[a]).total_cmp(&score(&self.local[b])));
            let candidates: Vec<Vec<Real>> = order
                .iter()
                .take(2 * MAX_LOCAL_OPTIMA)
                .map(|&i| self.problem.gather(&self.local[i].q))
                .collect();
            self.local.clear();
            self.local_abandoned.clear();
            let mut refiner = Refiner::new(self.problem);
            for x in candidates {
                let r = refiner.polish(self.problem, &x, self.params);
                self.add(&r);
            }
        } else {
            // beside real solutions, only stationary points count as local optima
            let keep = std::mem::take(&mut self.local_abandoned);
            let mut k = keep.iter();
            self.local.retain(|_| !*k.next().unwrap_or(&true));
        }
        // sort on values rounded to 1e-6: equal joints that differ by refinement noise
        // must not decide the order
        let key =
            |s: &Solution| -> Vec<i64> { s.q.iter().map(|v| (v * 1e6).round() as i64).collect() };
        self.solutions.sort_by_cached_key(key);
        self.local.sort_by(|a, b| score(a).total_cmp(&score(b)));
        self.local.truncate(MAX_LOCAL_OPTIMA);
        self.stats.niches_nm = self.solutions.len();
        if self.correction.1 > 0 {
            self.stats.joint_correction = Some(self.correction.0 / self.correction.1 as Real);
        }
        SolutionSet {
            continuum: self.problem.is_redundant(),
            solutions: self.solutions,
            local_optima: self.local,
            stats: self.stats,
        }
    }
}

/// Inserts `sol` unless an equal one (modulo 2π for angles) is there; keeps the more
/// accurate of two equals. Returns the index of the equal entry, `None` when `sol` was new.
fn insert_distinct(
    problem: &Problem<'_>,
    list: &mut Vec<Solution>,
    sol: Solution,
    same_angle: Real,
    same_distance: Real,
) -> Option<usize> {
    let joints = problem.chain().joints();
    let same = |a: &[Real], b: &[Real]| {
        a.iter().zip(b).zip(joints).all(|((x, y), j)| {
            if j.kind.is_rotational() {
                wrap_pi(x - y).abs() <= same_angle
            } else {
                (x - y).abs() <= same_distance
            }
        })
    };
    match list.iter().position(|s| same(&s.q, &sol.q)) {
        Some(i) => {
            let score = |e: &PoseError| e.position + e.orientation;
            if score(&sol.error) < score(&list[i].error) {
                list[i] = sol;
            }
            Some(i)
        }
        None => {
            list.push(sol);
            None
        }
    }
}

/// Tolerance for a value that overshoots a limit by rounding only.
const LIMIT_SLACK: Real = 1e-9;

/// The in-limit representative of a full joint vector: revolute angles modulo 2π (the one
/// in [-π, π) when allowed, else the in-limit one nearest 0), continuous angles in [-π, π),
/// prismatic values as they are. `None` when some joint has no in-limit value.
#[must_use]
pub fn map_into_limits(problem: &Problem<'_>, q: &[Real]) -> Option<Vec<Real>> {
    use std::f64::consts::TAU;
    q.iter()
        .zip(problem.chain().joints())
        .map(|(&v, j)| {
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
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use modik_kinematics::Chain;
    use modik_kinematics::nalgebra::Vector3;

    fn two_r() -> Chain {
        Chain::from_urdf_str(
            r#"<robot name="2r"><link name="a"/><link name="b"/><link name="c"/>
            <joint name="j1" type="revolute"><parent link="a"/><child link="b"/><axis xyz="0 0 1"/>
              <limit lower="-3.14159" upper="3.14159" effort="1" velocity="1"/></joint>
            <joint name="j2" type="revolute"><parent link="b"/><child link="c"/><origin xyz="1 0 0"/>
              <axis xyz="0 0 1"/><limit lower="-3.14159" upper="3.14159" effort="1" velocity="1"/></joint>
            </robot>"#,
            None,
            None,
        )
        .unwrap()
    }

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

    #[test]
    fn revolute_values_map_to_their_in_limit_representative() {
        let chain = two_r();
        let problem = Problem::position_only(&chain, Vector3::new(1.0, 0.0, 0.0)).unwrap();
        let q = map_into_limits(&problem, &[0.5 + 4.0 * std::f64::consts::PI, -7.0]).unwrap();
        assert!((q[0] - 0.5).abs() < 1e-12);
        assert!((q[1] - (-7.0 + std::f64::consts::TAU)).abs() < 1e-12);
    }
}
