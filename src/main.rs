//! `modik`: inverse kinematics workbench for modular and reconfigurable robots.

use std::process::ExitCode;

use clap::{CommandFactory, Parser, Subcommand};

/// `eprintln!` that never panics: with a closed stderr (`modik … 2>&1 | true`) `eprintln!`
/// panics and finished work would exit with status 101. A line nobody can read is dropped.
macro_rules! stderr_line {
    ($($arg:tt)*) => {{
        use std::io::Write as _;
        let _ = writeln!(std::io::stderr(), $($arg)*);
    }};
}

mod cli;

/// The allocator of the whole process (see the manifest for why).
#[global_allocator]
static ALLOCATOR: mimalloc::MiMalloc = mimalloc::MiMalloc;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_command_definition_is_consistent() {
        // clap's own checks (duplicate flags, conflicts naming unknown args) for every command
        Args::command().debug_assert();
    }
}

/// Inverse kinematics workbench for modular and reconfigurable robots: finds every IK
/// solution of a pose for any URDF serial chain.
#[derive(Debug, Parser)]
#[command(name = "modik", version, about, long_about = None, propagate_version = true)]
struct Args {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Show the serial chain of a robot: joints, axes, limits, link lengths, λ_KC.
    Info(cli::info::InfoArgs),
    /// Forward kinematics: the tip pose for a joint vector.
    Fk(cli::fk::FkArgs),
    /// Every IK solution of a target pose (or of a targets file), as a table, JSON or picture.
    Solve(cli::solve::SolveArgs),
    /// Self-collision (and obstacle) check of one configuration, with the allowed-collision matrix.
    Collide(cli::collide::CollideArgs),
    /// Benchmark the solve modes against the ground-truth cases (recall, precision, speed).
    Bench(cli::bench::BenchArgs),
    /// Export a module assembly (RON) to URDF.
    Assemble(cli::assemble::AssembleArgs),
    /// Every distinct serial assembly an inventory of modules can build, with kinematic classes.
    Enumerate(cli::enumerate::EnumerateArgs),
    /// Choose one IK solution per task point for the least torque, power or energy along
    /// septic trajectories (exact dynamic programme over the points).
    Plan(cli::plan::PlanArgs),
    /// Inverse dynamics of one joint state: the joint torques (RNEA from URDF inertials).
    Torque(cli::torque::TorqueArgs),
    /// Print a shell completion script (bash, zsh, fish, elvish, powershell).
    Completions(cli::shell::CompletionsArgs),
    /// Print the man page of modik or of one command (roff; `modik man solve | man -l -`).
    Man(cli::shell::ManArgs),
    /// Sweep KCs × task points: reach, IK and collision-free counts, ranked; resumable, sharded.
    Sweep(Box<cli::sweep::SweepArgs>),
    /// Merge the output folders of a sharded sweep into the tables of one run.
    SweepMerge(cli::sweep::SweepMergeArgs),
    /// The robot in 3-D: a self-contained HTML viewer (WebGL 2, no network) and/or glTF.
    View(Box<cli::view::ViewArgs>),
}

fn main() -> ExitCode {
    let args = Args::parse();
    let result = match args.command {
        Command::Info(a) => cli::info::run(&a),
        Command::Fk(a) => cli::fk::run(&a),
        Command::Solve(a) => cli::solve::run(&a),
        Command::Collide(a) => cli::collide::run(&a),
        Command::Bench(a) => cli::bench::run(&a),
        Command::Assemble(a) => cli::assemble::run(&a),
        Command::Enumerate(a) => cli::enumerate::run(&a),
        Command::Plan(a) => cli::plan::run(&a),
        Command::Torque(a) => cli::torque::run(&a),
        Command::Completions(a) => cli::shell::completions(&a, Args::command()),
        Command::Man(a) => cli::shell::man(&a, Args::command()),
        Command::Sweep(a) => cli::sweep::run(&a),
        Command::SweepMerge(a) => cli::sweep::run_merge(&a),
        Command::View(a) => cli::view::run(&a),
    };
    match result {
        Ok(code) => code,
        Err(e) if cli::common::is_closed_stdout(&e) => ExitCode::SUCCESS,
        Err(e) => {
            stderr_line!("error: {e:#}");
            ExitCode::from(1)
        }
    }
}
