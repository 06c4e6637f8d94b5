//! A shard's directory on disk, made to survive being killed: what sweep and
//! shard it holds (`shard.json`), the rows finished so far
//! (`sweep.partial.csv`, one line a cell, appended and flushed as each cell
//! finishes, in any order), and once complete the rows in cell order
//! (`sweep.csv`, what an uninterrupted run writes, byte for byte).
//!
//! How it works: a run of a shard into a directory that already holds rows of
//! the same sweep and shard reads them, drops a line cut short by a kill (a
//! row is one `write` of a whole line, so only the last line can be cut),
//! and runs only the cells not yet done. A requeued, preempted or
//! `--time`-killed Slurm task rerun with its own command loses no finished
//! cell. A directory of another sweep or shard is refused, never mixed.

use std::collections::BTreeMap;
use std::io::{Seek as _, Write as _};
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant, SystemTime};

use serde::{Deserialize, Serialize};

use super::{AxisSpec, Metric, SCENARIO_FILE, Shard, Sweep, SweepError, SweepSummary, file_error};

/// The shard's identity and its current session, `DIR/shard.json`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ShardState {
    /// The sweep's id ([`Sweep::id`]).
    pub id: String,
    /// flockfield's version that wrote the rows (rows of another version are
    /// not resumed: the numbers could differ).
    pub version: String,
    /// The swept scenario's name (the scenario itself is `DIR/scenario.toml`).
    pub scenario: String,
    /// The axes as given.
    pub axes: Vec<AxisSpec>,
    /// Simulated seconds per cell.
    pub t_end: f64,
    /// The picture's metric.
    pub metric: Metric,
    /// Which cells.
    pub shard: Shard,
    /// Cells in the whole grid.
    pub cells: usize,
    /// Cells this shard runs.
    pub shard_cells: usize,
    /// When this session (the first run, or the latest resume) began, in
    /// seconds since the Unix epoch.
    pub session_started: f64,
    /// Cells already done when it began (0 for a fresh shard).
    pub session_resumed: usize,
}

/// `DIR/shard.json`.
pub const STATE_FILE: &str = "shard.json";
/// The rows as they finish, `DIR/sweep.partial.csv`.
pub const PARTIAL_FILE: &str = "sweep.partial.csv";
/// The rows in cell order, `DIR/sweep.csv`.
pub const CSV_FILE: &str = "sweep.csv";

/// Seconds since the Unix epoch, now.
pub fn unix_now() -> f64 {
    SystemTime::now()
        .duration_since(SystemTime::UNIX_EPOCH)
        .map_or(0.0, |since| since.as_secs_f64())
}

/// Reads the JSON file `path` as a `T` (`what` it should be, for the
/// error), if there is one.
pub fn read_json<T: serde::de::DeserializeOwned>(
    path: &Path,
    what: &str,
) -> Result<Option<T>, SweepError> {
    match std::fs::read_to_string(path) {
        Ok(text) => serde_json::from_str(&text)
            .map(Some)
            .map_err(|e| file_error(path, format!("not {what} ({e})"))),
        Err(error) if error.kind() == std::io::ErrorKind::NotFound => Ok(None),
        Err(error) => Err(file_error(path, error)),
    }
}

/// Reads `DIR/shard.json`, if there is one.
pub fn read_state(dir: &Path) -> Result<Option<ShardState>, SweepError> {
    read_json(&dir.join(STATE_FILE), "a shard's state")
}

/// The rows a shard's directory holds: from `sweep.csv` if it is complete,
/// else from `sweep.partial.csv`, each line by its cell number (the first of
/// a cell twice wins: a cell's row is the same whoever ran it). `len` is the
/// length of the partial file's whole lines (a cut last line is not counted).
#[derive(Clone, Debug, Default)]
pub struct RowsOnDisk {
    /// Each finished cell's CSV line (no newline).
    pub lines: BTreeMap<usize, String>,
    /// Bytes of whole lines in the file read.
    pub whole_len: u64,
    /// The file read, if any.
    pub path: Option<PathBuf>,
    /// Whether it was the complete `sweep.csv`.
    pub complete: bool,
}

/// Reads the rows in `dir` of a sweep whose CSV header is `header`.
pub fn read_rows(dir: &Path, header: &str) -> Result<RowsOnDisk, SweepError> {
    for (name, complete) in [(CSV_FILE, true), (PARTIAL_FILE, false)] {
        let path = dir.join(name);
        let bytes = match std::fs::read(&path) {
            Ok(bytes) => bytes,
            Err(error) if error.kind() == std::io::ErrorKind::NotFound => continue,
            Err(error) => return Err(file_error(&path, error)),
        };
        let whole = bytes
            .iter()
            .rposition(|&b| b == b'\n')
            .map_or(0, |last| last + 1);
        let text = String::from_utf8_lossy(&bytes[..whole]);
        let mut it = text.lines();
        match it.next() {
            Some(first) if first == header => {}
            // Killed before its header was whole: nothing done yet.
            None if !complete => {
                return Ok(RowsOnDisk {
                    path: Some(path),
                    ..RowsOnDisk::default()
                });
            }
            _ => return Err(file_error(&path, "its header is not this sweep's")),
        }
        let mut lines = BTreeMap::new();
        for line in it {
            let cell: usize = line
                .split(',')
                .next()
                .and_then(|c| c.parse().ok())
                .ok_or_else(|| {
                    file_error(&path, format!("a row without its cell number: {line}"))
                })?;
            lines.entry(cell).or_insert_with(|| line.to_owned());
        }
        return Ok(RowsOnDisk {
            lines,
            whole_len: whole as u64,
            path: Some(path),
            complete,
        });
    }
    Ok(RowsOnDisk::default())
}

/// Checks that `dir` (if it holds a shard already) holds this sweep's
/// `shard` from this version; returns its rows.
pub fn open(dir: &Path, sweep: &Sweep, shard: Shard) -> Result<RowsOnDisk, SweepError> {
    if let Some(state) = read_state(dir)? {
        let id = sweep.id();
        if state.id != id || state.shard != shard {
            return Err(SweepError::Options(format!(
                "{}: holds shard {}/{} of sweep {}; this run is shard {}/{} of sweep {id}. \
                 Give another --out, or remove the directory to start over",
                dir.display(),
                state.shard.index,
                state.shard.count,
                state.id,
                shard.index,
                shard.count
            )));
        }
        if state.version != env!("CARGO_PKG_VERSION") {
            return Err(SweepError::Options(format!(
                "{}: its rows were written by flockfield {}, this is {}; their numbers may \
                 differ. Give another --out, or remove the directory to start over",
                dir.display(),
                state.version,
                env!("CARGO_PKG_VERSION")
            )));
        }
    }
    let rows = read_rows(dir, &sweep.csv_header())?;
    // Only this shard's cells count (a foreign line would be a corrupt file).
    if let Some(cell) = rows
        .lines
        .keys()
        .find(|&&cell| cell >= sweep.cell_count() || cell % shard.count != shard.index)
    {
        return Err(file_error(
            rows.path.as_deref().unwrap_or(dir),
            format!(
                "cell {cell} is not one of shard {}/{}",
                shard.index, shard.count
            ),
        ));
    }
    Ok(rows)
}

/// Writes `DIR/shard.json` for a session starting now with `resumed` cells done.
pub fn write_state(
    dir: &Path,
    sweep: &Sweep,
    shard: Shard,
    resumed: usize,
) -> Result<(), SweepError> {
    let state = ShardState {
        id: sweep.id(),
        version: env!("CARGO_PKG_VERSION").to_owned(),
        scenario: sweep.scenario.scenario.scene.name.clone(),
        axes: sweep.axes.iter().map(|axis| axis.spec.clone()).collect(),
        t_end: sweep.t_end_secs,
        metric: sweep.metric,
        shard,
        cells: sweep.cell_count(),
        shard_cells: sweep.cells_of(shard).count(),
        session_started: unix_now(),
        session_resumed: resumed,
    };
    let path = dir.join(STATE_FILE);
    let json = serde_json::to_string_pretty(&state).map_err(|e| file_error(&path, e))?;
    crate::io::write_atomically(&path, json.as_bytes()).map_err(|e| file_error(&path, e))
}

/// The partial file, open for appending one whole line a finished cell.
pub struct RowWriter {
    file: std::fs::File,
    path: PathBuf,
    last_sync: Instant,
}

/// How often the appended rows are forced to the disk (a killed process loses
/// nothing written; a crashed machine at most this much).
const SYNC_EVERY: Duration = Duration::from_secs(2);

impl RowWriter {
    /// Opens `DIR/sweep.partial.csv` after the whole lines of `rows` (a cut
    /// last line is cut off), writing the header into a new file.
    pub fn open(dir: &Path, header: &str, rows: &RowsOnDisk) -> Result<Self, SweepError> {
        let path = dir.join(PARTIAL_FILE);
        let mut file = std::fs::OpenOptions::new()
            .create(true)
            .truncate(false)
            .write(true)
            .open(&path)
            .map_err(|e| file_error(&path, e))?;
        let partial_read = rows.path.as_deref() == Some(path.as_path());
        let keep = if partial_read { rows.whole_len } else { 0 };
        file.set_len(keep).map_err(|e| file_error(&path, e))?;
        file.seek(std::io::SeekFrom::End(0))
            .map_err(|e| file_error(&path, e))?;
        let mut writer = Self {
            file,
            path,
            last_sync: Instant::now(),
        };
        if keep == 0 {
            writer.append(header)?;
            // The rows of a complete `sweep.csv` being rerun go back in too.
            if !partial_read {
                for line in rows.lines.values() {
                    writer.append(line)?;
                }
            }
        }
        Ok(writer)
    }

    /// Appends `line` and its newline in one write, flushed to the system.
    pub fn append(&mut self, line: &str) -> Result<(), SweepError> {
        let mut bytes = Vec::with_capacity(line.len() + 1);
        bytes.extend_from_slice(line.as_bytes());
        bytes.push(b'\n');
        self.file
            .write_all(&bytes)
            .map_err(|e| file_error(&self.path, e))?;
        if self.last_sync.elapsed() >= SYNC_EVERY {
            self.file
                .sync_data()
                .map_err(|e| file_error(&self.path, e))?;
            self.last_sync = Instant::now();
        }
        Ok(())
    }

    /// Forces what was appended to the disk.
    pub fn sync(&mut self) -> Result<(), SweepError> {
        self.file.sync_data().map_err(|e| file_error(&self.path, e))
    }

    /// The partial file.
    pub fn path(&self) -> &Path {
        &self.path
    }
}

/// Writes the complete `DIR/sweep.csv` (the header, then every line in cell
/// order) and removes the partial file.
pub fn complete(
    dir: &Path,
    header: &str,
    lines: &BTreeMap<usize, String>,
) -> Result<(), SweepError> {
    let path = dir.join(CSV_FILE);
    let mut text = String::with_capacity(
        header.len() + 1 + lines.values().map(|l| l.len() + 1).sum::<usize>(),
    );
    text.push_str(header);
    text.push('\n');
    for line in lines.values() {
        text.push_str(line);
        text.push('\n');
    }
    crate::io::write_atomically(&path, text.as_bytes()).map_err(|e| file_error(&path, e))?;
    let partial = dir.join(PARTIAL_FILE);
    match std::fs::remove_file(&partial) {
        Ok(()) => Ok(()),
        Err(error) if error.kind() == std::io::ErrorKind::NotFound => Ok(()),
        Err(error) => Err(file_error(&partial, error)),
    }
}

/// The sweep a directory holds rows of (a shard's, a merged or a planned
/// one, or one holding shard directories): its `scenario.toml` with the
/// axes, horizon and metric of its `shard.json`, `plan.json` or `summary.json`.
pub fn sweep_of(dir: &Path) -> Result<Sweep, SweepError> {
    let (axes, t_end, metric) = if let Some(state) = read_state(dir)? {
        (state.axes, state.t_end, state.metric)
    } else if let Some(plan) = super::plan::read(dir)? {
        (plan.axes, plan.t_end, plan.metric)
    } else if !dir.join("summary.json").is_file()
        && let Some(first) = find_shards(dir)?.first().filter(|first| *first != dir)
    {
        // A directory of shard directories: the first one's sweep.
        return sweep_of(first);
    } else {
        let summary: SweepSummary = read_json(&dir.join("summary.json"), "a sweep's summary")?
            .ok_or_else(|| {
                SweepError::Options(format!(
                    "{}: no sweep here (no shard.json, plan.json or summary.json)",
                    dir.display()
                ))
            })?;
        (summary.axes, summary.t_end, summary.metric)
    };
    let scenario = crate::config::load(&dir.join(SCENARIO_FILE))?;
    Sweep::new(scenario, &axes, t_end, metric, usize::MAX)
}

/// The shard directories under `dir`: its subdirectories that hold a
/// `shard.json` (by name), or `dir` itself when it is one (or an older
/// shard with only its `summary.json`).
pub fn find_shards(dir: &Path) -> Result<Vec<PathBuf>, SweepError> {
    let mut found: Vec<PathBuf> = match std::fs::read_dir(dir) {
        Ok(entries) => entries
            .filter_map(Result::ok)
            .map(|entry| entry.path())
            .filter(|path| path.join(STATE_FILE).is_file())
            .collect(),
        Err(error) => return Err(file_error(dir, error)),
    };
    found.sort();
    if found.is_empty() && (dir.join(STATE_FILE).is_file() || dir.join("summary.json").is_file()) {
        found.push(dir.to_owned());
    }
    Ok(found)
}
