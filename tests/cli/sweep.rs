//! gain sweeps — cells equal `simulate` runs of scenario files
//! written with their values, shards merge into the unsharded file byte for
//! byte, `--jobs` does not change a row, every CLI error says what to fix,
//! a stopped or killed sweep resumes to the same bytes.

#![allow(clippy::unwrap_used)] // Test helpers: a panic is the failure report.

use crate::common;

use std::path::Path;
use std::process::Output;

use crate::common::flockfield;
use flockfield::sim::Ending;
use flockfield::sweep::{AxisSpec, Metric, Sweep};

fn sweep_of(axes: &[&str], t_end: f64) -> Sweep {
    let axes: Vec<AxisSpec> = axes.iter().map(|a| AxisSpec::parse(a).unwrap()).collect();
    Sweep::new(
        common::builtin("arrowhead"),
        &axes,
        t_end,
        Metric::ConvergedAt,
        1000,
    )
    .unwrap()
}

fn run_cli(args: &[&str]) -> Output {
    flockfield().args(args).output().unwrap()
}

fn stderr(output: &Output) -> String {
    String::from_utf8_lossy(&output.stderr).into_owned()
}

fn refused(args: &[&str], needles: &[&str]) {
    let output = run_cli(args);
    assert!(!output.status.success(), "{args:?} was accepted");
    let text = stderr(&output);
    for needle in needles {
        assert!(
            text.contains(needle),
            "{args:?}: `{needle}` not in:\n{text}"
        );
    }
}

#[test]
fn two_cells_equal_simulate_runs_of_scenario_files_with_their_values() {
    let sweep = sweep_of(&["gains.alpha=0.3:1.2:3", "limits.v_max=2:3:2"], 60.0);
    let dir = tempfile::tempdir().unwrap();
    for cell in [1, 4] {
        let row = sweep.run_cell(cell);
        // The cell's values are in its scenario file.
        let path = dir.path().join(format!("cell{cell}.toml"));
        flockfield::config::save(&sweep.cell_scenario(cell), &path).unwrap();
        let text = std::fs::read_to_string(&path).unwrap();
        assert!(
            text.contains(&format!("v_max = {}", row.values[1])),
            "{text}"
        );
        // Through the library: the whole summary.
        let loaded = flockfield::config::load(&path).unwrap();
        let summary =
            flockfield::simulate::run(&loaded, &sweep.simulate_options(), |_| {}).unwrap();
        assert_eq!(summary, row.summary, "cell {cell}");
        // And `simulate`'s own sampling (0.1 s) gives the same summary: a sweep
        // cell is the run `simulate` reports, whatever either samples.
        let default_sampling = flockfield::simulate::SimulateOptions {
            t_end_secs: sweep.t_end_secs,
            ..Default::default()
        };
        let summary = flockfield::simulate::run(&loaded, &default_sampling, |_| {}).unwrap();
        assert_eq!(summary, row.summary, "cell {cell} at 0.1 s samples");
        // Through the binary: every summary field against the CSV row.
        let json = dir.path().join(format!("cell{cell}.json"));
        let output = flockfield()
            .arg("simulate")
            .arg(&path)
            .args(["--t-end", "60", "--sample-dt", &format!("{}", 0.2 * 60.0)])
            .arg("--summary")
            .arg(&json)
            .output()
            .unwrap();
        common::assert_success(&output);
        let summary: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
        let header = sweep.csv_header();
        let columns: Vec<&str> = header.split(',').collect();
        let line = row.csv();
        let fields: Vec<&str> = line.split(',').collect();
        for (column, field) in columns.iter().zip(&fields) {
            let expected = match *column {
                "steps" => summary["steps"]["accepted"].as_f64(),
                name if name.starts_with("passages_") => {
                    let side = name.trim_start_matches("passages_");
                    let count = summary["passages"]
                        .as_array()
                        .unwrap()
                        .iter()
                        .filter(|p| p["side"] == side)
                        .count();
                    Some(count as f64)
                }
                name => match summary.get(name) {
                    Some(value) => value.as_f64(),
                    None => continue,
                },
            };
            let got = field.parse::<f64>().ok();
            assert_eq!(got, expected, "cell {cell}: {column}");
        }
    }
}

#[test]
fn shards_merge_into_the_unsharded_sweep_byte_for_byte_whatever_the_jobs() {
    let dir = tempfile::tempdir().unwrap();
    let root = dir.path();
    let base = [
        "sweep",
        "arrowhead",
        "--vary",
        "gains.alpha=0.3:1.5:4",
        "--vary",
        "gains.delta1.1=0.5:4:3:log",
        "--t-end",
        "30",
    ];
    let run = |out: &Path, extra: &[&str]| {
        let mut args: Vec<&str> = base.to_vec();
        args.extend_from_slice(extra);
        let output = flockfield()
            .args(&args)
            .arg("--out")
            .arg(out)
            .output()
            .unwrap();
        common::assert_success(&output);
    };
    run(&root.join("whole"), &["--jobs", "2"]);
    run(&root.join("whole1"), &["--jobs", "1"]);
    for k in 0..3 {
        run(&root.join(format!("s{k}")), &["--shard", &format!("{k}/3")]);
    }
    let read = |p: &Path| std::fs::read(p).unwrap();
    let whole = read(&root.join("whole/sweep.csv"));
    assert_eq!(
        whole,
        read(&root.join("whole1/sweep.csv")),
        "--jobs changed a row"
    );
    assert_eq!(String::from_utf8_lossy(&whole).lines().count(), 1 + 12);
    // A shard holds its cells only.
    let shard1 = String::from_utf8(read(&root.join("s1/sweep.csv"))).unwrap();
    let cells: Vec<&str> = shard1
        .lines()
        .skip(1)
        .map(|l| l.split(',').next().unwrap())
        .collect();
    assert_eq!(cells, ["1", "4", "7", "10"]);
    let output = flockfield()
        .arg("sweep-merge")
        .args([root.join("s2"), root.join("s0"), root.join("s1")])
        .arg("--out")
        .arg(root.join("merged"))
        .output()
        .unwrap();
    common::assert_success(&output);
    assert_eq!(read(&root.join("merged/sweep.csv")), whole);
    assert!(root.join("merged/sweep.png").exists());
    let summary: serde_json::Value =
        serde_json::from_slice(&read(&root.join("merged/summary.json"))).unwrap();
    let whole_summary: serde_json::Value =
        serde_json::from_slice(&read(&root.join("whole/summary.json"))).unwrap();
    assert_eq!(summary["id"], whole_summary["id"]);
    assert_eq!(summary["best"], whole_summary["best"]);
    assert_eq!(summary["outcomes"], whole_summary["outcomes"]);

    // A shard of another sweep, a repeated shard, a missing shard.
    let output = flockfield()
        .args([
            "sweep",
            "arrowhead",
            "--vary",
            "gains.alpha=0.3:1.5:4",
            "--vary",
        ])
        .args([
            "gains.delta1.1=0.5:4:3",
            "--t-end",
            "30",
            "--shard",
            "0/3",
            "--out",
        ])
        .arg(root.join("other"))
        .output()
        .unwrap();
    common::assert_success(&output);
    let merge = |dirs: &[&str]| {
        let mut command = flockfield();
        command.arg("sweep-merge");
        for d in dirs {
            command.arg(root.join(d));
        }
        command.arg("--out").arg(root.join("bad")).output().unwrap()
    };
    let output = merge(&["s0", "s1", "other"]);
    assert!(!output.status.success());
    assert!(
        stderr(&output).contains("shard of another sweep"),
        "{}",
        stderr(&output)
    );
    let output = merge(&["s0", "s1", "s1"]);
    assert!(
        stderr(&output).contains("are the same shard 1/3"),
        "{}",
        stderr(&output)
    );
    let output = merge(&["s0", "s2"]);
    assert!(
        stderr(&output).contains("shards missing: 1/3"),
        "{}",
        stderr(&output)
    );
}

#[test]
fn sweep_errors_name_the_problem_and_the_fix() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("x");
    let out = out.to_str().unwrap();
    let sweep = |vary: &str, extra: &[&str]| {
        let mut args = vec!["sweep", "arrowhead", "--vary", vary, "--out", out];
        args.extend_from_slice(extra);
        args.into_iter().map(str::to_owned).collect::<Vec<_>>()
    };
    let check = |args: Vec<String>, needles: &[&str]| {
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        refused(&args, needles);
    };
    check(
        sweep("gains.alfa=0:1:3", &[]),
        &[
            "--vary gains.alfa: no such parameter",
            "gains.alpha",
            "limits.v_max",
            "obstacles.K.radius",
        ],
    );
    check(
        sweep("gains.alpha=2:1:3", &[]),
        &["reversed (2 > 1)", "FROM < TO"],
    );
    check(sweep("gains.alpha=1:1:3", &[]), &["is empty"]);
    check(sweep("gains.alpha=0.1:1:0", &[]), &["COUNT is 0"]);
    check(
        sweep("gains.alpha=0:1:3:log", &[]),
        &["log axis needs FROM > 0"],
    );
    check(sweep("gains.alpha=0.1:1", &[]), &["NAME=FROM:TO:COUNT"]);
    check(sweep("gains.alpha.11=0.1:1:3", &[]), &["10 boids"]);
    check(sweep("obstacles.3.radius=1:2:3", &[]), &["2 obstacle(s)"]);
    check(
        sweep("limits.v_max.2=1:2:3", &[]),
        &["one number for the whole flock"],
    );
    check(
        sweep(
            "gains.alpha=0.1:1:2000",
            &["--vary", "gains.beta=0.1:1:1000"],
        ),
        &["2000000 cells", "limit of 1000000", "--max-cells"],
    );
    check(
        sweep("gains.alpha=0.1:1:20", &["--max-cells", "10"]),
        &["20 cells, over the limit of 10"],
    );
    check(
        sweep("gains.alpha=0.1:1:3", &["--shard", "3/3"]),
        &["--shard 3/3", "0 ≤ K < N"],
    );
    check(
        sweep("gains.alpha=0.1:1:3", &["--shard", "a/b"]),
        &["--shard a/b"],
    );
    check(
        sweep("gains.alpha=0.1:1:3", &["--metric", "speed"]),
        &["--metric speed", "converged_at"],
    );
    check(
        sweep("gains.alpha=0.1:1:3", &["--jobs", "0"]),
        &["--jobs 0"],
    );
    check(
        sweep("gains.alpha=0.1:1:3", &["--vary", "gains.alpha=1:2:2"]),
        &["on two axes"],
    );
    refused(
        &[
            "sweep-merge",
            dir.path().join("nothing").to_str().unwrap(),
            "--out",
            out,
        ],
        &["nothing: no such directory"],
    );
    std::fs::create_dir(dir.path().join("empty")).unwrap();
    refused(
        &["sweep-merge", dir.path().join("empty").to_str().unwrap()],
        &["empty: no shard here (no shard.json"],
    );
}

#[test]
fn a_cell_with_invalid_values_is_an_error_row_and_the_stall_rule_holds() {
    // A radius so large that boid 1 starts inside obstacle 1's ring: the row says so.
    let sweep = sweep_of(&["obstacles.1.radius=1:20:2"], 30.0);
    let row = sweep.run_cell(1);
    assert_eq!(row.outcome, Ending::Error);
    assert!(
        row.summary
            .error
            .as_deref()
            .unwrap()
            .contains("avoidance ring of obstacle 1"),
        "{:?}",
        row.summary.error
    );
    assert!(row.csv().contains("error"));
    // The printed log scheme stalls short of its target (the paper's finding).
    let log = Sweep::new(
        common::builtin("arrowhead-log"),
        &[AxisSpec::parse("gains.alpha=0.6:0.6:1").unwrap()],
        120.0,
        Metric::FinalLeaderDistance,
        10,
    )
    .unwrap();
    let row = log.run_cell(0);
    assert_eq!(row.outcome, Ending::Stalled, "{}", row.csv());
    assert!(row.summary.final_leader_distance > 1.0);
}

/// The rows in `dir`'s partial file (whole lines after the header).
fn partial_rows(dir: &Path) -> usize {
    std::fs::read(dir.join("sweep.partial.csv")).map_or(0, |bytes| {
        bytes
            .iter()
            .filter(|&&b| b == b'\n')
            .count()
            .saturating_sub(1)
    })
}

/// `flockfield sweep` of 900 Table-1 cells on one thread into `out`, started.
fn big_sweep(out: &Path) -> std::process::Child {
    flockfield()
        .args([
            "sweep",
            "arrowhead",
            "--vary",
            "gains.alpha=0.1:3:30",
            "--vary",
            "gains.beta=0.005:0.05:30",
            "--jobs",
            "1",
        ])
        .arg("--out")
        .arg(out)
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap()
}

/// Waits until `out` holds more than `rows` finished rows.
fn wait_for_rows(out: &Path, rows: usize) {
    let started = std::time::Instant::now();
    while partial_rows(out) <= rows {
        assert!(started.elapsed().as_secs() < 120, "no rows were written");
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
}

fn signal(child: &std::process::Child, name: &str) {
    let status = std::process::Command::new("kill")
        .args([name, &child.id().to_string()])
        .status()
        .unwrap();
    assert!(status.success());
}

#[test]
fn a_sweep_stopped_by_ctrl_c_or_killed_resumes_and_writes_the_uninterrupted_csv() {
    if cfg!(not(unix)) {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let whole = dir.path().join("whole");
    let output = big_sweep(&whole).wait_with_output().unwrap();
    assert!(output.status.success(), "{}", stderr(&output));
    let out = dir.path().join("big");

    // Ctrl-C: the finished rows stay, nothing looks complete.
    let child = big_sweep(&out);
    wait_for_rows(&out, 20);
    signal(&child, "-INT");
    let output = child.wait_with_output().unwrap();
    assert_eq!(output.status.code(), Some(130), "{}", stderr(&output));
    assert!(
        !out.join("sweep.csv").exists(),
        "a partial run must not look complete"
    );
    assert!(
        stderr(&output).contains("interrupted after"),
        "{}",
        stderr(&output)
    );
    let after_interrupt = partial_rows(&out);
    assert!(
        (20..900).contains(&after_interrupt),
        "{after_interrupt} rows"
    );

    // Rerun, then killed outright (a Slurm --time limit, a preemption).
    let child = big_sweep(&out);
    wait_for_rows(&out, after_interrupt + 20);
    signal(&child, "-KILL");
    let output = child.wait_with_output().unwrap();
    assert!(
        stderr(&output).contains(&format!(
            "resuming {}: {after_interrupt} of 900 cells already done",
            out.display()
        )),
        "{}",
        stderr(&output)
    );
    let after_kill = partial_rows(&out);
    assert!(after_kill > after_interrupt, "{after_kill} rows");
    assert!(after_kill < 900, "the kill came after the last cell");
    // A line cut short by a kill mid-write.
    let mut file = std::fs::OpenOptions::new()
        .append(true)
        .open(out.join("sweep.partial.csv"))
        .unwrap();
    std::io::Write::write_all(&mut file, b"871,2.9,0.03,conv").unwrap();
    drop(file);

    // Rerun to the end: every finished cell kept, the cut line run again,
    // the CSV the uninterrupted sweep wrote, byte for byte.
    let output = big_sweep(&out).wait_with_output().unwrap();
    assert!(output.status.success(), "{}", stderr(&output));
    assert!(
        stderr(&output).contains(&format!("{after_kill} of 900 cells already done")),
        "{}",
        stderr(&output)
    );
    assert!(
        std::fs::read(out.join("sweep.csv")).unwrap()
            == std::fs::read(whole.join("sweep.csv")).unwrap(),
        "the resumed sweep's CSV differs"
    );
    assert!(!out.join("sweep.partial.csv").exists());
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["resumed"], after_kill);
    assert_eq!(summary["rows"], 900);

    // The directory is this sweep's: another sweep into it is refused.
    refused(
        &[
            "sweep",
            "arrowhead",
            "--vary",
            "gains.alpha=0.1:3:31",
            "--out",
            out.to_str().unwrap(),
        ],
        &["holds shard 0/1 of sweep", "Give another --out"],
    );
}

#[test]
fn a_plan_writes_the_array_job_and_status_and_merge_read_its_shards_as_they_come() {
    let dir = tempfile::tempdir().unwrap();
    let plan = dir.path().join("plan");
    let axes = [
        "--vary",
        "gains.alpha=0.3:1.2:4",
        "--vary",
        "gains.beta=0.005:0.02:3",
    ];
    let output = flockfield()
        .args(["sweep", "arrowhead", "--t-end", "20"])
        .args(axes)
        .args(["--plan", "slurm", "--shards", "2", "--cpus-per-task", "2"])
        .args(["--partition", "short", "--account", "flock-lab", "--out"])
        .arg(&plan)
        .output()
        .unwrap();
    assert!(output.status.success(), "{}", stderr(&output));
    let said = String::from_utf8_lossy(&output.stdout).into_owned();
    assert!(
        said.contains("planned 12 cells in 2 shards of ≤ 6 cells"),
        "{said}"
    );
    assert!(said.contains("pilot of cells [0, 6, 11]"), "{said}");
    let plan = plan.canonicalize().unwrap();
    let script = std::fs::read_to_string(plan.join("sweep.sbatch")).unwrap();
    for line in [
        "#SBATCH --array=0-1",
        "#SBATCH --cpus-per-task=2",
        "#SBATCH --partition=short",
        "#SBATCH --account=flock-lab",
        "#SBATCH --requeue",
        &format!("#SBATCH --output={}/logs/shard_%a.out", plan.display()),
        "--vary 'gains.alpha=0.3:1.2:4' --vary 'gains.beta=0.005:0.02:3' --t-end 20",
        "--shard \"${SLURM_ARRAY_TASK_ID}/2\"",
    ] {
        assert!(script.contains(line), "`{line}` not in:\n{script}");
    }
    let limit = script
        .lines()
        .find_map(|line| line.strip_prefix("#SBATCH --time="))
        .unwrap();
    // At least the pad of 5 min (the pilot's cells take milliseconds).
    assert!(limit >= "00:05:00" && limit.len() == 8, "{limit}");
    use std::os::unix::fs::PermissionsExt as _;
    let mode = std::fs::metadata(plan.join("sweep.sbatch"))
        .unwrap()
        .permissions()
        .mode();
    assert_eq!(mode & 0o100, 0o100, "the script is executable");

    let status = || {
        let output = flockfield()
            .arg("sweep-status")
            .arg(&plan)
            .output()
            .unwrap();
        assert!(output.status.success(), "{}", stderr(&output));
        String::from_utf8_lossy(&output.stdout).into_owned()
    };
    assert!(status().contains("0 / 12"), "{}", status());
    assert!(status().contains("not started"), "{}", status());
    // What the array's tasks run, by hand: shard 0, then shard 1 cut short.
    let task = |k: usize| {
        flockfield()
            .args(["sweep"])
            .arg(plan.join("scenario.toml"))
            .args(["--t-end", "20"])
            .args(axes)
            .args(["--shard", &format!("{k}/2"), "--out"])
            .arg(plan.join(format!("shard_{k}")))
            .output()
            .unwrap()
    };
    assert!(task(0).status.success());
    assert!(task(1).status.success());
    let shard_1 = plan.join("shard_1");
    let rows = std::fs::read_to_string(shard_1.join("sweep.csv")).unwrap();
    let kept: Vec<&str> = rows.lines().take(3).collect();
    std::fs::write(shard_1.join("sweep.partial.csv"), kept.join("\n") + "\n").unwrap();
    std::fs::remove_file(shard_1.join("sweep.csv")).unwrap();
    let now = status();
    assert!(now.contains("8 / 12"), "{now}");
    assert!(
        now.lines()
            .any(|l| l.starts_with("0 ") && l.contains("6 / 6") && l.contains("done")),
        "{now}"
    );
    assert!(
        now.lines()
            .any(|l| l.starts_with("1 ") && l.contains("2 / 6")),
        "{now}"
    );
    refused(
        &["sweep-merge", plan.to_str().unwrap()],
        &[
            &format!(
                "shard 1/2 ({}) has 2 of 6 cells; missing: 5, 7, 9, 11 (4 cells)",
                shard_1.display()
            ),
            "sbatch --array=K",
        ],
    );
    // The task again: it resumes; the merge is the one-process sweep's CSV.
    let again = task(1);
    assert!(
        stderr(&again).contains("2 of 6 cells already done"),
        "{}",
        stderr(&again)
    );
    assert!(
        status().contains("complete: flockfield sweep-merge"),
        "{}",
        status()
    );
    let merged = run_cli(&["sweep-merge", plan.to_str().unwrap()]);
    assert!(merged.status.success(), "{}", stderr(&merged));
    let whole = dir.path().join("whole");
    let one = flockfield()
        .args(["sweep", "arrowhead", "--t-end", "20"])
        .args(axes)
        .arg("--out")
        .arg(&whole)
        .output()
        .unwrap();
    assert!(one.status.success());
    assert!(
        std::fs::read(plan.join("sweep.csv")).unwrap()
            == std::fs::read(whole.join("sweep.csv")).unwrap(),
        "the merged plan differs from the one-process sweep"
    );
    // Planning the same directory for another sweep is refused.
    refused(
        &[
            "sweep",
            "arrowhead",
            "--vary",
            "gains.alpha=0.3:1.2:5",
            "--plan",
            "slurm",
            "--shards",
            "2",
            "--out",
            plan.to_str().unwrap(),
        ],
        &["planned for another sweep"],
    );
    refused(
        &[
            "sweep",
            "arrowhead",
            "--vary",
            "gains.alpha=0.3:1.2:5",
            "--plan",
            "slurm",
            "--out",
            "x",
        ],
        &["give --shards N"],
    );
}
