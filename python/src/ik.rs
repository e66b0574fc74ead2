//! `Robot.ik` and `Robot.ik_batch`: every IK solution of one pose or of many, with the GIL
//! released while the solver runs (and `ik_batch` on every core), and the result classes.

use std::sync::{Arc, Mutex, PoisonError};

use modik_collision::{CollisionChecker as Checker, Contact};
use modik_kinematics::Chain;
use modik_solver::{FamilyEnd, FamilyKind, LimitSide, Problem, SolutionSet, SolveOptions};
use numpy::{PyArray1, PyArray2};
use pyo3::exceptions::PyIndexError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use rayon::prelude::*;

use crate::collision::CollisionChecker;
use crate::convert::{self, Target};
use crate::errors;
use crate::params;
use crate::robot::Robot;

/// More worker threads than this is a typo (as the CLI's `--threads`).
const MAX_THREADS: usize = 1024;

/// What a solve needs besides the target: the options, the locks and the checker.
pub(crate) struct Request {
    pub(crate) options: SolveOptions,
    locks: Vec<(String, f64)>,
    pub(crate) checker: Option<Arc<Checker>>,
    pub(crate) collision_free_only: bool,
}

/// Why a solve failed, kept as the library's error until the GIL is held again.
enum Failure {
    Solver(String, modik_solver::Error),
    Collision(String, modik_collision::Error),
}

impl Failure {
    fn into_py(self) -> PyErr {
        match self {
            Failure::Solver(what, e) => errors::solver(&what, &e),
            Failure::Collision(what, e) => errors::collision(&what, &e),
        }
    }
}

/// The worker pool of `n` threads (`threads=n`), started on first use and kept: starting
/// threads on every call would cost small batches more than their solves.
pub(crate) fn pool(n: usize) -> PyResult<Arc<rayon::ThreadPool>> {
    static POOLS: Mutex<Vec<(usize, Arc<rayon::ThreadPool>)>> = Mutex::new(Vec::new());
    if !(1..=MAX_THREADS).contains(&n) {
        return Err(errors::input(format!(
            "threads: {n} must be from 1 to {MAX_THREADS}"
        )));
    }
    let mut pools = POOLS.lock().unwrap_or_else(PoisonError::into_inner);
    if let Some((_, p)) = pools.iter().find(|(k, _)| *k == n) {
        return Ok(p.clone());
    }
    let p = rayon::ThreadPoolBuilder::new()
        .num_threads(n)
        .build()
        .map_err(|e| errors::other(format!("cannot start the worker threads: {e}")))?;
    let p = Arc::new(p);
    // a few pools at most: a loop over thread counts must not keep every pool's threads
    if pools.len() >= 4 {
        pools.remove(0);
    }
    pools.push((n, p.clone()));
    Ok(p)
}

/// A tolerance: finite and > 0 (the CLI's `--position-tol` rule).
fn tolerance(v: f64, what: &str) -> PyResult<f64> {
    if !v.is_finite() || v <= 0.0 {
        return Err(errors::input(format!(
            "{what}: `{v}` must be a finite number > 0"
        )));
    }
    Ok(v)
}

impl Request {
    /// The request of `ik`'s keyword arguments: `params` (or the defaults), then `mode`,
    /// `seed` and the tolerances over them, as the CLI's flags over `--params`.
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn new(
        py: Python<'_>,
        robot: &Robot,
        mode: Option<&str>,
        seed: Option<u64>,
        lock: Option<&Bound<'_, PyAny>>,
        position_tol: Option<f64>,
        orientation_tol: Option<f64>,
        params: Option<&Bound<'_, PyAny>>,
        collision: Option<&Bound<'_, PyAny>>,
        collision_free_only: bool,
    ) -> PyResult<Request> {
        let mut options = params::options(params, mode, SolveOptions::default())?;
        if let Some(s) = seed {
            options.seed = s;
        }
        if let Some(t) = position_tol {
            options.refine.position_tol = tolerance(t, "position_tol")?;
        }
        if let Some(t) = orientation_tol {
            options.refine.orientation_tol = tolerance(t, "orientation_tol")?;
        }
        options
            .validate()
            .map_err(|e| errors::solver("params", &e))?;
        let locks = convert::locks(lock)?;
        // the solver keeps the last of two locks of one joint; a dict cannot hold two
        let checker = match collision {
            Some(c) if c.is_instance_of::<CollisionChecker>() => {
                let c = c.cast::<CollisionChecker>()?;
                Some(c.get().checker.clone())
            }
            Some(c) => {
                let on: bool = c.extract().map_err(|_| {
                    errors::input("collision: expected True, False or a modik.CollisionChecker")
                })?;
                (on || collision_free_only)
                    .then(|| robot.default_checker(py))
                    .transpose()?
            }
            None if collision_free_only => Some(robot.default_checker(py)?),
            None => None,
        };
        Ok(Request {
            options,
            locks,
            checker,
            collision_free_only,
        })
    }

    /// The solver problem of `target` on `chain`, with the locks.
    fn problem<'a>(&self, chain: &'a Chain, target: &Target) -> modik_solver::Result<Problem<'a>> {
        let mut p = target.problem(chain)?;
        for (name, v) in &self.locks {
            p = p.with_lock(name, *v)?;
        }
        Ok(p)
    }

    /// Solves one target with `seed` (errors say `what()`: named only when one happens, so
    /// a batch formats no name per pose), then checks the solutions.
    fn solve(
        &self,
        problem: &Problem<'_>,
        seed: u64,
        what: &dyn Fn() -> String,
    ) -> Result<IkResult, Failure> {
        let mut set = if seed == self.options.seed {
            modik_solver::solve(problem, &self.options)
        } else {
            let options = SolveOptions {
                seed,
                ..self.options.clone()
            };
            modik_solver::solve(problem, &options)
        }
        .map_err(|e| Failure::Solver(what(), e))?;
        let contacts = self
            .checker
            .as_ref()
            .map(|c| c.first_contacts(set.solutions.iter().map(|s| s.q.as_slice())))
            .transpose()
            .map_err(|e| Failure::Collision(format!("collision check of {}", what()), e))?;
        let mut dropped = 0;
        let contacts = match contacts {
            Some(contacts) if self.collision_free_only => {
                let before = contacts.len();
                let keep: Vec<bool> = contacts.iter().map(Option::is_none).collect();
                keep_family_samples(&mut set, &keep);
                let (kept, free): (Vec<_>, Vec<_>) = std::mem::take(&mut set.solutions)
                    .into_iter()
                    .zip(contacts)
                    .filter(|(_, c)| c.is_none())
                    .unzip();
                dropped = before - kept.len();
                set.solutions = kept;
                Some(free)
            }
            c => c,
        };
        Ok(IkResult {
            dof: problem.chain().dof(),
            set,
            contacts,
            dropped,
        })
    }
}

/// The families of `set` with only the samples `keep` says (one flag per solution): each
/// family's samples run on from the kept ones before it, a family left without any is
/// dropped and the solutions' family indices follow.
fn keep_family_samples(set: &mut SolutionSet, keep: &[bool]) {
    let mut first = 0;
    let mut index = vec![None; set.families.len()];
    let mut families = Vec::with_capacity(set.families.len());
    for (i, mut f) in std::mem::take(&mut set.families).into_iter().enumerate() {
        let range = f.first..f.first + f.samples;
        let kept = f.retain_samples(&keep[range], first);
        if kept > 0 {
            index[i] = Some(families.len());
            families.push(f);
            first += kept;
        }
    }
    set.families = families;
    for s in &mut set.solutions {
        s.family = s.family.and_then(|f| index[f]);
    }
}

#[pymethods]
impl Robot {
    /// Every IK solution of one target: a ``(4, 4)`` pose matrix (row-major, tip link in the
    /// base link) or a ``(3,)`` position (orientation free).
    ///
    /// ``mode``: ``"fast"`` (the default: closed form when the chain has one, else refinement
    /// restarts until nothing new appears), ``"paper"`` (the niching GA), ``"multistart"`` or
    /// ``"analytic"`` (closed form only: ``NotDecomposableError`` otherwise). ``lock`` holds
    /// joints (``{"joint3": 0.2}``); a solution is global when its position error is at most
    /// ``position_tol`` (m, default 1e-6) and its orientation error at most
    /// ``orientation_tol`` (rad, default 1e-6). ``params``: solver parameters, the fields of
    /// ``modik solve --params`` as a dict (``{"mode": "paper", "ga": {"t_max": 40}}``) or a
    /// RON file; ``mode``, ``seed`` and the tolerances override them. ``collision=True``
    /// checks every solution for self-collision with the CLI's defaults, or pass a
    /// ``CollisionChecker``; ``collision_free_only`` keeps only the collision-free ones.
    /// Same seed, same result.
    /// The GIL is released while the solver runs.
    ///
    /// >>> result = robot.ik(T)
    /// >>> result.q.shape            # (solutions, dof)
    /// (8, 6)
    /// >>> [s.sigma_min for s in result]
    #[pyo3(signature = (target, *, axis = None, tool_axis = None, mode = None, seed = None,
                        lock = None, position_tol = None, orientation_tol = None, params = None,
                        collision = None, collision_free_only = false))]
    #[allow(clippy::too_many_arguments)]
    fn ik(
        &self,
        py: Python<'_>,
        target: &Bound<'_, PyAny>,
        axis: Option<&Bound<'_, PyAny>>,
        tool_axis: Option<&Bound<'_, PyAny>>,
        mode: Option<&str>,
        seed: Option<u64>,
        lock: Option<&Bound<'_, PyAny>>,
        position_tol: Option<f64>,
        orientation_tol: Option<f64>,
        params: Option<&Bound<'_, PyAny>>,
        collision: Option<&Bound<'_, PyAny>>,
        collision_free_only: bool,
    ) -> PyResult<IkResult> {
        let target = convert::with_axis(
            vec![convert::target(target, "target")?],
            axis,
            tool_axis,
            "target",
        )?
        .pop()
        .expect("one target in, one out");
        let request = Request::new(
            py,
            self,
            mode,
            seed,
            lock,
            position_tol,
            orientation_tol,
            params,
            collision,
            collision_free_only,
        )?;
        let problem = request
            .problem(&self.chain, &target)
            .map_err(|e| errors::solver("target", &e))?;
        let seed = request.options.seed;
        py.detach(|| request.solve(&problem, seed, &|| "target".into()))
            .map_err(Failure::into_py)
    }

    /// Every IK solution of many targets: ``(n, 4, 4)`` poses or ``(n, 3)`` positions, solved
    /// in parallel on ``threads`` workers (default: one per core) with the GIL released.
    /// Target ``i`` is solved with seed ``modik.pose_seed(seed, i)`` (target 0 with ``seed``
    /// itself, as ``ik``), so the results do not depend on the thread count and equal the
    /// CLI's ``modik solve --targets``. Returns one ``IkResult`` per target, in order. The
    /// keyword arguments are those of ``ik``.
    ///
    /// >>> results = robot.ik_batch(Ts)          # Ts.shape == (n, 4, 4)
    /// >>> [len(r) for r in results]
    #[pyo3(signature = (targets, *, axis = None, tool_axis = None, threads = None, mode = None,
                        seed = None, lock = None, position_tol = None, orientation_tol = None,
                        params = None, collision = None, collision_free_only = false))]
    #[allow(clippy::too_many_arguments)]
    fn ik_batch(
        &self,
        py: Python<'_>,
        targets: &Bound<'_, PyAny>,
        axis: Option<&Bound<'_, PyAny>>,
        tool_axis: Option<&Bound<'_, PyAny>>,
        threads: Option<usize>,
        mode: Option<&str>,
        seed: Option<u64>,
        lock: Option<&Bound<'_, PyAny>>,
        position_tol: Option<f64>,
        orientation_tol: Option<f64>,
        params: Option<&Bound<'_, PyAny>>,
        collision: Option<&Bound<'_, PyAny>>,
        collision_free_only: bool,
    ) -> PyResult<Vec<IkResult>> {
        let targets = convert::with_axis(
            convert::targets(targets, "targets")?,
            axis,
            tool_axis,
            "targets",
        )?;
        let request = Request::new(
            py,
            self,
            mode,
            seed,
            lock,
            position_tol,
            orientation_tol,
            params,
            collision,
            collision_free_only,
        )?;
        let pool = threads.map(pool).transpose()?;
        self.solve_all(py, &targets, &request, pool.as_deref())
    }
}

impl Robot {
    /// Every target solved with `request` on `pool` (default: the global one), target `i`
    /// with the seed `modik solve --targets` gives pose `i`, the GIL released.
    pub(crate) fn solve_all(
        &self,
        py: Python<'_>,
        targets: &[Target],
        request: &Request,
        pool: Option<&rayon::ThreadPool>,
    ) -> PyResult<Vec<IkResult>> {
        let run = || {
            // every target is checked before the first solve, as the CLI does (in parallel
            // too: 10⁴ problems take milliseconds), and the first bad one named
            let problems = targets
                .par_iter()
                .map(|t| request.problem(&self.chain, t))
                .collect::<Vec<_>>()
                .into_iter()
                .enumerate()
                .map(|(i, p)| p.map_err(|e| Failure::Solver(format!("targets[{i}]"), e)))
                .collect::<Result<Vec<_>, Failure>>()?;
            // the first failure in target order, whichever thread met it first
            problems
                .par_iter()
                .enumerate()
                .map(|(i, p)| {
                    let seed = modik_solver::pose_seed(request.options.seed, i);
                    request.solve(p, seed, &|| format!("targets[{i}]"))
                })
                .collect::<Vec<_>>()
                .into_iter()
                .collect::<Result<Vec<_>, Failure>>()
        };
        py.detach(|| match pool {
            Some(pool) => pool.install(run),
            None => run(),
        })
        .map_err(Failure::into_py)
    }
}

/// The IK solutions of one target: iterable (``Solution`` objects), indexable, with the
/// solution set's fields as arrays.
///
/// ``q``: ``(k, dof)`` joint vectors (rad or m), each within the joint limits and with FK
/// within the tolerances of the target; ``position_error``, ``orientation_error``,
/// ``sigma_min`` (smallest singular value of the free-joint Jacobian), ``singular``:
/// ``(k,)``; ``collision_free``: ``(k,)`` bools when collision checking ran, else ``None``;
/// ``continuum``: the set is a continuum and its solutions are samples; ``method``:
/// ``"numeric"`` or ``"analytic:<family>"``; ``notes``: what needs saying (e.g. the pose
/// looks out of reach); ``local_optima``: the best near-misses when there is no solution.
#[pyclass(module = "modik", frozen)]
pub(crate) struct IkResult {
    dof: usize,
    set: SolutionSet,
    /// Per solution its first contact (`None`: collision free); `None` when not checked.
    contacts: Option<Vec<Option<Contact>>>,
    /// Colliding solutions removed by `collision_free_only`.
    pub(crate) dropped: usize,
}

impl IkResult {
    /// The solutions' joint vectors.
    pub(crate) fn joint_vectors(&self) -> Vec<Vec<f64>> {
        self.set.solutions.iter().map(|s| s.q.clone()).collect()
    }

    /// The solution set.
    pub(crate) fn set(&self) -> &SolutionSet {
        &self.set
    }

    /// Per solution whether it is collision free (every one when not checked).
    pub(crate) fn free_flags(&self) -> Vec<bool> {
        match &self.contacts {
            Some(c) => c.iter().map(Option::is_none).collect(),
            None => vec![true; self.set.solutions.len()],
        }
    }

    /// The solutions' σ_min.
    pub(crate) fn sigma_mins(&self) -> Vec<f64> {
        self.column(|s| s.sigma_min)
    }

    /// One number per solution.
    fn column(&self, f: impl Fn(&modik_solver::Solution) -> f64) -> Vec<f64> {
        self.set.solutions.iter().map(f).collect()
    }

    fn solution(&self, i: usize) -> Solution {
        let s = &self.set.solutions[i];
        let contact = self
            .contacts
            .as_ref()
            .and_then(|c| c.get(i))
            .and_then(Option::as_ref);
        Solution {
            q: s.q.clone(),
            position_error: s.error.position,
            orientation_error: s.error.orientation,
            sigma_min: s.sigma_min,
            singular: s.singular,
            collision_free: self.contacts.as_ref().map(|_| contact.is_none()),
            contact: contact.map(|c| (c.a.clone(), c.b.clone(), c.depth)),
        }
    }
}

#[pymethods]
impl IkResult {
    /// ``(k, dof)`` joint vectors, one row per solution.
    #[getter]
    fn q<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        let rows: Vec<&[f64]> = self.set.solutions.iter().map(|s| s.q.as_slice()).collect();
        convert::rows(py, &rows, self.dof)
    }

    /// ``(k,)`` position errors E_P (m).
    #[getter]
    fn position_error<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        convert::vector(py, &self.column(|s| s.error.position))
    }

    /// ``(k,)`` orientation errors E_O (rad).
    #[getter]
    fn orientation_error<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        convert::vector(py, &self.column(|s| s.error.orientation))
    }

    /// ``(k,)`` smallest singular values of the free-joint Jacobian (0 when singular).
    #[getter]
    fn sigma_min<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        convert::vector(py, &self.sigma_mins())
    }

    /// ``(k,)`` bools: a double root, a point of a singular family, or a point that could
    /// not be polished below the tolerance.
    #[getter]
    fn singular<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<bool>> {
        let v: Vec<bool> = self.set.solutions.iter().map(|s| s.singular).collect();
        PyArray1::from_slice(py, &v)
    }

    /// ``(k,)`` bools when collision checking ran, else ``None``.
    #[getter]
    fn collision_free<'py>(&self, py: Python<'py>) -> Option<Bound<'py, PyArray1<bool>>> {
        self.contacts
            .as_ref()
            .map(|c| PyArray1::from_slice(py, &c.iter().map(Option::is_none).collect::<Vec<_>>()))
    }

    /// Colliding solutions removed by ``collision_free_only``.
    #[getter]
    fn dropped(&self) -> usize {
        self.dropped
    }

    /// Whether the solution set is a continuum (the solutions are samples of it).
    #[getter]
    fn continuum(&self) -> bool {
        self.set.continuum
    }

    /// ``"numeric"`` or ``"analytic:<family>"``.
    #[getter]
    fn method(&self) -> &str {
        &self.set.method
    }

    /// The self-motion families of a one-degree-redundant target (a 7-joint arm's pose, a
    /// 6-joint arm's axis target; `docs/self-motion.md`), one dict each: ``kind``
    /// (``"loop"``, ``"arc"``, ``"point"``), ``ends`` (an arc's two ends, dicts with
    /// ``kind`` and for ``"joint_limit"`` the ``joint`` and ``side``), ``first`` and
    /// ``samples`` (its samples are ``q[first:first + samples]``, in order along it),
    /// ``length`` (rad), ``arclength`` (per sample) and ``sigma_min`` (its range). Empty for
    /// other targets.
    #[getter]
    fn families<'py>(&self, py: Python<'py>) -> PyResult<Vec<Bound<'py, PyDict>>> {
        self.set
            .families
            .iter()
            .map(|f| {
                let d = PyDict::new(py);
                let kind = |k: FamilyKind| match k {
                    FamilyKind::Loop => "loop",
                    FamilyKind::Arc => "arc",
                    FamilyKind::Point => "point",
                };
                d.set_item("kind", kind(f.kind))?;
                let ends = f
                    .ends
                    .iter()
                    .map(|e| {
                        let end = PyDict::new(py);
                        match e {
                            FamilyEnd::JointLimit { joint, side } => {
                                end.set_item("kind", "joint_limit")?;
                                end.set_item("joint", joint)?;
                                let side = match side {
                                    LimitSide::Lower => "lower",
                                    LimitSide::Upper => "upper",
                                };
                                end.set_item("side", side)?;
                            }
                            FamilyEnd::Singular => end.set_item("kind", "singular")?,
                            FamilyEnd::Truncated => end.set_item("kind", "truncated")?,
                            FamilyEnd::Stalled => end.set_item("kind", "stalled")?,
                        }
                        Ok(end)
                    })
                    .collect::<PyResult<Vec<_>>>()?;
                d.set_item("ends", ends)?;
                d.set_item("first", f.first)?;
                d.set_item("samples", f.samples)?;
                d.set_item("length", f.length)?;
                d.set_item("arclength", convert::vector(py, &f.arclength))?;
                d.set_item("sigma_min", (f.sigma_min[0], f.sigma_min[1]))?;
                Ok(d)
            })
            .collect()
    }

    /// ``(k,)`` ints: the family of each solution (an index into ``families``), -1 when the
    /// solutions are no family's samples.
    #[getter]
    fn family<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<i64>> {
        let v: Vec<i64> = self
            .set
            .solutions
            .iter()
            .map(|s| s.family.map_or(-1, |f| f as i64))
            .collect();
        PyArray1::from_slice(py, &v)
    }

    /// What needs saying about the target (e.g. it looks out of reach).
    #[getter]
    fn notes(&self) -> Vec<String> {
        self.set.notes.clone()
    }

    /// ``(m, dof)``: the best local optima (not solutions), most useful when there is none.
    #[getter]
    fn local_optima<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        let rows: Vec<&[f64]> = self
            .set
            .local_optima
            .iter()
            .map(|s| s.q.as_slice())
            .collect();
        convert::rows(py, &rows, self.dof)
    }

    /// Wall time of the solve (s).
    #[getter]
    fn seconds(&self) -> f64 {
        self.set.stats.seconds
    }

    /// The run statistics (the CLI's JSON ``stats``, plus ``refinements`` and ``seconds``).
    #[getter]
    fn stats<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let s = &self.set.stats;
        let d = PyDict::new(py);
        d.set_item("generations", s.generations)?;
        d.set_item("niches_ga", s.niches_ga)?;
        d.set_item("niches_nm", s.niches_nm)?;
        d.set_item("ga_position_error", s.ga_position_error)?;
        d.set_item("ga_orientation_error", s.ga_orientation_error)?;
        d.set_item("joint_correction", s.joint_correction)?;
        d.set_item("fk_evaluations", s.fk_evaluations)?;
        d.set_item("refinements", s.refinements)?;
        d.set_item("seconds", s.seconds)?;
        Ok(d)
    }

    fn __len__(&self) -> usize {
        self.set.solutions.len()
    }

    fn __getitem__(&self, index: isize) -> PyResult<Solution> {
        let n = self.set.solutions.len();
        let i = if index < 0 {
            index.checked_add_unsigned(n)
        } else {
            Some(index)
        };
        match i.and_then(|i| usize::try_from(i).ok()).filter(|&i| i < n) {
            Some(i) => Ok(self.solution(i)),
            None => Err(PyIndexError::new_err(format!(
                "solution index {index} out of range ({n} solutions)"
            ))),
        }
    }

    fn __iter__<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, pyo3::types::PyIterator>> {
        let items: Vec<Solution> = (0..self.set.solutions.len())
            .map(|i| self.solution(i))
            .collect();
        PyList::new(py, items)?.try_iter()
    }

    fn __repr__(&self) -> String {
        let mut s = format!(
            "IkResult({} solution{}, method='{}'",
            self.set.solutions.len(),
            if self.set.solutions.len() == 1 {
                ""
            } else {
                "s"
            },
            self.set.method
        );
        if self.set.continuum {
            s.push_str(", continuum=True");
        }
        if let Some(c) = &self.contacts {
            let free = c.iter().filter(|c| c.is_none()).count();
            s.push_str(&format!(", collision_free={free}"));
        }
        if self.dropped > 0 {
            s.push_str(&format!(", dropped={}", self.dropped));
        }
        if !self.set.notes.is_empty() {
            s.push_str(&format!(", notes={:?}", self.set.notes));
        }
        s.push(')');
        s
    }
}

/// One IK solution: ``q`` (``(dof,)``), its errors, ``sigma_min``, ``singular`` and, when
/// collision checking ran, ``collision_free`` and the first colliding pair ``contact``
/// (``(link_a, link_b, depth)``).
#[pyclass(module = "modik", frozen)]
pub(crate) struct Solution {
    q: Vec<f64>,
    #[pyo3(get)]
    position_error: f64,
    #[pyo3(get)]
    orientation_error: f64,
    #[pyo3(get)]
    sigma_min: f64,
    #[pyo3(get)]
    singular: bool,
    #[pyo3(get)]
    collision_free: Option<bool>,
    #[pyo3(get)]
    contact: Option<(String, String, f64)>,
}

#[pymethods]
impl Solution {
    /// The joint vector (rad or m), ``(dof,)``.
    #[getter]
    fn q<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        convert::vector(py, &self.q)
    }

    fn __repr__(&self) -> String {
        let q: Vec<String> = self.q.iter().map(|v| format!("{v:.6}")).collect();
        let mut s = format!(
            "Solution(q=[{}], sigma_min={:.3e}",
            q.join(", "),
            self.sigma_min
        );
        if self.singular {
            s.push_str(", singular=True");
        }
        match (&self.collision_free, &self.contact) {
            (_, Some((a, b, depth))) => {
                s.push_str(&format!(", collides: {a} x {b} depth {depth:.4} m"));
            }
            (Some(true), None) => s.push_str(", collision_free=True"),
            _ => {}
        }
        s.push(')');
        s
    }
}

/// The seed of target ``index`` in ``ik_batch`` (and ``modik solve --targets``) with seed
/// ``seed``.
#[pyfunction]
pub(crate) fn pose_seed(seed: u64, index: usize) -> u64 {
    modik_solver::pose_seed(seed, index)
}
