//! The sweep's run loop: the candidate stream in chunks, evaluated in parallel, each chunk
//! stored as it finishes, and the output folder it fills: `sweep.json` (what the sweep is),
//! `parts/` (one pair of Parquet files per chunk, each written by temp file + rename), and
//! the final tables assembled from the parts — by a single-shard run, or by [`merge`] from
//! the folders of every shard.

use std::collections::{BTreeMap, HashSet};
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
use crate::{Progress, Shard, Sweep, Task};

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

impl SweepFile {
    /// The `sweep.json` of `sweep` run as `shard`.
    fn of(sweep: &Sweep, shard: Shard) -> Result<SweepFile> {
        let o = &sweep.options;
        Ok(SweepFile {
            format: manifest::FORMAT.into(),
            fingerprint: fingerprint(sweep)?,
            shard,
            chunk_size: o.chunk_size,
            task_points: sweep.task.points.len() as u64,
            ranking: o.ranking.clone(),
            top: o.top,
        })
    }

    /// Reads and checks a `sweep.json`: every count in range before anything is sized by it.
    fn read(path: &Path) -> Result<SweepFile> {
        let file: SweepFile = read_json(path)?;
        let bad = |reason: String| Error::BadTable {
            path: path.to_path_buf(),
            reason,
        };
        if file.format != manifest::FORMAT {
            return Err(bad(format!(
                "format `{}`, this modik reads `{}`",
                file.format,
                manifest::FORMAT
            )));
        }
        let s = file.shard;
        if !(1..=crate::MAX_SHARD_COUNT).contains(&s.count) || s.index >= s.count {
            return Err(bad(format!(
                "shard {} of {}: the count must be from 1 to {} and the index below it",
                s.index,
                s.count,
                crate::MAX_SHARD_COUNT
            )));
        }
        if !(1..=crate::MAX_CHUNK_SIZE).contains(&file.chunk_size) {
            return Err(bad(format!(
                "chunk size {} is not from 1 to {}",
                file.chunk_size,
                crate::MAX_CHUNK_SIZE
            )));
        }
        if file.task_points == 0 || file.task_points > u64::from(u32::MAX) {
            return Err(bad(format!(
                "{} task points: expected 1 to {}",
                file.task_points,
                u32::MAX
            )));
        }
        Ok(file)
    }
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

/// The manifest's `task content` fingerprint entry of `task`: a reader that rebuilds the task
/// from the input files checks with it that it has the task that was swept.
#[must_use]
pub fn task_content(task: &Task) -> String {
    let bytes = serde_json::to_vec(task).unwrap_or_default();
    format!("sha256 {}", manifest::sha256_hex(&bytes))
}

/// What the rows of a sweep depend on, by content: two runs with equal fingerprints write
/// byte-identical part files (timings aside, which `deterministic timings` fixes). Paths are
/// left out (the same targets file by a relative or an absolute path is the same sweep);
/// every input file's content, the candidates, the collision meshes they use, the static
/// torque model and every option that changes a row are in.
/// The manifest fields a sweep of `sweep` writes whatever it ran: what it read, its
/// fingerprint and options, the cache's counts; the rest as for a run that has done
/// nothing yet (a shard of one, no KCs), for the caller to fill in.
fn sweep_manifest(sweep: &Sweep, file: &SweepFile, evaluator: &Evaluator) -> Manifest {
    let o = &sweep.options;
    let c = &evaluator.counters;
    Manifest {
        format: manifest::FORMAT.into(),
        version: env!("CARGO_PKG_VERSION").into(),
        inputs: sweep.inputs.clone(),
        fingerprint: file.fingerprint.clone(),
        options: serde_json::to_value(o).unwrap_or_default(),
        seed: o.seed,
        shard: Shard::default(),
        merged: Vec::new(),
        candidates: 0,
        task_points: file.task_points,
        chunks: 0,
        tables: false,
        counts: StageCounts::default(),
        cache: CacheStats::new(
            c.lookups.load(Ordering::Relaxed),
            c.misses.load(Ordering::Relaxed),
            c.fk_rejected.load(Ordering::Relaxed),
        ),
        timings: Timings::default(),
        ranking: o.ranking.to_string(),
        search: None,
        enumeration: catalog_walk(&sweep.candidates),
    }
}

/// The enumeration a catalog source walks, as the manifest records it.
fn catalog_walk(source: &CandidateSource) -> Option<crate::CatalogWalk> {
    match source {
        CandidateSource::Catalog { rules, limit, .. } => Some(crate::CatalogWalk {
            rules: rules.clone(),
            limit: *limit,
        }),
        CandidateSource::Robots(_) => None,
    }
}

/// What identifies a candidate stream in the fingerprint: the catalog's modules, the
/// inventory, the rules and the limit, or each robot's URDF text, by content.
pub(crate) fn candidates_fingerprint(source: &CandidateSource) -> String {
    match source {
        CandidateSource::Catalog {
            catalog,
            inventory,
            rules,
            limit,
            ..
        } => format!(
            "catalog `{}` sha256 {}, inventory {:?}, rules {:?}, limit {:?}",
            catalog.name(),
            manifest::sha256_hex(&serde_json::to_vec(catalog.modules()).unwrap_or_default()),
            inventory.counts,
            rules,
            limit
        ),
        CandidateSource::Robots(r) => r
            .iter()
            .map(|r| format!("sha256 {}", manifest::sha256_hex(r.urdf_text.as_bytes())))
            .collect::<Vec<_>>()
            .join(", "),
    }
}

fn fingerprint(sweep: &Sweep) -> Result<BTreeMap<String, String>> {
    let o = &sweep.options;
    let mut f = BTreeMap::new();
    f.insert("format".into(), manifest::FORMAT.into());
    f.insert(
        "modik-sweep version".into(),
        env!("CARGO_PKG_VERSION").into(),
    );
    let mut ordinal: BTreeMap<&str, usize> = BTreeMap::new();
    for i in &sweep.inputs {
        let n = ordinal.entry(i.role.as_str()).or_default();
        *n += 1;
        f.insert(
            format!("input {} {n}", i.role),
            format!("sha256 {}", i.sha256),
        );
    }
    // the typed inputs too: a library caller may give no files
    f.insert("task content".into(), task_content(&sweep.task));
    f.insert(
        "candidates".into(),
        candidates_fingerprint(&sweep.candidates),
    );
    for (name, hash) in candidates::mesh_contents(&sweep.candidates, &o.collision.package_paths)? {
        f.insert(format!("mesh {name}"), hash);
    }
    f.insert("seed".into(), o.seed.to_string());
    let mut solve = o.solve.clone();
    solve.seed = 0;
    f.insert(
        "solve options".into(),
        serde_json::to_string(&solve).unwrap_or_default(),
    );
    // where the meshes were found is in their contents above
    let mut collision = o.collision.clone();
    collision.package_paths.clear();
    f.insert(
        "collision".into(),
        serde_json::to_string(&collision).unwrap_or_default(),
    );
    f.insert(
        "static torque".into(),
        serde_json::to_string(&o.static_torque).unwrap_or_default(),
    );
    f.insert("chunk size".into(), o.chunk_size.to_string());
    f.insert("ranking".into(), o.ranking.to_string());
    f.insert(
        "deterministic timings".into(),
        o.deterministic_timings.to_string(),
    );
    Ok(f)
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

/// Writes `bytes` as `path` (temporary file + rename; a symbolic link there is replaced,
/// never followed).
pub(crate) fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    Ok(modik_io::write::replace(path, bytes)?)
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
    let text = modik_io::read_text(path, modik_io::FileKind::SweepRecord)?;
    serde_json::from_str(&text).map_err(|source| Error::Json {
        path: path.to_path_buf(),
        source,
    })
}

/// Removes the temporary files a killed run left (never a finished file).
fn remove_stale_temporaries(dir: &Path) -> Result<()> {
    Ok(modik_io::write::remove_stale_temporaries(dir)?)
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
        let old = SweepFile::read(&path)?;
        let mut diffs = differences(&old.fingerprint, &file.fingerprint);
        if old.shard != file.shard {
            diffs.push(format!(
                "shard: was {} of {}, now {} of {}",
                old.shard.index, old.shard.count, file.shard.index, file.shard.count
            ));
        }
        if !diffs.is_empty() {
            return Err(Error::DifferentSweep {
                dir: out.to_path_buf(),
                differences: diffs,
            });
        }
        if old.top != file.top {
            // top.csv only: no part file depends on it
            write_json(&path, file)?;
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

/// The chunks of the stream this shard still has to run: a chunk that does not follow the
/// last one read is reached by unranking ([`Stream::seek`]), not by walking to it.
struct Chunks<'a> {
    stream: Stream<'a>,
    /// KCs the stream has yielded (the next one is `position + 1`).
    position: u64,
    /// Length of the whole stream.
    total: u64,
    /// The next chunk of this shard to look at (`None` past the end of the ids).
    next_chunk: Option<u64>,
    chunk_size: u64,
    shard: Shard,
    out: &'a Path,
    progress: &'a dyn Progress,
}

impl Iterator for Chunks<'_> {
    type Item = (u64, Vec<(u64, Item)>);

    fn next(&mut self) -> Option<Self::Item> {
        loop {
            let chunk = self.next_chunk?;
            let first = chunk.checked_mul(self.chunk_size)?;
            if first >= self.total {
                return None;
            }
            self.next_chunk = chunk.checked_add(self.shard.count);
            let n = (self.total - first).min(self.chunk_size);
            if chunk_done(self.out, chunk) {
                self.progress.advance(n);
                continue;
            }
            if self.position != first {
                self.stream.seek(first);
                self.position = first;
            }
            let items: Vec<(u64, Item)> = self
                .stream
                .by_ref()
                .take(usize::try_from(n).unwrap_or(usize::MAX))
                .collect();
            self.position += items.len() as u64;
            return Some((chunk, items));
        }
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

/// The chunks of `shard` in a stream of `total` KCs.
fn owned_chunks(total: u64, chunk_size: u64, shard: Shard) -> impl Iterator<Item = u64> {
    let chunks = total.div_ceil(chunk_size);
    (shard.index..chunks).step_by(usize::try_from(shard.count).unwrap_or(usize::MAX))
}

fn owned_kcs(total: u64, chunk_size: u64, shard: Shard) -> u64 {
    owned_chunks(total, chunk_size, shard)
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
    let file = SweepFile::of(sweep, o.shard)?;
    prepare(out, resume, &file)?;
    let parts = out.join(PARTS);
    std::fs::create_dir_all(&parts).map_err(io("cannot create", &parts))?;
    remove_stale_temporaries(&parts)?;
    remove_stale_temporaries(out)?;

    let mut stream = Stream::new(&sweep.candidates)?;
    let total = stream.total();
    progress.total(Some(owned_kcs(total, o.chunk_size, o.shard)));
    let evaluator = Evaluator::new(&sweep.task, o);
    let evaluated = AtomicU64::new(0);
    let start = Instant::now();
    let chunks = Chunks {
        stream,
        position: 0,
        total,
        next_chunk: Some(o.shard.index),
        chunk_size: o.chunk_size,
        shard: o.shard,
        out,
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
                        name: candidates::candidate_name(&sweep.candidates, item),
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
    let mut manifest = Manifest {
        shard: o.shard,
        candidates: total,
        chunks: total.div_ceil(o.chunk_size),
        tables: o.shard.count == 1,
        timings: Timings {
            sweep_seconds,
            kcs_evaluated: evaluated.load(Ordering::Relaxed),
            assemble_seconds: 0.0,
        },
        ..sweep_manifest(sweep, &file, &evaluator)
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

/// The exact best `k` KCs by branch and bound ([`crate::search`]) into `out` (missing or
/// empty): `kcs.parquet` and `points.parquet` of those KCs (rank order), `top.csv` (the
/// first `top` of them) and `manifest.json` with what was pruned.
pub(crate) fn search(
    sweep: &Sweep,
    out: &Path,
    k: usize,
    progress: &dyn Progress,
) -> Result<RunReport> {
    let o = &sweep.options;
    let file = SweepFile::of(sweep, Shard::default())?;
    prepare(out, false, &file)?;
    remove_stale_temporaries(out)?;
    let evaluator = Evaluator::new(&sweep.task, o);
    let start = Instant::now();
    let found = crate::search::search(
        &sweep.candidates,
        &evaluator,
        &o.ranking,
        k,
        o.search_sample,
        progress,
    )?;
    let sweep_seconds = start.elapsed().as_secs_f64();
    let start = Instant::now();
    let kcs: Vec<KcRow> = found.rows.iter().map(|(k, _)| k.clone()).collect();
    let points: Vec<PointRow> = found
        .rows
        .iter()
        .flat_map(|(_, p)| p.iter().cloned())
        .collect();
    table::write_table(&out.join("kcs.parquet"), &kcs_batch(&kcs, true)?)?;
    table::write_table(&out.join("points.parquet"), &points_batch(&points)?)?;
    write_atomic(
        &out.join("top.csv"),
        top_csv(&kcs[..kcs.len().min(o.top)]).as_bytes(),
    )?;
    let manifest = Manifest {
        candidates: found.total,
        tables: true,
        counts: found.counts,
        timings: Timings {
            sweep_seconds,
            kcs_evaluated: found.stats.evaluated,
            assemble_seconds: start.elapsed().as_secs_f64(),
        },
        search: Some(found.stats),
        ..sweep_manifest(sweep, &file, &evaluator)
    };
    write_json(&out.join(MANIFEST_FILE), &manifest)?;
    let evaluated = manifest.timings.kcs_evaluated;
    Ok(RunReport {
        manifest,
        evaluated,
        top_points: points,
        top: kcs,
    })
}

/// Stage counts of one shard's own parts.
fn shard_counts(dir: &Path, file: &SweepFile, total: u64) -> Result<StageCounts> {
    let mut counts = StageCounts::default();
    for chunk in owned_chunks(total, file.chunk_size, file.shard) {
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

pub(crate) fn count_point(c: &mut StageCounts, r: &PointRow) {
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
            let last = (c + 1).saturating_mul(file.chunk_size).min(total);
            return Err(Error::Merge(format!(
                "chunk {c} (KCs {first}–{last}) of shard {} is missing from {}: run that shard's \
                 `modik sweep` again with --resume",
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
        let expected = (c + 1).saturating_mul(file.chunk_size).min(total) - first + 1;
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
        let kcs_in_chunk = (c + 1).saturating_mul(file.chunk_size).min(total) - c * file.chunk_size;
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
///
/// `out` must not exist yet (or be an empty folder). The tables are assembled in a
/// temporary folder beside it, renamed to `out` at the end: a failed merge leaves nothing,
/// and the same command can simply be run again.
pub fn merge(out: &Path, shard_dirs: &[PathBuf]) -> Result<RunReport> {
    let start = Instant::now();
    let out_empty = match std::fs::symlink_metadata(out) {
        Err(_) => false,
        Ok(m) if m.is_dir() && is_empty_dir(out)? => true,
        Ok(m) if m.is_dir() => {
            return Err(Error::Merge(format!(
                "{} is not empty: sweep-merge writes a new folder (remove it or give another name)",
                out.display()
            )));
        }
        Ok(m) => {
            return Err(Error::Merge(format!(
                "{} is a {}: sweep-merge writes a new folder there",
                out.display(),
                modik_io::describe(m.file_type())
            )));
        }
    };
    let parent = modik_io::write::folder_of(out);
    if !parent.is_dir() {
        return Err(Error::Merge(format!(
            "folder {} (where {} goes) does not exist",
            parent.display(),
            out.display()
        )));
    }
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
        let file = SweepFile::read(&sf)?;
        let mf = dir.join(MANIFEST_FILE);
        if !mf.exists() {
            return Err(Error::Merge(format!(
                "shard {} of {} in {} has not finished (no {MANIFEST_FILE}): run that shard's \
                 `modik sweep` again with --resume",
                file.shard.index,
                file.shard.count,
                dir.display()
            )));
        }
        let manifest: Manifest = read_json(&mf)?;
        if !manifest.merged.is_empty() {
            return Err(Error::Merge(format!(
                "{} is the output of sweep-merge, not a shard folder: it has its tables already",
                dir.display()
            )));
        }
        if manifest.candidates == 0 {
            return Err(Error::BadTable {
                path: mf,
                reason: "no candidates".into(),
            });
        }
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
        if f.shard.count != f0.shard.count
            || m.candidates != m0.candidates
            || f.chunk_size != f0.chunk_size
            || f.task_points != f0.task_points
        {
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
    // sized by the folders given, never by a count read from a file
    let mut by_index: BTreeMap<u64, PathBuf> = BTreeMap::new();
    for (f, _, dir) in &shards {
        if let Some(other) = by_index.insert(f.shard.index, dir.clone()) {
            return Err(Error::Merge(format!(
                "shard {} is given twice: {} and {}",
                f.shard.index,
                other.display(),
                dir.display()
            )));
        }
    }
    if (by_index.len() as u64) < count {
        const SHOWN: usize = 10;
        let missing: Vec<String> = (0..count)
            .filter(|i| !by_index.contains_key(i))
            .take(SHOWN)
            .map(|i| i.to_string())
            .collect();
        let more = count - by_index.len() as u64 - missing.len() as u64;
        return Err(Error::Merge(format!(
            "the sweep has {count} shards and {} were given; missing shard {}{} (give every shard's folder)",
            by_index.len(),
            missing.join(", "),
            if more > 0 {
                format!(" and {more} more")
            } else {
                String::new()
            }
        )));
    }
    let dirs: Vec<PathBuf> = by_index.into_values().collect();
    let mut file = f0.clone();
    file.shard = Shard::default();
    let name = out.file_name().map_or_else(
        || "merged".to_string(),
        |n| n.to_string_lossy().into_owned(),
    );
    let tmp = tempfile::Builder::new()
        .prefix(&format!(".{name}.merge-"))
        .tempdir_in(parent)
        .map_err(io("cannot create a folder in", parent))?;
    let work = tmp.path();
    write_json(&work.join(SWEEP_FILE), &file)?;
    let total = m0.candidates;
    let a = assemble(work, &dirs, &file, total)?;
    let sum = |f: fn(&Manifest) -> u64| {
        shards
            .iter()
            .map(|(_, m, _)| f(m))
            .fold(0u64, u64::saturating_add)
    };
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
        search: None,
        enumeration: m0.enumeration.clone(),
    };
    write_json(&work.join(MANIFEST_FILE), &manifest)?;
    #[cfg(unix)]
    {
        // tempfile makes its folders 0700; the tables are for everyone who reads the folder
        use std::os::unix::fs::PermissionsExt;
        std::fs::set_permissions(work, std::fs::Permissions::from_mode(0o755))
            .map_err(io("cannot write", work))?;
    }
    if out_empty {
        std::fs::remove_dir(out).map_err(io("cannot replace", out))?;
    }
    let work = tmp.keep();
    if let Err(e) = std::fs::rename(&work, out) {
        let _ = std::fs::remove_dir_all(&work);
        return Err(Error::Io {
            what: "cannot rename the merged folder to",
            path: out.to_path_buf(),
            source: e,
        });
    }
    Ok(RunReport {
        manifest,
        evaluated: 0,
        top: a.top,
        top_points: a.top_points,
    })
}
