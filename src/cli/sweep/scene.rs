//! `modik sweep --html`, `modik sweep-merge --html` and `modik view --sweep DIR`: the best KCs
//! of a sweep as a ranked grid with the heat map of their collision-free solutions per task
//! point; each KC whose URDF is at hand opens its robot at every task point with its
//! solutions.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};
use modik_collision::{CollisionChecker, CollisionOptions};
use modik_kinematics::{Chain, urdf_rs};
use modik_scene::{MeshSource, Scene, SceneBuilder, Sweep, SweepKc, Target};
use modik_solver::{SolveOptions, pose_seed};
use modik_sweep::{KcRow, Manifest, PointRow, SweepOptions, Task};
use rayon::prelude::*;

use crate::cli::view::solver_solutions;

/// The most KCs one page shows (the rest of the ranking is in `top.csv`).
pub(crate) const MAX_PAGE_KCS: usize = 500;

/// What a sweep page is made of.
#[derive(Debug)]
pub(crate) struct SweepView {
    /// The page title.
    pub(crate) title: String,
    /// The KCs shown, in rank order.
    pub(crate) top: Vec<KcRow>,
    /// The point rows of those KCs.
    pub(crate) points: Vec<PointRow>,
    /// Task points of the sweep.
    pub(crate) task_points: u32,
    /// KC id, URDF text, the folder its mesh names resolve against: the KCs that open.
    pub(crate) robots: Vec<(u64, String, PathBuf)>,
    /// The task, when known: the KCs' solutions are computed at its points.
    pub(crate) task: Option<Task>,
    /// The sweep's options (solve and collision settings).
    pub(crate) options: SweepOptions,
    /// What the page should say (why some KCs do not open, …).
    pub(crate) notes: Vec<String>,
}

/// A KC's robot, its checker and its solutions at every task point.
struct Opened {
    kc: u64,
    urdf: urdf_rs::Robot,
    chain: Chain,
    dir: PathBuf,
    checker: CollisionChecker,
    points: Vec<Solved>,
}

/// One task point of an opened KC.
struct Solved {
    /// The target in the base frame.
    pose: modik_scene::Pose7,
    position_only: bool,
    /// The axis of an axis target.
    axis: Option<[f64; 3]>,
    solutions: Vec<modik_solver::Solution>,
    continuum: bool,
    method: String,
}

fn open(kc: u64, text: &str, dir: &Path, task: &Task, options: &SweepOptions) -> Result<Opened> {
    let name = format!("a{kc:06}");
    let urdf = urdf_rs::read_from_string(text).with_context(|| format!("KC {name}: URDF"))?;
    let chain = Chain::from_urdf(&urdf, None, None).with_context(|| format!("KC {name}"))?;
    let c = &options.collision;
    let checker = CollisionChecker::new_for_checking(
        &urdf,
        &chain,
        &CollisionOptions {
            mesh: c.mesh,
            package_paths: c.package_paths.clone(),
            urdf_dir: dir.to_path_buf(),
            safety_margin: c.safety_margin,
            acm_samples: c.acm_samples,
            acm_seed: c.acm_seed,
            disable_never_colliding: c.disable_never_colliding,
            allowed: None,
            obstacles: task.obstacles_in_base(),
        },
    )
    .with_context(|| format!("KC {name}: collision shapes"))?;
    let names = chain.joint_names();
    let mut points = Vec::with_capacity(task.points.len());
    for (i, point) in task.points.iter().enumerate() {
        let target = task.target_in_base(i);
        let problem = target.problem(&chain)?;
        let (pose, position_only, axis) = crate::cli::targets::scene_goal(&target);
        // as the sweep does: a lock on a joint this KC lacks does not concern it, and one it
        // cannot take leaves the point without solutions
        let mut locked = Some(problem);
        for (joint, v) in point
            .locks
            .iter()
            .filter(|(j, _)| names.contains(&j.as_str()))
        {
            locked = locked.and_then(|p| p.with_lock(joint, *v).ok());
        }
        let mut solved = Solved {
            pose,
            position_only,
            axis,
            solutions: Vec::new(),
            continuum: false,
            method: String::new(),
        };
        if let Some(problem) = locked {
            let opts = SolveOptions {
                seed: pose_seed(options.seed, i),
                ..options.solve.clone()
            };
            let set = modik_solver::solve(&problem, &opts)
                .with_context(|| format!("KC {name}: point {i}"))?;
            solved.solutions = set.solutions;
            solved.continuum = set.continuum;
            solved.method = set.method;
        }
        points.push(solved);
    }
    Ok(Opened {
        kc,
        urdf,
        chain,
        dir: dir.to_path_buf(),
        checker,
        points,
    })
}

/// The scene of a sweep page.
pub(crate) fn sweep_scene(v: &SweepView) -> Result<Scene> {
    let mut scene = SceneBuilder::new(&v.title);
    for n in &v.notes {
        scene.note(n.clone());
    }
    let opened: Vec<Opened> = match &v.task {
        Some(task) => v
            .robots
            .par_iter()
            .map(|(kc, text, dir)| open(*kc, text, dir, task, &v.options))
            .collect::<Result<_>>()?,
        None => Vec::new(),
    };
    let torque = v.top.iter().any(|k| k.min_torque_ok.is_some());
    let mut columns: Vec<String> = ["dof", "reached", "min free", "total free", "mass kg"]
        .map(String::from)
        .to_vec();
    if torque {
        columns.push("min torque-ok".into());
    }
    let mut kcs = Vec::with_capacity(v.top.len());
    for row in &v.top {
        let mut per_point = vec![0u32; v.task_points as usize];
        for p in v.points.iter().filter(|p| p.kc == row.kc) {
            if let Some(cell) = per_point.get_mut(p.point as usize) {
                *cell = p.collision_free;
            }
        }
        let mut counts = vec![
            f64::from(row.dof),
            f64::from(row.points_reached),
            f64::from(row.min_collision_free),
            row.total_collision_free as f64,
            row.mass,
        ];
        if torque {
            counts.push(row.min_torque_ok.map_or(f64::NAN, f64::from));
        }
        let mut kc = SweepKc {
            rank: row.rank as usize,
            name: format!("a{:06}", row.kc),
            modules: row.modules.split_whitespace().map(String::from).collect(),
            counts,
            per_point,
            robot: None,
            targets: Vec::new(),
        };
        if let Some(o) = opened.iter().find(|o| o.kc == row.kc) {
            let source = MeshSource {
                urdf_dir: o.dir.clone(),
                package_paths: v.options.collision.package_paths.clone(),
            };
            let r = scene
                .add_robot(&o.urdf, &o.chain, &source)
                .with_context(|| format!("KC {}: visual geometry", kc.name))?;
            kc.robot = Some(r);
            for (i, p) in o.points.iter().enumerate() {
                let solutions = solver_solutions(&scene, r, &p.solutions, Some(&o.checker))?;
                let t = scene.add_target(Target {
                    label: format!("{} · point {i}", kc.name),
                    robot: r,
                    pose: Some(p.pose),
                    position_only: p.position_only,
                    axis: p.axis,
                    continuum: p.continuum,
                    method: p.method.clone(),
                    note: None,
                    solutions,
                    families: Vec::new(),
                })?;
                kc.targets.push(t);
            }
        }
        kcs.push(kc);
    }
    let points = v.task.as_ref().map_or_else(Vec::new, |task| {
        (0..task.points.len())
            .map(|i| {
                let p = task.target_in_base(i).position();
                [p.x, p.y, p.z]
            })
            .collect()
    });
    scene.scene_mut().sweep = Some(Sweep {
        columns,
        points,
        kcs,
    });
    Ok(scene.finish())
}

/// The best KCs of a sweep folder with its final tables (`modik sweep` on one machine, or
/// `modik sweep-merge`), at most `limit`, and their point rows.
pub(crate) fn read_top(dir: &Path, limit: usize) -> Result<(Vec<KcRow>, Vec<PointRow>)> {
    let mut kcs = modik_sweep::read_kcs(&dir.join("kcs.parquet"), true)?;
    kcs.sort_by_key(|r| r.rank);
    kcs.truncate(limit);
    let wanted: std::collections::HashSet<u64> = kcs.iter().map(|k| k.kc).collect();
    let points = modik_sweep::read_points(&dir.join("points.parquet"))?
        .into_iter()
        .filter(|p| wanted.contains(&p.kc))
        .collect();
    Ok((kcs, points))
}

/// The page of a finished sweep folder: its ranking and heat map, the KCs whose URDFs are in
/// `DIR/urdf/` (or a shard's, `--export-top`) opened at the task points, when the task file
/// the manifest names is still the one swept.
pub(crate) fn folder_view(dir: &Path, shards: &[PathBuf]) -> Result<SweepView> {
    let shown = dir.display();
    let text = modik_io::read_text(&dir.join("manifest.json"), modik_io::FileKind::SweepRecord)?;
    let manifest: Manifest = serde_json::from_str(&text)
        .with_context(|| format!("{shown}/manifest.json: not the manifest of a modik sweep"))?;
    if !manifest.tables {
        bail!(
            "{shown}: shard {} of {} has no final tables: show the folder `modik sweep-merge` writes",
            manifest.shard.index,
            manifest.shard.count
        );
    }
    let options: SweepOptions = serde_json::from_value(manifest.options.clone())
        .with_context(|| format!("{shown}/manifest.json: its options"))?;
    let (top, points) = read_top(dir, options.top.clamp(1, MAX_PAGE_KCS))?;
    let mut notes = Vec::new();
    let mut robots = Vec::new();
    let mut missing = Vec::new();
    for k in &top {
        let name = format!("a{:06}.urdf", k.kc);
        let found = std::iter::once(dir)
            .chain(shards.iter().map(PathBuf::as_path))
            .map(|d| d.join("urdf").join(&name))
            .find(|p| p.is_file());
        match found {
            Some(path) => {
                let text = modik_io::read_text(&path, modik_io::FileKind::Urdf)?;
                robots.push((k.kc, text, task_mesh_dir(&manifest, &path)));
            }
            None => missing.push(k.kc),
        }
    }
    // the others rebuilt from the catalog and inventory the sweep read, when unchanged
    if !missing.is_empty() && manifest.enumeration.is_some() {
        match modik_sweep::manifest_urdfs(&manifest, &missing) {
            Ok(rebuilt) => {
                robots.extend(rebuilt);
                missing.clear();
            }
            Err(e) => notes.push(format!("the KCs without a URDF could not be rebuilt: {e}")),
        }
    }
    if !missing.is_empty() {
        notes.push(format!(
            "{} of the {} KCs shown have no URDF in {shown}/urdf/ and do not open \
             (modik sweep --export-top K writes them)",
            missing.len(),
            top.len()
        ));
    }
    let task = match task_of(&manifest) {
        Ok(t) => Some(t),
        Err(why) => {
            notes.push(format!("the KCs open without task points: {why}"));
            None
        }
    };
    Ok(SweepView {
        title: format!("sweep {shown}"),
        top,
        points,
        task_points: manifest.task_points as u32,
        robots,
        task,
        options,
        notes,
    })
}

/// The folder a KC's mesh names resolve against: the catalog's for catalog sweeps (its
/// modules' meshes), else the exported URDF's.
fn task_mesh_dir(manifest: &Manifest, urdf: &Path) -> PathBuf {
    manifest
        .inputs
        .iter()
        .find(|i| i.role == "catalog")
        .and_then(|i| i.path.parent().map(Path::to_path_buf))
        .unwrap_or_else(|| {
            urdf.parent()
                .map_or_else(|| PathBuf::from("."), Path::to_path_buf)
        })
}

/// The task again from the files the manifest names, when they are unchanged and give the
/// task that was swept (its content hash; a `--base` other than the identity is not
/// recorded, and such a task is not rebuilt).
fn task_of(manifest: &Manifest) -> std::result::Result<Task, String> {
    let input = |role: &str| manifest.inputs.iter().find(|i| i.role == role);
    let targets = input("task").ok_or("the manifest names no task file")?;
    let now = modik_sweep::InputFile::read("task", &targets.path).map_err(|e| e.to_string())?;
    if now.sha256 != targets.sha256 {
        return Err(format!(
            "{} changed since the sweep",
            targets.path.display()
        ));
    }
    let specs = crate::cli::targets::read_targets(&targets.path).map_err(|e| format!("{e:#}"))?;
    let mut task = super::config::task_from_specs(specs);
    if let Some(o) = input("obstacles") {
        task.obstacles = modik_collision::Obstacles::from_ron_file(&o.path)
            .map_err(|e| format!("obstacles {}: {e}", o.path.display()))?;
    }
    if manifest.fingerprint.get("task content") != Some(&modik_sweep::task_content(&task)) {
        return Err(
            "the sweep moved the task with --base, which the folder does not record".into(),
        );
    }
    Ok(task)
}
