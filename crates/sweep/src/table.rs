//! The rows of the two tables and their Parquet files (arrow-rs).
//!
//! `points.parquet`: `kc` u64, `point` u32, `reach_ok` bool, `solutions` u32,
//! `collision_free` u32, `continuum` bool, `best_sigma_min` f64 (nullable), `seconds` f64,
//! `torque_ok` u32 (nullable), `families` u32 (nullable), `free_length` f64 (nullable).
//! `kcs.parquet`: `kc` u64, `modules` string, `clockings` string, `dof` u8, `class` string,
//! `points_reached` u32, `min_collision_free` u32, `total_collision_free` u64, `mass` f64,
//! `min_torque_ok` u32 (nullable), `rank` u64. Part files of the kcs table have every column but `rank`.

use std::path::Path;
use std::sync::Arc;

use arrow_array::cast::AsArray;
use arrow_array::types::{Float64Type, UInt8Type, UInt32Type, UInt64Type};
use arrow_array::{
    ArrayRef, BooleanArray, Float64Array, RecordBatch, StringArray, UInt8Array, UInt32Array,
    UInt64Array,
};
use arrow_schema::{DataType, Field, Schema, SchemaRef};
use parquet::arrow::ArrowWriter;
use parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder;
use parquet::basic::Compression;
use parquet::file::properties::WriterProperties;

use modik_io::write::AtomicFile;

use crate::Real;
use crate::error::{Error, Result};

/// One (KC, task point) row of `points.parquet`.
#[derive(Debug, Clone, PartialEq)]
pub struct PointRow {
    /// The KC's id (position in the candidate stream, from 1).
    pub kc: u64,
    /// Task point index (from 0).
    pub point: u32,
    /// Whether the reach bound let the point through to IK.
    pub reach_ok: bool,
    /// Distinct IK solutions (FK-checked on this KC).
    pub solutions: u32,
    /// Those of them that are free of self-collision and obstacles.
    pub collision_free: u32,
    /// The solutions are samples of a continuum (redundant KC).
    pub continuum: bool,
    /// Largest σ_min (smallest singular value of the free-joint Jacobian) over the
    /// collision-free solutions: how far the best one is from a singularity. `None` when no
    /// solution is collision free.
    pub best_sigma_min: Option<Real>,
    /// Wall time spent on this pair (s); 0 with `deterministic` timings.
    pub seconds: Real,
    /// Collision-free solutions whose gravity torque is within every joint's URDF effort
    /// limit (joints without a limit never fail); `None` without the static-torque stage.
    pub torque_ok: Option<u32>,
    /// Self-motion families of the point (a redundant KC, whose solutions are then samples
    /// of them: `solutions` and `collision_free` count samples); `None` otherwise.
    pub families: Option<u32>,
    /// Joint-space length (rad) of the collision-free parts of those families, summed (the
    /// arclength from the first to the last collision-free sample of each run); `None`
    /// without families.
    pub free_length: Option<Real>,
}

/// One KC row of `kcs.parquet`.
#[derive(Debug, Clone, PartialEq)]
pub struct KcRow {
    /// The KC's id.
    pub kc: u64,
    /// Module names, root first (or the URDF's robot name).
    pub modules: String,
    /// Clocking step of every connection after the root.
    pub clockings: String,
    /// Number of joints.
    pub dof: u8,
    /// Kinematic class label (`kc-…`, as `modik enumerate`).
    pub class: String,
    /// Task points with at least one collision-free solution.
    pub points_reached: u32,
    /// The fewest collision-free solutions over the task points.
    pub min_collision_free: u32,
    /// Collision-free solutions summed over the task points.
    pub total_collision_free: u64,
    /// Total mass (kg).
    pub mass: Real,
    /// The fewest `torque_ok` solutions over the task points; `None` without the
    /// static-torque stage.
    pub min_torque_ok: Option<u32>,
    /// Position in the ranking (1 = best); 0 in part files, which are not ranked yet.
    pub rank: u64,
}

impl KcRow {
    /// Number of modules: the words of `modules`.
    #[must_use]
    pub fn module_count(&self) -> usize {
        self.modules.split_whitespace().count()
    }
}

pub(crate) fn points_schema() -> SchemaRef {
    Arc::new(Schema::new(vec![
        Field::new("kc", DataType::UInt64, false),
        Field::new("point", DataType::UInt32, false),
        Field::new("reach_ok", DataType::Boolean, false),
        Field::new("solutions", DataType::UInt32, false),
        Field::new("collision_free", DataType::UInt32, false),
        Field::new("continuum", DataType::Boolean, false),
        Field::new("best_sigma_min", DataType::Float64, true),
        Field::new("seconds", DataType::Float64, false),
        Field::new("torque_ok", DataType::UInt32, true),
        Field::new("families", DataType::UInt32, true),
        Field::new("free_length", DataType::Float64, true),
    ]))
}

pub(crate) fn kcs_schema(ranked: bool) -> SchemaRef {
    let mut fields = vec![
        Field::new("kc", DataType::UInt64, false),
        Field::new("modules", DataType::Utf8, false),
        Field::new("clockings", DataType::Utf8, false),
        Field::new("dof", DataType::UInt8, false),
        Field::new("class", DataType::Utf8, false),
        Field::new("points_reached", DataType::UInt32, false),
        Field::new("min_collision_free", DataType::UInt32, false),
        Field::new("total_collision_free", DataType::UInt64, false),
        Field::new("mass", DataType::Float64, false),
        Field::new("min_torque_ok", DataType::UInt32, true),
    ];
    if ranked {
        fields.push(Field::new("rank", DataType::UInt64, false));
    }
    Arc::new(Schema::new(fields))
}

pub(crate) fn points_batch(rows: &[PointRow]) -> Result<RecordBatch> {
    let cols: Vec<ArrayRef> = vec![
        Arc::new(UInt64Array::from_iter_values(rows.iter().map(|r| r.kc))),
        Arc::new(UInt32Array::from_iter_values(rows.iter().map(|r| r.point))),
        Arc::new(BooleanArray::from_iter(
            rows.iter().map(|r| Some(r.reach_ok)),
        )),
        Arc::new(UInt32Array::from_iter_values(
            rows.iter().map(|r| r.solutions),
        )),
        Arc::new(UInt32Array::from_iter_values(
            rows.iter().map(|r| r.collision_free),
        )),
        Arc::new(BooleanArray::from_iter(
            rows.iter().map(|r| Some(r.continuum)),
        )),
        Arc::new(Float64Array::from_iter(
            rows.iter().map(|r| r.best_sigma_min),
        )),
        Arc::new(Float64Array::from_iter_values(
            rows.iter().map(|r| r.seconds),
        )),
        Arc::new(UInt32Array::from_iter(rows.iter().map(|r| r.torque_ok))),
        Arc::new(UInt32Array::from_iter(rows.iter().map(|r| r.families))),
        Arc::new(Float64Array::from_iter(rows.iter().map(|r| r.free_length))),
    ];
    Ok(RecordBatch::try_new(points_schema(), cols)?)
}

pub(crate) fn kcs_batch(rows: &[KcRow], ranked: bool) -> Result<RecordBatch> {
    let mut cols: Vec<ArrayRef> = vec![
        Arc::new(UInt64Array::from_iter_values(rows.iter().map(|r| r.kc))),
        Arc::new(StringArray::from_iter_values(
            rows.iter().map(|r| r.modules.as_str()),
        )),
        Arc::new(StringArray::from_iter_values(
            rows.iter().map(|r| r.clockings.as_str()),
        )),
        Arc::new(UInt8Array::from_iter_values(rows.iter().map(|r| r.dof))),
        Arc::new(StringArray::from_iter_values(
            rows.iter().map(|r| r.class.as_str()),
        )),
        Arc::new(UInt32Array::from_iter_values(
            rows.iter().map(|r| r.points_reached),
        )),
        Arc::new(UInt32Array::from_iter_values(
            rows.iter().map(|r| r.min_collision_free),
        )),
        Arc::new(UInt64Array::from_iter_values(
            rows.iter().map(|r| r.total_collision_free),
        )),
        Arc::new(Float64Array::from_iter_values(rows.iter().map(|r| r.mass))),
        Arc::new(UInt32Array::from_iter(rows.iter().map(|r| r.min_torque_ok))),
    ];
    if ranked {
        cols.push(Arc::new(UInt64Array::from_iter_values(
            rows.iter().map(|r| r.rank),
        )));
    }
    Ok(RecordBatch::try_new(kcs_schema(ranked), cols)?)
}

/// Rows per Parquet row group. The writer holds a row group in memory until it is full:
/// arrow-rs' default (1 Mi rows) made a sweep's memory grow with its first 10⁵ KCs.
const ROW_GROUP_ROWS: usize = 1 << 16;

fn properties() -> WriterProperties {
    WriterProperties::builder()
        .set_compression(Compression::SNAPPY)
        .set_max_row_group_row_count(Some(ROW_GROUP_ROWS))
        .build()
}

/// A Parquet file written to a temporary file next to `path`, synced and renamed into
/// place by [`TableWriter::finish`]: readers and resumed runs never see half a file, and a
/// failed write (full disk) leaves nothing behind.
pub(crate) struct TableWriter {
    path: std::path::PathBuf,
    writer: ArrowWriter<AtomicFile>,
}

impl TableWriter {
    pub(crate) fn create(path: &Path, schema: SchemaRef) -> Result<TableWriter> {
        modik_io::write::check_replaceable(path, "output")?;
        let tmp = AtomicFile::create(path)?;
        let writer = ArrowWriter::try_new(tmp, schema, Some(properties()))
            .map_err(|e| write_error(path, e))?;
        Ok(TableWriter {
            path: path.to_path_buf(),
            writer,
        })
    }

    pub(crate) fn write(&mut self, batch: &RecordBatch) -> Result<()> {
        self.writer
            .write(batch)
            .map_err(|e| write_error(&self.path, e))
    }

    pub(crate) fn finish(self) -> Result<()> {
        let path = self.path;
        let tmp = self
            .writer
            .into_inner()
            .map_err(|e| write_error(&path, e))?;
        Ok(tmp.commit()?)
    }
}

fn write_error(path: &Path, e: parquet::errors::ParquetError) -> Error {
    // the writer wraps the OS error of a full disk; keep it readable
    match e {
        parquet::errors::ParquetError::External(inner) => {
            match inner.downcast::<std::io::Error>() {
                Ok(source) => Error::Io {
                    what: "cannot write",
                    path: path.to_path_buf(),
                    source: *source,
                },
                Err(other) => Error::BadTable {
                    path: path.to_path_buf(),
                    reason: format!("cannot write: {other}"),
                },
            }
        }
        other => Error::BadTable {
            path: path.to_path_buf(),
            reason: format!("cannot write: {other}"),
        },
    }
}

/// Writes `batch` as the whole file `path` (temp + rename).
pub(crate) fn write_table(path: &Path, batch: &RecordBatch) -> Result<()> {
    let mut w = TableWriter::create(path, batch.schema())?;
    w.write(batch)?;
    w.finish()
}

/// The record batches of a Parquet file, checked against `schema`.
pub(crate) fn read_batches(path: &Path, schema: &SchemaRef) -> Result<Vec<RecordBatch>> {
    let bad = |reason: String| Error::BadTable {
        path: path.to_path_buf(),
        reason,
    };
    let (file, _) = modik_io::open(path, modik_io::FileKind::Table)?;
    let length = file.metadata().map_err(|e| bad(e.to_string()))?.len();
    let builder = ParquetRecordBatchReaderBuilder::try_new(file)
        .map_err(|e| bad(format!("not a readable Parquet file: {e}")))?;
    // the reader asserts what the footer claims (it panics on a negative column offset or
    // size): every column chunk's byte range is checked to lie in the file first
    for (g, group) in builder.metadata().row_groups().iter().enumerate() {
        for (c, column) in group.columns().iter().enumerate() {
            let start = column
                .dictionary_page_offset()
                .unwrap_or_else(|| column.data_page_offset());
            let size = column.compressed_size();
            let end = u64::try_from(start)
                .ok()
                .zip(u64::try_from(size).ok())
                .and_then(|(a, b)| a.checked_add(b));
            if end.is_none_or(|e| e > length) {
                return Err(bad(format!(
                    "row group {g}, column {c}: its bytes ({start}, {size} long) lie outside \
                     the file ({length} bytes)"
                )));
            }
        }
    }
    let reader = builder.build().map_err(|e| bad(e.to_string()))?;
    let mut out = Vec::new();
    for b in reader {
        let b = b.map_err(|e| bad(e.to_string()))?;
        if b.schema().fields() != schema.fields() {
            return Err(bad(format!(
                "unexpected columns {:?}",
                b.schema()
                    .fields()
                    .iter()
                    .map(|f| f.name().as_str())
                    .collect::<Vec<_>>()
            )));
        }
        out.push(b);
    }
    Ok(out)
}

/// Reads a points table (part or final).
pub fn read_points(path: &Path) -> Result<Vec<PointRow>> {
    let mut rows = Vec::new();
    for b in read_batches(path, &points_schema())? {
        let kc = b.column(0).as_primitive::<UInt64Type>();
        let point = b.column(1).as_primitive::<UInt32Type>();
        let reach = b.column(2).as_boolean();
        let sol = b.column(3).as_primitive::<UInt32Type>();
        let cf = b.column(4).as_primitive::<UInt32Type>();
        let cont = b.column(5).as_boolean();
        let sigma = b.column(6).as_primitive::<Float64Type>();
        let secs = b.column(7).as_primitive::<Float64Type>();
        let torque = b.column(8).as_primitive::<UInt32Type>();
        let families = b.column(9).as_primitive::<UInt32Type>();
        let free_length = b.column(10).as_primitive::<Float64Type>();
        for i in 0..b.num_rows() {
            rows.push(PointRow {
                kc: kc.value(i),
                point: point.value(i),
                reach_ok: reach.value(i),
                solutions: sol.value(i),
                collision_free: cf.value(i),
                continuum: cont.value(i),
                best_sigma_min: (!arrow_array::Array::is_null(sigma, i)).then(|| sigma.value(i)),
                seconds: secs.value(i),
                torque_ok: (!arrow_array::Array::is_null(torque, i)).then(|| torque.value(i)),
                families: (!arrow_array::Array::is_null(families, i)).then(|| families.value(i)),
                free_length: (!arrow_array::Array::is_null(free_length, i))
                    .then(|| free_length.value(i)),
            });
        }
    }
    Ok(rows)
}

/// Reads a kcs table: the final one (`ranked`) or a part file.
pub fn read_kcs(path: &Path, ranked: bool) -> Result<Vec<KcRow>> {
    let mut rows = Vec::new();
    for b in read_batches(path, &kcs_schema(ranked))? {
        let kc = b.column(0).as_primitive::<UInt64Type>();
        let modules = b.column(1).as_string::<i32>();
        let clockings = b.column(2).as_string::<i32>();
        let dof = b.column(3).as_primitive::<UInt8Type>();
        let class = b.column(4).as_string::<i32>();
        let reached = b.column(5).as_primitive::<UInt32Type>();
        let min_cf = b.column(6).as_primitive::<UInt32Type>();
        let total_cf = b.column(7).as_primitive::<UInt64Type>();
        let mass = b.column(8).as_primitive::<Float64Type>();
        let min_torque = b.column(9).as_primitive::<UInt32Type>();
        let rank = ranked.then(|| b.column(10).as_primitive::<UInt64Type>());
        for i in 0..b.num_rows() {
            rows.push(KcRow {
                kc: kc.value(i),
                modules: modules.value(i).to_string(),
                clockings: clockings.value(i).to_string(),
                dof: dof.value(i),
                class: class.value(i).to_string(),
                points_reached: reached.value(i),
                min_collision_free: min_cf.value(i),
                total_collision_free: total_cf.value(i),
                mass: mass.value(i),
                min_torque_ok: (!arrow_array::Array::is_null(min_torque, i))
                    .then(|| min_torque.value(i)),
                rank: rank.map_or(0, |r| r.value(i)),
            });
        }
    }
    Ok(rows)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rows_round_trip_through_parquet() {
        let dir = tempfile::tempdir().unwrap();
        let points = vec![
            PointRow {
                kc: 1,
                point: 0,
                reach_ok: true,
                solutions: 8,
                collision_free: 6,
                continuum: false,
                best_sigma_min: Some(0.25),
                seconds: 0.001,
                torque_ok: Some(5),
                families: None,
                free_length: None,
            },
            PointRow {
                kc: 1,
                point: 1,
                reach_ok: false,
                solutions: 0,
                collision_free: 0,
                continuum: false,
                best_sigma_min: None,
                seconds: 0.0,
                torque_ok: None,
                families: Some(2),
                free_length: Some(4.5),
            },
        ];
        let p = dir.path().join("p.parquet");
        write_table(&p, &points_batch(&points).unwrap()).unwrap();
        assert_eq!(read_points(&p).unwrap(), points);
        let kcs = vec![KcRow {
            kc: 1,
            modules: "base rot tool".into(),
            clockings: "0 1".into(),
            dof: 1,
            class: "kc-1".into(),
            points_reached: 1,
            min_collision_free: 0,
            total_collision_free: 6,
            mass: 8.9,
            min_torque_ok: Some(0),
            rank: 1,
        }];
        let k = dir.path().join("k.parquet");
        write_table(&k, &kcs_batch(&kcs, true).unwrap()).unwrap();
        assert_eq!(read_kcs(&k, true).unwrap(), kcs);
        assert_eq!(kcs[0].module_count(), 3);
        // a points file is no kcs file
        assert!(
            read_kcs(&p, true)
                .unwrap_err()
                .to_string()
                .contains("unexpected columns")
        );
        // no temporary file is left behind
        let names: Vec<_> = std::fs::read_dir(dir.path())
            .unwrap()
            .map(|e| e.unwrap().file_name())
            .collect();
        assert_eq!(names.len(), 2, "{names:?}");
    }
}
