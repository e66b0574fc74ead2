//! `modik plan` arguments checked into a typed configuration before any work starts.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};
use modik_collision::SelfCollision;
use modik_dynamics::{CostKind, DurationPolicy, Dynamics, MAX_DURATION, PlanOptions};
use modik_solver::SolveOptions;

use super::{PlanArgs, PlanFormat};
use crate::cli::common::{LoadedRobot, joint_list, load_robot, outside_limits};
use crate::cli::targets::{TargetSpec, read_targets};
use crate::cli::write::OutputFile;

/// The most intermediate samples per segment the CLI takes (10 000 × 1e4 segments of RNEA
/// is minutes, not a typo's hours).
const MAX_CLI_SAMPLES: usize = 10_000;

/// SVG or PNG plot.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum PlotFormat {
    Svg,
    Png,
}

/// A validated `modik plan` run.
#[derive(Debug)]
pub(super) struct PlanConfig {
    pub(super) robot: LoadedRobot,
    pub(super) model: Dynamics,
    pub(super) targets_path: PathBuf,
    pub(super) specs: Vec<TargetSpec>,
    pub(super) solve: SolveOptions,
    pub(super) plan: PlanOptions,
    pub(super) cost: CostKind,
    pub(super) start: Option<Vec<f64>>,
    /// 0-based solution index per point.
    pub(super) branches: Option<Vec<usize>>,
    pub(super) exhaustive: bool,
    pub(super) collision: Option<SelfCollision>,
    pub(super) obstacles: usize,
    pub(super) threads: Option<usize>,
    pub(super) format: PlanFormat,
    /// Whether --format was given (with --out, stdout repeats JSON only when asked).
    pub(super) format_given: bool,
    pub(super) out: Option<OutputFile>,
    pub(super) plot: Option<(OutputFile, PlotFormat)>,
}

impl PlanConfig {
    pub(super) fn from_args(args: &PlanArgs) -> Result<PlanConfig> {
        let robot = load_robot(&args.chain)?;
        let model = args.model.load(&robot)?;
        let specs = read_targets(&args.targets)?;
        let duration = match args.duration {
            None => DurationPolicy::VelocityLimited,
            Some(t) if t.is_finite() && t > 0.0 && t <= MAX_DURATION => DurationPolicy::Fixed(t),
            Some(t) => bail!("--duration {t}: give a number of seconds > 0 and ≤ {MAX_DURATION:e}"),
        };
        if args.samples == 0 || args.samples > MAX_CLI_SAMPLES {
            bail!(
                "--samples {}: give 1 to {MAX_CLI_SAMPLES} intermediate samples",
                args.samples
            );
        }
        let start = args
            .start
            .as_deref()
            .map(|s| parse_start(s, &robot, args.degrees))
            .transpose()?;
        if specs.len() < 2 && start.is_none() {
            bail!(
                "targets file {}: a plan needs two task points, or one and --start",
                args.targets.display()
            );
        }
        let branches = args
            .branches
            .as_deref()
            .map(|b| parse_branches(b, specs.len()))
            .transpose()?;
        let solve = SolveOptions {
            mode: args.mode.into(),
            seed: args.seed,
            ..SolveOptions::default()
        };
        let out = args
            .out
            .as_deref()
            .map(|p| OutputFile::check(p, args.force, "--out"))
            .transpose()?;
        let plot = args
            .plot
            .as_deref()
            .map(|p| -> Result<_> {
                let format = plot_format(p)?;
                Ok((OutputFile::check(p, args.force, "--plot")?, format))
            })
            .transpose()?;
        let wanted = args.collision || args.collision_options.asks_for_checking();
        let (collision, obstacles) = if wanted {
            // built before any solve, so a bad mesh or obstacle file stops the run early
            let setup = args.collision_options.build(&robot)?;
            let n = setup.obstacles.obstacles.len();
            (Some(setup.checker), n)
        } else {
            (None, 0)
        };
        if let (Some(c), Some(s)) = (&collision, &start)
            && let Some(contact) = c.first_contact(s)?
        {
            bail!(
                "--start collides: {} x {}{}",
                contact.a,
                if contact.obstacle { "obstacle " } else { "" },
                contact.b
            );
        }
        // one rule for every command (README "Output on a pipe"): stdout does not depend
        // on being a terminal
        let format = args.format.unwrap_or(PlanFormat::Table);
        Ok(PlanConfig {
            robot,
            model,
            targets_path: args.targets.clone(),
            specs,
            solve,
            plan: PlanOptions {
                samples: args.samples,
                duration,
            },
            cost: args.cost.into(),
            start,
            branches,
            exhaustive: args.exhaustive,
            collision,
            obstacles,
            threads: args.threads,
            format,
            format_given: args.format.is_some(),
            out,
            plot,
        })
    }
}

fn plot_format(path: &Path) -> Result<PlotFormat> {
    let ext = path
        .extension()
        .map(|e| e.to_string_lossy().to_ascii_lowercase());
    match ext.as_deref() {
        Some("svg") => Ok(PlotFormat::Svg),
        Some("png") => Ok(PlotFormat::Png),
        _ => bail!(
            "--plot {}: the file name must end in .svg or .png",
            path.display()
        ),
    }
}

/// `--start`: one value per joint, within the limits (it is where the robot is).
fn parse_start(text: &str, robot: &LoadedRobot, degrees: bool) -> Result<Vec<f64>> {
    let chain = &robot.chain;
    let (q, given) = joint_list(text, "--start", robot, degrees)?;
    for ((v, shown), j) in q.iter().zip(&given).zip(chain.joints()) {
        crate::cli::targets::check_magnitude(*v, "value", "rad or m").context("--start")?;
        if outside_limits(j, *v) {
            bail!(
                "--start: joint `{}` = {shown} is outside its limits [{:.4}, {:.4}] {}",
                j.name,
                j.lower,
                j.upper,
                if j.kind.is_rotational() { "rad" } else { "m" }
            );
        }
    }
    Ok(q)
}

/// `--branches 3,6`: 1-based table numbers, one per point, into 0-based indices.
fn parse_branches(text: &str, points: usize) -> Result<Vec<usize>> {
    let b = text
        .split(',')
        .map(|s| {
            let s = s.trim();
            match s.parse::<usize>() {
                Ok(n) if n >= 1 => Ok(n - 1),
                _ => bail!("--branches: `{s}` is not a solution number (1, 2, ...)"),
            }
        })
        .collect::<Result<Vec<_>>>()?;
    if b.len() != points {
        bail!("--branches: {} numbers for {points} task points", b.len());
    }
    Ok(b)
}
