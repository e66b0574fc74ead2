//! `modik fk`: the tip pose of a joint vector.

use std::process::ExitCode;

use anyhow::{Context, Result};
use clap::Args;
use modik_kinematics::nalgebra::Isometry3;
use serde_json::json;

use super::common::{ChainArgs, Format, load_robot, parse_list};

/// Arguments of `modik fk`.
#[derive(Debug, Args)]
pub(crate) struct FkArgs {
    #[command(flatten)]
    pub(crate) chain: ChainArgs,
    /// Joint values q1,q2,… in chain order (radians and metres; see --degrees).
    #[arg(long, value_name = "Q1,Q2,...", allow_hyphen_values = true)]
    pub(crate) q: String,
    /// Read revolute joint values in degrees.
    #[arg(long)]
    pub(crate) degrees: bool,
    /// Output format.
    #[arg(long, value_enum, default_value = "text")]
    pub(crate) format: Format,
}

/// The JSON object of a pose, as DESIGN.md fixes it.
pub(crate) fn pose_json(t: &Isometry3<f64>) -> serde_json::Value {
    let m = t.to_homogeneous();
    let rows: Vec<Vec<f64>> = (0..4)
        .map(|r| (0..4).map(|c| m[(r, c)]).collect())
        .collect();
    let q = t.rotation.quaternion();
    let (r, p, y) = t.rotation.euler_angles();
    json!({"matrix": rows, "position": [t.translation.x, t.translation.y, t.translation.z],
           "quaternion": [q.w, q.i, q.j, q.k], "rpy": [r, p, y]})
}

pub(crate) fn run(args: &FkArgs) -> Result<ExitCode> {
    let robot = load_robot(&args.chain)?;
    let chain = &robot.chain;
    let mut q = parse_list(&args.q, "--q")?;
    if args.degrees {
        for (v, j) in q.iter_mut().zip(chain.joints()) {
            if j.kind.is_rotational() {
                *v = v.to_radians();
            }
        }
    }
    let t = chain
        .fk(&q)
        .with_context(|| format!("--q for {}", robot.path.display()))?;
    match args.format {
        Format::Json => println!("{}", serde_json::to_string_pretty(&pose_json(&t))?),
        Format::Text => {
            let m = t.to_homogeneous();
            println!("{} pose in {}:", chain.tip_link(), chain.base_link());
            for r in 0..4 {
                println!(
                    "  [{:>10.6} {:>10.6} {:>10.6} {:>10.6}]",
                    m[(r, 0)],
                    m[(r, 1)],
                    m[(r, 2)],
                    m[(r, 3)]
                );
            }
            let qt = t.rotation.quaternion();
            let (r, p, y) = t.rotation.euler_angles();
            println!(
                "  xyz  {:.6} {:.6} {:.6} m",
                t.translation.x, t.translation.y, t.translation.z
            );
            println!(
                "  quat {:.6} {:.6} {:.6} {:.6} (w x y z)",
                qt.w, qt.i, qt.j, qt.k
            );
            println!(
                "  rpy  {:.6} {:.6} {:.6} rad  ({:.3}° {:.3}° {:.3}°)",
                r,
                p,
                y,
                r.to_degrees(),
                p.to_degrees(),
                y.to_degrees()
            );
        }
    }
    Ok(ExitCode::SUCCESS)
}
