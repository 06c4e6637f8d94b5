//! How far a sharded sweep has got, read from its files alone (no scheduler
//! asked): per shard the cells done of its cells, whether rows are still
//! arriving, its pace in its current session; overall the cells done, the
//! pace of the shards running and the time left at that pace.

use std::path::{Path, PathBuf};
use std::time::SystemTime;

use super::shard_dir::{self, CSV_FILE, PARTIAL_FILE};
use super::{SweepError, file_error};

/// A shard's state on disk.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ShardProgress {
    /// No directory or no state yet (not started).
    NotStarted,
    /// Rows arrived recently.
    Running,
    /// Rows stopped arriving before the shard was done (killed, cancelled,
    /// out of time, or waiting to be requeued).
    Stopped,
    /// Every cell is in its `sweep.csv`.
    Done,
}

impl ShardProgress {
    /// Its word in the table.
    pub fn name(self) -> &'static str {
        match self {
            Self::NotStarted => "not started",
            Self::Running => "running",
            Self::Stopped => "stopped",
            Self::Done => "done",
        }
    }
}

/// One shard's line.
#[derive(Clone, Debug)]
pub struct ShardLine {
    /// Its index K of N.
    pub index: usize,
    /// Its directory.
    pub dir: PathBuf,
    /// Cells done.
    pub done: usize,
    /// Its cells.
    pub cells: usize,
    /// Its state.
    pub progress: ShardProgress,
    /// Cells a second in its current session (None before two rows).
    pub rate: Option<f64>,
    /// Seconds since its last row was written.
    pub idle_secs: Option<f64>,
}

/// A sweep's progress.
#[derive(Clone, Debug)]
pub struct SweepStatus {
    /// The sweep's id.
    pub id: String,
    /// The scenario's name.
    pub scenario: String,
    /// Cells in the grid.
    pub cells: usize,
    /// Shards (N).
    pub shards: usize,
    /// Each shard, by index.
    pub lines: Vec<ShardLine>,
}

/// A shard whose last row is older than this many of its own cells (and at
/// least 10 s; a minute before its first rows) reads as stopped.
const STOPPED_AFTER_CELLS: f64 = 20.0;

impl SweepStatus {
    /// Cells done in all.
    pub fn done(&self) -> usize {
        self.lines.iter().map(|line| line.done).sum()
    }

    /// Cells a second of the shards running now.
    pub fn rate(&self) -> Option<f64> {
        let rates: Vec<f64> = self
            .lines
            .iter()
            .filter(|line| line.progress == ShardProgress::Running)
            .filter_map(|line| line.rate)
            .collect();
        (!rates.is_empty()).then(|| rates.iter().sum())
    }

    /// Seconds left at [`Self::rate`].
    pub fn secs_left(&self) -> Option<f64> {
        let left = self.cells.saturating_sub(self.done()) as f64;
        self.rate()
            .filter(|&rate| rate > 0.0)
            .map(|rate| left / rate)
    }

    /// The table `flockfield sweep-status` prints.
    pub fn text(&self) -> String {
        let mut out = format!(
            "sweep {} of `{}`: {} cells in {} shards\nshard  {:>17}  {:<12} {:>14}  last row\n",
            self.id, self.scenario, self.cells, self.shards, "done / cells", "state", "pace"
        );
        for line in &self.lines {
            out.push_str(&format!(
                "{:<5}  {:>8} / {:<6}  {:<12} {:>14}  {}\n",
                line.index,
                line.done,
                line.cells,
                line.progress.name(),
                line.rate.map_or("—".to_owned(), super::pace_text),
                line.idle_secs.map_or("—".to_owned(), |secs| format!(
                    "{} ago",
                    duration_text(secs)
                ))
            ));
        }
        let done = self.done();
        out.push_str(&format!(
            "all    {:>8} / {:<6}  {:.1} % done; {}; {}\n",
            done,
            self.cells,
            100.0 * done as f64 / self.cells.max(1) as f64,
            self.rate()
                .map_or("no shard running".to_owned(), super::pace_text),
            if done == self.cells {
                "complete: flockfield sweep-merge".to_owned()
            } else {
                self.secs_left()
                    .map_or("time left unknown".to_owned(), |secs| {
                        format!("about {} left", duration_text(secs))
                    })
            }
        ));
        out
    }
}

/// "42 s", "3 min 5 s", "2 h 10 min".
pub fn duration_text(secs: f64) -> String {
    let secs = secs.max(0.0).round() as u64;
    if secs < 60 {
        format!("{secs} s")
    } else if secs < 3600 {
        format!("{} min {} s", secs / 60, secs % 60)
    } else {
        format!("{} h {} min", secs / 3600, secs % 3600 / 60)
    }
}

/// Whole lines in `path` less its header (0 if absent).
fn rows_in(path: &Path) -> usize {
    std::fs::read(path).map_or(0, |bytes| {
        bytes
            .iter()
            .filter(|&&b| b == b'\n')
            .count()
            .saturating_sub(1)
    })
}

/// Seconds since `path` was last written.
fn age_of(path: &Path) -> Option<f64> {
    let modified = std::fs::metadata(path).ok()?.modified().ok()?;
    Some(
        SystemTime::now()
            .duration_since(modified)
            .map_or(0.0, |age| age.as_secs_f64()),
    )
}

/// The progress of the sweep in `dir`: a planned one (`plan.json`, its
/// shards in `shard_K`), or a directory of shard directories.
pub fn read(dir: &Path) -> Result<SweepStatus, SweepError> {
    let plan = super::plan::read(dir)?;
    let found = shard_dir::find_shards(dir)?;
    let states: Vec<(PathBuf, shard_dir::ShardState)> = found
        .iter()
        .filter_map(|shard| {
            shard_dir::read_state(shard)
                .transpose()
                .map(|state| state.map(|state| (shard.clone(), state)))
        })
        .collect::<Result<_, _>>()?;
    let (id, scenario, cells, shards) = match (&plan, states.first()) {
        (Some(plan), _) => (
            plan.id.clone(),
            plan.scenario.clone(),
            plan.cells,
            plan.shards,
        ),
        (None, Some((_, state))) => (
            state.id.clone(),
            state.scenario.clone(),
            state.cells,
            state.shard.count,
        ),
        (None, None) => {
            return Err(file_error(
                dir,
                "no sweep here: neither a plan.json nor shard directories with a shard.json \
                 (a shard writes its shard.json when it starts)",
            ));
        }
    };
    if let Some((other, state)) = states.iter().find(|(_, state)| state.id != id) {
        return Err(SweepError::Options(format!(
            "{}: a shard of another sweep (id {}); this directory's sweep is {id}",
            other.display(),
            state.id
        )));
    }
    let now = shard_dir::unix_now();
    let lines = (0..shards)
        .map(|index| {
            let shard = super::Shard {
                index,
                count: shards,
            };
            let shard_cells = (index..cells).step_by(shards.max(1)).count();
            let state = states.iter().find(|(_, state)| state.shard == shard);
            let Some((shard_path, state)) = state else {
                return ShardLine {
                    index,
                    dir: dir.join(format!("shard_{index}")),
                    done: 0,
                    cells: shard_cells,
                    progress: ShardProgress::NotStarted,
                    rate: None,
                    idle_secs: None,
                };
            };
            let complete = shard_path.join(CSV_FILE);
            let partial = shard_path.join(PARTIAL_FILE);
            let (done, written) = if complete.is_file() && !partial.exists() {
                (rows_in(&complete), complete)
            } else {
                (rows_in(&partial), partial)
            };
            let idle_secs = age_of(&written);
            let session_secs = (now - state.session_started - idle_secs.unwrap_or(0.0)).max(0.0);
            let new_cells = done.saturating_sub(state.session_resumed);
            let rate =
                (new_cells > 0 && session_secs > 0.0).then(|| new_cells as f64 / session_secs);
            let patience = rate.map_or(60.0, |rate| (STOPPED_AFTER_CELLS / rate).max(10.0));
            let progress = if done >= state.shard_cells {
                ShardProgress::Done
            } else if idle_secs.is_some_and(|idle| idle <= patience) {
                ShardProgress::Running
            } else {
                ShardProgress::Stopped
            };
            ShardLine {
                index,
                dir: shard_path.clone(),
                done,
                cells: state.shard_cells,
                progress,
                rate,
                idle_secs,
            }
        })
        .collect();
    Ok(SweepStatus {
        id,
        scenario,
        cells,
        shards,
        lines,
    })
}

#[cfg(test)]
mod tests {
    use super::duration_text;

    #[test]
    fn a_duration_reads_in_the_largest_units_that_fit() {
        assert_eq!(duration_text(42.4), "42 s");
        assert_eq!(duration_text(185.0), "3 min 5 s");
        assert_eq!(duration_text(7800.0), "2 h 10 min");
    }
}
