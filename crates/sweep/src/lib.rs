//! Which reconfiguration does the task: every candidate kinematic configuration (KC) of a
//! module inventory (or a list of robot files) × every task point, through a filter chain,
//! into two Parquet tables and a ranking.
//!
//! **Filter chain** (cheapest first, each stage counted in `manifest.json`):
//! 1. *reach bound* — the tip cannot be further from the *fixed origin* (the first joint's,
//!    or that of a deeper joint no joint before it moves: origins on the axis lines of every
//!    earlier joint) than the link lengths after it (λ-style) plus prismatic travel; for a
//!    pose target the last revolute joint's origin, which the pose fixes, must also lie
//!    within the link lengths between the fixed and the last joint's origin: otherwise no
//!    IK for that point (exact: necessary conditions, tolerances included);
//! 2. *IK* — `modik_solver::solve` (fast mode unless told otherwise) with seed
//!    [`point_seed`]`(seed, key id, point)`, through a bounded cache keyed on the chain's
//!    exact normalised kinematics ([`ChainKey`], the tip turned to a canonical angle about
//!    a last joint with a full turn of range): kinematically equal KCs are solved once
//!    per point, on the key's canonical chain, and every solution is FK-checked on each
//!    KC's own chain;
//! 3. *collision-free count* — self-collision and obstacles (modik-collision), per KC;
//! 4. optional *static torque* ([`SweepOptions::static_torque`]) — the gravity torque
//!    (modik-dynamics) at each collision-free solution within every joint's URDF effort
//!    limit: the `torque_ok` count.
//!
//! **Scale.** The candidate stream is cut into chunks of [`SweepOptions::chunk_size`] KCs;
//! chunk `c` belongs to shard `c mod count`. Chunks run in parallel (rayon) and each is
//! written as part files by temp file + rename, so a run killed at any moment resumes
//! ([`Sweep::run`] with `resume`) to exactly the tables of an uninterrupted run, and
//! [`merge`] assembles the shards of a job array into the same tables as one process.
//!
//! ```
//! use modik_sweep::{CandidateSource, RobotSource, Sweep, SweepOptions, Target, Task, TaskPoint};
//! use modik_sweep::nalgebra::{Isometry3, Translation3, UnitQuaternion};
//! let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/../..");
//! let robot = RobotSource::from_file(format!("{dir}/assemblies/puma_like.urdf").as_ref())?;
//! // a pose the arm reaches: FK of a joint vector
//! let pose = robot.chain.fk(&[0.3, -0.5, 0.8, 0.2, 0.6, -0.4])?;
//! let task = Task::new(vec![TaskPoint { target: Target::Pose(pose), locks: vec![] }]);
//! let sweep = Sweep::new(task, CandidateSource::Robots(vec![robot]), SweepOptions::default())?;
//! let out = tempfile::tempdir()?;
//! let report = sweep.run(out.path(), false, &())?;
//! let points = modik_sweep::read_points(&out.path().join("points.parquet"))?;
//! assert_eq!(points[0].solutions, 8); // a PUMA-like arm: 8 IK solutions
//! assert_eq!(report.manifest.counts.kcs, 1);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

mod candidates;
mod error;
mod evaluate;
mod key;
mod manifest;
mod rank;
mod run;
mod search;
mod svg;
mod table;
mod task;

use std::path::{Path, PathBuf};

use modik_collision::MeshMode;
use modik_solver::SolveOptions;
use serde::{Deserialize, Serialize};

pub use candidates::{CandidateSource, RobotSource, class_of_chain, manifest_urdfs, urdf_mass};
pub use error::{Error, Result};
pub use key::{ChainKey, KEY_RESOLUTION, point_seed};
pub use manifest::{CacheStats, CatalogWalk, InputFile, Manifest, StageCounts, Timings};
pub use rank::{RankKey, Ranking};
pub use run::{RunReport, merge, task_content};
pub use search::{BATCH as SEARCH_BATCH, SearchStats};
pub use svg::heat_map_svg;
pub use table::{KcRow, PointRow, read_kcs, read_points};
pub use task::{Target, Task, TaskPoint, base_from_xyz_rpy};

/// Re-export so users build poses with the same nalgebra.
pub use modik_kinematics::nalgebra;

/// The scalar type: modik-kinematics' one `Real`, re-exported.
pub use modik_kinematics::Real;

/// Collision checking of the solutions (as `modik solve --collision`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct CollisionSettings {
    /// Shapes closer than this collide (m) (default: 0).
    pub safety_margin: Real,
    /// Random configurations per KC for the allowed-collision matrix (default: 10 000, as
    /// `modik solve --collision`).
    pub acm_samples: usize,
    /// Meshes as convex hulls or triangle meshes (default: convex hull).
    pub mesh: MeshMode,
    /// Folders searched for `package://` meshes (default: none).
    pub package_paths: Vec<PathBuf>,
    /// Seed of the allowed-collision matrix samples (default: 0, as `modik solve`).
    pub acm_seed: u64,
    /// Also skip the pairs that collided in none of the samples or only in the default
    /// configuration, as MoveIt does (default: false: such a pair can still collide).
    pub disable_never_colliding: bool,
}

impl Default for CollisionSettings {
    fn default() -> Self {
        CollisionSettings {
            safety_margin: 0.0,
            acm_samples: 10_000,
            mesh: MeshMode::default(),
            package_paths: Vec::new(),
            acm_seed: 0,
            disable_never_colliding: false,
        }
    }
}

/// The static-torque stage: the gravity torque `g(q)` (modik-dynamics, from the URDF
/// inertials) at each collision-free solution, compared with the URDF effort limits. Its
/// model options are modik-dynamics' own, except that `gravity` is given in the task frame
/// (default: 0, 0, −9.81): the task's base rotates it into each KC's base frame.
pub type StaticTorque = modik_dynamics::ModelOptions;

/// Which part of the candidate stream a process runs: chunks `c` with `c mod count == index`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Shard {
    /// This shard (from 0).
    pub index: u64,
    /// Number of shards (≥ 1).
    pub count: u64,
}

impl Default for Shard {
    fn default() -> Self {
        Shard { index: 0, count: 1 }
    }
}

/// How a sweep runs. `Default` is what `modik sweep` does without options.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct SweepOptions {
    /// Run seed; point seeds are derived from it (default: 1).
    pub seed: u64,
    /// IK options (default: fast mode without `fast.local_optima`, as the sweep counts
    /// solutions only); their `seed` is replaced by the point seeds.
    pub solve: SolveOptions,
    /// Collision checking.
    pub collision: CollisionSettings,
    /// KCs per chunk: the unit of part files, resume and sharding (default: 256).
    pub chunk_size: u64,
    /// This process's shard (default: the whole stream).
    pub shard: Shard,
    /// The ranking order (default: [`Ranking::default`]).
    pub ranking: Ranking,
    /// KCs in `top.csv` (default: 20).
    pub top: usize,
    /// Entries of the IK cache, (key, point) pairs (default: 16 384): memory stays bounded
    /// however many KCs the sweep visits.
    pub cache_entries: usize,
    /// Write 0 in the `seconds` column, so that two runs' files are byte-identical
    /// (default: false).
    pub deterministic_timings: bool,
    /// The static-torque stage (default: off; the `torque_ok` columns are then null).
    pub static_torque: Option<StaticTorque>,
    /// KCs spread evenly over the stream that a top-K search ([`Sweep::search`]) evaluates
    /// before its walk, so that the walk prunes against a good K-th best from its start
    /// (default: `None`, one in 1000 of the stream, at most 1 048 576; `Some(0)`: none). The
    /// answer does not depend on it, only the time and what is pruned.
    pub search_sample: Option<u64>,
}

impl Default for SweepOptions {
    fn default() -> Self {
        SweepOptions {
            seed: 1,
            solve: {
                let mut o = SolveOptions::default();
                // counts only: an out-of-reach pose needs no local optima from the numeric
                // search once the closed form has said it has no solution
                o.fast.local_optima = false;
                o
            },
            collision: CollisionSettings::default(),
            chunk_size: 256,
            shard: Shard::default(),
            ranking: Ranking::default(),
            top: 20,
            cache_entries: 16_384,
            deterministic_timings: false,
            static_torque: None,
            search_sample: None,
        }
    }
}

/// The largest chunk: one chunk's rows are held in memory.
pub const MAX_CHUNK_SIZE: u64 = 1 << 20;

/// The largest shard count (a job array of a million tasks): a count read from a flag or a
/// `sweep.json` is checked against it before anything is sized by it.
pub const MAX_SHARD_COUNT: u64 = 1 << 20;

/// The largest IK cache (entries; 16 Mi × a few hundred bytes is a few GiB).
pub const MAX_CACHE_ENTRIES: usize = 1 << 24;

impl SweepOptions {
    /// Checks the ranges.
    pub fn validate(&self) -> Result<()> {
        if self.shard.count == 0 {
            return Err(Error::InvalidOption {
                option: "shard",
                reason: "the shard count must be at least 1".into(),
            });
        }
        if self.shard.count > MAX_SHARD_COUNT {
            return Err(Error::InvalidOption {
                option: "shard",
                reason: format!(
                    "the shard count {} is above {MAX_SHARD_COUNT}",
                    self.shard.count
                ),
            });
        }
        if !(1..=MAX_CACHE_ENTRIES).contains(&self.cache_entries) {
            return Err(Error::InvalidOption {
                option: "cache_entries",
                reason: format!(
                    "must be from 1 to {MAX_CACHE_ENTRIES}, got {}",
                    self.cache_entries
                ),
            });
        }
        if self.shard.index >= self.shard.count {
            return Err(Error::InvalidOption {
                option: "shard",
                reason: format!(
                    "shard index {} is not below the shard count {} (indices run from 0 to {})",
                    self.shard.index,
                    self.shard.count,
                    self.shard.count - 1
                ),
            });
        }
        if !(1..=MAX_CHUNK_SIZE).contains(&self.chunk_size) {
            return Err(Error::InvalidOption {
                option: "chunk_size",
                reason: format!(
                    "must be from 1 to {MAX_CHUNK_SIZE}, got {}",
                    self.chunk_size
                ),
            });
        }
        if self.ranking.0.is_empty() {
            return Err(Error::InvalidOption {
                option: "rank",
                reason: "no ranking key".into(),
            });
        }
        let m = self.collision.safety_margin;
        if !(m.is_finite() && (0.0..=modik_kinematics::MAX_MAGNITUDE).contains(&m)) {
            return Err(Error::InvalidOption {
                option: "safety_margin",
                reason: format!("must be finite and ≥ 0, got {m}"),
            });
        }
        if let Some(t) = &self.static_torque
            && t.gravity
                .iter()
                .any(|g| !g.is_finite() || g.abs() > modik_dynamics::MAX_INERTIAL)
        {
            return Err(Error::InvalidOption {
                option: "gravity",
                reason: format!(
                    "must be finite, each component at most {:e} m/s², got {:?}",
                    modik_dynamics::MAX_INERTIAL,
                    t.gravity
                ),
            });
        }
        self.solve.validate()?;
        Ok(())
    }
}

/// Refuses a per-point lock that no candidate can take: on a joint no candidate has, or at
/// a value outside the limits of every candidate joint of that name (it would silently
/// leave that point unreached by every KC).
fn check_locks(task: &Task, candidates: &CandidateSource) -> Result<()> {
    // (joint name, lower, upper) of every candidate joint, continuous ones unlimited
    let joints: Vec<(String, Real, Real)> = match candidates {
        CandidateSource::Robots(r) => r
            .iter()
            .flat_map(|r| r.chain.joints())
            .map(|j| {
                let free = j.kind == modik_kinematics::JointKind::Continuous;
                let (lo, hi) = if free {
                    (Real::NEG_INFINITY, Real::INFINITY)
                } else {
                    (j.lower, j.upper)
                };
                (j.name.clone(), lo, hi)
            })
            .collect(),
        CandidateSource::Catalog {
            catalog,
            inventory,
            rules,
            ..
        } => {
            // assemblies name their joints j1, j2, … from the root; any joint module may
            // be any of them
            let counts = inventory.counts_for(catalog)?;
            let mut most: u64 = 0;
            let mut range = (Real::INFINITY, Real::NEG_INFINITY);
            for (m, &n) in catalog.modules().iter().zip(&counts) {
                if let Some(j) = &m.joint
                    && n > 0
                {
                    most += u64::from(n);
                    let free = j.kind == modik_catalog::JointType::Continuous;
                    let (lo, hi) = if free {
                        (Real::NEG_INFINITY, Real::INFINITY)
                    } else {
                        (j.lower, j.upper)
                    };
                    range = (range.0.min(lo), range.1.max(hi));
                }
            }
            let most = rules.max_dof.map_or(most, |d| most.min(d as u64));
            let most = most.min(1 << 16);
            (1..=most)
                .map(|k| (format!("j{k}"), range.0, range.1))
                .collect()
        }
    };
    for (p, point) in task.points.iter().enumerate() {
        for (name, v) in &point.locks {
            let same: Vec<&(String, Real, Real)> =
                joints.iter().filter(|(n, _, _)| n == name).collect();
            if same.is_empty() {
                return Err(Error::Invalid(format!(
                    "task point {p}: lock on joint `{name}`, which no candidate has"
                )));
            }
            if !same.iter().any(|(_, lo, hi)| (*lo..=*hi).contains(v)) {
                return Err(Error::Invalid(format!(
                    "task point {p}: lock {name} = {v} is outside the limits of that joint in \
                     every candidate"
                )));
            }
        }
    }
    Ok(())
}

/// What the caller wants to hear while a sweep runs (a progress bar); `()` ignores it.
pub trait Progress: Sync {
    /// The number of KCs this process will evaluate, when known.
    fn total(&self, _kcs: Option<u64>) {}
    /// `kcs` more KCs are done (or were found done when resuming).
    fn advance(&self, _kcs: u64) {}
}

impl Progress for () {}

/// A sweep: a task, a candidate stream and options, validated.
#[derive(Debug)]
pub struct Sweep {
    task: Task,
    candidates: CandidateSource,
    options: SweepOptions,
    inputs: Vec<InputFile>,
}

impl Sweep {
    /// Validates the task, the options and the candidate stream (an empty stream is an
    /// error).
    pub fn new(task: Task, candidates: CandidateSource, options: SweepOptions) -> Result<Sweep> {
        task.validate()?;
        options.validate()?;
        check_locks(&task, &candidates)?;
        if candidates::Stream::new(&candidates)?.next().is_none() {
            return Err(Error::Invalid(
                "the candidate set is empty: no KC to sweep".into(),
            ));
        }
        if let CandidateSource::Robots(r) = &candidates
            && let Some(bad) = r.iter().find(|r| r.chain.dof() == 0)
        {
            return Err(Error::Invalid(format!(
                "{}: the robot has no movable joint",
                bad.path.display()
            )));
        }
        // robot files are checked for the dynamics before the first KC runs (catalog KCs
        // are built one by one: a failure there names the candidate)
        if let (CandidateSource::Robots(r), Some(model)) = (&candidates, &options.static_torque) {
            for robot in r {
                modik_dynamics::Dynamics::from_urdf(&robot.urdf, &robot.chain, model).map_err(
                    |e| {
                        Error::Invalid(format!(
                            "{}: the static-torque stage needs the dynamics: {e}",
                            robot.path.display()
                        ))
                    },
                )?;
            }
        }
        Ok(Sweep {
            task,
            candidates,
            options,
            inputs: Vec::new(),
        })
    }

    /// Records the input files (task, catalog, ...) with their content hashes: they go into
    /// `manifest.json`, and a resume checks them.
    #[must_use]
    pub fn with_inputs(mut self, inputs: Vec<InputFile>) -> Sweep {
        self.inputs = inputs;
        self
    }

    /// The task.
    #[must_use]
    pub fn task(&self) -> &Task {
        &self.task
    }

    /// The options.
    #[must_use]
    pub fn options(&self) -> &SweepOptions {
        &self.options
    }

    /// Runs (or, with `resume`, continues) the sweep into `out`. A single shard writes the
    /// final tables; one shard of several writes its part files and `manifest.json` for
    /// [`merge`].
    pub fn run(&self, out: &Path, resume: bool, progress: &dyn Progress) -> Result<RunReport> {
        run::run(self, out, resume, progress)
    }

    /// The exact best `k` KCs under the ranking, by branch and bound over the assembly tree
    /// (module docs of [`SearchStats`]'s module: every bound is a necessary condition, so the
    /// rows, their order and ranks are those of [`Sweep::run`]'s first `k`), written into
    /// `out` (missing or empty): `kcs.parquet` and `points.parquet` hold those KCs only,
    /// `top.csv` the first [`SweepOptions::top`], `manifest.json` what was pruned. One
    /// process (the shard option is ignored), no resume.
    pub fn search(&self, out: &Path, k: usize, progress: &dyn Progress) -> Result<RunReport> {
        run::search(self, out, k, progress)
    }

    /// Writes the URDFs of the given KCs into `dir` as `a000042.urdf` (catalog KCs are
    /// assembled again; robot files are copied).
    pub fn export_urdfs(&self, kcs: &[u64], dir: &Path) -> Result<Vec<PathBuf>> {
        std::fs::create_dir_all(dir).map_err(error::io("cannot create", dir))?;
        let mut paths = Vec::new();
        for (kc, text) in candidates::urdf_text_of(&self.candidates, kcs)? {
            let path = dir.join(format!("a{kc:06}.urdf"));
            run::write_atomic(&path, text.as_bytes())?;
            paths.push(path);
        }
        Ok(paths)
    }

    /// The URDF text of each of `kcs` the candidates have (KC id order), with the folder its
    /// relative mesh names resolve against: for callers that draw the KCs.
    pub fn urdf_texts(&self, kcs: &[u64]) -> Result<Vec<(u64, String, PathBuf)>> {
        let texts = candidates::urdf_text_of(&self.candidates, kcs)?;
        Ok(texts
            .into_iter()
            .map(|(kc, text)| {
                let dir = match &self.candidates {
                    CandidateSource::Catalog { catalog_dir, .. } => catalog_dir.clone(),
                    CandidateSource::Robots(r) => r[(kc - 1) as usize]
                        .path
                        .parent()
                        .map_or_else(|| PathBuf::from("."), Path::to_path_buf),
                };
                (kc, text, dir)
            })
            .collect())
    }
}
