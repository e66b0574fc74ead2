//! `modik.sweep`: the design-space sweep of `modik sweep` (every KC of a catalog and an
//! inventory, or a list of robot files, against task points), written into the same tables.
//! The sweep is the library's (`modik_sweep::Sweep`); this module builds its task and
//! candidates from Python arguments and runs it with the GIL released. The Python wrapper
//! (`modik/sweep.py`) turns the returned paths into a result and, with pyarrow, tables.

use std::path::{Path, PathBuf};

use modik_collision::Obstacles;
use modik_sweep::{
    CandidateSource, CollisionSettings, InputFile, Ranking, RobotSource, StaticTorque, Sweep,
    SweepOptions, Task, TaskPoint, base_from_xyz_rpy,
};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::catalog::{Catalog, inventory, limit, rules};
use crate::collision::mesh_mode;
use crate::convert;
use crate::errors;
use crate::ik;
use crate::params;
use crate::robot::package_paths;

/// The task: the targets (`(n, 4, 4)` poses or `(n, 3)` positions) with `lock` on every
/// point, the base pose and the obstacles.
fn task(
    targets: &Bound<'_, PyAny>,
    lock: Option<&Bound<'_, PyAny>>,
    base: Option<&Bound<'_, PyAny>>,
    degrees: bool,
    obstacles: Option<&Path>,
    inputs: &mut Vec<InputFile>,
) -> PyResult<Task> {
    let locks = convert::locks(lock)?;
    let points = convert::targets(targets, "targets")?
        .into_iter()
        .map(|t| TaskPoint {
            target: t,
            locks: locks.clone(),
        })
        .collect();
    let mut task = Task::new(points);
    if let Some(b) = base {
        let v = convert::array(b, "base")?;
        let Some(v) = v.as_slice().filter(|v| v.len() == 6) else {
            return Err(errors::input(
                "base: expected 6 numbers x, y, z, roll, pitch, yaw",
            ));
        };
        let mut xyz_rpy = [0.0; 6];
        for (i, (out, &x)) in xyz_rpy.iter_mut().zip(v).enumerate() {
            if !x.is_finite() || x.abs() > modik_kinematics::MAX_MAGNITUDE {
                return Err(errors::input(format!(
                    "base: entry {i} `{x}` is not a finite number within ±{:e}",
                    modik_kinematics::MAX_MAGNITUDE
                )));
            }
            *out = if degrees && i >= 3 { x.to_radians() } else { x };
        }
        task.base = base_from_xyz_rpy(xyz_rpy);
    }
    if let Some(o) = obstacles {
        task.obstacles = Obstacles::from_ron_file(o)
            .map_err(|e| errors::collision(&format!("obstacles {}", o.display()), &e))?;
        inputs.push(InputFile::read("obstacles", o).map_err(|e| errors::sweep("", &e))?);
    }
    Ok(task)
}

/// The sweep's tables in `out` after a run, as `{name: path}` (the Python wrapper's input).
fn written<'py>(
    py: Python<'py>,
    out: &Path,
    tables: bool,
    evaluated: u64,
    urdfs: Vec<PathBuf>,
) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("out", out)?;
    d.set_item("manifest", out.join("manifest.json"))?;
    d.set_item("tables", tables)?;
    if tables {
        d.set_item("kcs", out.join("kcs.parquet"))?;
        d.set_item("points", out.join("points.parquet"))?;
        d.set_item("top", out.join("top.csv"))?;
    }
    d.set_item("evaluated", evaluated)?;
    d.set_item("urdfs", urdfs)?;
    Ok(d)
}

/// Runs `modik sweep` (see `modik.sweep` in `modik/sweep.py` for the arguments).
#[pyfunction]
#[pyo3(signature = (targets, out, *, catalog = None, inventory = None, robots = Vec::new(),
                    lock = None, base = None, degrees = false, obstacles = None, min_dof = 1,
                    max_dof = None, optional_base = false, optional_tool = false,
                    no_adjacent_links = false, continuous_steps = 4, limit = None,
                    mode = "fast", seed = 1, params = None, safety_margin = 0.0,
                    acm_samples = 10_000, acm_seed = 0, disable_never_colliding = false,
                    mesh = "convex_hull", package_path = Vec::new(), chunk_size = 256,
                    rank = None, top = 20, cache_entries = 16_384,
                    deterministic_timings = false, static_torque = false, gravity = None,
                    allow_missing_inertials = false, resume = false, threads = None,
                    export_top = None))]
#[allow(clippy::too_many_arguments)]
pub(crate) fn sweep<'py>(
    py: Python<'py>,
    targets: &Bound<'py, PyAny>,
    out: PathBuf,
    catalog: Option<PathBuf>,
    inventory: Option<PathBuf>,
    robots: Vec<PathBuf>,
    lock: Option<&Bound<'py, PyAny>>,
    base: Option<&Bound<'py, PyAny>>,
    degrees: bool,
    obstacles: Option<PathBuf>,
    min_dof: usize,
    max_dof: Option<usize>,
    optional_base: bool,
    optional_tool: bool,
    no_adjacent_links: bool,
    continuous_steps: u32,
    limit: Option<u64>,
    mode: &str,
    seed: u64,
    params: Option<&Bound<'py, PyAny>>,
    safety_margin: f64,
    acm_samples: usize,
    acm_seed: u64,
    disable_never_colliding: bool,
    mesh: &str,
    package_path: Vec<PathBuf>,
    chunk_size: u64,
    rank: Option<&str>,
    top: usize,
    cache_entries: usize,
    deterministic_timings: bool,
    static_torque: bool,
    gravity: Option<&Bound<'py, PyAny>>,
    allow_missing_inertials: bool,
    resume: bool,
    threads: Option<usize>,
    export_top: Option<usize>,
) -> PyResult<Bound<'py, PyDict>> {
    // the output rule of every CLI output, before anything is read
    let mut input_paths: Vec<&Path> = catalog.iter().map(PathBuf::as_path).collect();
    input_paths.extend(inventory.as_deref());
    input_paths.extend(robots.iter().map(PathBuf::as_path));
    input_paths.extend(obstacles.as_deref());
    if out.is_file() {
        return Err(errors::input(format!(
            "out {}: is a file, not a folder",
            out.display()
        )));
    }
    modik_io::write::check_inputs_outside(&out, "out", &input_paths)
        .map_err(|e| errors::input(e.to_string()))?;
    if export_top.is_some_and(|k| k > top) {
        return Err(errors::input(format!(
            "export_top {}: at most top ({top}) KCs",
            export_top.unwrap_or_default()
        )));
    }
    if !static_torque && rank.is_some_and(|r| r.contains("min-torque-ok")) {
        return Err(errors::input(format!(
            "rank {}: min-torque-ok ranks by the static-torque stage: add static_torque=True",
            rank.unwrap_or_default()
        )));
    }
    let mut inputs = Vec::new();
    let task = task(
        targets,
        lock,
        base,
        degrees,
        obstacles.as_deref(),
        &mut inputs,
    )?;
    let read = |role: &str, p: &Path| InputFile::read(role, p).map_err(|e| errors::sweep("", &e));
    let candidates = match (&catalog, &inventory, robots.is_empty()) {
        (Some(c), Some(i), true) => {
            let modules = Catalog::open(c)?;
            let stock = self::inventory(i)?;
            inputs.push(read("catalog", c)?);
            inputs.push(read("inventory", i)?);
            let rules = rules(
                min_dof,
                max_dof,
                optional_base,
                optional_tool,
                no_adjacent_links,
                continuous_steps,
            );
            let what = format!("{} with {}", c.display(), i.display());
            modik_catalog::Enumeration::new(&modules.catalog, &stock, rules.clone())
                .map_err(|e| errors::catalog(&what, &e))?;
            CandidateSource::Catalog {
                catalog: (*modules.catalog).clone(),
                catalog_dir: crate::catalog::folder_of(c),
                inventory: stock,
                rules,
                limit: self::limit(limit)?,
            }
        }
        (None, None, false) => {
            let mut sources = Vec::with_capacity(robots.len());
            for path in &robots {
                sources.push(RobotSource::from_file(path).map_err(|e| errors::sweep("", &e))?);
                inputs.push(read("robot", path)?);
            }
            CandidateSource::Robots(sources)
        }
        _ => {
            return Err(errors::input(
                "give the candidates: catalog= and inventory= (every KC they build), or \
                 robots=[...] (robot files), not both",
            ));
        }
    };
    // the sweep replaces the seed by the point seeds (from `seed`)
    let solve = params::options(params, Some(mode), SweepOptions::default().solve)?;
    let options = SweepOptions {
        seed,
        solve,
        collision: CollisionSettings {
            safety_margin,
            acm_samples,
            mesh: mesh_mode(mesh)?,
            package_paths: package_paths(package_path)?,
            acm_seed,
            disable_never_colliding,
        },
        chunk_size,
        ranking: match rank {
            Some(r) => r
                .parse::<Ranking>()
                .map_err(|e| errors::sweep("rank", &e))?,
            None if static_torque => Ranking::with_static_torque(),
            None => Ranking::default(),
        },
        top,
        cache_entries,
        deterministic_timings,
        static_torque: static_torque
            .then(|| -> PyResult<StaticTorque> {
                Ok(StaticTorque {
                    gravity: match gravity {
                        Some(g) => convert::three(g, "gravity")?,
                        None => [0.0, 0.0, -9.81],
                    },
                    allow_missing_inertials,
                })
            })
            .transpose()?,
        ..SweepOptions::default()
    };
    let sweep = Sweep::new(task, candidates, options)
        .map_err(|e| errors::sweep("", &e))?
        .with_inputs(inputs);
    let pool = threads.map(ik::pool).transpose()?;
    let run = || -> modik_sweep::Result<_> {
        let outcome = sweep.run(&out, resume, &())?;
        let urdfs = match export_top {
            Some(k) if outcome.manifest.tables => {
                let kcs: Vec<u64> = outcome.top.iter().take(k).map(|r| r.kc).collect();
                sweep.export_urdfs(&kcs, &out.join("urdf"))?
            }
            _ => Vec::new(),
        };
        Ok((outcome, urdfs))
    };
    let (outcome, urdfs) = py
        .detach(|| match &pool {
            Some(pool) => pool.install(run),
            None => run(),
        })
        .map_err(|e| errors::sweep(&format!("sweep into {}", out.display()), &e))?;
    written(py, &out, outcome.manifest.tables, outcome.evaluated, urdfs)
}
