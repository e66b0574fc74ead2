//! `modik solve`: every IK solution of one or many targets, as a table for people, JSON for
//! tools (DESIGN.md schema) and a picture with one panel per solution.

use std::fmt::Write as _;
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use anyhow::{Context, Result, anyhow, bail};
use clap::{ArgGroup, Args, ValueEnum};
use indicatif::{ProgressBar, ProgressStyle};
use modik_collision::{CollisionOptions, Contact, Obstacles, SelfCollision};
use modik_kinematics::nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};
use modik_kinematics::{Chain, JointKind};
use modik_solver::{Mode, Problem, SolutionSet, SolveOptions};
use rayon::prelude::*;

use super::common::{
    ChainArgs, LoadedRobot, collision_context, load_robot, parse_fixed, parse_margin,
};
use super::picture::{self, Panel, PictureFormat};
use super::targets::{
    PoseResult, Results, SolutionRecord, StatsRecord, Target, TargetSpec, check_magnitude,
    check_position, pose_seed, quaternion_from_wxyz, read_targets,
};
use super::write::OutputFile;

/// Arguments of `modik solve`.
#[derive(Debug, Args)]
#[command(group(ArgGroup::new("target").required(true).args(["xyz", "targets"])))]
pub(crate) struct SolveArgs {
    #[command(flatten)]
    pub(crate) chain: ChainArgs,
    /// Target position X,Y,Z of the tip link in the base link (m). Without --rpy/--quat the
    /// target is position-only.
    #[arg(long, value_name = "X,Y,Z", allow_hyphen_values = true)]
    pub(crate) xyz: Option<String>,
    /// Target orientation as URDF roll, pitch, yaw (rad; degrees with --degrees).
    #[arg(
        long,
        value_name = "R,P,Y",
        allow_hyphen_values = true,
        requires = "xyz",
        conflicts_with = "quat"
    )]
    pub(crate) rpy: Option<String>,
    /// Target orientation as a unit quaternion W,X,Y,Z.
    #[arg(
        long,
        value_name = "W,X,Y,Z",
        allow_hyphen_values = true,
        requires = "xyz"
    )]
    pub(crate) quat: Option<String>,
    /// Read --rpy and revolute --lock values in degrees.
    #[arg(long)]
    pub(crate) degrees: bool,
    /// Targets file (JSON): many poses, solved in parallel. `{"poses": [{"position": [x, y,
    /// z], "quaternion": [w, x, y, z]}, {"matrix": [[4 numbers] × 4 rows]}, …]}`; a pose
    /// without orientation is position-only, and `"lock": {"JOINT": value}` holds joints.
    #[arg(long, value_name = "FILE.json", conflicts_with = "xyz")]
    pub(crate) targets: Option<PathBuf>,
    /// Algorithm (default: fast, or what --params sets).
    #[arg(long, value_enum)]
    pub(crate) mode: Option<ModeArg>,
    /// Run seed (default: 1, or what --params sets); pose i uses a seed derived from it.
    #[arg(long, value_name = "N")]
    pub(crate) seed: Option<u64>,
    /// Worker threads (default: one per core). Results do not depend on it.
    #[arg(long, value_name = "N", value_parser = parse_threads)]
    pub(crate) threads: Option<usize>,
    /// Solver options as RON `SolveOptions` (mode, seed, ga, refine, fast,
    /// multistart_fk_budget); command-line options override it.
    #[arg(long, value_name = "FILE.ron")]
    pub(crate) params: Option<PathBuf>,
    /// Hold a joint at a value for every pose (rad or m; revolute in degrees with
    /// --degrees). Repeatable; a pose's own `lock` wins for the same joint.
    #[arg(long = "lock", value_name = "JOINT=VALUE", allow_hyphen_values = true)]
    pub(crate) locks: Vec<String>,
    /// A solution is global when E_P ≤ this (m; default 1e-6).
    #[arg(long, value_name = "M", value_parser = parse_tolerance, allow_hyphen_values = true)]
    pub(crate) position_tol: Option<f64>,
    /// ... and E_O ≤ this (rad; default 1e-6).
    #[arg(long, value_name = "RAD", value_parser = parse_tolerance, allow_hyphen_values = true)]
    pub(crate) orientation_tol: Option<f64>,
    /// Output format on stdout (default: table on a terminal, JSON otherwise).
    #[arg(long, value_enum)]
    pub(crate) format: Option<SolveFormat>,
    /// Show joint values in radians in the table (JSON is always radians).
    #[arg(long)]
    pub(crate) radians: bool,
    /// Write the results JSON to this file (atomically; never over an existing file
    /// without --force). stdout then shows the table only when asked or on a terminal.
    #[arg(long, value_name = "FILE")]
    pub(crate) out: Option<PathBuf>,
    /// Allow --out and --picture to replace existing files.
    #[arg(long)]
    pub(crate) force: bool,
    /// Draw the solutions of one pose, one panel each: FILE.svg or FILE.png.
    #[arg(long, value_name = "FILE.svg|FILE.png")]
    pub(crate) picture: Option<PathBuf>,
    /// Which pose of a targets file the picture shows (0-based).
    #[arg(long, value_name = "INDEX", default_value_t = 0, requires = "picture")]
    pub(crate) picture_pose: usize,
    /// Check every solution for self-collision with the URDF collision geometry: JSON gets
    /// `collision_free`, the table and picture the first colliding pair.
    #[arg(long)]
    pub(crate) collision: bool,
    /// Keep only the collision-free solutions (implies --collision).
    #[arg(long)]
    pub(crate) collision_free_only: bool,
    /// Static obstacles in the base frame (RON, see modik-collision's `Obstacles`), checked
    /// too (implies --collision).
    #[arg(long, value_name = "FILE.ron")]
    pub(crate) obstacles: Option<PathBuf>,
    /// Shapes closer than this collide (m; default 0; implies --collision).
    #[arg(long, value_name = "M", value_parser = parse_margin, allow_hyphen_values = true)]
    pub(crate) safety_margin: Option<f64>,
}

/// `--mode` values.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub(crate) enum ModeArg {
    /// Small GA, early refinement, restarts until nothing new appears (default).
    Fast,
    /// The paper's algorithm with Table V parameters.
    Paper,
    /// Refinement from random starts only (baseline).
    Multistart,
}

impl From<ModeArg> for Mode {
    fn from(m: ModeArg) -> Mode {
        match m {
            ModeArg::Fast => Mode::Fast,
            ModeArg::Paper => Mode::Paper,
            ModeArg::Multistart => Mode::Multistart,
        }
    }
}

/// `--format` values.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub(crate) enum SolveFormat {
    /// One row per solution, degrees, then the run statistics.
    Table,
    /// The results JSON: per pose its solutions, local optima and statistics (radians).
    Json,
}

/// More worker threads than this is a typo: starting 100 000 threads took minutes before
/// the first solve.
const MAX_THREADS: usize = 1024;

fn parse_threads(s: &str) -> Result<usize, String> {
    let n: usize = s
        .parse()
        .map_err(|_| format!("`{s}` is not a whole number"))?;
    if n == 0 {
        return Err("must be at least 1".into());
    }
    if n > MAX_THREADS {
        return Err(format!("{n} is more than {MAX_THREADS}"));
    }
    Ok(n)
}

fn parse_tolerance(s: &str) -> Result<f64, String> {
    let v: f64 = s.parse().map_err(|_| format!("`{s}` is not a number"))?;
    if !v.is_finite() || v <= 0.0 {
        return Err(format!("`{s}` must be a finite number > 0"));
    }
    Ok(v)
}

/// Reads `--params`: a RON `SolveOptions`, every field optional. Fields the options do not
/// have are errors (serde would skip them silently), named with their path.
pub(crate) fn read_params(path: &Path) -> Result<SolveOptions> {
    let text =
        std::fs::read_to_string(path).with_context(|| format!("cannot read {}", path.display()))?;
    parse_params(&text).with_context(|| format!("--params {}", path.display()))
}

/// Deserializes RON text, collecting the paths (`ga.t_max`) of the fields `T` does not have.
fn deserialize_reporting_unknown<T: serde::de::DeserializeOwned>(
    text: &str,
) -> Result<(T, Vec<String>), ron::error::SpannedError> {
    let mut de = ron::Deserializer::from_str(text)?;
    let mut unknown = Vec::new();
    let value: T = serde_ignored::deserialize(&mut de, |path| {
        // serde_ignored shows `Some(..)` as a `?` segment
        let path = path.to_string();
        let segments: Vec<&str> = path.split('.').filter(|s| *s != "?").collect();
        unknown.push(segments.join("."));
    })
    .map_err(|e| de.span_error(e))?;
    de.end().map_err(|e| de.span_error(e))?;
    Ok((value, unknown))
}

fn parse_params(text: &str) -> Result<SolveOptions> {
    let (opts, unknown) = deserialize_reporting_unknown::<SolveOptions>(text)
        .map_err(|e| anyhow!("not a valid SolveOptions: {e}"))?;
    if !unknown.is_empty() {
        // a bare GaParams is the likeliest mistake: say where it goes
        let bare_ga = deserialize_reporting_unknown::<modik_solver::GaParams>(text)
            .is_ok_and(|(_, u)| u.is_empty());
        let hint = if bare_ga {
            " (these are GA parameters: write them as `(ga: Some((...)))`)"
        } else {
            ""
        };
        bail!("unknown field `{}`{hint}", unknown.join("`, `"));
    }
    // every range is the solver's own check, so the library and the CLI agree
    opts.validate()?;
    Ok(opts)
}

pub(crate) fn run(args: &SolveArgs) -> Result<ExitCode> {
    // everything that can be wrong is found before the first solve
    let robot = load_robot(&args.chain)?;
    let chain = &robot.chain;
    let mut options = match &args.params {
        Some(p) => read_params(p)?,
        None => SolveOptions::default(),
    };
    if let Some(m) = args.mode {
        options.mode = m.into();
    }
    if let Some(s) = args.seed {
        options.seed = s;
    }
    if let Some(t) = args.position_tol {
        options.refine.position_tol = t;
    }
    if let Some(t) = args.orientation_tol {
        options.refine.orientation_tol = t;
    }
    let jobs = jobs(args, chain)?;
    let problems = jobs
        .iter()
        .enumerate()
        .map(|(i, job)| {
            problem(chain, job).with_context(|| match &args.targets {
                Some(path) => format!("targets file {}: pose {i}", path.display()),
                None => "target".to_string(),
            })
        })
        .collect::<Result<Vec<_>>>()?;
    let out = args
        .out
        .as_deref()
        .map(|p| OutputFile::check(p, args.force, "--out"))
        .transpose()?;
    let picture = match &args.picture {
        Some(p) => {
            let format = PictureFormat::from_path(p)?;
            if args.picture_pose >= jobs.len() {
                bail!(
                    "--picture-pose {}: there are only {} poses",
                    args.picture_pose,
                    jobs.len()
                );
            }
            Some((OutputFile::check(p, args.force, "--picture")?, format))
        }
        None => None,
    };
    let collision = collision_checker(args, &robot)?;
    let stdout_terminal = std::io::stdout().is_terminal();
    let format = args.format.unwrap_or(if stdout_terminal {
        SolveFormat::Table
    } else {
        SolveFormat::Json
    });
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(args.threads.unwrap_or(0))
        .build()
        .context("cannot start the worker threads")?;

    let checker = collision.as_ref().map(|(c, _)| c);
    let mut solved = pool.install(|| solve_all(&problems, &options, checker))?;
    if args.collision_free_only {
        for s in &mut solved {
            s.keep_collision_free();
        }
    }

    let results = results(chain, &options, &jobs, &solved);
    let json = serde_json::to_string_pretty(&results)? + "\n";
    if let Some(out) = &out {
        out.write(json.as_bytes())?;
        eprintln!("wrote {}", out.path().display());
    }
    if let Some((file, format)) = &picture {
        let k = args.picture_pose;
        let obstacles = collision
            .as_ref()
            .map(|(_, o)| o.clone())
            .unwrap_or_default();
        let svg = picture_svg(&robot, &options, &jobs[k], k, &solved[k], &obstacles)?;
        let bytes = match format {
            PictureFormat::Svg => svg.into_bytes(),
            PictureFormat::Png => picture::svg_to_png(&svg)?,
        };
        file.write(&bytes)?;
        eprintln!("wrote {}", file.path().display());
    }
    // with --out the JSON is in the file; stdout repeats it only when asked to
    let print_json = format == SolveFormat::Json && (out.is_none() || args.format.is_some());
    if format == SolveFormat::Table {
        let check = collision.as_ref().map(|(c, o)| (c, o.obstacles.len()));
        let text = table(
            chain,
            &options,
            check,
            &jobs,
            &results,
            &solved,
            args.radians,
        );
        write_stdout(&text)?;
    } else if print_json {
        write_stdout(&json)?;
    }
    Ok(ExitCode::SUCCESS)
}

/// Writes to stdout; a closed pipe (`modik solve … | head`) ends the output quietly where
/// `print!` would panic.
fn write_stdout(text: &str) -> Result<()> {
    use std::io::Write;
    let mut out = std::io::stdout().lock();
    match out.write_all(text.as_bytes()).and_then(|()| out.flush()) {
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => Ok(()),
        r => r.context("cannot write to stdout"),
    }
}

/// The targets with --lock merged in (a pose's own lock wins).
fn jobs(args: &SolveArgs, chain: &Chain) -> Result<Vec<TargetSpec>> {
    let cli_locks = args
        .locks
        .iter()
        .map(|l| parse_lock(l, chain, args.degrees))
        .collect::<Result<Vec<_>>>()?;
    // the solver keeps the last of two locks of one joint: say so instead of guessing
    for (i, (name, v)) in cli_locks.iter().enumerate() {
        if let Some((_, w)) = cli_locks[..i].iter().find(|(n, _)| n == name) {
            bail!("--lock: joint `{name}` is locked twice (to {w} and to {v})");
        }
    }
    let specs = match (&args.xyz, &args.targets) {
        (Some(xyz), None) => vec![cli_target(args, xyz)?],
        (None, Some(path)) => read_targets(path)?,
        // clap's group makes exactly one present
        _ => bail!("give either --xyz or --targets"),
    };
    Ok(specs
        .into_iter()
        .map(|mut spec| {
            let mut locks = cli_locks.clone();
            for (name, v) in spec.locks.drain(..) {
                locks.retain(|(n, _)| *n != name);
                locks.push((name, v));
            }
            spec.locks = locks;
            spec
        })
        .collect())
}

fn cli_target(args: &SolveArgs, xyz: &str) -> Result<TargetSpec> {
    let p = Vector3::from(parse_fixed::<3>(xyz, "--xyz")?);
    check_position(&p).context("--xyz")?;
    let rotation = if let Some(rpy) = &args.rpy {
        let mut a = parse_fixed::<3>(rpy, "--rpy")?;
        for v in a {
            check_magnitude(v, "angle", "rad").context("--rpy")?;
        }
        if args.degrees {
            a = a.map(f64::to_radians);
        }
        Some(UnitQuaternion::from_euler_angles(a[0], a[1], a[2]))
    } else if let Some(q) = &args.quat {
        Some(quaternion_from_wxyz(parse_fixed::<4>(q, "--quat")?).context("--quat")?)
    } else {
        None
    };
    let target = match rotation {
        Some(r) => Target::Pose(Isometry3::from_parts(Translation3::from(p), r)),
        None => Target::Position(p),
    };
    Ok(TargetSpec {
        target,
        locks: Vec::new(),
    })
}

/// `JOINT=VALUE`; the joint is checked here so the message can list the chain's joints.
fn parse_lock(text: &str, chain: &Chain, degrees: bool) -> Result<(String, f64)> {
    let (name, value) = text
        .split_once('=')
        .ok_or_else(|| anyhow!("--lock `{text}`: expected JOINT=VALUE"))?;
    let name = name.trim();
    let joint = chain
        .joint_index(name)
        .map(|i| &chain.joints()[i])
        .ok_or_else(|| {
            anyhow!(
                "--lock `{text}`: the chain has no joint `{name}` (joints: {})",
                chain.joint_names().join(", ")
            )
        })?;
    let v: f64 = value
        .trim()
        .parse()
        .ok()
        .filter(|v: &f64| v.is_finite())
        .ok_or_else(|| anyhow!("--lock `{text}`: `{}` is not a finite number", value.trim()))?;
    check_magnitude(v, "value", "rad or m").with_context(|| format!("--lock `{text}`"))?;
    let v = if degrees && joint.kind.is_rotational() {
        v.to_radians()
    } else {
        v
    };
    Ok((name.to_string(), v))
}

fn problem<'a>(chain: &'a Chain, spec: &TargetSpec) -> Result<Problem<'a>> {
    let mut p = match &spec.target {
        Target::Pose(t) => Problem::new(chain, *t)?,
        Target::Position(x) => Problem::position_only(chain, *x)?,
    };
    for (name, v) in &spec.locks {
        p = p.with_lock(name, *v)?;
    }
    Ok(p)
}

/// A solved pose: the solver's set and, when collision checking ran, the first contact of
/// each solution (`None`: collision free), aligned with `set.solutions`.
#[derive(Debug)]
struct Solved {
    set: SolutionSet,
    contacts: Option<Vec<Option<Contact>>>,
    /// Colliding solutions removed by --collision-free-only.
    dropped: usize,
}

impl Solved {
    fn keep_collision_free(&mut self) {
        let Some(contacts) = self.contacts.take() else {
            return;
        };
        let before = contacts.len();
        let (kept, free): (Vec<_>, Vec<_>) = std::mem::take(&mut self.set.solutions)
            .into_iter()
            .zip(contacts)
            .filter(|(_, c)| c.is_none())
            .unzip();
        self.dropped = before - kept.len();
        self.set.solutions = kept;
        self.contacts = Some(free);
    }
}

/// The self-collision checker (and the obstacles it knows) when any collision option is
/// given; built before solving so a bad obstacle file or mesh stops the run early.
fn collision_checker(
    args: &SolveArgs,
    robot: &LoadedRobot,
) -> Result<Option<(SelfCollision, Obstacles)>> {
    let wanted = args.collision
        || args.collision_free_only
        || args.obstacles.is_some()
        || args.safety_margin.is_some();
    if !wanted {
        return Ok(None);
    }
    let obstacles = match &args.obstacles {
        Some(p) => Obstacles::from_ron_file(p).context("--obstacles")?,
        None => Obstacles::default(),
    };
    let urdf_dir = match robot.path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => PathBuf::from("."),
    };
    let options = CollisionOptions {
        urdf_dir,
        safety_margin: args.safety_margin.unwrap_or(0.0),
        // a pair that collided in none of the sampled configurations can still collide at
        // an IK solution; a false "collision free" costs more than checking the pair
        disable_never_colliding: false,
        obstacles: obstacles.clone(),
        ..CollisionOptions::default()
    };
    let checker = SelfCollision::new(&robot.urdf, &robot.chain, &options)
        .with_context(|| collision_context(&robot.path, args.obstacles.as_deref()))?;
    Ok(Some((checker, obstacles)))
}

/// Solves every problem on the current rayon pool, in input order, each with its own seed,
/// and checks the solutions for collisions when a checker is given.
fn solve_all(
    problems: &[Problem<'_>],
    options: &SolveOptions,
    checker: Option<&SelfCollision>,
) -> Result<Vec<Solved>> {
    let bar = if problems.len() > 1 && std::io::stderr().is_terminal() {
        ProgressBar::new(problems.len() as u64).with_style(
            ProgressStyle::with_template("{bar:40} {pos}/{len} poses, {elapsed} (eta {eta})")
                .map_err(|e| anyhow!("progress bar template: {e}"))?,
        )
    } else {
        ProgressBar::hidden()
    };
    let solved = problems
        .par_iter()
        .enumerate()
        .map(|(i, p)| {
            let opts = SolveOptions {
                seed: pose_seed(options.seed, i),
                ..options.clone()
            };
            let set = modik_solver::solve(p, &opts).with_context(|| format!("pose {i}"))?;
            let contacts = checker
                .map(|c| {
                    set.solutions
                        .iter()
                        .map(|s| c.first_contact(&s.q))
                        .collect::<Result<Vec<_>, _>>()
                })
                .transpose()
                .with_context(|| format!("collision check of pose {i}"))?;
            bar.inc(1);
            Ok(Solved {
                set,
                contacts,
                dropped: 0,
            })
        })
        .collect::<Result<Vec<_>>>();
    bar.finish_and_clear();
    solved
}

fn results(
    chain: &Chain,
    options: &SolveOptions,
    jobs: &[TargetSpec],
    solved: &[Solved],
) -> Results {
    Results {
        robot: chain.name().to_string(),
        base: chain.base_link().to_string(),
        tip: chain.tip_link().to_string(),
        joints: chain.joint_names().iter().map(|s| s.to_string()).collect(),
        mode: options.mode.as_str().to_string(),
        seed: options.seed,
        poses: jobs
            .iter()
            .zip(solved)
            .enumerate()
            .map(|(index, (job, solved))| {
                let set = &solved.set;
                let mut solutions: Vec<SolutionRecord> =
                    set.solutions.iter().map(SolutionRecord::from).collect();
                if let Some(contacts) = &solved.contacts {
                    for (s, c) in solutions.iter_mut().zip(contacts) {
                        s.collision_free = Some(c.is_none());
                    }
                }
                PoseResult {
                    index,
                    seconds: set.stats.seconds,
                    solutions,
                    local_optima: set.local_optima.iter().map(SolutionRecord::from).collect(),
                    continuum: set.continuum,
                    note: pose_note(chain, job, solved),
                    stats: StatsRecord::from(&set.stats),
                }
            })
            .collect(),
    }
}

/// What needs saying about a pose: every solution collides, or it looks out of reach.
fn pose_note(chain: &Chain, spec: &TargetSpec, solved: &Solved) -> Option<String> {
    if solved.dropped > 0 {
        let kept = solved.set.solutions.len();
        return Some(format!(
            "{} of {} solutions collide and were left out (--collision-free-only)",
            solved.dropped,
            solved.dropped + kept
        ));
    }
    reach_note(chain, spec, &solved.set)
}

/// A note for a pose without solutions: it looks out of reach, with the evidence.
fn reach_note(chain: &Chain, spec: &TargetSpec, set: &SolutionSet) -> Option<String> {
    if !set.solutions.is_empty() {
        return None;
    }
    let mut note = "no solution found: the pose looks out of reach".to_string();
    let distance = spec.target.position().norm();
    let reach = chain.lambda_kc();
    // λ_KC bounds the tip's distance from the base origin when no joint slides
    let rotational = chain.joints().iter().all(|j| j.kind.is_rotational());
    if rotational && distance > reach {
        let _ = write!(
            note,
            " (it is {distance:.3} m from the base origin; the chain's links add up to {reach:.3} m)"
        );
    }
    if let Some(best) = set.local_optima.first() {
        let _ = write!(
            note,
            "; closest local optimum: E_P = {} m, E_O = {} rad",
            small(best.error.position, 3),
            small(best.error.orientation, 3)
        );
    }
    Some(note)
}

/// A joint value for people: degrees (or radians) for rotational joints, metres otherwise.
fn joint_value(kind: JointKind, v: f64, radians: bool) -> f64 {
    if kind.is_rotational() && !radians {
        v.to_degrees()
    } else {
        v
    }
}

/// An error or statistic for people: fixed point from 0.01 up, else scientific with a
/// signed two-digit exponent, so columns line up (`0.035`, `2.0e-11`, `0`).
fn small(v: f64, digits: usize) -> String {
    if v == 0.0 {
        "0".into()
    } else if v.abs() >= 0.01 {
        format!("{v:.prec$}", prec = digits + 1)
    } else {
        let s = format!("{v:.digits$e}");
        match s.split_once('e') {
            Some((m, e)) => {
                let e: i32 = e.parse().unwrap_or(0);
                format!("{m}e{}{:02}", if e < 0 { '-' } else { '+' }, e.abs())
            }
            None => s,
        }
    }
}

fn describe_target(spec: &TargetSpec) -> String {
    let p = spec.target.position();
    let xyz = format!("xyz ({:.4}, {:.4}, {:.4}) m", p.x, p.y, p.z);
    match &spec.target {
        Target::Pose(t) => {
            let (r, pi, y) = t.rotation.euler_angles();
            format!(
                "{xyz}, rpy ({:.2}°, {:.2}°, {:.2}°)",
                r.to_degrees(),
                pi.to_degrees(),
                y.to_degrees()
            )
        }
        Target::Position(_) => format!("{xyz}, orientation free"),
    }
}

/// The collision column of one solution: `free`, or the first colliding pair.
fn contact_cell(c: Option<&Contact>) -> String {
    match c {
        None => "free".into(),
        Some(c) if c.obstacle => format!("{} x obstacle {}", c.a, c.b),
        Some(c) => format!("{} x {}", c.a, c.b),
    }
}

fn table(
    chain: &Chain,
    options: &SolveOptions,
    collision: Option<(&SelfCollision, usize)>,
    jobs: &[TargetSpec],
    results: &Results,
    solved: &[Solved],
    radians: bool,
) -> String {
    let mut s = String::new();
    let joints = chain.joints();
    let unit = if radians { "rad" } else { "deg" };
    let legend: Vec<String> = joints
        .iter()
        .enumerate()
        .map(|(i, j)| {
            let u = if j.kind.is_rotational() { unit } else { "m" };
            format!("q{} {} ({u})", i + 1, j.name)
        })
        .collect();
    let _ = writeln!(
        s,
        "{}: {} -> {}, {} joints: {}",
        chain.name(),
        chain.base_link(),
        chain.tip_link(),
        chain.dof(),
        legend.join(", ")
    );
    let _ = writeln!(
        s,
        "mode {}, seed {}, global when E_P <= {:e} m and E_O <= {:e} rad",
        options.mode.as_str(),
        options.seed,
        options.refine.position_tol,
        options.refine.orientation_tol
    );
    if let Some((checker, obstacles)) = collision {
        let _ = writeln!(
            s,
            "collision checking: {} link pairs, {obstacles} obstacle{}, safety margin {} m",
            checker.checked_pairs().len(),
            if obstacles == 1 { "" } else { "s" },
            checker.safety_margin()
        );
    }
    let header = {
        let mut h = format!("  {:>4}", "#");
        for i in 0..joints.len() {
            let _ = write!(h, " {:>9}", format!("q{}", i + 1));
        }
        let _ = write!(h, "  {:>9}  {:>9}", "E_P (m)", "E_O (rad)");
        h
    };
    let solution_header = if collision.is_some() {
        format!("{header}  first collision")
    } else {
        header.clone()
    };
    let row = |label: &str, r: &SolutionRecord| {
        let mut line = format!("  {label:>4}");
        for (v, j) in r.q.iter().zip(joints) {
            let _ = write!(line, " {:>9.3}", joint_value(j.kind, *v, radians));
        }
        let _ = write!(
            line,
            "  {:>9}  {:>9}",
            small(r.position_error, 1),
            small(r.orientation_error, 1)
        );
        line
    };
    for ((job, pose), solved) in jobs.iter().zip(&results.poses).zip(solved) {
        let _ = writeln!(s, "\npose {}: {}", pose.index, describe_target(job));
        if !job.locks.is_empty() {
            let locks: Vec<String> = job
                .locks
                .iter()
                .map(|(n, v)| {
                    let kind = joints
                        .iter()
                        .find(|j| &j.name == n)
                        .map_or(JointKind::Prismatic, |j| j.kind);
                    let u = if kind.is_rotational() { unit } else { "m" };
                    format!("{n} = {:.3} {u}", joint_value(kind, *v, radians))
                })
                .collect();
            let _ = writeln!(s, "  locked: {}", locks.join(", "));
        }
        let n = pose.solutions.len();
        let _ = writeln!(
            s,
            "  {n} solution{}{}",
            if n == 1 { "" } else { "s" },
            if pose.continuum {
                " (samples of a continuum: more free joints than task constraints)"
            } else {
                ""
            }
        );
        if n > 0 {
            let _ = writeln!(s, "{solution_header}");
            for (k, r) in pose.solutions.iter().enumerate() {
                let mut line = row(&(k + 1).to_string(), r);
                if let Some(contacts) = &solved.contacts {
                    let _ = write!(line, "  {}", contact_cell(contacts[k].as_ref()));
                }
                let _ = writeln!(s, "{line}");
            }
        }
        if !pose.local_optima.is_empty() {
            let _ = writeln!(
                s,
                "  local optima (not solutions: refinement stopped above the tolerances):"
            );
            let _ = writeln!(s, "{header}");
            for (k, r) in pose.local_optima.iter().enumerate() {
                let _ = writeln!(s, "{}", row(&format!("L{}", k + 1), r));
            }
        }
        if let Some(note) = &pose.note {
            let _ = writeln!(s, "  note: {note}");
        }
    }
    let _ = writeln!(
        s,
        "\nrun statistics (the paper's Tables VI-IX columns; E^J in rad)"
    );
    let _ = writeln!(
        s,
        "  {:>4} {:>6} {:>6} {:>11} {:>12} {:>9} {:>6} {:>10} {:>9}",
        "pose", "N_GA", "N_NM", "E^P_GA (m)", "E^O_GA (rad)", "E^J", "gens", "FK evals", "time (s)"
    );
    for p in &results.poses {
        let st = &p.stats;
        let _ = writeln!(
            s,
            "  {:>4} {:>6} {:>6} {:>11} {:>12} {:>9} {:>6} {:>10} {:>9.3}",
            p.index,
            st.niches_ga,
            st.niches_nm,
            st.ga_position_error.map_or("-".into(), |v| small(v, 3)),
            st.ga_orientation_error.map_or("-".into(), |v| small(v, 3)),
            st.joint_correction.map_or("-".into(), |v| small(v, 3)),
            st.generations,
            st.fk_evaluations,
            p.seconds
        );
    }
    s
}

fn picture_svg(
    robot: &LoadedRobot,
    options: &SolveOptions,
    spec: &TargetSpec,
    index: usize,
    solved: &Solved,
    obstacles: &Obstacles,
) -> Result<String> {
    let chain = &robot.chain;
    let set = &solved.set;
    // local optima stand in when nothing was found, not when collisions removed everything
    let (list, kind) = if set.solutions.is_empty() && solved.dropped == 0 {
        (&set.local_optima, "local optimum")
    } else {
        (&set.solutions, "solution")
    };
    let panels: Vec<Panel> = list
        .iter()
        .take(picture::MAX_PANELS)
        .enumerate()
        .map(|(k, s)| {
            let values: Vec<String> =
                s.q.iter()
                    .zip(chain.joints())
                    .map(|(v, j)| {
                        if j.kind.is_rotational() {
                            format!("{:.1}°", v.to_degrees())
                        } else {
                            format!("{v:.3} m")
                        }
                    })
                    .collect();
            // contacts are aligned with the solutions, not with the local optima
            let contact = solved
                .contacts
                .as_ref()
                .filter(|_| kind == "solution")
                .and_then(|c| c.get(k));
            let mut detail = format!(
                "E_P {} m, E_O {} rad",
                small(s.error.position, 1),
                small(s.error.orientation, 1)
            );
            if let Some(c) = contact {
                let _ = write!(detail, " · collision: {}", contact_cell(c.as_ref()));
            }
            Panel {
                title: format!("{kind} {} of {}", k + 1, list.len()),
                values,
                detail,
                q: s.q.clone(),
                colliding: contact
                    .and_then(|c| c.as_ref())
                    .map(|c| vec![c.a.clone(), c.b.clone()])
                    .unwrap_or_default(),
            }
        })
        .collect();
    let count = set.solutions.len();
    let header = vec![
        format!(
            "{}: {} -> {}, pose {index}",
            chain.name(),
            chain.base_link(),
            chain.tip_link()
        ),
        describe_target(spec),
        if count == 0 && solved.dropped > 0 {
            format!(
                "all {} solutions collide (--collision-free-only): nothing to draw",
                solved.dropped
            )
        } else if count == 0 {
            "no solution: the pose looks out of reach; the closest local optima are drawn".into()
        } else {
            format!(
                "{count} solution{} · mode {} · seed {}",
                if count == 1 { "" } else { "s" },
                options.mode.as_str(),
                pose_seed(options.seed, index)
            )
        },
    ];
    picture::draw_svg(robot, &spec.target, &header, &panels, obstacles)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn params_accept_partial_solve_options_and_name_unknown_fields() {
        let o = parse_params("(mode: paper, ga: Some((t_max: 40)), refine: (position_tol: 1e-7))")
            .unwrap();
        assert_eq!(o.mode, Mode::Paper);
        assert_eq!(o.ga.as_ref().unwrap().t_max, 40);
        assert_eq!(o.refine.position_tol, 1e-7);
        assert_eq!(o.seed, SolveOptions::default().seed);
        let e = format!(
            "{:#}",
            parse_params("(mode: fast, ga: Some((t_maxx: 4)))").unwrap_err()
        );
        assert!(e.contains("unknown field `ga.t_maxx`"), "{e}");
        let e = format!("{:#}", parse_params("(t_max: 4)").unwrap_err());
        assert!(e.contains("`t_max`") && e.contains("(ga: Some("), "{e}");
        let e = format!("{:#}", parse_params("(mode: quick)").unwrap_err());
        assert!(e.contains("not a valid SolveOptions"), "{e}");
        let e = format!(
            "{:#}",
            parse_params("(ga: Some((r_cluster: 0.0)))").unwrap_err()
        );
        assert!(e.contains("r_cluster"), "{e}");
        let e = format!(
            "{:#}",
            parse_params("(refine: (orientation_tol: -1.0))").unwrap_err()
        );
        assert!(e.contains("refine.orientation_tol"), "{e}");
    }

    #[test]
    fn thread_and_tolerance_values_are_checked() {
        assert!(parse_threads("0").unwrap_err().contains("at least 1"));
        assert_eq!(parse_threads("3"), Ok(3));
        assert!(parse_tolerance("nan").is_err());
        assert!(parse_tolerance("inf").is_err());
        assert!(parse_tolerance("0").is_err());
        assert_eq!(parse_tolerance("1e-5"), Ok(1e-5));
    }

    #[test]
    fn small_numbers_print_aligned() {
        assert_eq!(small(0.0, 1), "0");
        assert_eq!(small(2.0242e-11, 1), "2.0e-11");
        assert_eq!(small(0.0348, 3), "0.0348");
        assert_eq!(small(2.197, 1), "2.20");
        assert_eq!(small(9.99e-3, 1), "1.0e-02");
    }
}
