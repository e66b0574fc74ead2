//! Raw arguments → a validated [`SolveConfig`]: the robot, the solver options after
//! `--params` and the overrides, every target and its problem, the output files, the picture
//! and the collision checker. Everything that can be wrong is found here, before the first
//! solve (ripgrep's `LowArgs` → `HiArgs`).

use std::path::{Path, PathBuf};

use anyhow::{Context, Result, anyhow, bail};
use modik_kinematics::Chain;
use modik_kinematics::nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};
use modik_solver::{Problem, SolveOptions};

use super::args::SolveArgs;
use crate::cli::collision_args::CollisionSetup;
use crate::cli::common::Format;
use crate::cli::common::{LoadedRobot, load_robot, parse_fixed};
use crate::cli::picture::{LinkShapes, PictureFormat};
use crate::cli::targets::{
    Target, TargetSpec, check_direction, check_magnitude, check_position, quaternion_from_wxyz,
    read_targets,
};
use crate::cli::view::SceneOutputs;
use modik_io::write::{Output, check_outputs};

/// Everything `modik solve` needs, checked.
#[derive(Debug)]
pub(crate) struct SolveConfig {
    /// The robot file and its chain.
    pub(crate) robot: LoadedRobot,
    /// Solver options: `--params`, then the command-line overrides.
    pub(crate) options: SolveOptions,
    /// The targets, with `--lock` merged in, in input order.
    pub(crate) targets: Vec<TargetSpec>,
    /// The targets file, for error messages (`None`: one target from `--xyz`).
    targets_file: Option<PathBuf>,
    /// `--out`, checked writable.
    pub(crate) out: Option<Output>,
    /// `--picture`, checked writable, with its pose in range.
    pub(crate) picture: Option<PictureRequest>,
    /// The collision checker when any collision option is given.
    pub(crate) collision: Option<CollisionSetup>,
    /// `--html` and `--gltf`, checked writable.
    pub(crate) scene: SceneOutputs,
    /// Where the viewer finds `package://` meshes.
    pub(crate) package_paths: Vec<PathBuf>,
    /// `--collision-free-only`.
    pub(crate) collision_free_only: bool,
    /// Worker threads (0: one per core).
    pub(crate) threads: usize,
    /// What stdout shows.
    pub(crate) stdout: Stdout,
    /// `--radians`: joint values of the table in radians.
    pub(crate) radians: bool,
}

/// What `modik solve` prints on stdout.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Stdout {
    /// The table (the default, and `--format table`).
    Table,
    /// The results JSON (`--format json`).
    Json,
    /// A few lines of totals (the default with `--out`).
    Summary,
}

/// The picture to draw: file, format and pose.
#[derive(Debug)]
pub(crate) struct PictureRequest {
    pub(crate) file: Output,
    pub(crate) format: PictureFormat,
    /// Index of the pose drawn.
    pub(crate) pose: usize,
    /// The links' collision shapes, meshes read.
    pub(crate) shapes: LinkShapes,
}

impl SolveConfig {
    /// Validates `args` completely: loads the robot, reads `--params` and the targets,
    /// builds every problem once, checks the output files and builds the collision checker.
    pub(crate) fn from_args(args: &SolveArgs) -> Result<SolveConfig> {
        let robot = load_robot(&args.chain)?;
        let options = options(args)?;
        let targets = targets(args, &robot.chain)?;
        // a target the chain cannot take (a lock of a joint it lacks, a bad value) stops
        // the run here, not after the other poses were solved
        problems(&robot.chain, &targets, args.targets.as_deref())?;
        let out = args
            .out
            .as_deref()
            .map(|p| Output::check(p, "--out", args.force))
            .transpose()?;
        let picture = match &args.picture {
            Some(p) => {
                let format = PictureFormat::from_path(p, "--picture")?;
                if args.picture_pose >= targets.len() {
                    bail!(
                        "--picture-pose {}: there are only {} poses",
                        args.picture_pose,
                        targets.len()
                    );
                }
                let package_paths = args.collision_args.package_paths()?;
                Some(PictureRequest {
                    file: Output::check(p, "--picture", args.force)?,
                    format,
                    pose: args.picture_pose,
                    shapes: LinkShapes::load(&robot, &package_paths)?,
                })
            }
            None => None,
        };
        // compared as canonical paths, to each other and to the inputs, before any solving
        let mut inputs = args.collision_args.inputs();
        inputs.extend(
            [
                Some(&args.chain.robot),
                args.targets.as_ref(),
                args.params.as_ref(),
            ]
            .into_iter()
            .flatten()
            .map(PathBuf::as_path),
        );
        let scene = SceneOutputs::check(
            args.html.as_deref(),
            "--html",
            args.scene.gltf.as_deref(),
            args.force,
        )?;
        let outputs: Vec<&Output> = out
            .iter()
            .chain(picture.as_ref().map(|p| &p.file))
            .chain(scene.files())
            .collect();
        check_outputs(&outputs, &inputs)?;
        let collision = collision_setup(args, &robot)?;
        // one rule for every command: stdout does not depend on being a terminal
        let stdout = match (args.format, &out) {
            (Some(Format::Text), _) => Stdout::Table,
            (Some(Format::Json), _) => Stdout::Json,
            // the results are in the file: a table of 300 poses helps nobody on a terminal
            (None, Some(_)) => Stdout::Summary,
            (None, None) => Stdout::Table,
        };
        Ok(SolveConfig {
            robot,
            options,
            targets,
            targets_file: args.targets.clone(),
            out,
            picture,
            collision,
            scene,
            package_paths: args.collision_args.package_paths()?,
            collision_free_only: args.collision_free_only,
            threads: args.threads.unwrap_or(0),
            stdout,
            radians: args.radians,
        })
    }

    /// The chain being solved.
    pub(crate) fn chain(&self) -> &Chain {
        &self.robot.chain
    }

    /// One solver problem per target, in input order; errors name the pose.
    pub(crate) fn problems(&self) -> Result<Vec<Problem<'_>>> {
        problems(self.chain(), &self.targets, self.targets_file.as_deref())
    }
}

/// One solver problem per target; errors name the pose (and the file it came from).
fn problems<'a>(
    chain: &'a Chain,
    targets: &[TargetSpec],
    file: Option<&Path>,
) -> Result<Vec<Problem<'a>>> {
    targets
        .iter()
        .enumerate()
        .map(|(i, spec)| {
            problem(chain, spec).with_context(|| match file {
                Some(path) => format!("targets file {}: pose {i}", path.display()),
                None => "target".to_string(),
            })
        })
        .collect()
}

/// `--params` (or the defaults) with the command-line overrides applied.
fn options(args: &SolveArgs) -> Result<SolveOptions> {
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
    if let Some(m) = args.max_step {
        options.self_motion.max_step = m;
    }
    options.windings |= args.windings;
    options.self_motion.validate().map_err(|e| anyhow!("{e}"))?;
    Ok(options)
}

/// Reads `--params`: a RON `SolveOptions`, every field optional. Fields the options do not
/// have are errors (serde would skip them silently), named with their path.
pub(crate) fn read_params(path: &Path) -> Result<SolveOptions> {
    let text = modik_io::read_text(path, modik_io::FileKind::Params)?;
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

/// The targets with --lock merged in (a pose's own lock wins).
fn targets(args: &SolveArgs, chain: &Chain) -> Result<Vec<TargetSpec>> {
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
    let direction = |text: &Option<String>, flag: &str| -> Result<Option<Vector3<f64>>> {
        text.as_deref()
            .map(|t| {
                let d = Vector3::from(parse_fixed::<3>(t, flag)?);
                check_direction(&d).context(flag.to_string())?;
                Ok(d)
            })
            .transpose()
    };
    let axis = direction(&args.axis, "--axis")?;
    let tool = direction(&args.tool_axis, "--tool-axis")?.unwrap_or_else(Vector3::z);
    let target = match (rotation, axis) {
        (Some(r), _) => Target::Pose(Isometry3::from_parts(Translation3::from(p), r)),
        (None, Some(axis)) => Target::Axis {
            position: p,
            axis,
            tool,
        },
        (None, None) => Target::Position(p),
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
    let mut p = spec.target.problem(chain)?;
    for (name, v) in &spec.locks {
        p = p.with_lock(name, *v)?;
    }
    Ok(p)
}

/// The self-collision checker (and the obstacles it knows) when any collision option is
/// given; built before solving so a bad obstacle file or mesh stops the run early.
fn collision_setup(args: &SolveArgs, robot: &LoadedRobot) -> Result<Option<CollisionSetup>> {
    let c = &args.collision_args;
    if !(args.collision || args.collision_free_only || c.asks_for_checking()) {
        // the paths are checked anyway: a typo there should not wait for --collision
        c.package_paths()?;
        return Ok(None);
    }
    // a pair that collided in none of the sampled configurations can still collide at an
    // IK solution; a false "collision free" costs more than checking the pair, so solve
    // checks it unless --disable-never-colliding says otherwise
    c.build(robot).map(Some)
}

#[cfg(test)]
mod tests {
    use super::*;
    use modik_solver::Mode;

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
            parse_params("(mode: paper, ga: Some((r_cluster: 0.0)))").unwrap_err()
        );
        assert!(e.contains("r_cluster"), "{e}");
        // GA parameters are checked only when the mode runs the GA
        assert!(parse_params("(ga: Some((r_cluster: 0.0)))").is_ok());
        let e = format!(
            "{:#}",
            parse_params("(refine: (orientation_tol: -1.0))").unwrap_err()
        );
        assert!(e.contains("refine.orientation_tol"), "{e}");
    }
}
