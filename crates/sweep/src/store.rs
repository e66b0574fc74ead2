//! The output folder: `sweep.json` (what the sweep is), `parts/` (one pair of Parquet files
//! per chunk, each written by temp file + rename), and the final tables assembled from the
//! parts — by a single-shard run, or by [`merge`] from the folders of every shard.

use std::collections::{BTreeMap, HashSet};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::Instant;

use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::candidates::{self, CandidateSource, Item, Stream};
use crate::error::{Error, Result, io};
use crate::evaluate::Evaluator;
use crate::manifest::{self, CacheStats, Manifest, StageCounts, Timings};
use crate::rank::{RankCounter, Ranked, Ranking};
use crate::table::{
    self, KcRow, PointRow, TableWriter, kcs_batch, kcs_schema, points_batch, points_schema,
    read_batches, read_kcs,
};
use crate::{Progress, Shard, Sweep};

const SWEEP_FILE: &str = "sweep.json";
const MANIFEST_FILE: &str = "manifest.json";
const PARTS: &str = "parts";

/// `sweep.json`: what a folder's part files belong to.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
struct SweepFile {
    format: String,
    fingerprint: BTreeMap<String, String>,
    shard: Shard,
    chunk_size: u64,
    task_points: u64,
    ranking: Ranking,
    top: usize,
}

/// What [`Sweep::run`] or [`merge`] did.
#[derive(Debug, Clone)]
pub struct RunReport {
    /// The manifest written (also `manifest.json`).
    pub manifest: Manifest,
    /// KCs evaluated by this call (resumed chunks are not evaluated again).
    pub evaluated: u64,
    /// The best KCs (`top` of them, rank order), when the final tables were written.
    pub top: Vec<KcRow>,
    /// The rows of `points.parquet` of those KCs (KC rank order, then point).
    pub top_points: Vec<PointRow>,
}

fn fingerprint(sweep: &Sweep) -> BTreeMap<String, String> {
    let o = &sweep.options;
    let mut f = BTreeMap::new();
    f.insert("format".into(), manifest::FORMAT.into());
    f.insert(
        "modik-sweep version".into(),
        env!("CARGO_PKG_VERSION").into(),
    );
    for i in &sweep.inputs {
        f.insert(
            format!("input {} {}", i.role, i.path.display()),
            format!("sha256 {}", i.sha256),
        );
    }
    // the typed inputs too: a library caller may give no files
    let task = serde_json::to_vec(&sweep.task).unwrap_or_default();
    f.insert(
        "task content".into(),
        format!("sha256 {}", manifest::sha256_hex(&task)),
    );
    let candidates = match &sweep.candidates {
        CandidateSource::Catalog {
            catalog,
            inventory,
            rules,
            limit,
            ..
        } => format!(
            "catalog `{}`, inventory {:?}, rules {:?}, limit {:?}",
            catalog.name(),
            inventory.counts,
            rules,
            limit
        ),
        CandidateSource::Robots(r) => r
            .iter()
            .map(|r| {
                format!(
                    "{} sha256 {}",
                    r.path.display(),
                    manifest::sha256_hex(r.urdf_text.as_bytes())
                )
            })
            .collect::<Vec<_>>()
            .join(", "),
    };
    f.insert("candidates".into(), candidates);
    f.insert("seed".into(), o.seed.to_string());
    let mut solve = o.solve.clone();
    solve.seed = 0;
    f.insert(
        "solve options".into(),
        serde_json::to_string(&solve).unwrap_or_default(),
    );
    f.insert(
        "collision".into(),
        serde_json::to_string(&o.collision).unwrap_or_default(),
    );
    f.insert("chunk size".into(), o.chunk_size.to_string());
    f.insert("ranking".into(), o.ranking.to_string());
    f.insert(
        "deterministic timings".into(),
        o.deterministic_timings.to_string(),
    );
    f
}

fn differences(old: &BTreeMap<String, String>, new: &BTreeMap<String, String>) -> Vec<String> {
    let keys: std::collections::BTreeSet<&String> = old.keys().chain(new.keys()).collect();
    keys.into_iter()
        .filter(|k| old.get(*k) != new.get(*k))
        .map(|k| {
            let show = |v: Option<&String>| v.map_or_else(|| "(none)".to_string(), Clone::clone);
            format!("{k}: was {}, now {}", show(old.get(k)), show(new.get(k)))
        })
        .collect()
}

/// tempfile creates 0600 files; the tables are ordinary files others (a Slurm job's other
/// user, DuckDB in a container) read.
pub(crate) fn readable_by_all(file: &std::fs::File) {
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        let _ = file.set_permissions(std::fs::Permissions::from_mode(0o644));
    }
}

/// Writes `bytes` to `path` by temp file + rename.
pub(crate) fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    let name = path
        .file_name()
        .map_or_else(String::new, |n| n.to_string_lossy().into_owned());
    let mut tmp = tempfile::Builder::new()
        .prefix(&format!(".{name}."))
        .suffix(".tmp")
        .tempfile_in(dir)
        .map_err(io("cannot create a file in", dir))?;
    tmp.write_all(bytes).map_err(io("cannot write", path))?;
    readable_by_all(tmp.as_file());
    tmp.as_file().sync_all().map_err(io("cannot write", path))?;
    tmp.persist(path).map_err(|e| Error::Io {
        what: "cannot write",
        path: path.to_path_buf(),
        source: e.error,
    })?;
    Ok(())
}

fn write_json<T: Serialize>(path: &Path, value: &T) -> Result<()> {
    let mut text = serde_json::to_string_pretty(value).map_err(|source| Error::Json {
        path: path.to_path_buf(),
        source,
    })?;
    text.push('\n');
    write_atomic(path, text.as_bytes())
}

fn read_json<T: for<'de> Deserialize<'de>>(path: &Path) -> Result<T> {
    let text = std::fs::read_to_string(path).map_err(io("cannot read", path))?;
    serde_json::from_str(&text).map_err(|source| Error::Json {
        path: path.to_path_buf(),
        source,
    })
}

/// Removes the temporary files a killed run left (never a finished file).
fn remove_stale_temporaries(dir: &Path) -> Result<()> {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return Ok(());
    };
    for e in entries.flatten() {
        let name = e.file_name();
        let name = name.to_string_lossy();
        if name.starts_with('.') && name.ends_with(".tmp") {
            std::fs::remove_file(e.path()).map_err(io("cannot remove", e.path()))?;
        }
    }
    Ok(())
}

fn is_empty_dir(dir: &Path) -> Result<bool> {
    Ok(std::fs::read_dir(dir)
        .map_err(io("cannot read", dir))?
        .next()
        .is_none())
}

/// Creates or checks the output folder; returns whether it was resumed.
fn prepare(out: &Path, resume: bool, file: &SweepFile) -> Result<()> {
    if out.exists() && !out.is_dir() {
        return Err(Error::Invalid(format!(
            "{} exists and is not a folder",
            out.display()
        )));
    }
    if out.exists() && !is_empty_dir(out)? {
        if !resume {
            return Err(Error::NotEmpty {
                dir: out.to_path_buf(),
            });
        }
        let path = out.join(SWEEP_FILE);
        if !path.exists() {
            return Err(Error::Invalid(format!(
                "{} is not a sweep folder (it has no {SWEEP_FILE}): cannot resume there",
                out.display()
            )));
        }
        let old: SweepFile = read_json(&path)?;
        let mut diffs = differences(&old.fingerprint, &file.fingerprint);
        if old.shard != file.shard {
            diffs.push(format!(
                "shard: was {} of {}, now {} of {}",
                old.shard.index, old.shard.count, file.shard.index, file.shard.count
            ));
        }
        if old.top != file.top {
            // top.csv only: no part file depends on it
            write_json(&path, file)?;
        }
        if !diffs.is_empty() {
            return Err(Error::DifferentSweep {
                dir: out.to_path_buf(),
                differences: diffs,
            });
        }
        return Ok(());
    }
    std::fs::create_dir_all(out).map_err(io("cannot create", out))?;
    write_json(&out.join(SWEEP_FILE), file)
}

fn part_path(dir: &Path, kind: &str, chunk: u64) -> PathBuf {
    dir.join(PARTS).join(format!("{kind}-{chunk:08}.parquet"))
}

fn chunk_done(dir: &Path, chunk: u64) -> bool {
    // kcs is renamed into place after points: its presence means the chunk is whole
    part_path(dir, "kcs", chunk).exists() && part_path(dir, "points", chunk).exists()
}

/// The chunks of the stream this shard still has to run; counts the stream as it goes.
struct Chunks<'a> {
    stream: std::iter::Peekable<Stream<'a>>,
    chunk_size: u64,
    shard: Shard,
    out: &'a Path,
    total: &'a AtomicU64,
    progress: &'a dyn Progress,
}

impl Iterator for Chunks<'_> {
    type Item = (u64, Vec<(u64, Item)>);

    fn next(&mut self) -> Option<Self::Item> {
        loop {
            let &(kc, _) = self.stream.peek()?;
            let chunk = (kc - 1) / self.chunk_size;
            let mine = chunk % self.shard.count == self.shard.index;
            let todo = mine && !chunk_done(self.out, chunk);
            let mut items = Vec::new();
            let mut n = 0;
            while let Some((kc, _)) = self.stream.peek() {
                if (kc - 1) / self.chunk_size != chunk {
                    break;
                }
                let (kc, item) = self.stream.next().expect("peeked");
                n += 1;
                self.total.store(kc, Ordering::Relaxed);
                if todo {
                    items.push((kc, item));
                }
            }
            if todo {
                return Some((chunk, items));
            }
            if mine {
                self.progress.advance(n);
            }
        }
    }
}

fn candidate_name(source: &CandidateSource, item: &Item) -> String {
    match (source, item) {
        (CandidateSource::Catalog { catalog, .. }, Item::Catalog(c)) => {
            c.module_names(catalog).join(" ")
        }
        (CandidateSource::Robots(r), Item::Robot(i)) => r[*i].path.display().to_string(),
        _ => String::new(),
    }
}

fn write_chunk(out: &Path, chunk: u64, results: &[(KcRow, Vec<PointRow>)]) -> Result<()> {
    let points: Vec<PointRow> = results
        .iter()
        .flat_map(|(_, p)| p.iter().cloned())
        .collect();
    let kcs: Vec<KcRow> = results.iter().map(|(k, _)| k.clone()).collect();
    table::write_table(&part_path(out, "points", chunk), &points_batch(&points)?)?;
    table::write_table(&part_path(out, "kcs", chunk), &kcs_batch(&kcs, false)?)
}

fn owned_kcs(total: u64, chunk_size: u64, shard: Shard) -> u64 {
    let chunks = total.div_ceil(chunk_size);
    (0..chunks)
        .filter(|c| c % shard.count == shard.index)
        .map(|c| (total - c * chunk_size).min(chunk_size))
        .sum()
}

pub(crate) fn run(
    sweep: &Sweep,
    out: &Path,
    resume: bool,
    progress: &dyn Progress,
) -> Result<RunReport> {
    let o = &sweep.options;
    let file = SweepFile {
        format: manifest::FORMAT.into(),
        fingerprint: fingerprint(sweep),
        shard: o.shard,
        chunk_size: o.chunk_size,
        task_points: sweep.task.points.len() as u64,
        ranking: o.ranking.clone(),
        top: o.top,
    };
    prepare(out, resume, &file)?;
    let parts = out.join(PARTS);
    std::fs::create_dir_all(&parts).map_err(io("cannot create", &parts))?;
    remove_stale_temporaries(&parts)?;
    remove_stale_temporaries(out)?;

    let known = match &sweep.candidates {
        CandidateSource::Robots(r) => Some(r.len() as u64),
        CandidateSource::Catalog { limit, .. } => *limit,
    };
    progress.total(known.map(|t| owned_kcs(t, o.chunk_size, o.shard)));
    let evaluator = Evaluator::new(&sweep.task, o);
    let total = AtomicU64::new(0);
    let evaluated = AtomicU64::new(0);
    let start = Instant::now();
    let chunks = Chunks {
        stream: Stream::new(&sweep.candidates)?.peekable(),
        chunk_size: o.chunk_size,
        shard: o.shard,
        out,
        total: &total,
        progress,
    };
    chunks
        .par_bridge()
        .try_for_each(|(chunk, items)| -> Result<()> {
            let results = items
                .par_iter()
                .map(|(kc, item)| {
                    let wrap = |e: Error| Error::Candidate {
                        kc: *kc,
                        name: candidate_name(&sweep.candidates, item),
                        source: Box::new(e),
                    };
                    let built = candidates::build(&sweep.candidates, *kc, item).map_err(wrap)?;
                    let rows = evaluator.evaluate(*kc, &built).map_err(wrap)?;
                    progress.advance(1);
                    Ok(rows)
                })
                .collect::<Result<Vec<_>>>()?;
            write_chunk(out, chunk, &results)?;
            evaluated.fetch_add(items.len() as u64, Ordering::Relaxed);
            Ok(())
        })?;
    let sweep_seconds = start.elapsed().as_secs_f64();
    let total = total.load(Ordering::Relaxed);
    let c = &evaluator.counters;
    let cache = CacheStats::new(
        c.lookups.load(Ordering::Relaxed),
        c.misses.load(Ordering::Relaxed),
        c.fk_rejected.load(Ordering::Relaxed),
    );
    let mut manifest = Manifest {
        format: manifest::FORMAT.into(),
        version: env!("CARGO_PKG_VERSION").into(),
        inputs: sweep.inputs.clone(),
        fingerprint: file.fingerprint.clone(),
        options: serde_json::to_value(o).unwrap_or_default(),
        seed: o.seed,
        shard: o.shard,
        merged: Vec::new(),
        candidates: total,
        task_points: file.task_points,
        chunks: total.div_ceil(o.chunk_size),
        tables: o.shard.count == 1,
        counts: StageCounts::default(),
        cache,
        timings: Timings {
            sweep_seconds,
            kcs_evaluated: evaluated.load(Ordering::Relaxed),
            assemble_seconds: 0.0,
        },
        ranking: o.ranking.to_string(),
    };
    let evaluated = manifest.timings.kcs_evaluated;
    if o.shard.count == 1 {
        let start = Instant::now();
        let a = assemble(out, &[out.to_path_buf()], &file, total)?;
        manifest.counts = a.counts;
        manifest.timings.assemble_seconds = start.elapsed().as_secs_f64();
        write_json(&out.join(MANIFEST_FILE), &manifest)?;
        Ok(RunReport {
            manifest,
            evaluated,
            top: a.top,
            top_points: a.top_points,
        })
    } else {
        manifest.counts = shard_counts(out, &file, total)?;
        write_json(&out.join(MANIFEST_FILE), &manifest)?;
        Ok(RunReport {
            manifest,
            evaluated,
            top: Vec::new(),
            top_points: Vec::new(),
        })
    }
}

/// Stage counts of one shard's own parts.
fn shard_counts(dir: &Path, file: &SweepFile, total: u64) -> Result<StageCounts> {
    let mut counts = StageCounts::default();
    for chunk in
        (0..total.div_ceil(file.chunk_size)).filter(|c| c % file.shard.count == file.shard.index)
    {
        for r in table::read_points(&part_path(dir, "points", chunk))? {
            count_point(&mut counts, &r);
        }
        for k in read_kcs(&part_path(dir, "kcs", chunk), false)? {
            counts.kcs += 1;
            counts.kcs_reaching_all += u64::from(u64::from(k.points_reached) == file.task_points);
        }
    }
    Ok(counts)
}

fn count_point(c: &mut StageCounts, r: &PointRow) {
    c.pairs += 1;
    c.reach_rejected += u64::from(!r.reach_ok);
    c.ik_solved += u64::from(r.reach_ok);
    c.with_solutions += u64::from(r.solutions > 0);
    c.collision_free += u64::from(r.collision_free > 0);
    if let Some(t) = r.torque_ok {
        *c.torque_ok.get_or_insert(0) += u64::from(t > 0);
    }
}

struct Assembled {
    counts: StageCounts,
    top: Vec<KcRow>,
    top_points: Vec<PointRow>,
}

/// The final tables of a sweep of `total` KCs from the part files in `dirs` (shard `i`'s
/// folder at index `i`): the same bytes whatever the shard layout, since the parts are.
fn assemble(out: &Path, dirs: &[PathBuf], file: &SweepFile, total: u64) -> Result<Assembled> {
    let count = dirs.len() as u64;
    let chunks = total.div_ceil(file.chunk_size);
    let part = |kind: &str, c: u64| part_path(&dirs[(c % count) as usize], kind, c);
    for c in 0..chunks {
        if !chunk_done(&dirs[(c % count) as usize], c) {
            let first = c * file.chunk_size + 1;
            let last = ((c + 1) * file.chunk_size).min(total);
            return Err(Error::Merge(format!(
                "chunk {c} (KCs {first}–{last}) of shard {} is missing from {}: that shard did not finish (run it again with --resume)",
                c % count,
                dirs[(c % count) as usize].display()
            )));
        }
    }
    // The ranking in memory bounded by the number of distinct ranking keys, not of KCs (a
    // billion KCs share a few thousand keys): pass 1 counts the KCs of each key, so a KC's
    // rank is the number of KCs with a better key, plus those with its key and a smaller id
    // (pass 2 meets them first: it reads the parts in id order), plus 1.
    let mut ranks = RankCounter::new(&file.ranking);
    for c in 0..chunks {
        let path = part("kcs", c);
        let rows = read_kcs(&path, false)?;
        let first = c * file.chunk_size + 1;
        let expected = ((c + 1) * file.chunk_size).min(total) - first + 1;
        if rows.len() as u64 != expected
            || rows
                .iter()
                .enumerate()
                .any(|(i, r)| r.kc != first + i as u64)
        {
            return Err(Error::BadTable {
                path,
                reason: format!("expected KCs {first}–{}", first + expected - 1),
            });
        }
        for r in &rows {
            ranks.count(&Ranked::of(r));
        }
    }
    ranks.settle();

    let mut counts = StageCounts::default();
    let mut top = Vec::new();
    let mut w = TableWriter::create(&out.join("kcs.parquet"), kcs_schema(true))?;
    for c in 0..chunks {
        let mut rows = read_kcs(&part("kcs", c), false)?;
        for r in &mut rows {
            r.rank = ranks.next_rank(&Ranked::of(r));
            counts.kcs += 1;
            counts.kcs_reaching_all += u64::from(u64::from(r.points_reached) == file.task_points);
        }
        top.extend(rows.iter().filter(|r| r.rank <= file.top as u64).cloned());
        w.write(&kcs_batch(&rows, true)?)?;
    }
    w.finish()?;
    let top_kcs: HashSet<u64> = top.iter().map(|r| r.kc).collect();

    let mut top_points = Vec::new();
    let mut w = TableWriter::create(&out.join("points.parquet"), points_schema())?;
    for c in 0..chunks {
        let path = part("points", c);
        let batches = read_batches(&path, &points_schema())?;
        let rows = table::read_points(&path)?;
        let kcs_in_chunk = ((c + 1) * file.chunk_size).min(total) - c * file.chunk_size;
        if rows.len() as u64 != kcs_in_chunk * file.task_points {
            return Err(Error::BadTable {
                path,
                reason: format!("expected {} rows", kcs_in_chunk * file.task_points),
            });
        }
        for r in &rows {
            count_point(&mut counts, r);
        }
        top_points.extend(rows.into_iter().filter(|r| top_kcs.contains(&r.kc)));
        for b in &batches {
            w.write(b)?;
        }
    }
    w.finish()?;
    top.sort_by_key(|r| r.rank);
    let order: BTreeMap<u64, u64> = top.iter().map(|r| (r.kc, r.rank)).collect();
    top_points.sort_by_key(|r| (order[&r.kc], r.point));
    write_atomic(&out.join("top.csv"), top_csv(&top).as_bytes())?;
    Ok(Assembled {
        counts,
        top,
        top_points,
    })
}

fn csv_field(s: &str) -> String {
    if s.contains([',', '"', '\n']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}

fn top_csv(rows: &[KcRow]) -> String {
    let mut s = String::from(
        "rank,kc,modules,clockings,dof,class,points_reached,min_collision_free,total_collision_free,mass,min_torque_ok\n",
    );
    for r in rows {
        s.push_str(&format!(
            "{},{},{},{},{},{},{},{},{},{},{}\n",
            r.rank,
            r.kc,
            csv_field(&r.modules),
            csv_field(&r.clockings),
            r.dof,
            csv_field(&r.class),
            r.points_reached,
            r.min_collision_free,
            r.total_collision_free,
            r.mass,
            r.min_torque_ok.map_or_else(String::new, |t| t.to_string())
        ));
    }
    s
}

/// Assembles the tables of a sharded sweep into `out` from the shard folders (each written
/// by [`Sweep::run`] with one shard of the same sweep, run to the end). Checks that the
/// folders belong to one sweep (same fingerprint), that every shard is there once and
/// finished; the tables are byte-identical to a single-process run's apart from `seconds`.
pub fn merge(out: &Path, shard_dirs: &[PathBuf]) -> Result<RunReport> {
    let start = Instant::now();
    let Some(first_dir) = shard_dirs.first() else {
        return Err(Error::Merge("no shard folder given".into()));
    };
    let mut shards: Vec<(SweepFile, Manifest, PathBuf)> = Vec::new();
    for dir in shard_dirs {
        let sf = dir.join(SWEEP_FILE);
        if !sf.exists() {
            return Err(Error::Merge(format!(
                "{} is not a sweep folder (no {SWEEP_FILE})",
                dir.display()
            )));
        }
        let file: SweepFile = read_json(&sf)?;
        let mf = dir.join(MANIFEST_FILE);
        if !mf.exists() {
            return Err(Error::Merge(format!(
                "shard {} of {} in {} has not finished (no {MANIFEST_FILE}): run it again with --resume",
                file.shard.index,
                file.shard.count,
                dir.display()
            )));
        }
        let manifest: Manifest = read_json(&mf)?;
        shards.push((file, manifest, dir.clone()));
    }
    let (f0, m0, _) = &shards[0];
    for (f, m, dir) in &shards[1..] {
        let diffs = differences(&f0.fingerprint, &f.fingerprint);
        if !diffs.is_empty() {
            return Err(Error::Merge(format!(
                "{} and {} are shards of different sweeps: {}",
                first_dir.display(),
                dir.display(),
                diffs.join("; ")
            )));
        }
        if f.shard.count != f0.shard.count || m.candidates != m0.candidates {
            return Err(Error::Merge(format!(
                "{} ({} shards, {} candidates) and {} ({} shards, {} candidates) do not fit together",
                first_dir.display(),
                f0.shard.count,
                m0.candidates,
                dir.display(),
                f.shard.count,
                m.candidates
            )));
        }
    }
    let count = f0.shard.count;
    let mut by_index: Vec<Option<PathBuf>> = vec![None; usize::try_from(count).unwrap_or(0)];
    for (f, _, dir) in &shards {
        let slot = &mut by_index[f.shard.index as usize];
        if let Some(other) = slot {
            return Err(Error::Merge(format!(
                "shard {} is given twice: {} and {}",
                f.shard.index,
                other.display(),
                dir.display()
            )));
        }
        *slot = Some(dir.clone());
    }
    let missing: Vec<String> = by_index
        .iter()
        .enumerate()
        .filter(|(_, d)| d.is_none())
        .map(|(i, _)| i.to_string())
        .collect();
    if !missing.is_empty() {
        return Err(Error::Merge(format!(
            "the sweep has {count} shards; missing shard {} (give every shard's folder)",
            missing.join(", ")
        )));
    }
    let dirs: Vec<PathBuf> = by_index.into_iter().flatten().collect();
    let mut file = f0.clone();
    file.shard = Shard::default();
    if out.exists() && (!out.is_dir() || !is_empty_dir(out)?) {
        return Err(Error::NotEmpty {
            dir: out.to_path_buf(),
        });
    }
    std::fs::create_dir_all(out).map_err(io("cannot create", out))?;
    write_json(&out.join(SWEEP_FILE), &file)?;
    let total = m0.candidates;
    let a = assemble(out, &dirs, &file, total)?;
    let sum = |f: fn(&Manifest) -> u64| shards.iter().map(|(_, m, _)| f(m)).sum::<u64>();
    let manifest = Manifest {
        format: manifest::FORMAT.into(),
        version: env!("CARGO_PKG_VERSION").into(),
        inputs: m0.inputs.clone(),
        fingerprint: file.fingerprint.clone(),
        options: m0.options.clone(),
        seed: m0.seed,
        shard: Shard::default(),
        merged: dirs.clone(),
        candidates: total,
        task_points: file.task_points,
        chunks: total.div_ceil(file.chunk_size),
        tables: true,
        counts: a.counts,
        cache: CacheStats::new(
            sum(|m| m.cache.lookups),
            sum(|m| m.cache.misses),
            sum(|m| m.cache.fk_rejected),
        ),
        timings: Timings {
            sweep_seconds: shards.iter().map(|(_, m, _)| m.timings.sweep_seconds).sum(),
            kcs_evaluated: sum(|m| m.timings.kcs_evaluated),
            assemble_seconds: start.elapsed().as_secs_f64(),
        },
        ranking: file.ranking.to_string(),
    };
    write_json(&out.join(MANIFEST_FILE), &manifest)?;
    Ok(RunReport {
        manifest,
        evaluated: 0,
        top: a.top,
        top_points: a.top_points,
    })
}
