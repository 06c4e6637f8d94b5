//! A sweep planned for a Slurm cluster: a pilot of a few cells measures the
//! cost of one, and `DIR/sweep.sbatch` (an array job of N shards, its
//! `--time` from the estimate with a margin) and `DIR/plan.json` are written
//! beside the swept `DIR/scenario.toml`, so that `sbatch DIR/sweep.sbatch` is
//! the whole submission. Each array task runs `flockfield sweep … --shard
//! K/N --out DIR/shard_K`, which resumes what a killed or requeued task
//! left ([`super::shard_dir`]); `sweep-status DIR` shows how far they are and
//! `sweep-merge DIR` joins them.

use std::path::{Path, PathBuf};
use std::time::Instant;

use serde::{Deserialize, Serialize};

use super::{AxisSpec, Metric, SCENARIO_FILE, Sweep, SweepError, file_error};

/// The plan's record, `DIR/plan.json`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Plan {
    /// The sweep's id.
    pub id: String,
    /// The swept scenario's name.
    pub scenario: String,
    /// The axes.
    pub axes: Vec<AxisSpec>,
    /// Simulated seconds per cell.
    pub t_end: f64,
    /// The picture's metric.
    pub metric: Metric,
    /// Cells in the grid.
    pub cells: usize,
    /// Array tasks (shards).
    pub shards: usize,
    /// CPUs (worker threads) per task.
    pub cpus_per_task: usize,
    /// The cells the pilot ran.
    pub pilot_cells: Vec<usize>,
    /// The pilot's slowest cell (s of one core): what `--time` is sized by.
    pub secs_per_cell_max: f64,
    /// The pilot's mean cell (s of one core): what the core-hours are.
    pub secs_per_cell_mean: f64,
    /// The whole array's estimated cost (core-hours).
    pub core_hours: f64,
    /// The largest shard's estimated wall time (s) on its CPUs.
    pub shard_wall_secs: f64,
    /// The `--time` limit written (s).
    pub time_limit_secs: u64,
    /// The partition, if one was given.
    pub partition: Option<String>,
    /// The account, if one was given.
    pub account: Option<String>,
}

/// `DIR/plan.json`.
pub const PLAN_FILE: &str = "plan.json";
/// `DIR/sweep.sbatch`.
pub const SBATCH_FILE: &str = "sweep.sbatch";
/// `--time` is the estimate times this, plus [`TIME_PAD_SECS`].
pub const TIME_MARGIN: f64 = 2.0;
/// Added to every `--time` (start-up, a slow node, the file system).
pub const TIME_PAD_SECS: f64 = 300.0;

/// What a plan is for.
#[derive(Clone, Debug)]
pub struct PlanOptions {
    /// The plan's directory (created).
    pub dir: PathBuf,
    /// Array tasks.
    pub shards: usize,
    /// CPUs per task (the shard's `--jobs`).
    pub cpus_per_task: usize,
    /// `#SBATCH --partition`, if any.
    pub partition: Option<String>,
    /// `#SBATCH --account`, if any.
    pub account: Option<String>,
    /// The flockfield the tasks run (it must be reachable from the nodes).
    pub binary: PathBuf,
}

/// Reads `DIR/plan.json`, if there is one.
pub fn read(dir: &Path) -> Result<Option<Plan>, SweepError> {
    super::shard_dir::read_json(&dir.join(PLAN_FILE), "a sweep plan")
}

/// The pilot's cells: the grid's first, middle and last (fewer when the grid is).
pub fn pilot_cells(cells: usize) -> Vec<usize> {
    let mut pilot = vec![0, cells / 2, cells.saturating_sub(1)];
    pilot.dedup();
    pilot.retain(|&cell| cell < cells);
    pilot
}

/// Runs the pilot cells one after another on this thread; their times (s).
pub fn pilot(sweep: &Sweep, cells: &[usize]) -> Vec<f64> {
    cells
        .iter()
        .map(|&cell| {
            let started = Instant::now();
            let _row = sweep.run_cell(cell);
            started.elapsed().as_secs_f64()
        })
        .collect()
}

/// Slurm's `--time` text of `secs`: `D-HH:MM:SS`, or `HH:MM:SS` under a day.
pub fn slurm_time(secs: u64) -> String {
    let (days, rest) = (secs / 86_400, secs % 86_400);
    let (hours, minutes, seconds) = (rest / 3600, rest % 3600 / 60, rest % 60);
    if days > 0 {
        format!("{days}-{hours:02}:{minutes:02}:{seconds:02}")
    } else {
        format!("{hours:02}:{minutes:02}:{seconds:02}")
    }
}

/// `text` quoted for the shell (single quotes).
fn quoted(text: &str) -> String {
    format!("'{}'", text.replace('\'', r"'\''"))
}

/// The plan of `sweep` under `options` from the pilot's `times` of `cells`.
pub fn estimate(sweep: &Sweep, options: &PlanOptions, cells: &[usize], times: &[f64]) -> Plan {
    let max = times.iter().copied().fold(0.0, f64::max);
    let mean = times.iter().sum::<f64>() / times.len().max(1) as f64;
    let total = sweep.cell_count();
    let shards = options.shards.clamp(1, total.max(1));
    let per_shard = total.div_ceil(shards);
    let cpus = options.cpus_per_task.max(1);
    // The shard's cells over its CPUs, a cell no faster than the slowest seen.
    let shard_wall_secs = per_shard.div_ceil(cpus) as f64 * max;
    let time_limit_secs = (shard_wall_secs * TIME_MARGIN + TIME_PAD_SECS).ceil() as u64;
    Plan {
        id: sweep.id(),
        scenario: sweep.scenario.scenario.scene.name.clone(),
        axes: sweep.axes.iter().map(|axis| axis.spec.clone()).collect(),
        t_end: sweep.t_end_secs,
        metric: sweep.metric,
        cells: total,
        shards,
        cpus_per_task: cpus,
        pilot_cells: cells.to_vec(),
        secs_per_cell_max: max,
        secs_per_cell_mean: mean,
        core_hours: total as f64 * mean / 3600.0,
        shard_wall_secs,
        time_limit_secs,
        partition: options.partition.clone(),
        account: options.account.clone(),
    }
}

/// The array job script of `plan` in `dir` (absolute), running `binary`.
pub fn sbatch_script(plan: &Plan, dir: &Path, binary: &Path) -> String {
    let dir_text = dir.display().to_string();
    let mut lines = vec![
        "#!/bin/bash".to_owned(),
        format!(
            "# flockfield sweep plan: `{}`, {} cells ({}) in {} shards.",
            plan.scenario,
            plan.cells,
            plan.axes
                .iter()
                .map(AxisSpec::to_string)
                .collect::<Vec<_>>()
                .join(" × "),
            plan.shards
        ),
        format!(
            "# Pilot of cells {}: {:.3} s a cell at most, {:.3} s on average (one core);",
            plan.pilot_cells
                .iter()
                .map(usize::to_string)
                .collect::<Vec<_>>()
                .join(", "),
            plan.secs_per_cell_max,
            plan.secs_per_cell_mean
        ),
        format!(
            "# the array ≈ {:.3} core-hours, a shard ≈ {:.0} s on {} CPUs; --time is {}× that + {:.0} s.",
            plan.core_hours, plan.shard_wall_secs, plan.cpus_per_task, TIME_MARGIN, TIME_PAD_SECS
        ),
        format!(
            "# Submit: sbatch {script}. One task again (it resumes): sbatch --array=K {script}",
            script = dir.join(SBATCH_FILE).display()
        ),
        format!(
            "# Progress: flockfield sweep-status {dir_text}. When all are done: flockfield sweep-merge {dir_text}"
        ),
        "# Your cluster's lines (partition, account, QOS …) go here, with the others:".to_owned(),
        "#SBATCH --job-name=flockfield-sweep".to_owned(),
        format!("#SBATCH --array=0-{}", plan.shards - 1),
        format!("#SBATCH --cpus-per-task={}", plan.cpus_per_task),
        format!("#SBATCH --time={}", slurm_time(plan.time_limit_secs)),
        format!("#SBATCH --output={dir_text}/logs/shard_%a.out"),
        "#SBATCH --open-mode=append".to_owned(),
        "#SBATCH --requeue".to_owned(),
    ];
    if let Some(partition) = &plan.partition {
        lines.push(format!("#SBATCH --partition={partition}"));
    }
    if let Some(account) = &plan.account {
        lines.push(format!("#SBATCH --account={account}"));
    }
    let vary: Vec<String> = plan
        .axes
        .iter()
        .map(|axis| format!("--vary {}", quoted(&axis.to_string())))
        .collect();
    lines.extend([
        "set -euo pipefail".to_owned(),
        format!(
            "exec {} sweep {} {} --t-end {} --metric {} --max-cells {} \\",
            quoted(&binary.display().to_string()),
            quoted(&dir.join(SCENARIO_FILE).display().to_string()),
            vary.join(" "),
            plan.t_end,
            plan.metric.name(),
            plan.cells
        ),
        format!(
            "    --jobs \"${{SLURM_CPUS_PER_TASK:-1}}\" --shard \"${{SLURM_ARRAY_TASK_ID}}/{}\" --out {}\"/shard_${{SLURM_ARRAY_TASK_ID}}\"",
            plan.shards,
            quoted(&dir_text)
        ),
    ]);
    let mut text = lines.join("\n");
    text.push('\n');
    text
}

/// Plans `sweep` into `options.dir`: runs the pilot, writes
/// `scenario.toml`, `plan.json` and `sweep.sbatch` (executable), and
/// creates `logs/`. Refuses a directory planned for another sweep.
pub fn write(sweep: &Sweep, options: &PlanOptions) -> Result<Plan, SweepError> {
    if options.shards == 0 {
        return Err(SweepError::Options(
            "--shards 0: give at least one array task".to_owned(),
        ));
    }
    if options.cpus_per_task == 0 {
        return Err(SweepError::Options(
            "--cpus-per-task 0: give at least one CPU a task".to_owned(),
        ));
    }
    std::fs::create_dir_all(options.dir.join("logs")).map_err(|e| file_error(&options.dir, e))?;
    let dir = options
        .dir
        .canonicalize()
        .map_err(|e| file_error(&options.dir, e))?;
    if let Some(old) = read(&dir)?
        && old.id != sweep.id()
    {
        return Err(SweepError::Options(format!(
            "{}: planned for another sweep ({}, id {}); give another directory or remove it",
            dir.display(),
            old.axes
                .iter()
                .map(AxisSpec::to_string)
                .collect::<Vec<_>>()
                .join(" "),
            old.id
        )));
    }
    let cells = pilot_cells(sweep.cell_count());
    let times = pilot(sweep, &cells);
    let plan = estimate(sweep, options, &cells, &times);
    crate::config::save(&sweep.scenario.scenario, &dir.join(SCENARIO_FILE))?;
    let path = dir.join(PLAN_FILE);
    let json = serde_json::to_string_pretty(&plan).map_err(|e| file_error(&path, e))?;
    crate::io::write_atomically(&path, json.as_bytes()).map_err(|e| file_error(&path, e))?;
    let path = dir.join(SBATCH_FILE);
    let script = sbatch_script(&plan, &dir, &options.binary);
    crate::io::write_atomically(&path, script.as_bytes()).map_err(|e| file_error(&path, e))?;
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt as _;
        std::fs::set_permissions(&path, std::fs::Permissions::from_mode(0o755))
            .map_err(|e| file_error(&path, e))?;
    }
    Ok(plan)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn slurm_time_limits_read_as_slurm_writes_them() {
        assert_eq!(slurm_time(59), "00:00:59");
        assert_eq!(slurm_time(3 * 3600 + 25 * 60 + 7), "03:25:07");
        assert_eq!(slurm_time(86_400 + 3600), "1-01:00:00");
    }

    #[test]
    fn the_pilot_takes_the_first_middle_and_last_cell_once() {
        assert_eq!(pilot_cells(400), vec![0, 200, 399]);
        assert_eq!(pilot_cells(2), vec![0, 1]);
        assert_eq!(pilot_cells(1), vec![0]);
    }

    #[test]
    fn a_quoted_argument_survives_the_shell() {
        assert_eq!(quoted("gains.alpha=0.2:2:20"), "'gains.alpha=0.2:2:20'");
        assert_eq!(quoted("it's"), r"'it'\''s'");
    }
}
