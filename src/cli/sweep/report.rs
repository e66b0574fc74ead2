//! What `modik sweep` and `modik sweep-merge` print and write after the run: the URDFs of
//! the best KCs, the heat map, the viewer page and the summary.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use anyhow::Result;
use modik_io::write::{Output, check_outputs};
use modik_sweep::RunReport;

use super::config::{MergeConfig, SweepConfig};
use super::run::Outcome;
use super::scene;
use crate::cli::common::print_stdout;

/// The outputs of a sweep after its tables: `--export-top` URDFs, `--report`, `--html`, and
/// the summary on stdout.
pub(super) fn emit(config: &SweepConfig, outcome: &Outcome) -> Result<()> {
    let run = &outcome.report;
    let exported = match config.export_top {
        Some(k) if run.manifest.tables => {
            let mut kcs: Vec<u64> = run.top.iter().take(k).map(|r| r.kc).collect();
            if k > kcs.len() {
                // --export-top beyond --top: read the ranks from the table
                kcs = best_kcs(&config.out, k)?;
            }
            config.sweep.export_urdfs(&kcs, &config.out.join("urdf"))?
        }
        _ => Vec::new(),
    };
    if let Some(svg) = &config.report {
        write_heat_map(svg, run)?;
    }
    if let Some(page) = &config.html {
        let top: Vec<_> = run.top.iter().take(scene::MAX_PAGE_KCS).cloned().collect();
        let kcs: Vec<u64> = top.iter().map(|r| r.kc).collect();
        let view = scene::SweepView {
            title: format!("sweep {}", config.out.display()),
            top,
            points: run.top_points.clone(),
            task_points: run.manifest.task_points as u32,
            robots: config.sweep.urdf_texts(&kcs)?,
            task: Some(config.sweep.task().clone()),
            options: config.sweep.options().clone(),
            notes: Vec::new(),
        };
        page.write(modik_scene::html(&scene::sweep_scene(&view)?)?.as_bytes())?;
        stderr_line!("wrote {}", page.path().display());
    }
    print_summary(
        &config.out,
        run,
        &exported,
        outcome.seconds,
        config.report.as_ref().map(ReportFile::path),
    )
}

/// The outputs of a merge after its tables: `--report`, `--html` and the summary.
pub(super) fn emit_merge(config: &MergeConfig, outcome: &Outcome) -> Result<()> {
    let run = &outcome.report;
    if let Some(svg) = &config.report {
        write_heat_map(svg, run)?;
    }
    if let Some(page) = &config.html {
        let view = scene::folder_view(&config.out, &config.shards)?;
        page.write(modik_scene::html(&scene::sweep_scene(&view)?)?.as_bytes())?;
        stderr_line!("wrote {}", page.path().display());
    }
    print_summary(
        &config.out,
        run,
        &[],
        outcome.seconds,
        config.report.as_ref().map(ReportFile::path),
    )
}

/// The best `k` KCs of a finished sweep folder, by rank.
fn best_kcs(out: &Path, k: usize) -> Result<Vec<u64>> {
    let mut rows = modik_sweep::read_kcs(&out.join("kcs.parquet"), true)?;
    rows.sort_by_key(|r| r.rank);
    Ok(rows.into_iter().take(k).map(|r| r.kc).collect())
}

/// Whether `file` names an entry directly in `folder`, compared by path components without
/// `.` (so `sweep1/heat.svg` is in `./sweep1/`).
fn inside_folder(file: &Path, folder: &Path) -> bool {
    use std::path::Component;
    fn parts(p: &Path) -> Vec<Component<'_>> {
        p.components().filter(|c| *c != Component::CurDir).collect()
    }
    file.parent().is_some_and(|p| parts(p) == parts(folder))
}

/// The `--report` heat map or the `--html` page, checked by the output-path rule before any
/// work.
#[derive(Debug)]
pub(crate) enum ReportFile {
    /// Checked now.
    Checked(Output),
    /// Inside the output folder the command is about to create: a new folder holds no
    /// file, so only the name is known to be fine; the rule runs again when it is written
    /// (flag, force).
    InNewFolder(PathBuf, &'static str, bool),
}

impl ReportFile {
    /// Checks `path` (an SVG file; not one of `inputs`) for a command whose output folder
    /// is `out`.
    pub(crate) fn check(path: &Path, out: &Path, force: bool, inputs: &[&Path]) -> Result<Self> {
        if path.extension().is_none_or(|e| e != "svg") {
            anyhow::bail!(
                "--report {}: the heat map is an SVG file (FILE.svg)",
                path.display()
            );
        }
        Self::check_as(path, "--report", out, force, inputs)
    }

    /// Checks `path`, the file of `flag`, for a command whose output folder is `out`.
    pub(crate) fn check_as(
        path: &Path,
        flag: &'static str,
        out: &Path,
        force: bool,
        inputs: &[&Path],
    ) -> Result<Self> {
        if !out.exists() && inside_folder(path, out) {
            return Ok(ReportFile::InNewFolder(path.to_path_buf(), flag, force));
        }
        let file = Output::check(path, flag, force)?;
        check_outputs(&[&file], inputs)?;
        Ok(ReportFile::Checked(file))
    }

    /// The path.
    pub(crate) fn path(&self) -> &Path {
        match self {
            ReportFile::Checked(f) => f.path(),
            ReportFile::InNewFolder(p, _, _) => p,
        }
    }

    /// Writes `bytes` (atomically, by the output-path rule).
    pub(crate) fn write(&self, bytes: &[u8]) -> Result<()> {
        match self {
            ReportFile::Checked(f) => f.write(bytes)?,
            ReportFile::InNewFolder(p, flag, force) => {
                Output::check(p, flag, *force)?.write(bytes)?
            }
        }
        Ok(())
    }
}

fn write_heat_map(file: &ReportFile, outcome: &RunReport) -> Result<()> {
    if !outcome.manifest.tables {
        anyhow::bail!(
            "--report: this is shard {} of {}: draw the heat map after `modik sweep-merge`",
            outcome.manifest.shard.index,
            outcome.manifest.shard.count
        );
    }
    let svg = modik_sweep::heat_map_svg(
        &outcome.top,
        &outcome.top_points,
        outcome.manifest.task_points as u32,
    );
    file.write(svg.as_bytes())
}

fn print_summary(
    out: &Path,
    outcome: &RunReport,
    exported: &[PathBuf],
    seconds: f64,
    report: Option<&Path>,
) -> Result<()> {
    let m = &outcome.manifest;
    let c = &m.counts;
    let mut s = String::new();
    let pct = |a: u64, b: u64| {
        if b == 0 {
            0.0
        } else {
            100.0 * a as f64 / b as f64
        }
    };
    if let Some(st) = &m.search {
        let _ = writeln!(
            s,
            "search: the best {} of {} KCs × {} task points -> {}\n  \
             {} KCs sampled across the stream first; \
             {} partial assemblies visited; pruned {} subtrees ({} KCs) by the prefix bound \
             and {} KCs by their own reach bound; {} KCs stopped at a task point that showed \
             they cannot enter; {} KCs evaluated ({} pairs):",
            st.k,
            m.candidates,
            m.task_points,
            out.display(),
            st.sampled,
            st.nodes,
            st.prefix_pruned_subtrees,
            st.prefix_pruned_kcs,
            st.kc_pruned,
            st.stopped_early,
            st.evaluated,
            c.pairs
        );
    } else if m.tables {
        let _ = writeln!(
            s,
            "sweep: {} KCs × {} task points = {} pairs -> {}",
            c.kcs,
            m.task_points,
            c.pairs,
            out.display()
        );
    } else {
        let _ = writeln!(
            s,
            "sweep shard {} of {}: {} of {} KCs × {} task points -> {} (merge the shards with `modik sweep-merge`)",
            m.shard.index,
            m.shard.count,
            c.kcs,
            m.candidates,
            m.task_points,
            out.display()
        );
    }
    let _ = writeln!(
        s,
        "  beyond reach            {:>12} pairs ({:.1} %)",
        c.reach_rejected,
        pct(c.reach_rejected, c.pairs)
    );
    let _ = writeln!(s, "  through IK              {:>12} pairs", c.ik_solved);
    let _ = writeln!(
        s,
        "  with IK solutions       {:>12} pairs",
        c.with_solutions
    );
    let _ = writeln!(
        s,
        "  with collision-free ones{:>12} pairs",
        c.collision_free
    );
    if let Some(t) = c.torque_ok {
        let _ = writeln!(s, "  within effort limits    {t:>12} pairs");
    }
    let _ = writeln!(s, "  KCs reaching every point{:>12}", c.kcs_reaching_all);
    let t = &m.timings;
    let rate = if t.sweep_seconds > 0.0 {
        (t.kcs_evaluated * m.task_points) as f64 / t.sweep_seconds
    } else {
        0.0
    };
    let _ = writeln!(
        s,
        "IK cache: {} lookups, hit rate {:.1} %; {} KCs evaluated in {:.2} s ({rate:.0} pairs/s); total {seconds:.2} s",
        m.cache.lookups,
        100.0 * m.cache.hit_rate,
        t.kcs_evaluated,
        t.sweep_seconds
    );
    if !outcome.top.is_empty() {
        let torque = c.torque_ok.is_some();
        let _ = writeln!(
            s,
            "\n rank        kc  dof  reached  min free  total free{}   mass kg  modules",
            if torque { "  min torque-ok" } else { "" }
        );
        for r in outcome.top.iter().take(10) {
            let _ = writeln!(
                s,
                "{:>5}  a{:06}  {:>3}  {:>7}  {:>8}  {:>10}{}  {:>8.3}  {}",
                r.rank,
                r.kc,
                r.dof,
                r.points_reached,
                r.min_collision_free,
                r.total_collision_free,
                r.min_torque_ok
                    .map_or_else(String::new, |t| format!("  {t:>13}")),
                r.mass,
                r.modules
            );
        }
        let _ = writeln!(
            s,
            "(all {} in {}/top.csv; ranking {})",
            outcome.top.len(),
            out.display(),
            m.ranking
        );
        class_table(&mut s, &outcome.top);
    }
    if !exported.is_empty() {
        let _ = writeln!(
            s,
            "URDFs of the best {}: {}/urdf/",
            exported.len(),
            out.display()
        );
    }
    if let Some(r) = report {
        let _ = writeln!(s, "heat map: {}", r.display());
    }
    print_stdout(&s)
}

/// The top rows by kinematic class, in the order of each class's best rank: assemblies of
/// one class are the same KC (the same joint axes and link geometry, e.g. two clockings of
/// a symmetric module), so a top list of copies reads as the few KCs it is.
fn class_table(s: &mut String, top: &[modik_sweep::KcRow]) {
    let mut classes: Vec<(&str, Vec<&modik_sweep::KcRow>)> = Vec::new();
    for r in top {
        match classes.iter_mut().find(|(c, _)| *c == r.class) {
            Some((_, rows)) => rows.push(r),
            None => classes.push((&r.class, vec![r])),
        }
    }
    if classes.len() == top.len() {
        return;
    }
    let _ = writeln!(
        s,
        "\nby kinematic class ({} classes in the top {}; assemblies of one class are the same KC):\n \
         best rank  class            in top  assemblies",
        classes.len(),
        top.len()
    );
    for (class, rows) in &classes {
        let names: Vec<String> = rows
            .iter()
            .take(6)
            .map(|r| format!("a{:06}", r.kc))
            .collect();
        let more = if rows.len() > 6 { " ..." } else { "" };
        let _ = writeln!(
            s,
            "{:>10}  {class:<15}  {:>6}  {}{more}",
            rows[0].rank,
            rows.len(),
            names.join(" ")
        );
    }
}
