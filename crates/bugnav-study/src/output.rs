//! Results files: `runs.csv` and `runs.parquet`, one row per episode in the study's
//! canonical episode order, so that the thread count never changes a byte.
//!
//! Both are written under a `.part` name while the sweep runs (the CSV row by row, each
//! row on disk as soon as its episode and all before it are done; the Parquet file in
//! row groups) and renamed into place by [`ResultsWriter::finish`]. A file named
//! `runs.csv` or `runs.parquet` is therefore always complete and valid; whether the sweep
//! itself completed is recorded in `provenance.json`. [`read_rows`] reads the rows back
//! (exactly: floats are written in their shortest round-trip form), which is how an
//! interrupted sweep resumes and shards are merged.

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};
use std::sync::Arc;

use arrow_array::{ArrayRef, BooleanArray, Float64Array, Int64Array, RecordBatch, StringArray};
use arrow_schema::{DataType, Field, Schema};
use bugnav_core::Range;
use bugnav_core::real::to_f64;
use bugnav_mapio::fileio::{AtomicWriter, Placed, WrittenFile};
use bugnav_sim::episode::{EpisodeResult, Sample};
use parquet::arrow::ArrowWriter;
use parquet::basic::Compression;
use parquet::file::properties::WriterProperties;
use thiserror::Error;

use crate::numtext::{push_float_field, push_u64};
use crate::row::{Row, Value};

/// Rows per Parquet row group (also how many rows wait in memory for Parquet).
const BATCH: usize = 4096;

/// The Parquet writer settings of every file bugnav writes: Snappy, and bugnav's
/// version as the writer.
fn parquet_properties() -> WriterProperties {
    WriterProperties::builder()
        .set_compression(Compression::SNAPPY)
        .set_created_by(format!("bugnav {}", env!("CARGO_PKG_VERSION")))
        .build()
}

/// A results file could not be written.
#[derive(Debug, Error)]
#[error("{path}: {message}")]
pub struct OutputError {
    /// The file.
    pub path: String,
    /// What went wrong.
    pub message: String,
}

/// The file and the message of a file helper's error, as they are.
impl From<bugnav_mapio::error::EnvError> for OutputError {
    fn from(e: bugnav_mapio::error::EnvError) -> Self {
        OutputError {
            path: e.origin,
            message: e.message,
        }
    }
}

fn out_err(path: &Path, e: impl std::fmt::Display) -> OutputError {
    OutputError {
        path: path.display().to_string(),
        message: e.to_string(),
    }
}

/// A CSV field, quoted when it needs to be (the text `runs.csv` holds for a value).
pub fn csv_field(v: &Value) -> String {
    match v {
        Value::Str(s) if s.contains([',', '"', '\n', '\r']) => {
            format!("\"{}\"", s.replace('"', "\"\""))
        }
        Value::Str(s) => s.clone(),
        Value::I64(x) => x.to_string(),
        Value::F64(x) => float_field(*x),
        Value::Bool(b) => b.to_string(),
    }
}

/// A float as `runs.csv` and the trajectory files write it: the shortest text that
/// reads back to the same bits, always with a decimal point (`0.0`, `60.0`), so that a
/// reader that guesses column types from the text (pandas, polars, DuckDB) sees a float
/// column even when every value in its sample happens to be whole. NaN is `NaN`.
///
/// ```
/// use bugnav_study::output::float_field;
/// assert_eq!(float_field(0.0), "0.0");
/// assert_eq!(float_field(56.8), "56.8");
/// assert_eq!(float_field(-3.0), "-3.0");
/// assert_eq!(float_field(f64::NAN), "NaN");
/// assert_eq!(float_field(1e-7), "0.0000001");
/// ```
///
/// The text is `Display`'s, written by [`crate::numtext::push_float_field`] (which the
/// trajectory writer calls directly, into its row buffer).
pub fn float_field(x: f64) -> String {
    let mut b = Vec::with_capacity(24);
    push_float_field(&mut b, x);
    String::from_utf8(b).expect("a float's text is ASCII")
}

/// Splits one CSV line (without its newline) into fields, undoing [`csv_field`]'s quoting.
pub fn split_csv_line(line: &str) -> Option<Vec<String>> {
    let mut fields = Vec::new();
    let mut field = String::new();
    let mut chars = line.chars().peekable();
    let mut quoted = false;
    while let Some(c) = chars.next() {
        match (quoted, c) {
            (true, '"') if chars.peek() == Some(&'"') => {
                field.push('"');
                chars.next();
            }
            (true, '"') => quoted = false,
            (true, c) => field.push(c),
            (false, '"') if field.is_empty() => quoted = true,
            (false, ',') => fields.push(std::mem::take(&mut field)),
            (false, c) => field.push(c),
        }
    }
    if quoted {
        return None;
    }
    fields.push(field);
    Some(fields)
}

/// A row from the fields of a `runs.csv` line.
pub fn row_from_fields(fields: Vec<String>) -> Result<Row, String> {
    let types = Row::default().columns();
    if fields.len() != types.len() {
        return Err(format!(
            "{} fields instead of {}",
            fields.len(),
            types.len()
        ));
    }
    let values: Result<Vec<Value>, String> = fields
        .into_iter()
        .zip(types)
        .map(|(f, (name, t))| {
            let bad = |_| format!("column {name}: cannot read '{f}'");
            Ok(match t {
                Value::Str(_) => Value::Str(f.clone()),
                Value::I64(_) => Value::I64(
                    f.parse()
                        .map_err(|e: std::num::ParseIntError| bad(e.to_string()))?,
                ),
                Value::F64(_) => Value::F64(
                    f.parse()
                        .map_err(|e: std::num::ParseFloatError| bad(e.to_string()))?,
                ),
                Value::Bool(_) => Value::Bool(
                    f.parse()
                        .map_err(|e: std::str::ParseBoolError| bad(e.to_string()))?,
                ),
            })
        })
        .collect();
    Row::from_values(values?).map_err(|e| e.to_string())
}

/// Reads the complete rows of a `runs.csv` (or of a `.part` file cut short by a crash):
/// every line that ends in a newline and parses; reading stops at the first that does
/// not. Returns the rows and whether anything after them was dropped.
///
/// A file that is empty or ends inside its header line (a crash just after it was
/// created) holds zero rows; a file whose complete first line is another header is not
/// ours and is refused.
pub fn read_rows(path: &Path) -> Result<(Vec<Row>, bool), OutputError> {
    let bytes = std::fs::read(path).map_err(|e| out_err(path, e))?;
    let header = csv_header();
    if bytes.len() < header.len() && header.as_bytes().starts_with(&bytes) {
        return Ok((Vec::new(), !bytes.is_empty()));
    }
    // A crash can cut a row in the middle of a UTF-8 sequence: read the valid prefix.
    let text = match std::str::from_utf8(&bytes) {
        Ok(t) => t,
        Err(e) => std::str::from_utf8(&bytes[..e.valid_up_to()]).expect("valid prefix"),
    };
    let dropped_bytes = text.len() < bytes.len();
    let mut lines = text.split_inclusive('\n');
    match lines.next() {
        Some(h) if h == header => {}
        _ => {
            return Err(out_err(
                path,
                "not a bugnav runs.csv (its header differs from this version's)",
            ));
        }
    }
    let mut rows = Vec::new();
    for line in lines {
        let Some(body) = line.strip_suffix('\n') else {
            return Ok((rows, true));
        };
        match split_csv_line(body).map(row_from_fields) {
            Some(Ok(row)) => rows.push(row),
            _ => return Ok((rows, true)),
        }
    }
    Ok((rows, dropped_bytes))
}

/// The header line of `runs.csv`.
pub fn csv_header() -> String {
    let names: Vec<&str> = Row::default().columns().iter().map(|(n, _)| *n).collect();
    names.join(",") + "\n"
}

/// One row of `runs.csv`.
pub fn csv_line(row: &Row) -> String {
    let fields: Vec<String> = row.columns().iter().map(|(_, v)| csv_field(v)).collect();
    fields.join(",") + "\n"
}

/// The Arrow schema of the rows.
pub fn schema() -> Arc<Schema> {
    let fields: Vec<Field> = Row::default()
        .columns()
        .iter()
        .map(|(name, v)| {
            let t = match v {
                Value::Str(_) => DataType::Utf8,
                Value::I64(_) => DataType::Int64,
                Value::F64(_) => DataType::Float64,
                Value::Bool(_) => DataType::Boolean,
            };
            Field::new(*name, t, false)
        })
        .collect();
    Arc::new(Schema::new(fields))
}

/// Rows as one Arrow record batch.
pub fn record_batch(rows: &[Row], schema: &Arc<Schema>) -> RecordBatch {
    let table: Vec<Vec<(&'static str, Value)>> = rows.iter().map(|r| r.columns()).collect();
    let columns: Vec<ArrayRef> = (0..schema.fields().len())
        .map(|k| -> ArrayRef {
            let cells = table.iter().map(|r| &r[k].1);
            match schema.field(k).data_type() {
                DataType::Utf8 => Arc::new(StringArray::from_iter_values(cells.map(|v| match v {
                    Value::Str(s) => s.as_str(),
                    _ => unreachable!("column types follow Row::columns"),
                }))),
                DataType::Int64 => Arc::new(Int64Array::from_iter_values(cells.map(|v| match v {
                    Value::I64(x) => *x,
                    _ => unreachable!("column types follow Row::columns"),
                }))),
                DataType::Float64 => {
                    Arc::new(Float64Array::from_iter_values(cells.map(|v| match v {
                        Value::F64(x) => *x,
                        _ => unreachable!("column types follow Row::columns"),
                    })))
                }
                _ => Arc::new(BooleanArray::from_iter(cells.map(|v| match v {
                    Value::Bool(b) => Some(*b),
                    _ => unreachable!("column types follow Row::columns"),
                }))),
            }
        })
        .collect();
    RecordBatch::try_new(schema.clone(), columns).expect("columns match the schema")
}

/// Streams rows into `runs.csv` and `runs.parquet` (see the module docs).
///
/// Crash safety by construction: the CSV `.part` file starts as a complete file (the
/// header and any rows recovered from an interrupted run) written beside it as
/// `runs.csv.part.new`, synced and renamed over it, so that rows already on disk are
/// never destroyed before their copy is durable; from then on it only grows. The Parquet
/// `.part` file is scratch, rebuilt from the rows on every start.
pub struct ResultsWriter {
    dir: PathBuf,
    csv: BufWriter<File>,
    parquet: ArrowWriter<File>,
    schema: Arc<Schema>,
    pending: Vec<Row>,
    rows: u64,
    last_sync: std::time::Instant,
}

/// The CSV is flushed to the operating system after every row (a crash or a kill loses
/// nothing), and synced to the disk at most this often (a power loss loses at most this
/// much work, which a resumed sweep then runs again).
const SYNC_INTERVAL: std::time::Duration = std::time::Duration::from_secs(1);

impl ResultsWriter {
    /// Starts the files in `dir` (which must exist) with the rows `recovered` from an
    /// interrupted run (none for a fresh start).
    pub fn create(dir: &Path, recovered: &[Row]) -> Result<ResultsWriter, OutputError> {
        let csv_path = dir.join("runs.csv.part");
        let new_path = dir.join("runs.csv.part.new");
        let pq_path = dir.join("runs.parquet.part");
        {
            let fail = |e| out_err(&new_path, e);
            let mut w = BufWriter::new(File::create(&new_path).map_err(fail)?);
            w.write_all(csv_header().as_bytes()).map_err(fail)?;
            for row in recovered {
                w.write_all(csv_line(row).as_bytes()).map_err(fail)?;
            }
            let f = w.into_inner().map_err(|e| out_err(&new_path, e.error()))?;
            f.sync_all().map_err(fail)?;
        }
        std::fs::rename(&new_path, &csv_path).map_err(|e| out_err(&new_path, e))?;
        crate::folder::sync_dir(dir).map_err(|e| out_err(dir, e))?;
        let csv = BufWriter::new(
            std::fs::OpenOptions::new()
                .append(true)
                .open(&csv_path)
                .map_err(|e| out_err(&csv_path, e))?,
        );
        let schema = schema();
        let props = parquet_properties();
        let file = File::create(&pq_path).map_err(|e| out_err(&pq_path, e))?;
        let parquet = ArrowWriter::try_new(file, schema.clone(), Some(props))
            .map_err(|e| out_err(&pq_path, e))?;
        let mut w = ResultsWriter {
            dir: dir.to_path_buf(),
            csv,
            parquet,
            schema,
            pending: Vec::new(),
            rows: recovered.len() as u64,
            last_sync: std::time::Instant::now(),
        };
        for chunk in recovered.chunks(BATCH) {
            w.pending.extend_from_slice(chunk);
            if w.pending.len() >= BATCH {
                w.flush_parquet()?;
            }
        }
        Ok(w)
    }

    /// Appends a row: to the CSV at once (flushed), to the Parquet row group.
    pub fn write(&mut self, row: Row) -> Result<(), OutputError> {
        let csv_path = self.dir.join("runs.csv.part");
        self.csv
            .write_all(csv_line(&row).as_bytes())
            .map_err(|e| out_err(&csv_path, e))?;
        self.csv.flush().map_err(|e| out_err(&csv_path, e))?;
        if self.last_sync.elapsed() >= SYNC_INTERVAL {
            self.csv
                .get_ref()
                .sync_data()
                .map_err(|e| out_err(&csv_path, e))?;
            self.last_sync = std::time::Instant::now();
        }
        self.pending.push(row);
        self.rows += 1;
        if self.pending.len() >= BATCH {
            self.flush_parquet()?;
        }
        Ok(())
    }

    fn flush_parquet(&mut self) -> Result<(), OutputError> {
        if self.pending.is_empty() {
            return Ok(());
        }
        let batch = record_batch(&self.pending, &self.schema);
        self.parquet
            .write(&batch)
            .map_err(|e| out_err(&self.dir.join("runs.parquet.part"), e))?;
        self.parquet
            .flush()
            .map_err(|e| out_err(&self.dir.join("runs.parquet.part"), e))?;
        self.pending.clear();
        Ok(())
    }

    /// Rows written so far.
    pub fn rows(&self) -> u64 {
        self.rows
    }

    /// Closes both files, syncs them, renames them into place and syncs the folder.
    /// Returns the number of rows.
    pub fn finish(mut self) -> Result<u64, OutputError> {
        self.flush_parquet()?;
        let csv_part = self.dir.join("runs.csv.part");
        let pq_part = self.dir.join("runs.parquet.part");
        let file = self
            .csv
            .into_inner()
            .map_err(|e| out_err(&csv_part, e.error()))?;
        file.sync_all().map_err(|e| out_err(&csv_part, e))?;
        let pq_file = self
            .parquet
            .into_inner()
            .map_err(|e| out_err(&pq_part, e))?;
        pq_file.sync_all().map_err(|e| out_err(&pq_part, e))?;
        for (part, name) in [(csv_part, "runs.csv"), (pq_part, "runs.parquet")] {
            std::fs::rename(&part, self.dir.join(name)).map_err(|e| out_err(&part, e))?;
        }
        crate::folder::sync_dir(&self.dir).map_err(|e| out_err(&self.dir, e))?;
        Ok(self.rows)
    }
}

/// The header line of a trajectory CSV (`trajectory.csv`, `trajectories/episode_ID.csv`).
pub const TRAJECTORY_HEADER: &str =
    "tick,time_s,x,y,heading,est_x,est_y,range,state,events,v_cmd,w_cmd,blocked\n";

/// One row of a trajectory CSV: a control tick's true pose, estimate, perceived range,
/// state, events and command (or the final row with the outcome). Written sample by
/// sample, a long episode streams to disk in constant memory.
pub fn trajectory_line(p: &Sample) -> String {
    let mut line = Vec::with_capacity(160);
    push_trajectory_fields(&mut line, p);
    line.push(b'\n');
    String::from_utf8(line).expect("a trajectory row is UTF-8")
}

/// Appends the fields of [`trajectory_line`], without its newline: straight into the
/// caller's buffer, with no text allocated per field (the streamed trajectory reuses one
/// buffer for all its rows).
fn push_trajectory_fields(out: &mut Vec<u8>, p: &Sample) {
    push_u64(out, u64::from(p.tick));
    for x in [
        p.time,
        p.pose.position.x,
        p.pose.position.y,
        p.pose.heading,
        p.estimate.x,
        p.estimate.y,
        p.range,
    ] {
        out.push(b',');
        push_float_field(out, x);
    }
    out.push(b',');
    out.extend_from_slice(p.state.as_bytes());
    out.push(b',');
    push_events(out, p);
    for x in [p.cmd.v, p.cmd.w] {
        out.push(b',');
        push_float_field(out, to_f64(x));
    }
    out.extend_from_slice(if p.blocked { b",1" } else { b",0" });
}

/// A recorded trajectory as CSV: [`TRAJECTORY_HEADER`], then one [`trajectory_line`]
/// per sample.
pub fn trajectory_csv(res: &EpisodeResult) -> String {
    let mut s = Vec::with_capacity(TRAJECTORY_HEADER.len() + 160 * res.trajectory.len());
    s.extend_from_slice(TRAJECTORY_HEADER.as_bytes());
    for p in &res.trajectory {
        push_trajectory_fields(&mut s, p);
        s.push(b'\n');
    }
    String::from_utf8(s).expect("a trajectory is UTF-8")
}

/// How a trajectory is written: CSV ([`TRAJECTORY_HEADER`] and a [`trajectory_line`]
/// a sample) or Parquet (the same columns, typed: see [`trajectory_schema`]).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum TrajectoryFormat {
    /// `.csv`, one text line a sample.
    #[default]
    Csv,
    /// `.parquet`, in row groups of [`BATCH`] samples.
    Parquet,
}

impl TrajectoryFormat {
    /// The file extension, without the dot.
    pub fn extension(self) -> &'static str {
        match self {
            TrajectoryFormat::Csv => "csv",
            TrajectoryFormat::Parquet => "parquet",
        }
    }
}

/// The Parquet schema of a trajectory: the CSV's columns with their types (`blocked` is
/// 0 or 1, as in the CSV, so both files read the same).
pub fn trajectory_schema() -> Arc<Schema> {
    let f = |name: &str, t: DataType| Field::new(name, t, false);
    let float = |name: &str| f(name, DataType::Float64);
    Arc::new(Schema::new(vec![
        f("tick", DataType::Int64),
        float("time_s"),
        float("x"),
        float("y"),
        float("heading"),
        float("est_x"),
        float("est_y"),
        float("range"),
        f("state", DataType::Utf8),
        f("events", DataType::Utf8),
        float("v_cmd"),
        float("w_cmd"),
        f("blocked", DataType::Int64),
    ]))
}

/// The `events` field of a trajectory row: `hit`, `leave`, `reversal` joined by `+`, or empty.
pub fn events_text(p: &Sample) -> String {
    let mut b = Vec::new();
    push_events(&mut b, p);
    String::from_utf8(b).expect("event names are ASCII")
}

/// Appends [`events_text`].
fn push_events(out: &mut Vec<u8>, p: &Sample) {
    let e = p.events;
    let mut first = true;
    for (on, name) in [(e.hit, "hit"), (e.leave, "leave"), (e.reversal, "reversal")] {
        if on {
            if !first {
                out.push(b'+');
            }
            out.extend_from_slice(name.as_bytes());
            first = false;
        }
    }
}

/// The names of the optional ray columns of a trajectory with `n` readings a tick:
/// `ray_0` .. `ray_{n-1}`, each ray's range in m as the controller saw it (empty, or null
/// in Parquet, where it read nothing; all empty on the final row).
pub fn ray_column_names(n: usize) -> impl Iterator<Item = String> {
    (0..n).map(|j| format!("ray_{j}"))
}

/// [`trajectory_schema`] with `n` ray columns after the others (docs/results.md).
pub fn trajectory_schema_with_rays(n: usize) -> Arc<Schema> {
    let mut fields: Vec<Field> = trajectory_schema()
        .fields()
        .iter()
        .map(|f| f.as_ref().clone())
        .collect();
    fields.extend(ray_column_names(n).map(|name| Field::new(name, DataType::Float64, true)));
    Arc::new(Schema::new(fields))
}

/// Appends the ray fields of a CSV row: `,r` each, `r` empty where nothing was read (and
/// for every ray of the final row, which has no readings).
fn push_ray_fields(out: &mut Vec<u8>, n: usize, readings: &[Range]) {
    for j in 0..n {
        out.push(b',');
        if let Some(Range::Hit(d)) = readings.get(j) {
            push_float_field(out, to_f64(*d));
        }
    }
}

/// How many bytes of CSV rows [`TrajectorySink`] gathers before it hands them to the
/// file: a few dozen rows at a time, so that a 1 MB trajectory takes a dozen `write`
/// calls rather than the hundred-odd of the file's own 8 KiB buffer.
const CSV_CHUNK: usize = 64 * 1024;

/// Samples as one record batch of [`trajectory_schema`] (or, with `rays` ray columns,
/// [`trajectory_schema_with_rays`]: `readings` holds `rays` values a sample).
fn trajectory_batch(
    samples: &[Sample],
    readings: &[Option<f64>],
    rays: usize,
    schema: &Arc<Schema>,
) -> RecordBatch {
    let float = |f: fn(&Sample) -> f64| -> ArrayRef {
        Arc::new(Float64Array::from_iter_values(samples.iter().map(f)))
    };
    let columns: Vec<ArrayRef> = vec![
        Arc::new(Int64Array::from_iter_values(
            samples.iter().map(|p| i64::from(p.tick)),
        )),
        float(|p| p.time),
        float(|p| p.pose.position.x),
        float(|p| p.pose.position.y),
        float(|p| p.pose.heading),
        float(|p| p.estimate.x),
        float(|p| p.estimate.y),
        float(|p| p.range),
        Arc::new(StringArray::from_iter_values(
            samples.iter().map(|p| p.state),
        )),
        Arc::new(StringArray::from_iter_values(
            samples.iter().map(events_text),
        )),
        float(|p| to_f64(p.cmd.v)),
        float(|p| to_f64(p.cmd.w)),
        Arc::new(Int64Array::from_iter_values(
            samples.iter().map(|p| i64::from(p.blocked)),
        )),
    ];
    let mut columns = columns;
    for j in 0..rays {
        columns.push(Arc::new(Float64Array::from_iter(
            (0..samples.len()).map(|i| readings[i * rays + j]),
        )));
    }
    RecordBatch::try_new(schema.clone(), columns).expect("columns match the schema")
}

/// Where a streamed trajectory goes.
enum TrajectorySink {
    Csv {
        file: AtomicWriter,
        rays: usize,
        /// Rows not yet handed to `file` (at most about [`CSV_CHUNK`] bytes), reused
        /// for the whole file.
        pending: Vec<u8>,
    },
    Parquet {
        // Boxed: the writer is large beside the CSV variant's file.
        writer: Box<ArrowWriter<AtomicWriter>>,
        schema: Arc<Schema>,
        pending: Vec<Sample>,
        readings: Vec<Option<f64>>,
        rays: usize,
    },
}

impl TrajectorySink {
    fn create(
        path: &Path,
        format: TrajectoryFormat,
        rays: usize,
    ) -> Result<TrajectorySink, OutputError> {
        let file = AtomicWriter::create(path).map_err(OutputError::from)?;
        Ok(match format {
            TrajectoryFormat::Csv => {
                let mut file = file;
                let mut header = TRAJECTORY_HEADER.trim_end().to_string();
                for name in ray_column_names(rays) {
                    header.push(',');
                    header.push_str(&name);
                }
                header.push('\n');
                file.write_all(header.as_bytes())
                    .map_err(|e| out_err(path, e))?;
                TrajectorySink::Csv {
                    file,
                    rays,
                    pending: Vec::with_capacity(CSV_CHUNK + 4096),
                }
            }
            TrajectoryFormat::Parquet => {
                let schema = if rays == 0 {
                    trajectory_schema()
                } else {
                    trajectory_schema_with_rays(rays)
                };
                let writer = ArrowWriter::try_new(file, schema.clone(), Some(parquet_properties()))
                    .map_err(|e| out_err(path, e))?;
                TrajectorySink::Parquet {
                    writer: Box::new(writer),
                    schema,
                    pending: Vec::with_capacity(BATCH),
                    readings: Vec::with_capacity(BATCH * rays),
                    rays,
                }
            }
        })
    }

    fn push(&mut self, path: &Path, sample: &Sample, seen: &[Range]) -> Result<(), OutputError> {
        match self {
            TrajectorySink::Csv {
                file,
                rays,
                pending,
            } => {
                push_trajectory_fields(pending, sample);
                push_ray_fields(pending, *rays, seen);
                pending.push(b'\n');
                if pending.len() >= CSV_CHUNK {
                    file.write_all(pending).map_err(|e| out_err(path, e))?;
                    pending.clear();
                    // On to the disk while the next rows come: the final sync then
                    // waits for the last chunk only.
                    file.start_writeback().map_err(OutputError::from)?;
                }
                Ok(())
            }
            TrajectorySink::Parquet {
                writer,
                schema,
                pending,
                readings,
                rays,
            } => {
                pending.push(*sample);
                readings
                    .extend((0..*rays).map(|j| seen.get(j).and_then(|r| r.distance().map(to_f64))));
                if pending.len() == BATCH {
                    writer
                        .write(&trajectory_batch(pending, readings, *rays, schema))
                        .map_err(|e| out_err(path, e))?;
                    pending.clear();
                    readings.clear();
                }
                Ok(())
            }
        }
    }

    /// Everything written to the temporary file, not yet synced or in place.
    fn written(self, path: &Path) -> Result<WrittenFile, OutputError> {
        let file = match self {
            TrajectorySink::Csv {
                mut file, pending, ..
            } => {
                file.write_all(&pending).map_err(|e| out_err(path, e))?;
                file
            }
            TrajectorySink::Parquet {
                mut writer,
                schema,
                pending,
                readings,
                rays,
            } => {
                if !pending.is_empty() {
                    writer
                        .write(&trajectory_batch(&pending, &readings, rays, &schema))
                        .map_err(|e| out_err(path, e))?;
                }
                writer.into_inner().map_err(|e| out_err(path, e))?
            }
        };
        file.written().map_err(OutputError::from)
    }
}

/// Runs an episode (`run`, handed the sample observer) while writing its trajectory to
/// `path` in `format`, sample by sample, atomically: the file appears complete, or not at
/// all. Each sample also goes to `also` (a picture, say). Long episodes stream to disk in
/// constant memory (a CSV line, or a Parquet row group, at a time).
///
/// ```
/// use bugnav_sim::{Map, World, episode::{run_episode_with, EpisodeConfig}};
/// use bugnav_core::algorithms::wf::WallFollowOnly;
/// use bugnav_study::output::{stream_trajectory, TrajectoryFormat};
/// let map = concat!(env!("CARGO_MANIFEST_DIR"), "/../../examples/maps/room_box.toml");
/// let world = World::new(Map::load(map).unwrap());
/// let path = std::env::temp_dir().join(format!("bugnav-doc-stream-{}.csv", std::process::id()));
/// let cfg = EpisodeConfig { time_limit: 5.0, record_trajectory: false, ..EpisodeConfig::default() };
/// let mut samples = 0;
/// let (res, written) = stream_trajectory(
///     &path,
///     TrajectoryFormat::Csv,
///     |o| run_episode_with(&world, &mut WallFollowOnly::as_run(0), &cfg, o),
///     |_| samples += 1,
/// );
/// written.unwrap();
/// let text = std::fs::read_to_string(&path).unwrap();
/// assert_eq!(text.lines().count(), 1 + samples);
/// assert_eq!(samples, res.ticks as usize + 1); // every tick, then the final row
/// # std::fs::remove_file(&path).unwrap();
/// ```
pub fn stream_trajectory<T>(
    path: &Path,
    format: TrajectoryFormat,
    run: impl FnOnce(&mut dyn FnMut(&Sample)) -> T,
    mut also: impl FnMut(&Sample),
) -> (T, Result<(), OutputError>) {
    stream_trajectory_with_rays(
        path,
        format,
        0,
        |observer| run(&mut |s| observer(s, &[])),
        |s, _| also(s),
    )
}

/// [`stream_trajectory`] with `rays` ray columns ([`ray_column_names`]) after the
/// others, filled from the readings `run` hands its observer with each sample (as
/// [`bugnav_sim::episode::run_episode_seen`] does); with `rays` 0, exactly
/// [`stream_trajectory`]'s file.
pub fn stream_trajectory_with_rays<T>(
    path: &Path,
    format: TrajectoryFormat,
    rays: usize,
    run: impl FnOnce(&mut dyn FnMut(&Sample, &[Range])) -> T,
    also: impl FnMut(&Sample, &[Range]),
) -> (T, Result<(), OutputError>) {
    let (result, written) = stream_trajectory_unsynced(path, format, rays, run, also);
    let done = written.and_then(|w| w.commit().map_err(OutputError::from));
    (result, done)
}

/// [`stream_trajectory_with_rays`], stopping short of the sync and rename: the file is
/// put in place by [`WrittenFile::commit`], which another thread can wait on.
pub fn stream_trajectory_unsynced<T>(
    path: &Path,
    format: TrajectoryFormat,
    rays: usize,
    run: impl FnOnce(&mut dyn FnMut(&Sample, &[Range])) -> T,
    mut also: impl FnMut(&Sample, &[Range]),
) -> (T, Result<WrittenFile, OutputError>) {
    let mut rows = Rows::create(path, format, rays);
    let result = run(&mut |sample: &Sample, seen: &[Range]| {
        also(sample, seen);
        rows.push(sample, seen);
    });
    (result, rows.written())
}

/// A trajectory being written: its sink, or the first error, after which the rest of
/// the rows are passed over (the error is what the file's writing answers).
struct Rows<'p> {
    path: &'p Path,
    sink: Result<TrajectorySink, OutputError>,
}

impl<'p> Rows<'p> {
    fn create(path: &'p Path, format: TrajectoryFormat, rays: usize) -> Self {
        Rows {
            path,
            sink: TrajectorySink::create(path, format, rays),
        }
    }

    fn push(&mut self, sample: &Sample, seen: &[Range]) {
        if let Ok(s) = &mut self.sink
            && let Err(e) = s.push(self.path, sample, seen)
        {
            self.sink = Err(e);
        }
    }

    fn written(self) -> Result<WrittenFile, OutputError> {
        self.sink?.written(self.path)
    }
}

/// [`stream_trajectory_unsynced`] with the rows formatted and written by a thread of
/// their own, in batches, while `run` goes on, and then while `meanwhile` works on the
/// result (draws the pictures, say): the same file, byte for byte, in about the time of
/// the slower of the two (`bugnav run` on a machine with a core to spare). That thread
/// also syncs the file and, once the episode has come to its end (not if it unwinds),
/// renames it into place ([`WrittenFile::place`]) while `meanwhile` works: only its
/// folder's sync is left
/// ([`bugnav_mapio::fileio::sync_folders`]).
pub fn stream_trajectory_beside<T, R>(
    path: &Path,
    format: TrajectoryFormat,
    rays: usize,
    run: impl FnOnce(&mut dyn FnMut(&Sample, &[Range])) -> T,
    mut also: impl FnMut(&Sample, &[Range]),
    meanwhile: impl FnOnce(&T) -> R,
) -> (T, R, Result<Placed, OutputError>) {
    /// Samples per batch handed over.
    const BATCH: usize = 256;
    /// A batch: the samples, their readings end to end, and where each one's end.
    type Batch = (Vec<Sample>, Vec<Range>, Vec<usize>);
    std::thread::scope(|scope| {
        let (tx, rx) = std::sync::mpsc::sync_channel::<Batch>(4);
        // The writer hands each batch back emptied, to be filled again: a run's batches
        // are a few buffers reused, not a fresh one (and its page faults) every 256 ticks.
        let (back, spent) = std::sync::mpsc::channel::<Batch>();
        // Said once the episode has come to its end: only then is the file put in place
        // (an episode that unwinds drops the sender unsaid, and its rows stay a temporary
        // file, removed).
        let (ended, end) = std::sync::mpsc::channel::<()>();
        let writer = scope.spawn(move || {
            let mut rows = Rows::create(path, format, rays);
            for (mut samples, mut seen, mut ends) in rx {
                let mut start = 0;
                for (sample, &end) in samples.iter().zip(&ends) {
                    rows.push(sample, &seen[start..end]);
                    start = end;
                }
                samples.clear();
                seen.clear();
                ends.clear();
                let _ = back.send((samples, seen, ends));
            }
            let written = rows.written()?;
            if end.recv().is_err() {
                return Err(out_err(path, "the episode stopped before its end"));
            }
            written.place().map_err(OutputError::from)
        });
        let mut batch: Batch = Default::default();
        let result = run(&mut |sample: &Sample, seen: &[Range]| {
            also(sample, seen);
            if batch.0.capacity() == 0 {
                batch = spent.try_recv().unwrap_or_else(|_| {
                    (
                        Vec::with_capacity(BATCH),
                        Vec::with_capacity(BATCH * seen.len()),
                        Vec::with_capacity(BATCH),
                    )
                });
            }
            batch.0.push(*sample);
            batch.1.extend_from_slice(seen);
            batch.2.push(batch.1.len());
            if batch.0.len() == BATCH {
                // A writer that has stopped (its file failed) says so when joined.
                let _ = tx.send(std::mem::take(&mut batch));
            }
        });
        if !batch.0.is_empty() {
            let _ = tx.send(batch);
        }
        drop(tx);
        let _ = ended.send(());
        let also_done = meanwhile(&result);
        let written = writer.join().expect("the trajectory writer does not panic");
        (result, also_done, written)
    })
}

#[cfg(test)]
mod beside_tests {
    use super::*;
    use bugnav_core::algorithms::wf::WallFollowOnly;
    use bugnav_sim::episode::{EpisodeConfig, run_episode_seen};
    use bugnav_sim::{Map, World};

    fn files(dir: &Path) -> Vec<String> {
        let mut names: Vec<String> = std::fs::read_dir(dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().into_string().unwrap())
            .collect();
        names.sort();
        names
    }

    /// The writer puts the trajectory in place once the episode has come to its end,
    /// and not when it unwinds: then nothing is left, not even the temporary file.
    #[test]
    fn only_an_episode_that_ends_puts_its_trajectory_in_place() {
        let map = concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../../examples/maps/room_box.toml"
        );
        let world = World::new(Map::load(map).unwrap());
        let cfg = EpisodeConfig {
            time_limit: 60.0,
            record_trajectory: false,
            ..EpisodeConfig::default()
        };
        let dir = std::env::temp_dir().join(format!("bugnav-beside-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("trajectory.csv");
        let unwound = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
            stream_trajectory_beside(
                &path,
                TrajectoryFormat::Csv,
                24,
                |o| {
                    let mut seen = 0;
                    run_episode_seen(&world, &mut WallFollowOnly::as_run(0), &cfg, &mut |s, r| {
                        seen += 1;
                        assert!(seen < 400, "the episode fails part-way");
                        o(s, r)
                    })
                },
                |_, _| {},
                |_| (),
            )
        }));
        assert!(unwound.is_err());
        assert_eq!(files(&dir), Vec::<String>::new());
        let (res, (), placed) = stream_trajectory_beside(
            &path,
            TrajectoryFormat::Csv,
            24,
            |o| run_episode_seen(&world, &mut WallFollowOnly::as_run(0), &cfg, o),
            |_, _| {},
            |_| (),
        );
        bugnav_mapio::fileio::sync_folders([placed.unwrap()]).unwrap();
        assert_eq!(files(&dir), ["trajectory.csv"]);
        let rows = std::fs::read_to_string(&path).unwrap().lines().count();
        assert_eq!(rows, 1 + res.ticks as usize + 1);
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
