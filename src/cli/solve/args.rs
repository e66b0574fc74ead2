//! The raw arguments of `modik solve` as clap parses them, and the value parsers that can
//! judge a single value on its own. Everything that needs the robot or a file is checked in
//! [`config`](super::config).

use std::path::PathBuf;

use clap::{ArgGroup, Args, ValueEnum};
use modik_solver::Mode;

use crate::cli::collision_args::CollisionArgs;
use crate::cli::common::{ChainArgs, Format, parse_threads};
use crate::cli::view::SceneOutputArgs;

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
    /// Target direction X,Y,Z of the tool axis in the base link: the rotation about it is
    /// free (five constraints, as for a drill or a welding torch).
    #[arg(
        long,
        value_name = "X,Y,Z",
        allow_hyphen_values = true,
        requires = "xyz",
        conflicts_with_all = ["rpy", "quat"]
    )]
    pub(crate) axis: Option<String>,
    /// The tool axis X,Y,Z in the tip link's frame for --axis (default: 0,0,1, the tip's z).
    #[arg(
        long,
        value_name = "X,Y,Z",
        allow_hyphen_values = true,
        requires = "axis"
    )]
    pub(crate) tool_axis: Option<String>,
    /// Read --rpy and revolute --lock values in degrees.
    #[arg(long)]
    pub(crate) degrees: bool,
    /// Targets file (JSON): many poses, solved in parallel. `{"poses": [{"position": [x, y,
    /// z], "quaternion": [w, x, y, z]}, {"matrix": [[4 numbers] × 4 rows]}, …]}`; a pose
    /// without orientation is position-only, one with `"axis": [x, y, z]` an axis target, and
    /// `"lock": {"JOINT": value}` holds joints.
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
    /// Self-motion of a 7-free-joint pose: the largest change of any joint between
    /// consecutive samples of a family (rad; default 0.02, or what --params sets).
    #[arg(long, value_name = "RAD", value_parser = parse_tolerance, allow_hyphen_values = true)]
    pub(crate) max_step: Option<f64>,
    /// List every in-limit lift q + 2πk of each solution (joints whose range is wider than a
    /// full turn, e.g. ±2π), not one per class modulo 2π.
    #[arg(long)]
    pub(crate) windings: bool,
    /// Output format on stdout (default: text, the table; with --out a short summary, the results
    /// being in the file). The same on a terminal and on a pipe.
    #[arg(long, value_enum)]
    pub(crate) format: Option<Format>,
    /// Show joint values in radians in the table (JSON is always radians).
    #[arg(long)]
    pub(crate) radians: bool,
    /// Write the results JSON to this file (atomically; never over an existing file
    /// without --force). stdout then shows a summary unless --format asks for more.
    #[arg(long, value_name = "FILE")]
    pub(crate) out: Option<PathBuf>,
    /// Write the 3-D viewer of every pose and its solutions: one self-contained HTML page
    /// (WebGL 2, no network; see docs/viewer.md).
    #[arg(long, value_name = "FILE.html")]
    pub(crate) html: Option<PathBuf>,
    #[command(flatten)]
    pub(crate) scene: SceneOutputArgs,
    /// Allow --out, --picture, --html and --gltf to replace existing files.
    #[arg(long)]
    pub(crate) force: bool,
    /// Draw the solutions of one pose, one panel each: FILE.svg or FILE.png.
    #[arg(long, value_name = "FILE.svg|FILE.png")]
    pub(crate) picture: Option<PathBuf>,
    /// Which pose of a targets file the picture shows (0-based).
    #[arg(long, value_name = "INDEX", default_value_t = 0, requires = "picture")]
    pub(crate) picture_pose: usize,
    /// Check every solution for self-collision with the URDF collision geometry: JSON gets
    /// `collision_free`, the table and picture the first colliding pair. --safety-margin,
    /// --obstacles, --acm and --disable-never-colliding imply it.
    #[arg(long)]
    pub(crate) collision: bool,
    /// Keep only the collision-free solutions (implies --collision).
    #[arg(long)]
    pub(crate) collision_free_only: bool,
    #[command(flatten)]
    pub(crate) collision_args: CollisionArgs,
}

/// `--mode` values.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub(crate) enum ModeArg {
    /// Closed form when the chain decomposes, else refinement restarts until nothing new
    /// appears (default).
    Fast,
    /// The paper's algorithm with Table V parameters.
    Paper,
    /// Refinement from random starts only (baseline).
    Multistart,
    /// Closed form only: an error naming the reason when the chain does not decompose
    /// (fast mode takes the closed form by itself whenever the chain decomposes).
    Analytic,
}

impl From<ModeArg> for Mode {
    fn from(m: ModeArg) -> Mode {
        match m {
            ModeArg::Fast => Mode::Fast,
            ModeArg::Paper => Mode::Paper,
            ModeArg::Multistart => Mode::Multistart,
            ModeArg::Analytic => Mode::Analytic,
        }
    }
}

fn parse_tolerance(s: &str) -> Result<f64, String> {
    let v: f64 = s.parse().map_err(|_| format!("`{s}` is not a number"))?;
    if !v.is_finite() || v <= 0.0 {
        return Err(format!("`{s}` must be a finite number > 0"));
    }
    Ok(v)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn thread_and_tolerance_values_are_checked() {
        assert!(parse_threads("0").unwrap_err().contains("at least 1"));
        assert_eq!(parse_threads("3"), Ok(3));
        assert!(parse_tolerance("nan").is_err());
        assert!(parse_tolerance("inf").is_err());
        assert!(parse_tolerance("0").is_err());
        assert_eq!(parse_tolerance("1e-5"), Ok(1e-5));
    }
}
