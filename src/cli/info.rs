//! `modik info`: what the chain of a robot file is.

use std::fmt::Write as _;
use std::process::ExitCode;

use anyhow::Result;
use clap::Args;
use serde_json::json;

use super::common::{ChainArgs, Format, load_robot, print_stdout};
use modik_kinematics::Chain;

/// Arguments of `modik info`.
#[derive(Debug, Args)]
pub(crate) struct InfoArgs {
    #[command(flatten)]
    pub(crate) chain: ChainArgs,
    /// Output format.
    #[arg(long, value_enum, default_value = "text")]
    pub(crate) format: Format,
}

fn info_json(chain: &Chain) -> serde_json::Value {
    let joints: Vec<_> = chain
        .joints()
        .iter()
        .map(|j| {
            json!({"name": j.name, "kind": j.kind.as_str(), "axis": [j.axis.x, j.axis.y, j.axis.z],
                   "lower": j.lower, "upper": j.upper, "child": j.child_link})
        })
        .collect();
    json!({"robot": chain.name(), "base": chain.base_link(), "tip": chain.tip_link(),
           "dof": chain.dof(), "joints": joints, "link_lengths": chain.link_lengths(),
           "lambda_kc": chain.lambda_kc()})
}

/// One row per joint; "link" is the segment from the previous joint origin (the base origin
/// for the first joint) to this joint's origin, the segments λ_KC sums.
fn info_text(chain: &Chain, path: &std::path::Path) -> String {
    let lengths = chain.link_lengths();
    let mut s = String::new();
    // writing to a String cannot fail
    let _ = writeln!(
        s,
        "robot {}  ({})\nchain {} -> {}, {} DOF",
        chain.name(),
        path.display(),
        chain.base_link(),
        chain.tip_link(),
        chain.dof()
    );
    let _ = writeln!(
        s,
        "{:>2}  {:<16} {:<10} {:>24}  {:>19}  {:>8}",
        "#", "joint", "kind", "axis", "limits", "link (m)"
    );
    for (i, j) in chain.joints().iter().enumerate() {
        let limits = if j.kind.is_rotational() {
            format!(
                "[{:.1}°, {:.1}°]",
                j.lower.to_degrees(),
                j.upper.to_degrees()
            )
        } else {
            format!("[{:.3}, {:.3}] m", j.lower, j.upper)
        };
        let _ = writeln!(
            s,
            "{:>2}  {:<16} {:<10} {:>24}  {:>19}  {:>8.4}",
            i + 1,
            j.name,
            j.kind.as_str(),
            format!("({:.3}, {:.3}, {:.3})", j.axis.x, j.axis.y, j.axis.z),
            limits,
            lengths[i]
        );
    }
    let _ = writeln!(
        s,
        "    tip offset {:.4} m;  λ_KC (sum of link lengths) = {:.4} m",
        lengths[chain.dof()],
        chain.lambda_kc()
    );
    s
}

pub(crate) fn run(args: &InfoArgs) -> Result<ExitCode> {
    let robot = load_robot(&args.chain)?;
    let out = match args.format {
        Format::Json => serde_json::to_string_pretty(&info_json(&robot.chain))? + "\n",
        Format::Text => info_text(&robot.chain, &robot.path),
    };
    print_stdout(&out)?;
    Ok(ExitCode::SUCCESS)
}
