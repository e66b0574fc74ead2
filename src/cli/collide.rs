//! `modik collide`: is one configuration of a robot in self-collision (or against obstacles)?

use std::fmt::Write as _;
use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::{Context, Result, bail};
use clap::{Args, ValueEnum};
use modik_collision::{
    AllowedPairs, CollisionOptions, CollisionReport, MAX_ACM_SAMPLES, MeshMode, Obstacles, Reason,
    SelfCollision,
};
use serde::Serialize;

use super::common::{ChainArgs, Format, JointValues, collision_context, load_robot, print_stdout};
use super::write::OutputFile;

/// Mesh collision elements as convex hulls or triangle meshes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub(crate) enum MeshArg {
    /// The convex hull of each mesh (fast, conservative).
    ConvexHull,
    /// The exact triangle mesh (surfaces only).
    Trimesh,
}

/// Arguments of `modik collide`.
#[derive(Debug, Args)]
pub(crate) struct CollideArgs {
    #[command(flatten)]
    pub(crate) chain: ChainArgs,
    #[command(flatten)]
    pub(crate) q: JointValues,
    /// Output format. JSON: {"collision_free", "pairs": [{"a", "b", "depth"}], "allowed"}.
    #[arg(long, value_enum, default_value = "text")]
    pub(crate) format: Format,
    /// Folder searched for `package://NAME/…` meshes (repeatable; ROS_PACKAGE_PATH entries
    /// are searched after these, then the URDF's folder and its parents).
    #[arg(long, value_name = "DIR")]
    pub(crate) package_path: Vec<PathBuf>,
    /// How mesh collision elements become shapes.
    #[arg(long, value_enum, default_value = "convex-hull")]
    pub(crate) mesh: MeshArg,
    /// Shapes closer than this count as colliding (m); depths are then negative.
    #[arg(
        long,
        value_name = "M",
        default_value_t = 0.0,
        allow_hyphen_values = true
    )]
    pub(crate) safety_margin: f64,
    /// Static obstacles in the base frame (RON, see modik-collision's `Obstacles`).
    #[arg(long, value_name = "FILE.ron")]
    pub(crate) obstacles: Option<PathBuf>,
    /// Use this allowed-collision matrix (RON, from --save-acm) instead of sampling one.
    #[arg(long, value_name = "FILE.ron")]
    pub(crate) acm: Option<PathBuf>,
    /// Random configurations sampled for the allowed-collision matrix (0: none).
    #[arg(long, value_name = "N", default_value_t = 10_000, value_parser = parse_samples)]
    pub(crate) samples: usize,
    /// Seed of those samples.
    #[arg(long, default_value_t = 0)]
    pub(crate) seed: u64,
    /// Also skip pairs that collided in none of the samples, as MoveIt's setup assistant
    /// does. Off by default: such a pair can still collide in a configuration the samples
    /// missed, and this command answers for one exact configuration.
    #[arg(long)]
    pub(crate) disable_never_colliding: bool,
    /// Write the allowed-collision matrix as RON (reusable with --acm).
    #[arg(long, value_name = "FILE.ron")]
    pub(crate) save_acm: Option<PathBuf>,
    /// Write the allowed-collision matrix as SRDF `<disable_collisions>` entries for MoveIt.
    #[arg(long, value_name = "FILE.srdf")]
    pub(crate) srdf: Option<PathBuf>,
    /// Allow --save-acm and --srdf to replace existing files.
    #[arg(long)]
    pub(crate) force: bool,
}

fn parse_samples(s: &str) -> Result<usize, String> {
    let n: usize = s
        .parse()
        .map_err(|_| format!("`{s}` is not a whole number"))?;
    if n > MAX_ACM_SAMPLES {
        return Err(format!(
            "{n} is more than {MAX_ACM_SAMPLES} (MoveIt samples 10000)"
        ));
    }
    Ok(n)
}

/// The JSON answer: exactly the keys issue 6 fixes, in its order.
#[derive(Debug, Serialize)]
struct CollideJson<'a> {
    collision_free: bool,
    pairs: Vec<PairJson<'a>>,
    /// The pairs the allowed-collision matrix skips.
    allowed: Vec<[&'a str; 2]>,
}

#[derive(Debug, Serialize)]
struct PairJson<'a> {
    a: &'a str,
    b: &'a str,
    depth: f64,
}

fn report_json<'a>(report: &'a CollisionReport, allowed: &'a AllowedPairs) -> CollideJson<'a> {
    CollideJson {
        collision_free: report.is_collision_free(),
        pairs: report
            .contacts
            .iter()
            .map(|c| PairJson {
                a: &c.a,
                b: &c.b,
                depth: c.depth,
            })
            .collect(),
        allowed: allowed
            .pairs
            .iter()
            .map(|p| [p.a.as_str(), p.b.as_str()])
            .collect(),
    }
}

fn reason_text(r: Reason) -> &'static str {
    match r {
        Reason::Adjacent => "adjacent",
        Reason::NoGeometry => "no geometry",
        Reason::Always => "always in collision",
        Reason::Never => "never in collision",
        Reason::User => "user",
    }
}

fn report_text(
    report: &CollisionReport,
    sc: &SelfCollision,
    obstacles: usize,
    never_disabled: bool,
) -> String {
    let mut s = String::new();
    let chain = sc.chain();
    let allowed = sc.allowed();
    // writing to a String cannot fail
    let _ = writeln!(
        s,
        "{} ({} → {}): {}",
        chain.name(),
        chain.base_link(),
        chain.tip_link(),
        if report.is_collision_free() {
            "collision free".to_string()
        } else {
            format!("{} colliding pair(s)", report.contacts.len())
        }
    );
    if !report.is_collision_free() {
        let width = report.contacts.iter().map(|c| c.a.len()).max().unwrap_or(0);
        for c in &report.contacts {
            let other = if c.obstacle { "obstacle " } else { "" };
            let _ = writeln!(
                s,
                "  {:<width$}  x  {other}{:<20}  depth {:.6} m",
                c.a, c.b, c.depth
            );
        }
    }
    let _ = writeln!(
        s,
        "checked: {} link pairs, {obstacles} obstacle(s), safety margin {} m",
        sc.checked_pairs().len(),
        sc.safety_margin()
    );
    let sampled = if allowed.samples > 0 {
        format!(
            "{} random configurations, seed {}",
            allowed.samples, allowed.seed
        )
    } else {
        "no sampling".to_string()
    };
    let _ = writeln!(
        s,
        "skipped (allowed-collision matrix, {sampled}): {} pairs",
        allowed.pairs.len()
    );
    for (reason, n) in allowed.counts() {
        let pairs: Vec<String> = allowed
            .pairs
            .iter()
            .filter(|p| p.reason == reason)
            .map(|p| format!("{}–{}", p.a, p.b))
            .collect();
        let _ = writeln!(s, "  {n} {}: {}", reason_text(reason), pairs.join(", "));
    }
    if never_disabled {
        let _ = writeln!(
            s,
            "note: pairs never in collision in the samples are skipped (--disable-never-colliding); \
             a configuration the samples missed can still make them collide"
        );
    } else {
        let _ = writeln!(
            s,
            "pairs that never collided in the samples are still checked \
             (--disable-never-colliding skips them, as MoveIt does)"
        );
    }
    s
}

pub(crate) fn run(args: &CollideArgs) -> Result<ExitCode> {
    // every cheap check before the sampling, which is the slow step
    let robot = load_robot(&args.chain)?;
    let chain = &robot.chain;
    let q = args.q.resolve(&robot)?;
    let max_margin = modik_kinematics::MAX_MAGNITUDE;
    if !(args.safety_margin.is_finite() && (0.0..=max_margin).contains(&args.safety_margin)) {
        bail!(
            "--safety-margin must be a finite number from 0 to {max_margin:e} (m), got {}",
            args.safety_margin
        );
    }
    // output files are checked before the sampling, and never replace a file silently
    // (the URDF itself was one `--srdf robot.urdf` away)
    if let (Some(a), Some(b)) = (&args.save_acm, &args.srdf)
        && a == b
    {
        bail!("--save-acm and --srdf name the same file {}", a.display());
    }
    let save_acm = args
        .save_acm
        .as_deref()
        .map(|p| OutputFile::check(p, args.force, "--save-acm"))
        .transpose()?;
    let srdf = args
        .srdf
        .as_deref()
        .map(|p| OutputFile::check(p, args.force, "--srdf"))
        .transpose()?;
    for dir in &args.package_path {
        if !dir.is_dir() {
            bail!("--package-path {}: not a folder", dir.display());
        }
    }
    let obstacles = match &args.obstacles {
        Some(p) => Obstacles::from_ron_file(p).context("--obstacles")?,
        None => Obstacles::default(),
    };
    let allowed = match &args.acm {
        Some(p) => Some(AllowedPairs::load_ron(p).context("--acm")?),
        None => None,
    };
    let mut package_paths = args.package_path.clone();
    if let Some(ros) = std::env::var_os("ROS_PACKAGE_PATH") {
        package_paths.extend(std::env::split_paths(&ros).filter(|p| !p.as_os_str().is_empty()));
    }
    let urdf_dir = match robot.path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => PathBuf::from("."),
    };
    let n_obstacles = obstacles.obstacles.len();
    let options = CollisionOptions {
        mesh: match args.mesh {
            MeshArg::ConvexHull => MeshMode::ConvexHull,
            MeshArg::Trimesh => MeshMode::TriMesh,
        },
        package_paths,
        urdf_dir,
        safety_margin: args.safety_margin,
        acm_samples: args.samples,
        seed: args.seed,
        disable_never_colliding: args.disable_never_colliding,
        allowed,
        obstacles,
    };
    let sc = SelfCollision::new(&robot.urdf, chain, &options)
        .with_context(|| collision_context(&robot.path, args.obstacles.as_deref()))?;
    if let Some(file) = &save_acm {
        file.write(sc.allowed().to_ron_string()?.as_bytes())?;
    }
    if let Some(file) = &srdf {
        file.write(sc.allowed().to_srdf().as_bytes())?;
    }
    let report = sc.check(&q)?;
    let out = match args.format {
        Format::Json => serde_json::to_string_pretty(&report_json(&report, sc.allowed()))? + "\n",
        Format::Text => report_text(&report, &sc, n_obstacles, args.disable_never_colliding),
    };
    print_stdout(&out)?;
    Ok(ExitCode::SUCCESS)
}
