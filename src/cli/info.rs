//! `modik info`: what the chain of a robot file is.

use std::process::ExitCode;

use anyhow::Result;
use clap::Args;
use serde_json::json;

use super::common::{ChainArgs, Format, load_robot};

/// Arguments of `modik info`.
#[derive(Debug, Args)]
pub(crate) struct InfoArgs {
    #[command(flatten)]
    pub(crate) chain: ChainArgs,
    /// Output format.
    #[arg(long, value_enum, default_value = "text")]
    pub(crate) format: Format,
}

pub(crate) fn run(args: &InfoArgs) -> Result<ExitCode> {
    let robot = load_robot(&args.chain)?;
    let chain = &robot.chain;
    let lengths = chain.link_lengths();
    match args.format {
        Format::Json => {
            let joints: Vec<_> = chain
                .joints()
                .iter()
                .map(|j| {
                    json!({"name": j.name, "kind": j.kind.as_str(), "axis": [j.axis.x, j.axis.y, j.axis.z],
                           "lower": j.lower, "upper": j.upper, "child": j.child_link})
                })
                .collect();
            let v = json!({"robot": chain.name(), "base": chain.base_link(), "tip": chain.tip_link(),
                           "dof": chain.dof(), "joints": joints, "link_lengths": lengths,
                           "lambda_kc": chain.lambda_kc()});
            println!("{}", serde_json::to_string_pretty(&v)?);
        }
        Format::Text => {
            println!(
                "robot {}  ({})\nchain {} -> {}, {} DOF",
                chain.name(),
                robot.path.display(),
                chain.base_link(),
                chain.tip_link(),
                chain.dof()
            );
            println!(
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
                println!(
                    "{:>2}  {:<16} {:<10} {:>24}  {:>19}  {:>8.4}",
                    i + 1,
                    j.name,
                    j.kind.as_str(),
                    format!("({:.3}, {:.3}, {:.3})", j.axis.x, j.axis.y, j.axis.z),
                    limits,
                    lengths[i]
                );
            }
            println!(
                "    tip offset {:.4} m;  λ_KC (sum of link lengths) = {:.4} m",
                lengths[chain.dof()],
                chain.lambda_kc()
            );
        }
    }
    Ok(ExitCode::SUCCESS)
}
