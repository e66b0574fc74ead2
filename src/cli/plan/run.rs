//! `modik plan` run: the IK of every task point (as `modik solve`), every candidate segment,
//! then the optimal and the worst path.

use std::io::IsTerminal;
use std::time::Instant;

use anyhow::{Context, Result, anyhow, bail};
use indicatif::{ProgressBar, ProgressStyle};
use modik_dynamics::{
    CURVE_STEP, Curve, CurvePoint, Goal, Path, SegmentSamples, SegmentTable, Trajectory,
    evaluate_task, evaluate_task_curves, evaluate_task_windings, exhaustive_path, optimal_path,
    segment_samples, usable_candidates,
};
use modik_solver::{FamilyKind, Problem, SolveOptions};
use rayon::prelude::*;

use super::config::PlanConfig;
use crate::cli::targets::TargetSpec;
use modik_solver::pose_seed;

/// The candidate joint vectors of one task point.
type Candidates = Vec<Vec<f64>>;

/// Every solution of one task point, whether it may be planned over (collision free), and
/// its self-motion families as curves of candidates.
struct Solved {
    q: Vec<Vec<f64>>,
    sigma_min: Vec<f64>,
    usable: Vec<bool>,
    curves: Vec<Curve>,
}

/// Per point, the values `of` each candidate at `indices`.
fn gather<T: Clone>(
    points: &[Solved],
    indices: &[Vec<usize>],
    of: impl Fn(&Solved) -> &Vec<T>,
) -> Vec<Vec<T>> {
    points
        .iter()
        .zip(indices)
        .map(|(p, ix)| ix.iter().map(|&i| of(p)[i].clone()).collect())
        .collect()
}

/// What a run found.
#[derive(Debug)]
pub(super) struct Outcome {
    /// Candidate joint vectors per task point (collision-free ones with --collision).
    pub(super) points: Vec<Vec<Vec<f64>>>,
    /// σ_min of each candidate (distance from a singularity), aligned with `points`.
    pub(super) sigma_min: Vec<Vec<f64>>,
    /// Per point on self-motion families, how many samples they have (the candidates are
    /// those the two passes planned over); `None` for a point without families.
    pub(super) family_samples: Vec<Option<usize>>,
    /// Colliding IK solutions left out per point.
    pub(super) dropped: Vec<usize>,
    pub(super) table: SegmentTable,
    pub(super) best: Path,
    pub(super) worst: Path,
    /// The exhaustive optimum and the number of paths it visited (--exhaustive).
    pub(super) exhaustive: Option<(Path, u128)>,
    /// The --branches path and its cost (`None`: infeasible).
    pub(super) given: Option<(Vec<usize>, Option<f64>)>,
    pub(super) ik_seconds: f64,
    pub(super) plan_seconds: f64,
}

fn problem<'a>(chain: &'a modik_kinematics::Chain, spec: &TargetSpec) -> Result<Problem<'a>> {
    let mut p = spec.target.problem(chain)?;
    for (name, v) in &spec.locks {
        p = p.with_lock(name, *v)?;
    }
    Ok(p)
}

/// Task points solved at a time with `--exhaustive`: enough to keep every core busy, few
/// enough that a path count beyond what it enumerates is refused early.
const EXHAUSTIVE_CHUNK: usize = 64;

fn progress(len: usize, what: &str) -> Result<ProgressBar> {
    if len < 2 || !std::io::stderr().is_terminal() {
        return Ok(ProgressBar::hidden());
    }
    let style = ProgressStyle::with_template(&format!(
        "{{bar:40}} {{pos}}/{{len}} {what}, {{elapsed}} (eta {{eta}})"
    ))
    .map_err(|e| anyhow!("progress bar template: {e}"))?;
    Ok(ProgressBar::new(len as u64).with_style(style))
}

pub(super) fn run(cfg: &PlanConfig) -> Result<Outcome> {
    let chain = &cfg.robot.chain;
    let file = cfg.targets_path.display();
    let problems = cfg
        .specs
        .iter()
        .enumerate()
        .map(|(i, s)| problem(chain, s).with_context(|| format!("targets file {file}: pose {i}")))
        .collect::<Result<Vec<_>>>()?;
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(cfg.threads.unwrap_or(0))
        .build()
        .context("cannot start the worker threads")?;
    pool.install(|| run_on_pool(cfg, &problems))
}

fn run_on_pool(cfg: &PlanConfig, problems: &[Problem<'_>]) -> Result<Outcome> {
    let file = cfg.targets_path.display();
    let clock = Instant::now();
    let bar = progress(problems.len(), "task points")?;
    // with --exhaustive the poses are solved in chunks, in order, so a path count beyond
    // what it enumerates is refused once the poses solved so far reach it, not after every
    // solve; the chunks are fixed, so which message a task gets does not depend on timing
    let chunk = if cfg.exhaustive {
        EXHAUSTIVE_CHUNK
    } else {
        problems.len().max(1)
    };
    let mut solved_points: Vec<Solved> = Vec::with_capacity(problems.len());
    let mut dropped: Vec<usize> = Vec::with_capacity(problems.len());
    let mut paths: u128 = 1;
    for (c, block) in problems.chunks(chunk).enumerate() {
        // the same per-pose seeds as `modik solve --targets`, so both see the same solutions
        let solved = block
            .par_iter()
            .enumerate()
            .map(|(j, p)| {
                let i = c * chunk + j;
                let opts = SolveOptions {
                    seed: pose_seed(cfg.solve.seed, i),
                    ..cfg.solve.clone()
                };
                let set = modik_solver::solve(p, &opts)
                    .with_context(|| format!("targets file {file}: pose {i}"))?;
                let mut all = Solved {
                    q: Vec::with_capacity(set.solutions.len()),
                    sigma_min: Vec::with_capacity(set.solutions.len()),
                    usable: Vec::with_capacity(set.solutions.len()),
                    // lifts interleave a family's samples: with windings every lift is a
                    // candidate instead
                    curves: if cfg.solve.windings {
                        Vec::new()
                    } else {
                        set.families
                            .iter()
                            .map(|f| {
                                Curve::new(f.first, f.arclength.clone(), f.kind == FamilyKind::Loop)
                            })
                            .collect()
                    },
                };
                for s in set.solutions {
                    let free = match &cfg.collision {
                        Some(c) => c
                            .is_collision_free(&s.q)
                            .with_context(|| format!("collision check of pose {i}"))?,
                        None => true,
                    };
                    all.usable.push(free);
                    all.sigma_min.push(s.sigma_min);
                    all.q.push(s.q);
                }
                bar.inc(1);
                Ok(all)
            })
            .collect::<Result<Vec<_>>>();
        let solved = match solved {
            Ok(s) => s,
            Err(e) => {
                bar.finish_and_clear();
                return Err(e);
            }
        };
        for (j, all) in solved.into_iter().enumerate() {
            let i = c * chunk + j;
            let kept = all.usable.iter().filter(|&&u| u).count();
            let lost = all.usable.len() - kept;
            if kept == 0 {
                bar.finish_and_clear();
                if lost > 0 {
                    bail!(
                        "targets file {file}: every IK solution of pose {i} collides ({lost} of \
                         them): nothing to plan"
                    );
                }
                bail!(
                    "targets file {file}: pose {i} has no IK solution (it looks out of reach; \
                     `modik solve` shows the closest local optima): nothing to plan"
                );
            }
            paths = paths.saturating_mul(kept as u128);
            dropped.push(lost);
            solved_points.push(all);
        }
        if cfg.exhaustive && paths > modik_dynamics::MAX_EXHAUSTIVE_PATHS {
            bar.finish_and_clear();
            // refused before the segments are evaluated, and before the rest is solved
            let count = if solved_points.len() == problems.len() {
                format!("{} paths", path_count_text(paths))
            } else {
                let at_least = if paths == u128::MAX { "" } else { "at least " };
                format!(
                    "{at_least}{} paths (the first {} of {} task points alone)",
                    path_count_text(paths),
                    solved_points.len(),
                    problems.len()
                )
            };
            bail!(
                "--exhaustive: {count}, more than the {:e} it enumerates; the dynamic programme \
                 finds the same optimum (leave out --exhaustive)",
                modik_dynamics::MAX_EXHAUSTIVE_PATHS as f64
            );
        }
    }
    bar.finish_and_clear();
    let ik_seconds = clock.elapsed().as_secs_f64();
    let on_curves = solved_points.iter().any(|p| !p.curves.is_empty());
    if let (Some(_), true) = (&cfg.branches, on_curves) {
        let i = solved_points
            .iter()
            .position(|p| !p.curves.is_empty())
            .unwrap_or(0);
        bail!(
            "--branches: the candidates of point {i} are samples of self-motion families, which \
             the plan chooses among (the first pass's optimum refined along its family): leave \
             out --branches"
        );
    }
    // without families the candidates are the usable solutions, in order
    let (mut points, mut sigma_min): (Vec<Candidates>, Vec<Vec<f64>>) = solved_points
        .iter()
        .map(|p| {
            (
                usable_candidates(&p.usable, &p.q),
                usable_candidates(&p.usable, &p.sigma_min),
            )
        })
        .unzip();
    if let Some(b) = &cfg.branches {
        for (i, (&k, p)) in b.iter().zip(&points).enumerate() {
            if k >= p.len() {
                bail!(
                    "--branches: point {i} has {} solutions, not {}",
                    p.len(),
                    k + 1
                );
            }
        }
    }

    let clock = Instant::now();
    let mut family_samples: Vec<Option<usize>> = vec![None; points.len()];
    let segments: usize = {
        let sizes: Vec<usize> = cfg
            .start
            .iter()
            .map(|_| 1)
            .chain(points.iter().map(Vec::len))
            .collect();
        sizes.windows(2).map(|w| w[0] * w[1]).sum()
    };
    let spinner = if std::io::stderr().is_terminal() {
        ProgressBar::new_spinner().with_message(format!(
            "{segments} segments × {} samples",
            cfg.plan.samples + 2
        ))
    } else {
        ProgressBar::hidden()
    };
    spinner.enable_steady_tick(std::time::Duration::from_millis(120));
    let feasible = |q: &[f64]| match &cfg.collision {
        Some(c) => c.is_collision_free(q).map_err(|e| e.to_string()),
        None => Ok(true),
    };
    // with windings every lift is a candidate, and each move goes to the nearest lift of
    // the solution it chose; on self-motion families, two passes (modik-dynamics' curves)
    let table = if on_curves {
        let curve_points: Vec<CurvePoint<'_>> = solved_points
            .iter()
            .map(|p| CurvePoint {
                q: &p.q,
                usable: &p.usable,
                curves: &p.curves,
            })
            .collect();
        evaluate_task_curves(
            &cfg.model,
            &curve_points,
            cfg.start.as_deref(),
            &cfg.plan,
            cfg.cost,
            CURVE_STEP,
            feasible,
        )
        .map(|plan| {
            points = gather(&solved_points, &plan.candidates, |p| &p.q);
            sigma_min = gather(&solved_points, &plan.candidates, |p| &p.sigma_min);
            family_samples = solved_points
                .iter()
                .map(|p| (!p.curves.is_empty()).then_some(p.q.len()))
                .collect();
            plan.table
        })
    } else if cfg.solve.windings {
        let joints = cfg.robot.chain.joints();
        let classes: Vec<Vec<usize>> = points
            .iter()
            .map(|p| modik_solver::winding_classes(joints, p))
            .collect();
        evaluate_task_windings(
            &cfg.model,
            &points,
            &classes,
            cfg.start.as_deref(),
            &cfg.plan,
            feasible,
        )
    } else {
        evaluate_task(
            &cfg.model,
            &points,
            cfg.start.as_deref(),
            &cfg.plan,
            feasible,
        )
    };
    spinner.finish_and_clear();
    let table = table.context("segment costs")?;
    let best = optimal_path(&table, cfg.cost, Goal::Minimize).map_err(|e| {
        if cfg.collision.is_some() {
            anyhow!("{e} (with --collision: every path passes through a collision)")
        } else {
            anyhow!(e)
        }
    })?;
    let worst = optimal_path(&table, cfg.cost, Goal::Maximize)?;
    let exhaustive = if cfg.exhaustive {
        let paths = table.path_count();
        let ex = exhaustive_path(&table, cfg.cost, Goal::Minimize).context("--exhaustive")?;
        if ex.cost != best.cost {
            bail!(
                "--exhaustive: enumeration found cost {} where the dynamic programme found {} \
                 (a bug: please report it)",
                ex.cost,
                best.cost
            );
        }
        Some((ex, paths))
    } else {
        None
    };
    let given = cfg
        .branches
        .as_ref()
        .map(|b| (b.clone(), table.path_cost(b, cfg.cost)));
    Ok(Outcome {
        points,
        sigma_min,
        family_samples,
        dropped,
        table,
        best,
        worst,
        exhaustive,
        given,
        ik_seconds,
        plan_seconds: clock.elapsed().as_secs_f64(),
    })
}

/// A path count for messages: exact up to 10¹², then in powers of ten (a saturated count is
/// "more than 3.4e38").
fn path_count_text(paths: u128) -> String {
    if paths == u128::MAX {
        format!("more than {:.1e}", u128::MAX as f64)
    } else if paths < 1_000_000_000_000 {
        paths.to_string()
    } else {
        format!("{:.2e}", paths as f64)
    }
}

/// τ and τ·q̇ along every segment of a path (for the plot), in order.
pub(super) fn path_samples(
    cfg: &PlanConfig,
    outcome: &Outcome,
    branches: &[usize],
) -> Result<Vec<SegmentSamples>> {
    let model = &cfg.model;
    let mut data = model.data();
    let mut configs: Vec<&[f64]> = Vec::new();
    if let Some(s) = &cfg.start {
        configs.push(s);
    }
    configs.extend(
        branches
            .iter()
            .zip(&outcome.points)
            .map(|(&b, p)| p[b].as_slice()),
    );
    configs
        .windows(2)
        .zip(&outcome.table.transitions)
        .map(|(w, t)| {
            let traj = Trajectory::new(model, w[0], w[1], t.duration)?;
            Ok(segment_samples(model, &mut data, &traj, cfg.plan.samples)?)
        })
        .collect()
}
