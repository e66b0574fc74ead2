//! `modik completions SHELL` and `modik man [COMMAND]`: shell completions (clap_complete)
//! and man pages (clap_mangen) generated from the same clap definitions as the parser, so
//! they never fall behind a flag.

use std::process::ExitCode;

use anyhow::{Result, anyhow};
use clap::Args;
use clap_complete::Shell;

use super::common::print_stdout;

/// Arguments of `modik completions`.
#[derive(Debug, Args)]
pub(crate) struct CompletionsArgs {
    /// The shell: bash (`modik completions bash > ~/.local/share/bash-completion/completions/modik`),
    /// zsh (a `_modik` file on `$fpath`), fish (`~/.config/fish/completions/modik.fish`),
    /// elvish or powershell.
    pub(crate) shell: Shell,
}

/// Arguments of `modik man`.
#[derive(Debug, Args)]
pub(crate) struct ManArgs {
    /// The command whose page to print (`modik man solve` is modik-solve(1)); without it
    /// modik(1). `modik man | man -l -` shows it.
    pub(crate) command: Option<String>,
}

/// Prints the completion script of `args.shell` for `cmd` (the whole `modik` command).
pub(crate) fn completions(args: &CompletionsArgs, mut cmd: clap::Command) -> Result<ExitCode> {
    let mut out = Vec::new();
    clap_complete::generate(args.shell, &mut cmd, "modik", &mut out);
    print_stdout(&String::from_utf8(out)?)?;
    Ok(ExitCode::SUCCESS)
}

/// Prints the man page (roff) of `cmd` or of one of its subcommands.
pub(crate) fn man(args: &ManArgs, cmd: clap::Command) -> Result<ExitCode> {
    let (page, title) = match &args.command {
        None => (cmd, "modik".to_string()),
        Some(name) => {
            let known: Vec<String> = cmd
                .get_subcommands()
                .map(|c| c.get_name().to_string())
                .collect();
            let sub = cmd
                .find_subcommand(name)
                .ok_or_else(|| anyhow!("no command `{name}` (commands: {})", known.join(", ")))?
                .clone();
            // the page's title is modik-COMMAND, as git's are
            (sub, format!("modik-{name}"))
        }
    };
    let mut out = Vec::new();
    clap_mangen::Man::new(page).title(title).render(&mut out)?;
    print_stdout(&String::from_utf8(out)?)?;
    Ok(ExitCode::SUCCESS)
}
