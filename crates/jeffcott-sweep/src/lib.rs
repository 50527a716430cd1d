//! The sweep engine: long parameter sweeps that survive being killed, split across a
//! cluster, and bad cells. Used by every `map` kind of the command line; `bifurcation` (a
//! sequential continuation) reuses its record and checkpoint files without shards: what a
//! step computes, the carried state and the stop rules are the library's
//! (`jeffcott::dynamics::diagram::BifurcationSweep`, restartable from its records), and the
//! command line only persists each record here and replays them on `--resume`.
//!
//! # Design notes: why a crate of its own
//!
//! The core library (`jeffcott`) is pure: values in, values out, no files, no printing.
//! The sweep engine is all files (a record, a checkpoint appended row by row, shard files,
//! atomic renames, the output-directory rule of [`out_dir`]) and a progress bar on a
//! terminal, so it cannot live there. It lived in the command line, where a second front end
//! (the Python package) could not reach it without depending on the whole command line
//! (clap, plotters). Here it depends only on `jeffcott` (for the typed map cells' panic
//! message), `csv`, `serde_json`, `rayon` and `indicatif`, and is generic over the rows:
//! [`SweepCells`] says how to compute a cell as a typed row, write it as CSV fields and read
//! it back (`jeffcott-cli`'s `map_cmd::MapCells` does it for `jeffcott::map::MapCell`);
//! [`run`] keeps the older interface of rows of text. The command line re-exports this crate
//! as `jeffcott_cli::sweep`, so code written against `crate::sweep::run` compiles unchanged.
//!
//! # Streaming
//!
//! [`run_streamed`] passes the rows to a sink in index order as they complete (workers take
//! the missing cells in index order, at most [`WINDOW`] ahead of the oldest one not passed
//! on); rows already in the checkpoint are read back by their byte offset when their turn
//! comes. [`merge_plan`] checks and indexes shard files; [`MergePlan::stream`] passes their
//! rows on in index order. Memory does not grow with the sweep beyond a few bytes per cell.
//!
//! # Plugging a sweep in
//!
//! A sweep is
//! - a number of cells `n_cells`, each with a stable index `0..n_cells` (for maps the
//!   grid's row-major order, Omega fastest: [`jeffcott::maps::Grid::cell`]);
//! - a function `cell(index) -> Result<row fields, error message>`, run in parallel
//!   (rayon), pure: the row depends on the index and the recorded parameters only, never on
//!   the thread count or on the order of evaluation;
//! - a function `error_row(index, message) -> row fields` for cells whose function failed
//!   (or panicked): by convention the cell's coordinates, region `error`, empty fields and
//!   the message in a last `error` column;
//! - the CSV header of a row (`columns`) and the run's parameters as JSON (`parameters`:
//!   everything that determines the rows, nothing that does not, e.g. not `--out`, the
//!   thread count or `--no-plots`).
//!
//! [`run`] returns the rows in index order (or, for a shard, writes them), and the caller
//! writes its outputs from the rows alone, so that a fresh run, a resumed run and a merge
//! of shards (`jeffcott merge`, [`merge_plan`]) produce the same files. Then it calls [`complete`].
//!
//! # Files in the output directory (`NAME` is the sweep's name, e.g. `map`)
//! - `NAME.sweep.json`: `{"format", "name", "jeffcott_version", "parameters", "columns",
//!   "cells", "shard"}`, written atomically before the first cell. `--resume` and `merge`
//!   refuse to go on when the parameters (or version, columns, cell count, shard) differ,
//!   naming each differing key.
//! - `NAME.partial.csv`: the checkpoint, header `index,<columns>`, then one line per
//!   finished cell in completion order, each written with one `write` call as soon as the
//!   cell is done (no user-space buffering). A killed run leaves at most one torn last line
//!   (no final newline); `--resume` drops it (truncates the file there), keeps every other
//!   row and computes only the missing cells. Removed by [`complete`] once the final outputs
//!   exist.
//! - `NAME.shard.csv` (with `--shard K/N`): the shard's rows, `index,<columns>` sorted by
//!   index, written atomically when the shard is finished; `jeffcott merge` joins them.
//!
//! # Sharding
//! `--shard K/N` (1 <= K <= N) takes the cells with `index % N == K - 1` (round robin:
//! slow cells cluster in parameter space, so every shard gets a fair share of them).
//!
//! # Output directories
//! The rule of [`out_dir`]: a fresh run refuses an existing non-empty directory
//! unless `--force` (which removes the sweep's own outputs and stale checkpoint files
//! first; other files stay).
//! `--resume` continues the sweep recorded in the directory; on an empty or missing
//! directory it starts afresh, and on a finished one it does nothing, so a requeued cluster
//! job can always pass `--resume`.

use indicatif::{ProgressBar, ProgressStyle};
use serde_json::{json, Value};
use std::collections::BTreeMap;
use std::fs::{File, OpenOptions};
use std::io::{IsTerminal, Read, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{mpsc, Condvar, Mutex};

/// Format tag of `NAME.sweep.json`.
pub const FORMAT: &str = "jeffcott-sweep/1";

/// A shard `K/N` of a sweep: the cells with `index % N == K - 1`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Shard {
    /// Which shard, 1-based.
    pub k: usize,
    /// How many shards.
    pub n: usize,
}

impl Shard {
    /// Parse `K/N` with `1 <= K <= N`.
    pub fn parse(s: &str) -> Result<Shard, String> {
        let bad = |why: &str| format!("invalid --shard '{s}': {why}");
        let (k, n) = s
            .split_once('/')
            .ok_or_else(|| bad("expected K/N, e.g. 2/3"))?;
        let num = |t: &str, what: &str| {
            t.trim()
                .parse::<usize>()
                .map_err(|_| bad(&format!("{what} = '{t}' is not a whole number")))
        };
        let (k, n) = (num(k, "K")?, num(n, "N")?);
        if n == 0 {
            return Err(bad("N must be at least 1"));
        }
        if k == 0 || k > n {
            return Err(bad(&format!("K must be in [1, N] = [1, {n}], got {k}")));
        }
        Ok(Shard { k, n })
    }

    /// Whether cell `index` belongs to this shard.
    pub fn contains(&self, index: usize) -> bool {
        index % self.n == self.k - 1
    }

    /// The shard's cells among `0..n_cells`, in index order.
    pub fn cells(&self, n_cells: usize) -> impl Iterator<Item = usize> {
        (self.k - 1..n_cells).step_by(self.n)
    }

    fn json(this: Option<Shard>) -> Value {
        this.map_or(Value::Null, |s| json!({"k": s.k, "n": s.n}))
    }

    fn from_json(v: &Value) -> Option<Shard> {
        Some(Shard {
            k: v.get("k")?.as_u64()? as usize,
            n: v.get("n")?.as_u64()? as usize,
        })
    }
}

pub use crate::out_dir::{is_empty_dir, OutMode};

pub mod out_dir;

/// Write `bytes` to `path` atomically: a hidden temporary file in the same directory,
/// renamed over `path` (errors name `path` and its directory, not the temporary file).
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), String> {
    let dir = path.parent().unwrap_or(Path::new("."));
    let name = path.file_name().and_then(|n| n.to_str()).unwrap_or("out");
    let tmp: PathBuf = dir.join(format!(".{name}.tmp{}", std::process::id()));
    let fail = |e: std::io::Error| {
        let _ = std::fs::remove_file(&tmp);
        format!(
            "cannot write {} (in {}): {e}",
            path.display(),
            dir.display()
        )
    };
    let mut f = File::create(&tmp).map_err(fail)?;
    f.write_all(bytes).map_err(fail)?;
    f.sync_all().ok();
    drop(f);
    std::fs::rename(&tmp, path).map_err(fail)
}

/// A sweep's description (see the module doc).
pub struct Sweep<'a> {
    /// File stem and progress label: `map`, `bifurcation`.
    pub name: &'a str,
    /// Header of a row.
    pub columns: Vec<String>,
    /// Number of cells.
    pub n_cells: usize,
    /// The run's parameters, recorded and checked on resume and merge.
    pub parameters: Value,
    /// Compute only this shard.
    pub shard: Option<Shard>,
    /// Output directory.
    pub out: &'a Path,
    /// Fresh, force or resume.
    pub mode: OutMode,
}

/// What [`run`] did.
#[derive(Debug)]
pub enum Outcome {
    /// Every cell is done: the rows in index order, with statistics.
    Rows {
        /// One row per cell, index order.
        rows: Vec<Vec<String>>,
        /// Cells taken from the checkpoint.
        resumed: usize,
        /// Cells computed in this run.
        computed: usize,
    },
    /// A shard is done and its rows are in the file.
    ShardWritten {
        /// `NAME.shard.csv`.
        path: PathBuf,
        /// Number of rows.
        cells: usize,
    },
    /// `--resume` found the sweep already finished; nothing was done.
    AlreadyComplete,
}

impl Sweep<'_> {
    fn file(&self, suffix: &str) -> PathBuf {
        self.out.join(format!("{}.{suffix}", self.name))
    }

    /// The content of `NAME.sweep.json`.
    pub fn record(&self) -> Value {
        json!({
            "format": FORMAT,
            "name": self.name,
            "jeffcott_version": env!("CARGO_PKG_VERSION"),
            "parameters": self.parameters,
            "columns": self.columns,
            "cells": self.n_cells,
            "shard": Shard::json(self.shard),
        })
    }

    fn header(&self) -> Vec<String> {
        std::iter::once("index".to_string())
            .chain(self.columns.iter().cloned())
            .collect()
    }

    fn cell_indices(&self) -> Vec<usize> {
        match self.shard {
            Some(s) => s.cells(self.n_cells).collect(),
            None => (0..self.n_cells).collect(),
        }
    }
}

/// Keys of two JSON values that differ, as `path: a vs b` (objects recursively; at most
/// 20 entries).
pub fn json_differences(a: &Value, b: &Value) -> Vec<String> {
    fn walk(path: &str, a: &Value, b: &Value, out: &mut Vec<String>) {
        match (a, b) {
            (Value::Object(x), Value::Object(y)) => {
                let keys: std::collections::BTreeSet<&String> = x.keys().chain(y.keys()).collect();
                for k in keys {
                    let p = if path.is_empty() {
                        k.clone()
                    } else {
                        format!("{path}.{k}")
                    };
                    let null = Value::Null;
                    walk(
                        &p,
                        x.get(k).unwrap_or(&null),
                        y.get(k).unwrap_or(&null),
                        out,
                    );
                }
            }
            _ if a != b => out.push(format!("{path}: {a} vs {b}")),
            _ => {}
        }
    }
    let mut out = Vec::new();
    walk("", a, b, &mut out);
    out.truncate(20);
    out
}

/// Read a JSON file.
pub fn read_json(path: &Path) -> Result<Value, String> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| format!("cannot read {}: {e}", path.display()))?;
    serde_json::from_str(&text).map_err(|e| format!("{} is not valid JSON: {e}", path.display()))
}

/// Scan the rows of a checkpoint or shard file in file order, checked against the sweep:
/// header, field counts, indices in range and in the shard. `row(index, offset, fields)`
/// is called for each row (`offset`: where its line starts). A last line without its
/// newline is torn: with `repair`, the file is truncated before it (and a note printed);
/// otherwise it is an error. The file is read as a stream (never whole into memory).
pub fn scan_rows(
    path: &Path,
    header: &[String],
    n_cells: usize,
    shard: Option<Shard>,
    repair: bool,
    row: &mut dyn FnMut(usize, u64, &csv::StringRecord) -> Result<(), String>,
) -> Result<(), String> {
    let cannot = |e: std::io::Error| format!("cannot read {}: {e}", path.display());
    let len = std::fs::metadata(path).map_err(cannot)?.len();
    let complete = complete_len(path, len).map_err(cannot)?;
    if complete < len {
        if !repair {
            return Err(format!(
                "{}: the last line is incomplete (no newline)",
                path.display()
            ));
        }
        let f = OpenOptions::new()
            .write(true)
            .open(path)
            .map_err(|e| format!("cannot open {}: {e}", path.display()))?;
        f.set_len(complete)
            .map_err(|e| format!("cannot truncate {}: {e}", path.display()))?;
        eprintln!(
            "jeffcott: {}: dropped a torn last line ({} bytes)",
            path.display(),
            len - complete
        );
    }
    let file = File::open(path).map_err(cannot)?;
    let mut reader = csv::ReaderBuilder::new()
        .has_headers(false)
        .flexible(true)
        .from_reader(std::io::BufReader::with_capacity(1 << 16, file).take(complete));
    let mut rec = csv::StringRecord::new();
    let mut line = 0;
    loop {
        let more = reader
            .read_record(&mut rec)
            .map_err(|e| format!("{}: line {}: {e}", path.display(), line + 1))?;
        if !more {
            break;
        }
        line += 1;
        if line == 1 {
            if rec.iter().ne(header.iter().map(String::as_str)) {
                return Err(format!(
                    "{}: header {:?} is not this sweep's {:?}",
                    path.display(),
                    rec.iter().collect::<Vec<_>>().join(","),
                    header.join(",")
                ));
            }
            continue;
        }
        let bad = |why: String| format!("{}: line {line}: {why}", path.display());
        if rec.len() != header.len() {
            return Err(bad(format!(
                "{} fields, expected {} (corrupt file)",
                rec.len(),
                header.len()
            )));
        }
        let index: usize = rec[0]
            .parse()
            .map_err(|_| bad(format!("index '{}' is not a whole number", &rec[0])))?;
        if index >= n_cells {
            return Err(bad(format!("cell {index} is out of range 0..{n_cells}")));
        }
        if let Some(s) = shard.filter(|s| !s.contains(index)) {
            return Err(bad(format!("cell {index} is not in shard {}/{}", s.k, s.n)));
        }
        let offset = rec.position().map_or(0, |p| p.byte());
        row(index, offset, &rec).map_err(bad)?;
    }
    Ok(())
}

/// The length of the file up to and including its last newline.
fn complete_len(path: &Path, len: u64) -> std::io::Result<u64> {
    let mut f = File::open(path)?;
    let mut end = len;
    let mut buf = vec![0u8; 1 << 16];
    while end > 0 {
        let start = end.saturating_sub(buf.len() as u64);
        let n = (end - start) as usize;
        let got = read_at(&mut f, &mut buf[..n], start)?;
        if let Some(i) = buf[..got].iter().rposition(|&b| b == b'\n') {
            return Ok(start + i as u64 + 1);
        }
        end = start;
    }
    Ok(0)
}

/// The rows of a checkpoint or shard file, `index -> fields`, checked against the
/// sweep ([`scan_rows`]; a cell present twice must have identical rows). Holds every row:
/// for long sweeps, [`index_rows`].
pub fn read_rows(
    path: &Path,
    header: &[String],
    n_cells: usize,
    shard: Option<Shard>,
    repair: bool,
) -> Result<BTreeMap<usize, Vec<String>>, String> {
    let mut rows = BTreeMap::new();
    scan_rows(
        path,
        header,
        n_cells,
        shard,
        repair,
        &mut |index, _, rec| {
            let row: Vec<String> = rec.iter().skip(1).map(String::from).collect();
            match rows.insert(index, row.clone()) {
                Some(old) if old != row => {
                    Err(format!("cell {index} appears twice with different rows"))
                }
                _ => Ok(()),
            }
        },
    )?;
    Ok(rows)
}

/// Where each row of a checkpoint or shard file starts ([`scan_rows`]; a cell present
/// twice must have identical rows; the first is used).
pub fn index_rows(
    path: &Path,
    header: &[String],
    n_cells: usize,
    shard: Option<Shard>,
    repair: bool,
) -> Result<RowIndex, String> {
    let mut ix = RowIndex::new(n_cells);
    let mut reader: Option<CheckpointReader> = None;
    scan_rows(
        path,
        header,
        n_cells,
        shard,
        repair,
        &mut |index, offset, rec| {
            let Some(old) = ix.offset(index) else {
                ix.offsets[index] = offset;
                return Ok(());
            };
            if reader.is_none() {
                reader = Some(CheckpointReader::open(path)?);
            }
            let first = reader.as_mut().expect("open").row_at(old, index)?;
            if first.iter().map(String::as_str).ne(rec.iter().skip(1)) {
                return Err(format!("cell {index} appears twice with different rows"));
            }
            Ok(())
        },
    )?;
    Ok(ix)
}

/// One CSV line (with its newline) from fields.
pub fn csv_line(fields: &[String]) -> Result<Vec<u8>, String> {
    let mut w = csv::Writer::from_writer(Vec::new());
    w.write_record(fields).map_err(|e| e.to_string())?;
    w.into_inner().map_err(|e| e.to_string())
}

/// A CSV file from a header and rows.
pub fn csv_file<'a>(
    header: &[String],
    rows: impl Iterator<Item = &'a Vec<String>>,
) -> Result<Vec<u8>, String> {
    let mut w = csv::Writer::from_writer(Vec::new());
    w.write_record(header).map_err(|e| e.to_string())?;
    for r in rows {
        w.write_record(r).map_err(|e| e.to_string())?;
    }
    w.into_inner().map_err(|e| e.to_string())
}

/// The output-directory rule ([`crate::out_dir`]) for a sweep's fresh or forced start: a
/// refusal offers `--resume` when `dir` holds a recorded sweep.
pub fn check_out_dir(dir: &Path, force: bool) -> Result<(), String> {
    let mode = if force {
        OutMode::Force
    } else {
        OutMode::Fresh
    };
    let hint = sweep_name_in(dir).is_ok();
    crate::out_dir::prepare_out_dir(dir, mode, hint, &[]).map(|_| ())
}

/// Remove a file if it exists.
pub fn remove_if_exists(p: &Path) -> Result<(), String> {
    match std::fs::remove_file(p) {
        Ok(()) => Ok(()),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(()),
        Err(e) => Err(format!("cannot remove {}: {e}", p.display())),
    }
}

fn progress(n: usize, done: usize, label: &str) -> ProgressBar {
    if !std::io::stderr().is_terminal() {
        return ProgressBar::hidden();
    }
    let pb = ProgressBar::new(n as u64);
    if let Ok(style) =
        ProgressStyle::with_template("{msg} [{bar:40}] {pos}/{len} cells, {per_sec}, eta {eta}")
    {
        pb.set_style(style.progress_chars("=> "));
    }
    pb.set_message(label.to_string());
    pb.set_position(done as u64);
    pb.reset_eta();
    pb
}

/// Start a fresh checkpoint: record, then the partial file's header.
pub fn start_fresh(s: &Sweep) -> Result<(), String> {
    for suffix in ["partial.csv", "shard.csv", "sweep.json"] {
        remove_if_exists(&s.file(suffix))?;
    }
    let text = serde_json::to_string_pretty(&s.record()).map_err(|e| e.to_string())?;
    write_atomic(&s.file("sweep.json"), text.as_bytes())?;
    write_atomic(&s.file("partial.csv"), &csv_line(&s.header())?)
}

/// How a resumed sweep stands.
pub enum Resumed {
    /// Nothing to resume: start afresh.
    Fresh,
    /// Finished already.
    Done,
    /// The checkpoint's rows.
    Partial(BTreeMap<usize, Vec<String>>),
}

/// Where a resumed sweep stands, before its checkpoint is read.
enum ResumeAt {
    Fresh,
    Done,
    /// The checkpoint (present, possibly just created with its header).
    Checkpoint(PathBuf),
}

/// Check the recorded sweep against `s` (see the module doc).
fn resume_at(s: &Sweep, final_files: &[&str]) -> Result<ResumeAt, String> {
    crate::out_dir::refuse_file(s.out)?;
    let rec_path = s.file("sweep.json");
    if !rec_path.exists() {
        if !s.out.exists() || is_empty_dir(s.out) {
            eprintln!(
                "jeffcott: --resume: nothing to resume in {}, starting the sweep",
                s.out.display()
            );
            return Ok(ResumeAt::Fresh);
        }
        return Err(format!(
            "--resume: {} is not a sweep directory (no {})",
            s.out.display(),
            rec_path.display()
        ));
    }
    let old = read_json(&rec_path)?;
    let diff = json_differences(&old, &s.record());
    if !diff.is_empty() {
        return Err(format!(
            "--resume: this command's parameters differ from the sweep recorded in {} \
             (recorded vs now): {}",
            rec_path.display(),
            diff.join("; ")
        ));
    }
    let partial = s.file("partial.csv");
    if !partial.exists() {
        let finished = s.file("shard.csv").exists() && s.shard.is_some()
            || s.shard.is_none() && final_files.iter().all(|f| s.out.join(f).exists());
        if finished {
            return Ok(ResumeAt::Done);
        }
        write_atomic(&partial, &csv_line(&s.header())?)?;
    }
    Ok(ResumeAt::Checkpoint(partial))
}

/// After reading the checkpoint: a file left empty by the repair gets its header again.
fn reheader(s: &Sweep, partial: &Path) -> Result<(), String> {
    if std::fs::metadata(partial).map_or(0, |m| m.len()) == 0 {
        write_atomic(partial, &csv_line(&s.header())?)?;
    }
    Ok(())
}

/// Check the recorded sweep against `s` and read its checkpoint (see the module doc).
pub fn resume_state(s: &Sweep, final_files: &[&str]) -> Result<Resumed, String> {
    match resume_at(s, final_files)? {
        ResumeAt::Fresh => Ok(Resumed::Fresh),
        ResumeAt::Done => Ok(Resumed::Done),
        ResumeAt::Checkpoint(partial) => {
            let rows = read_rows(&partial, &s.header(), s.n_cells, s.shard, true)?;
            reheader(s, &partial)?;
            Ok(Resumed::Partial(rows))
        }
    }
}

/// [`resume_state`] for [`run_streamed`]: `None` when the sweep is finished; a fresh
/// start is made here.
fn resume_index(s: &Sweep, final_files: &[&str]) -> Result<Option<RowIndex>, String> {
    match resume_at(s, final_files)? {
        ResumeAt::Fresh => {
            start_fresh(s)?;
            Ok(Some(RowIndex::new(s.n_cells)))
        }
        ResumeAt::Done => Ok(None),
        ResumeAt::Checkpoint(partial) => {
            let ix = index_rows(&partial, &s.header(), s.n_cells, s.shard, true)?;
            reheader(s, &partial)?;
            Ok(Some(ix))
        }
    }
}

/// A sweep's cells as typed rows: how to compute one, write it as fields and read it back.
/// [`run_streamed`] runs any such sweep; [`run`] is the same engine with rows of text.
pub trait SweepCells: Sync {
    /// A computed row.
    type Row: Send;
    /// Compute cell `index` (pure: the row depends on the index and the recorded
    /// parameters only). A failure is a row too (region `error`, see the module doc): never
    /// panic.
    fn compute(&self, index: usize) -> Self::Row;
    /// The row's fields, one per column.
    fn fields(&self, row: &Self::Row) -> Vec<String>;
    /// A row read back from the checkpoint (fields as [`SweepCells::fields`] wrote them).
    fn parse(&self, index: usize, fields: &[String]) -> Result<Self::Row, String>;
}

/// The rows of text of [`run`]: a closure per cell and one for failed cells.
struct TextCells<'a, C, E> {
    cell: &'a C,
    error_row: &'a E,
    ncol: usize,
}

impl<C, E> SweepCells for TextCells<'_, C, E>
where
    C: Fn(usize) -> Result<Vec<String>, String> + Sync,
    E: Fn(usize, &str) -> Vec<String> + Sync,
{
    type Row = Vec<String>;

    fn compute(&self, k: usize) -> Vec<String> {
        let r = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| (self.cell)(k)))
            .unwrap_or_else(|p| Err(jeffcott::map::panic_message(p)));
        match r {
            Ok(row) if row.len() == self.ncol => row,
            Ok(row) => (self.error_row)(
                k,
                &format!("internal: {} fields, expected {}", row.len(), self.ncol),
            ),
            Err(msg) => (self.error_row)(k, &msg.replace(['\n', '\r'], " ")),
        }
    }

    fn fields(&self, row: &Vec<String>) -> Vec<String> {
        row.clone()
    }

    fn parse(&self, _: usize, fields: &[String]) -> Result<Vec<String>, String> {
        Ok(fields.to_vec())
    }
}

/// Run the sweep (see the module doc) and return its rows in index order. `final_files`
/// are the caller's outputs of a whole sweep (e.g. `map.csv`): their presence with no
/// checkpoint means a resumed sweep is finished. Holds every row: for long sweeps use
/// [`run_streamed`].
pub fn run<C, E>(s: &Sweep, final_files: &[&str], cell: C, error_row: E) -> Result<Outcome, String>
where
    C: Fn(usize) -> Result<Vec<String>, String> + Sync,
    E: Fn(usize, &str) -> Vec<String> + Sync,
{
    let cells = TextCells {
        cell: &cell,
        error_row: &error_row,
        ncol: s.columns.len(),
    };
    let mut rows = Vec::new();
    let mut sink = |_: usize, r: &Vec<String>, _: &[String]| {
        rows.push(r.clone());
        Ok(())
    };
    Ok(match run_streamed(s, final_files, &cells, &mut sink)? {
        Streamed::AlreadyComplete => Outcome::AlreadyComplete,
        Streamed::ShardWritten { path, cells } => Outcome::ShardWritten { path, cells },
        Streamed::Done { resumed, computed } => Outcome::Rows {
            rows,
            resumed,
            computed,
        },
    })
}

/// What [`run_streamed`] did.
#[derive(Debug)]
pub enum Streamed {
    /// Every cell went to the sink, in index order.
    Done {
        /// Cells taken from the checkpoint.
        resumed: usize,
        /// Cells computed in this run.
        computed: usize,
    },
    /// A shard is done and its rows are in the file.
    ShardWritten {
        /// `NAME.shard.csv`.
        path: PathBuf,
        /// Number of rows.
        cells: usize,
    },
    /// `--resume` found the sweep already finished; nothing was done.
    AlreadyComplete,
}

/// How far ahead of the oldest unfinished cell the workers may run (rows waiting to be
/// passed on in index order are held in memory: at most this many).
pub const WINDOW: usize = 8192;

/// Run the sweep (see the module doc), passing every row to `sink` in index order, each
/// once, as it becomes available: a fresh, a resumed and a sharded run give the sink the
/// same rows. Memory does not grow with the number of cells beyond 8 bytes per cell (where
/// each checkpointed row is) and [`WINDOW`] rows: the workers take the missing cells in
/// index order and wait when they are that far ahead of the oldest one not passed on;
/// checkpointed rows are read back from the checkpoint when their turn comes. For a
/// shard, the rows go to `NAME.shard.csv` (the sink is not called).
pub fn run_streamed<C: SweepCells>(
    s: &Sweep,
    final_files: &[&str],
    cells: &C,
    sink: &mut dyn FnMut(usize, &C::Row, &[String]) -> Result<(), String>,
) -> Result<Streamed, String> {
    // The sweep's own files: its outputs and its picture `NAME.png`, `.svg` (start_fresh
    // removes the checkpoints).
    let hint = s.mode == OutMode::Fresh && sweep_name_in(s.out).is_ok();
    let mut own: Vec<String> = crate::out_dir::pictures(&[s.name]);
    own.extend(final_files.iter().map(|f| f.to_string()));
    let own: Vec<&str> = own.iter().map(String::as_str).collect();
    crate::out_dir::prepare_out_dir(s.out, s.mode, hint, &own)?;
    let index = if s.mode != OutMode::Resume {
        start_fresh(s)?;
        RowIndex::new(s.n_cells)
    } else {
        match resume_index(s, final_files)? {
            None => return Ok(Streamed::AlreadyComplete),
            Some(ix) => ix,
        }
    };
    let partial_path = s.file("partial.csv");
    let order: Vec<usize> = s.cell_indices();
    let todo: Vec<usize> = order.iter().copied().filter(|&k| !index.has(k)).collect();
    let resumed = order.len() - todo.len();
    let mut shard_file = match s.shard {
        Some(_) => {
            let mut f = StreamFile::create(&s.file("shard.csv"))?;
            f.write(&csv_line(&s.header())?)?;
            Some(f)
        }
        None => None,
    };
    let pb = progress(order.len(), resumed, s.name);
    let mut reader = CheckpointReader::open(&partial_path)?;
    let mut partial = OpenOptions::new()
        .append(true)
        .open(&partial_path)
        .map_err(|e| format!("cannot open {}: {e}", partial_path.display()))?;
    let mut emit = |k: usize, row: &C::Row, fields: &[String]| -> Result<(), String> {
        match shard_file.as_mut() {
            Some(f) => f.write(&csv_line(&indexed(k, fields))?),
            None => sink(k, row, fields),
        }
    };
    let threads = rayon::current_num_threads().max(1);
    let next = AtomicUsize::new(0);
    let gate = (Mutex::new((0usize, false)), Condvar::new());
    let (tx, rx) = mpsc::channel::<(usize, C::Row, Vec<String>)>();
    let mut computed = 0;
    std::thread::scope(|scope| -> Result<(), String> {
        for _ in 0..threads {
            let tx = tx.clone();
            let (next, gate, todo) = (&next, &gate, &todo);
            scope.spawn(move || loop {
                let p = next.fetch_add(1, Ordering::Relaxed);
                if p >= todo.len() {
                    break;
                }
                {
                    let mut g = gate.0.lock().unwrap_or_else(|e| e.into_inner());
                    while !g.1 && p >= g.0 + WINDOW {
                        g = gate.1.wait(g).unwrap_or_else(|e| e.into_inner());
                    }
                    if g.1 {
                        break;
                    }
                }
                let row = cells.compute(todo[p]);
                let fields = cells.fields(&row);
                if tx.send((p, row, fields)).is_err() {
                    break;
                }
            });
        }
        drop(tx);
        let mut ready: BTreeMap<usize, (C::Row, Vec<String>)> = BTreeMap::new();
        let mut pos = 0;
        let mut pass_on = || -> Result<(), String> {
            for &k in &order {
                if let Some(off) = index.offset(k) {
                    let fields = reader.row_at(off, k)?;
                    let row = cells.parse(k, &fields)?;
                    emit(k, &row, &fields)?;
                    continue;
                }
                while !ready.contains_key(&pos) {
                    let (p, row, fields) = rx
                        .recv()
                        .map_err(|_| "internal: the sweep's workers stopped".to_string())?;
                    let line = csv_line(&indexed(todo[p], &fields))?;
                    write_line(&mut partial, &line, &partial_path)?;
                    pb.inc(1);
                    computed += 1;
                    ready.insert(p, (row, fields));
                }
                let (row, fields) = ready.remove(&pos).expect("present");
                emit(k, &row, &fields)?;
                pos += 1;
                gate.0.lock().unwrap_or_else(|e| e.into_inner()).0 = pos;
                gate.1.notify_all();
            }
            Ok(())
        };
        let r = pass_on();
        gate.0.lock().unwrap_or_else(|e| e.into_inner()).1 = true;
        gate.1.notify_all();
        r
    })?;
    pb.finish_and_clear();
    drop(partial);
    if let (Some(sh), Some(f)) = (s.shard, shard_file) {
        let path = s.file("shard.csv");
        f.commit()?;
        remove_if_exists(&partial_path)?;
        eprintln!("jeffcott: shard {}/{} done", sh.k, sh.n);
        return Ok(Streamed::ShardWritten {
            path,
            cells: order.len(),
        });
    }
    Ok(Streamed::Done { resumed, computed })
}

fn indexed(k: usize, fields: &[String]) -> Vec<String> {
    let mut v = Vec::with_capacity(fields.len() + 1);
    v.push(k.to_string());
    v.extend(fields.iter().cloned());
    v
}

/// Where each checkpointed row starts in its file (`u64::MAX`: not there).
pub struct RowIndex {
    offsets: Vec<u64>,
}

impl RowIndex {
    /// No rows, for `n_cells` cells.
    pub fn new(n_cells: usize) -> Self {
        RowIndex {
            offsets: vec![u64::MAX; n_cells],
        }
    }

    /// Whether cell `k` is there.
    pub fn has(&self, k: usize) -> bool {
        self.offsets[k] != u64::MAX
    }

    /// Where cell `k`'s row starts.
    pub fn offset(&self, k: usize) -> Option<u64> {
        Some(self.offsets[k]).filter(|&o| o != u64::MAX)
    }

    /// Number of rows there.
    pub fn count(&self) -> usize {
        self.offsets.iter().filter(|&&o| o != u64::MAX).count()
    }
}

/// Reads single rows of a checkpoint or shard file by their offset.
pub struct CheckpointReader {
    file: File,
    path: PathBuf,
}

impl CheckpointReader {
    /// Open `path` for reading.
    pub fn open(path: &Path) -> Result<Self, String> {
        Ok(CheckpointReader {
            file: File::open(path).map_err(|e| format!("cannot read {}: {e}", path.display()))?,
            path: path.to_path_buf(),
        })
    }

    /// The fields (without the index) of the row of cell `k` starting at `offset`.
    pub fn row_at(&mut self, offset: u64, k: usize) -> Result<Vec<String>, String> {
        let bad = |why: String| format!("{}: row of cell {k}: {why}", self.path.display());
        let mut line = Vec::new();
        let mut chunk = vec![0u8; 1024];
        loop {
            let n = read_at(&mut self.file, &mut chunk, offset + line.len() as u64)
                .map_err(|e| bad(e.to_string()))?;
            if n == 0 {
                return Err(bad("no newline (corrupt file)".into()));
            }
            if let Some(i) = chunk[..n].iter().position(|&b| b == b'\n') {
                line.extend_from_slice(&chunk[..=i]);
                break;
            }
            line.extend_from_slice(&chunk[..n]);
        }
        let fields = split_line(&line).map_err(&bad)?;
        if fields.first().map(String::as_str) != Some(k.to_string().as_str()) {
            return Err(bad(format!("index field is {:?}", fields.first())));
        }
        Ok(fields.into_iter().skip(1).collect())
    }
}

/// The fields of one CSV line (with its newline): split at commas when nothing is quoted
/// (the rows of numbers and words), else by the CSV reader.
fn split_line(line: &[u8]) -> Result<Vec<String>, String> {
    let text = std::str::from_utf8(line).map_err(|e| e.to_string())?;
    let text = text.strip_suffix('\n').unwrap_or(text);
    let text = text.strip_suffix('\r').unwrap_or(text);
    if !text.contains('"') {
        return Ok(text.split(',').map(String::from).collect());
    }
    let mut r = csv::ReaderBuilder::new()
        .has_headers(false)
        .flexible(true)
        .from_reader(line);
    let rec = r
        .records()
        .next()
        .ok_or("empty line")?
        .map_err(|e| e.to_string())?;
    Ok(rec.iter().map(String::from).collect())
}

#[cfg(unix)]
fn read_at(f: &mut File, buf: &mut [u8], offset: u64) -> std::io::Result<usize> {
    std::os::unix::fs::FileExt::read_at(f, buf, offset)
}

#[cfg(not(unix))]
fn read_at(f: &mut File, buf: &mut [u8], offset: u64) -> std::io::Result<usize> {
    use std::io::{Read, Seek, SeekFrom};
    f.seek(SeekFrom::Start(offset))?;
    f.read(buf)
}

/// A file written as a stream and put in place atomically: rows go to a hidden temporary
/// file in the same directory, renamed to the final name by [`StreamFile::commit`]; dropped
/// without a commit, the temporary file is removed.
pub struct StreamFile {
    w: Option<std::io::BufWriter<File>>,
    tmp: PathBuf,
    path: PathBuf,
}

impl StreamFile {
    /// Start writing `path`.
    pub fn create(path: &Path) -> Result<Self, String> {
        let dir = path.parent().unwrap_or(Path::new("."));
        let name = path.file_name().and_then(|n| n.to_str()).unwrap_or("out");
        let tmp = dir.join(format!(".{name}.tmp{}", std::process::id()));
        // Temporary files of runs killed before their commit.
        let stale = format!(".{name}.tmp");
        for e in std::fs::read_dir(dir).into_iter().flatten().flatten() {
            if e.file_name()
                .to_str()
                .is_some_and(|n| n.starts_with(&stale))
            {
                let _ = std::fs::remove_file(e.path());
            }
        }
        let f = File::create(&tmp).map_err(|e| {
            format!(
                "cannot write {} (in {}): {e}",
                path.display(),
                dir.display()
            )
        })?;
        Ok(StreamFile {
            w: Some(std::io::BufWriter::with_capacity(1 << 16, f)),
            tmp,
            path: path.to_path_buf(),
        })
    }

    fn fail(&self, e: impl std::fmt::Display) -> String {
        format!("cannot write {}: {e}", self.path.display())
    }

    /// Append bytes.
    pub fn write(&mut self, bytes: &[u8]) -> Result<(), String> {
        let r = self.w.as_mut().expect("open").write_all(bytes);
        r.map_err(|e| self.fail(e))
    }

    /// Flush, and rename to the final name.
    pub fn commit(mut self) -> Result<(), String> {
        let w = self.w.take().expect("open");
        let f = w.into_inner().map_err(|e| self.fail(e.error()))?;
        f.sync_all().ok();
        drop(f);
        std::fs::rename(&self.tmp, &self.path).map_err(|e| self.fail(e))
    }
}

impl Write for StreamFile {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        self.w.as_mut().expect("open").write(buf)
    }

    fn flush(&mut self) -> std::io::Result<()> {
        self.w.as_mut().expect("open").flush()
    }
}

impl Drop for StreamFile {
    fn drop(&mut self) {
        if self.w.take().is_some() {
            let _ = std::fs::remove_file(&self.tmp);
        }
    }
}

fn write_line(f: &mut File, line: &[u8], path: &Path) -> Result<(), String> {
    f.write_all(line)
        .map_err(|e| format!("cannot append to {}: {e}", path.display()))
}

/// After the final outputs are written: remove the checkpoint (the record stays).
pub fn complete(out: &Path, name: &str) -> Result<(), String> {
    remove_if_exists(&out.join(format!("{name}.partial.csv")))
}

/// The sweep name recorded in a directory: the stem of its one `NAME.sweep.json`.
pub fn sweep_name_in(dir: &Path) -> Result<String, String> {
    let entries =
        std::fs::read_dir(dir).map_err(|e| format!("cannot read {}: {e}", dir.display()))?;
    let mut names: Vec<String> = entries
        .filter_map(|e| e.ok())
        .filter_map(|e| {
            e.file_name()
                .to_str()
                .and_then(|n| n.strip_suffix(".sweep.json"))
                .map(String::from)
        })
        .collect();
    names.sort();
    match names.len() {
        1 => Ok(names.remove(0)),
        0 => Err(format!(
            "{} holds no sweep (no NAME.sweep.json file)",
            dir.display()
        )),
        _ => Err(format!(
            "{} holds several sweeps: {}",
            dir.display(),
            names.join(", ")
        )),
    }
}

/// Shards joined by [`merge_shards`].
#[derive(Debug)]
pub struct Merged {
    /// The sweep's name (`map`).
    pub name: String,
    /// The common record, with `shard` null.
    pub record: Value,
    /// The rows in index order.
    pub rows: Vec<Vec<String>>,
}

fn list(ks: &[usize]) -> String {
    let mut s: Vec<String> = ks.iter().take(12).map(|k| k.to_string()).collect();
    if ks.len() > 12 {
        s.push(format!("... ({} in all)", ks.len()));
    }
    s.join(", ")
}

/// Check shards before joining them: every directory holds the same sweep (same record but for the
/// shard), every cell appears exactly once. Errors name the directory and the
/// differing key, or the missing / duplicate cells (and the shards that would hold them).
pub fn merge_plan(dirs: &[PathBuf]) -> Result<MergePlan, String> {
    let first = dirs
        .first()
        .ok_or("merge needs at least one shard directory")?;
    let name = sweep_name_in(first)?;
    let mut common: Option<(Value, &Path)> = None;
    let mut shards: Vec<(Shard, &Path)> = Vec::new();
    let mut files: Vec<PathBuf> = Vec::new();
    let mut slots: Vec<(u32, u64)> = Vec::new();
    let mut dups: Vec<usize> = Vec::new();
    let mut n_cells = 0;
    for dir in dirs {
        let n = sweep_name_in(dir)?;
        if n != name {
            return Err(format!(
                "{} holds a '{n}' sweep, {} a '{name}' sweep",
                dir.display(),
                first.display()
            ));
        }
        let rec_path = dir.join(format!("{name}.sweep.json"));
        let mut rec = read_json(&rec_path)?;
        if rec.get("format").and_then(Value::as_str) != Some(FORMAT) {
            return Err(format!("{}: not a {FORMAT} record", rec_path.display()));
        }
        let shard = rec.get("shard").and_then(Shard::from_json).ok_or_else(|| {
            format!(
                "{} is not a shard (it was run without --shard); merge joins shards",
                dir.display()
            )
        })?;
        rec["shard"] = Value::Null;
        match &common {
            None => common = Some((rec.clone(), dir)),
            Some((c, d)) => {
                let diff = json_differences(c, &rec);
                if !diff.is_empty() {
                    return Err(format!(
                        "{} and {} are shards of different sweeps ({} vs {}): {}",
                        d.display(),
                        dir.display(),
                        d.display(),
                        dir.display(),
                        diff.join("; ")
                    ));
                }
            }
        }
        n_cells = rec["cells"].as_u64().unwrap_or(0) as usize;
        let header: Vec<String> = std::iter::once("index".to_string())
            .chain(
                rec["columns"]
                    .as_array()
                    .into_iter()
                    .flatten()
                    .filter_map(|v| v.as_str().map(String::from)),
            )
            .collect();
        let path = dir.join(format!("{name}.shard.csv"));
        if !path.exists() {
            return Err(format!(
                "{}: shard {}/{} is not finished (no {}); run its command again with --resume",
                dir.display(),
                shard.k,
                shard.n,
                path.display()
            ));
        }
        let got = index_rows(&path, &header, n_cells, Some(shard), false)?;
        let expected = shard.cells(n_cells).count();
        if got.count() != expected {
            return Err(format!(
                "{}: shard {}/{} has {} of its {expected} cells",
                path.display(),
                shard.k,
                shard.n,
                got.count()
            ));
        }
        slots.resize(n_cells, (u32::MAX, 0));
        for k in shard.cells(n_cells) {
            if let Some(off) = got.offset(k) {
                if slots[k].0 != u32::MAX {
                    dups.push(k);
                } else {
                    slots[k] = (files.len() as u32, off);
                }
            }
        }
        files.push(path);
        shards.push((shard, dir));
    }
    let shard_list = |ks: &[usize]| {
        let mut s: Vec<String> = shards
            .iter()
            .filter(|(sh, _)| ks.iter().any(|&k| sh.contains(k)))
            .map(|(sh, d)| format!("{}/{} in {}", sh.k, sh.n, d.display()))
            .collect();
        s.dedup();
        s.join(", ")
    };
    if !dups.is_empty() {
        dups.sort();
        return Err(format!(
            "cells present more than once: {} (shards {})",
            list(&dups),
            shard_list(&dups)
        ));
    }
    slots.resize(n_cells, (u32::MAX, 0));
    let missing: Vec<usize> = (0..n_cells).filter(|&k| slots[k].0 == u32::MAX).collect();
    if !missing.is_empty() {
        let mut hint: Vec<String> = Vec::new();
        let ns: std::collections::BTreeSet<usize> = shards.iter().map(|s| s.0.n).collect();
        for n in ns {
            let have: Vec<usize> = shards
                .iter()
                .filter(|s| s.0.n == n)
                .map(|s| s.0.k)
                .collect();
            let absent: Vec<String> = (1..=n)
                .filter(|k| !have.contains(k))
                .map(|k| format!("{k}/{n}"))
                .collect();
            if !absent.is_empty() {
                hint.push(absent.join(", "));
            }
        }
        return Err(format!(
            "cells missing: {} (shards not given: {})",
            list(&missing),
            if hint.is_empty() {
                "none".into()
            } else {
                hint.join(", ")
            }
        ));
    }
    let (record, _) = common.ok_or("no shards")?;
    Ok(MergePlan {
        name,
        record,
        files,
        slots,
    })
}

/// Checked shards ([`merge_plan`]), ready to be joined: where each cell's row is.
pub struct MergePlan {
    /// The sweep's name (`map`).
    pub name: String,
    /// The common record, with `shard` null.
    pub record: Value,
    files: Vec<PathBuf>,
    slots: Vec<(u32, u64)>,
}

impl MergePlan {
    /// Number of cells.
    pub fn cells(&self) -> usize {
        self.slots.len()
    }

    /// Pass every row (without its index) to `sink`, in index order, read from the shard
    /// files one at a time (never all in memory).
    pub fn stream(
        &self,
        sink: &mut dyn FnMut(usize, &[String]) -> Result<(), String>,
    ) -> Result<(), String> {
        let mut readers = self
            .files
            .iter()
            .map(|p| CheckpointReader::open(p))
            .collect::<Result<Vec<_>, _>>()?;
        for (k, &(f, off)) in self.slots.iter().enumerate() {
            let row = readers[f as usize].row_at(off, k)?;
            sink(k, &row)?;
        }
        Ok(())
    }
}

/// Join finished shards ([`merge_plan`], then every row in memory: for long sweeps use
/// [`MergePlan::stream`]).
pub fn merge_shards(dirs: &[PathBuf]) -> Result<Merged, String> {
    let plan = merge_plan(dirs)?;
    let mut rows = Vec::with_capacity(plan.cells());
    plan.stream(&mut |_, r| {
        rows.push(r.to_vec());
        Ok(())
    })?;
    Ok(Merged {
        name: plan.name,
        record: plan.record,
        rows,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shard_rule_and_parse() {
        let s = Shard::parse("2/3").unwrap();
        assert_eq!(s.cells(8).collect::<Vec<_>>(), vec![1, 4, 7]);
        assert!(s.contains(4) && !s.contains(5));
        for (t, want) in [
            ("0/3", "K must be in [1, N]"),
            ("4/3", "K must be in [1, N]"),
            ("1/0", "N must be at least 1"),
            ("1-3", "expected K/N"),
            ("a/3", "K = 'a'"),
        ] {
            let e = Shard::parse(t).unwrap_err();
            assert!(e.contains(want), "{t}: {e}");
        }
    }

    #[test]
    fn json_differences_name_the_keys() {
        let a = json!({"p": {"zeta_t": 0.01, "kappa": 1e4}, "k": "x"});
        let b = json!({"p": {"zeta_t": 0.02, "kappa": 1e4}, "k": "x", "extra": 1});
        let d = json_differences(&a, &b);
        assert_eq!(d, vec!["extra: null vs 1", "p.zeta_t: 0.01 vs 0.02"]);
    }
}
