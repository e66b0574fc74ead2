//! Arguments → a validated sweep: every file read and checked before the first KC runs.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};
use modik_catalog::{Catalog, Inventory};
use modik_collision::Obstacles;
use modik_solver::SolveOptions;
use modik_sweep::{
    CandidateSource, CollisionSettings, InputFile, Ranking, RobotSource, Shard, StaticTorque,
    Sweep, SweepOptions, Task, TaskPoint, base_from_xyz_rpy,
};

use super::args::{SweepArgs, SweepMergeArgs};
use super::report::ReportFile;
use crate::cli::common::parse_fixed;
use crate::cli::solve::ModeArg;
use crate::cli::targets::{self, read_targets};

/// What `modik sweep` runs.
#[derive(Debug)]
pub(crate) struct SweepConfig {
    pub(crate) sweep: Sweep,
    pub(crate) out: PathBuf,
    pub(crate) resume: bool,
    pub(crate) threads: Option<usize>,
    pub(crate) export_top: Option<usize>,
    pub(crate) report: Option<ReportFile>,
    pub(crate) html: Option<ReportFile>,
    /// K of the exact top-K search, when it runs instead of the exhaustive sweep.
    pub(crate) search: Option<usize>,
}

/// An environment variable as a number, if set; a value that is no number is an error
/// naming the variable.
fn env_number(name: &str) -> Result<Option<u64>> {
    match std::env::var(name) {
        Ok(v) => v
            .trim()
            .parse()
            .map(Some)
            .with_context(|| format!("environment variable {name}=`{v}` is not a whole number")),
        Err(_) => Ok(None),
    }
}

/// `--shard-index/--shard-count`, defaulting to the job array's environment: Slurm sets
/// SLURM_ARRAY_TASK_ID (offset by SLURM_ARRAY_TASK_MIN, so `--array=1-4` works too) and
/// SLURM_ARRAY_TASK_COUNT; a Kubernetes Indexed Job sets JOB_COMPLETION_INDEX (its count
/// must be given with --shard-count).
pub(crate) fn shard_from(index: Option<u64>, count: Option<u64>) -> Result<Shard> {
    let slurm_id = env_number("SLURM_ARRAY_TASK_ID")?;
    // which variable the index came from, for the message when the count is missing
    let (env_index, env_count, source) = if let Some(id) = slurm_id {
        let min = env_number("SLURM_ARRAY_TASK_MIN")?.unwrap_or(0);
        let Some(i) = id.checked_sub(min) else {
            bail!("SLURM_ARRAY_TASK_ID={id} is below SLURM_ARRAY_TASK_MIN={min}");
        };
        (
            Some(i),
            env_number("SLURM_ARRAY_TASK_COUNT")?,
            "SLURM_ARRAY_TASK_ID, but SLURM_ARRAY_TASK_COUNT is not set: give the number of \
             shards with --shard-count (the array's task count)",
        )
    } else {
        (
            env_number("JOB_COMPLETION_INDEX")?,
            None,
            "JOB_COMPLETION_INDEX: give the number of shards with --shard-count (the Job's \
             completions)",
        )
    };
    let index = index.or(env_index).unwrap_or(0);
    let Some(count) = count
        .or(env_count)
        .or(if env_index.is_some() { None } else { Some(1) })
    else {
        bail!("shard index {index} comes from {source}");
    };
    if count > modik_sweep::MAX_SHARD_COUNT {
        bail!(
            "--shard-count {count}: at most {} shards",
            modik_sweep::MAX_SHARD_COUNT
        );
    }
    if count == 0 {
        bail!("--shard-count must be at least 1");
    }
    if index >= count {
        bail!(
            "shard index {index} is not below the shard count {count} (indices run from 0 to {})",
            count - 1
        );
    }
    Ok(Shard { index, count })
}

/// The task of a targets file's poses, base at the identity, no obstacles.
pub(super) fn task_from_specs(specs: Vec<targets::TargetSpec>) -> Task {
    let points = specs
        .into_iter()
        .map(|s| TaskPoint {
            target: s.target,
            locks: s.locks,
        })
        .collect();
    Task::new(points)
}

fn task(args: &SweepArgs, inputs: &mut Vec<InputFile>) -> Result<Task> {
    let specs = read_targets(&args.targets)?;
    inputs.push(InputFile::read("task", &args.targets)?);
    let mut task = task_from_specs(specs);
    if let Some(b) = &args.base {
        let mut v = parse_fixed::<6>(b, "--base")?;
        let angle_unit = if args.degrees { "°" } else { "rad" };
        for (i, x) in v.iter().enumerate() {
            let what = if i < 3 { "coordinate" } else { "angle" };
            targets::check_magnitude(*x, what, if i < 3 { "m" } else { angle_unit })
                .context("--base")?;
        }
        if args.degrees {
            for a in &mut v[3..] {
                *a = a.to_radians();
            }
        }
        task.base = base_from_xyz_rpy(v);
    }
    if let Some(o) = &args.collision.obstacles {
        task.obstacles =
            Obstacles::from_ron_file(o).with_context(|| format!("obstacles {}", o.display()))?;
        inputs.push(InputFile::read("obstacles", o)?);
    }
    Ok(task)
}

fn candidates(args: &SweepArgs, inputs: &mut Vec<InputFile>) -> Result<CandidateSource> {
    if let (Some(catalog_path), Some(inventory_path)) = (&args.catalog, &args.inventory) {
        let catalog = Catalog::from_file(catalog_path)?;
        let inventory = Inventory::from_file(inventory_path)?;
        inputs.push(InputFile::read("catalog", catalog_path)?);
        inputs.push(InputFile::read("inventory", inventory_path)?);
        if args.limit == Some(0) {
            bail!("--limit must be at least 1");
        }
        let rules = args.rules.rules();
        // the enumerator checks the rules against the inventory before the sweep starts
        modik_catalog::Enumeration::new(&catalog, &inventory, rules.clone()).with_context(
            || {
                format!(
                    "{} with {}",
                    catalog_path.display(),
                    inventory_path.display()
                )
            },
        )?;
        let catalog_dir = catalog_path
            .parent()
            .map_or_else(|| PathBuf::from("."), Path::to_path_buf);
        return Ok(CandidateSource::Catalog {
            catalog,
            catalog_dir,
            inventory,
            rules,
            limit: args.limit,
        });
    }
    // the enumeration options mean nothing for a list of robot files: refused, not ignored
    let given = (args.inventory.is_some().then_some("--inventory"))
        .or_else(|| args.rules.enumeration_flag_given())
        .or_else(|| args.limit.is_some().then_some("--limit"));
    if let Some(flag) = given {
        bail!("{flag} is an enumeration option of --catalog: it does nothing with --robots");
    }
    let mut robots = Vec::with_capacity(args.robots.len());
    for path in &args.robots {
        robots.push(RobotSource::from_file(path)?);
        inputs.push(InputFile::read("robot", path)?);
    }
    Ok(CandidateSource::Robots(robots))
}

impl SweepConfig {
    /// Every input read and checked, every output against the output-path rule, before the
    /// sweep starts.
    pub(super) fn from_args(args: &SweepArgs) -> Result<SweepConfig> {
        if args.mode == ModeArg::Analytic {
            bail!(
                "--mode analytic: a sweep's KCs need not decompose, and closed form only would \
                 fail on those that do not; fast mode (the default) takes the closed form for \
                 every KC that decomposes"
            );
        }
        if let Some(acm) = &args.collision.acm {
            bail!(
                "--acm {}: a saved allowed-collision matrix names the links of one robot; the sweep \
                 samples one per KC (--acm-samples, --acm-seed)",
                acm.display()
            );
        }
        // every output against the output-path rule and the inputs, before anything is read
        let inputs: Vec<&Path> = std::iter::once(args.targets.as_path())
            .chain(args.catalog.as_deref())
            .chain(args.inventory.as_deref())
            .chain(args.robots.iter().map(PathBuf::as_path))
            .chain(args.collision.inputs())
            .collect();
        if args.out.is_file() {
            bail!("--out {}: is a file, not a folder", args.out.display());
        }
        modik_io::write::check_inputs_outside(&args.out, "--out", &inputs)?;
        let report = args
            .report
            .as_deref()
            .map(|r| ReportFile::check(r, &args.out, args.force, &inputs))
            .transpose()?;
        let html = args
            .html
            .as_deref()
            .map(|h| ReportFile::check_as(h, "--html", &args.out, args.force, &inputs))
            .transpose()?;
        if let (Some(r), Some(h)) = (&report, &html)
            && r.path() == h.path()
        {
            bail!(
                "--report and --html are the same file: {}",
                h.path().display()
            );
        }
        let shard = shard_from(args.shard_index, args.shard_count)?;
        if let (Some(h), true) = (&args.html, shard.count > 1) {
            bail!(
                "--html {}: this is shard {} of {}, and the best KCs are known only from every \
                 shard's tables: write the page with `modik sweep-merge OUT SHARD_DIR... --html FILE.html`",
                h.display(),
                shard.index,
                shard.count
            );
        }
        if let (Some(r), true) = (&args.report, shard.count > 1) {
            // Refused before the work, not after it: a failing exit would fail the array task.
            bail!(
                "--report {}: this is shard {} of {}, and the heat map needs every shard's tables: \
                 draw it with `modik sweep-merge OUT SHARD_DIR... --report FILE.svg`",
                r.display(),
                shard.index,
                shard.count
            );
        }
        if let (Some(k), true) = (args.export_top, shard.count > 1) {
            bail!(
                "--export-top {k}: this is shard {} of {}, and the best KCs are known only from \
                 every shard's tables: leave --export-top out (the merged top.csv lists the best)",
                shard.index,
                shard.count
            );
        }
        if !args.static_torque
            && args
                .rank
                .as_deref()
                .is_some_and(|r| r.contains("min-torque-ok"))
        {
            bail!(
                "--rank {}: min-torque-ok ranks by the static-torque stage: add --static-torque",
                args.rank.as_deref().unwrap_or_default()
            );
        }
        let mut inputs = Vec::new();
        let task = task(args, &mut inputs)?;
        let candidates = candidates(args, &mut inputs)?;
        let options = SweepOptions {
            seed: args.seed,
            solve: SolveOptions {
                mode: args.mode.into(),
                ..SweepOptions::default().solve
            },
            collision: CollisionSettings {
                safety_margin: args.collision.safety_margin.unwrap_or(0.0),
                acm_samples: args.collision.acm_samples,
                mesh: args.collision.mesh_mode(),
                package_paths: args.collision.package_paths()?,
                acm_seed: args.collision.acm_seed,
                disable_never_colliding: args.collision.disable_never_colliding,
            },
            chunk_size: args.chunk_size,
            shard,
            ranking: match &args.rank {
                Some(r) => r.parse()?,
                None if args.static_torque => Ranking::with_static_torque(),
                None => Ranking::default(),
            },
            top: args.top.unwrap_or(SweepOptions::default().top),
            cache_entries: args.cache_entries,
            deterministic_timings: args.deterministic_timings,
            search_sample: args.search_sample,
            static_torque: if args.static_torque {
                Some(StaticTorque {
                    gravity: parse_fixed::<3>(&args.model.gravity, "--gravity")?,
                    allow_missing_inertials: args.model.allow_missing_inertials,
                })
            } else {
                None
            },
        };
        // the search needs no table of every KC; shards and resumed folders are those tables
        let search = args
            .top
            .filter(|_| !args.all && shard.count == 1 && !args.resume)
            .map(|k| k.max(args.export_top.unwrap_or(0)));
        let sweep = Sweep::new(task, candidates, options)?.with_inputs(inputs);
        Ok(SweepConfig {
            sweep,
            out: args.out.clone(),
            resume: args.resume,
            threads: args.threads,
            export_top: args.export_top,
            report,
            html,
            search,
        })
    }
}

/// What `modik sweep-merge` runs.
#[derive(Debug)]
pub(crate) struct MergeConfig {
    pub(crate) out: PathBuf,
    pub(crate) shards: Vec<PathBuf>,
    pub(crate) report: Option<ReportFile>,
    pub(crate) html: Option<ReportFile>,
}

impl MergeConfig {
    /// The outputs checked before the merge, by the rule of every output.
    pub(super) fn from_args(args: &SweepMergeArgs) -> Result<MergeConfig> {
        let report = args
            .report
            .as_deref()
            .map(|r| ReportFile::check(r, &args.out, args.force, &[]))
            .transpose()?;
        let html = args
            .html
            .as_deref()
            .map(|h| ReportFile::check_as(h, "--html", &args.out, args.force, &[]))
            .transpose()?;
        Ok(MergeConfig {
            out: args.out.clone(),
            shards: args.shards.clone(),
            report,
            html,
        })
    }
}
