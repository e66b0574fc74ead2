//! `modik info`: what the chain of a robot file is.

use std::fmt::Write as _;
use std::process::ExitCode;

use anyhow::Result;
use clap::Args;
use serde_json::json;

use super::common::{ChainArgs, Format, fixed, load_robot, print_stdout};
use modik_analytic::Analytic;
use modik_kinematics::Chain;

/// Lock value for the one-lock classification of redundant chains: generic (0 often makes
/// two axes line up, which is a different, special family), clamped into the limits.
const GENERIC_LOCK: f64 = 0.5;

/// For a 7-DOF chain, the family with each joint locked at a generic value.
fn one_lock_families(chain: &Chain) -> Vec<(String, Option<String>)> {
    if chain.dof() != 7 {
        return Vec::new();
    }
    chain
        .joints()
        .iter()
        .enumerate()
        .map(|(i, j)| {
            let v = GENERIC_LOCK.clamp(j.lower, j.upper);
            let family = Analytic::try_new(chain, &[(i, v)]).map(|a| a.name());
            (j.name.clone(), family)
        })
        .collect()
}

/// Arguments of `modik info`.
#[derive(Debug, Args)]
pub(crate) struct InfoArgs {
    #[command(flatten)]
    pub(crate) chain: ChainArgs,
    /// Output format (text, on a terminal and on a pipe alike).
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
    let analytic = match Analytic::new(chain, &[]) {
        Ok(a) => json!({"family": a.name(), "reversed": a.reversed(),
                        "description": a.describe()}),
        Err(e) => json!({"family": null, "reason": e.to_string()}),
    };
    let locked: Vec<_> = one_lock_families(chain)
        .into_iter()
        .map(|(joint, family)| json!({"joint": joint, "lock": GENERIC_LOCK, "family": family}))
        .collect();
    json!({"robot": chain.name(), "base": chain.base_link(), "tip": chain.tip_link(),
           "dof": chain.dof(), "joints": joints, "link_lengths": chain.link_lengths(),
           "lambda_kc": chain.lambda_kc(), "analytic": analytic, "analytic_one_lock": locked})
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
    // every cell first, then the widths: a long joint name widens its column instead of
    // pushing the rest of its row out of line
    let rows: Vec<[String; 6]> = chain
        .joints()
        .iter()
        .enumerate()
        .map(|(i, j)| {
            let limits = if j.kind.is_rotational() {
                format!(
                    "[{}°, {}°]",
                    fixed(j.lower.to_degrees(), 1),
                    fixed(j.upper.to_degrees(), 1)
                )
            } else {
                format!("[{}, {}] m", fixed(j.lower, 3), fixed(j.upper, 3))
            };
            [
                (i + 1).to_string(),
                j.name.clone(),
                j.kind.as_str().to_string(),
                format!(
                    "({}, {}, {})",
                    fixed(j.axis.x, 3),
                    fixed(j.axis.y, 3),
                    fixed(j.axis.z, 3)
                ),
                limits,
                fixed(lengths[i], 4),
            ]
        })
        .collect();
    let header = ["#", "joint", "kind", "axis", "limits", "link (m)"];
    let width = |c: usize| {
        rows.iter()
            .map(|r| r[c].chars().count())
            .chain([header[c].chars().count()])
            .max()
            .unwrap_or(0)
    };
    let w: Vec<usize> = (0..header.len()).map(width).collect();
    let line = |cells: [&str; 6]| {
        format!(
            "{:>w0$}  {:<w1$}  {:<w2$}  {:>w3$}  {:>w4$}  {:>w5$}",
            cells[0],
            cells[1],
            cells[2],
            cells[3],
            cells[4],
            cells[5],
            w0 = w[0],
            w1 = w[1],
            w2 = w[2],
            w3 = w[3],
            w4 = w[4],
            w5 = w[5]
        )
    };
    let _ = writeln!(s, "{}", line(header));
    for r in &rows {
        let _ = writeln!(s, "{}", line([&r[0], &r[1], &r[2], &r[3], &r[4], &r[5]]));
    }
    let _ = writeln!(
        s,
        "    tip offset {} m;  λ_KC (sum of link lengths) = {} m",
        fixed(lengths[chain.dof()], 4),
        fixed(chain.lambda_kc(), 4)
    );
    let _ = match Analytic::new(chain, &[]) {
        Ok(a) => writeln!(s, "analytic IK: {}", a.describe()),
        Err(e) => writeln!(s, "analytic IK: none ({e}); solve uses the numeric path"),
    };
    let locked = one_lock_families(chain);
    if !locked.is_empty() {
        let list: Vec<String> = locked
            .iter()
            .map(|(joint, family)| format!("{joint}: {}", family.as_deref().unwrap_or("none")))
            .collect();
        let _ = writeln!(
            s,
            "analytic IK with one joint locked (at {GENERIC_LOCK} rad): {}",
            list.join(", ")
        );
    }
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
