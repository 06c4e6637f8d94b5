//! A planned sweep on a real Slurm: a one-node cluster (munged, slurmctld,
//! slurmd) started in a temporary folder, the planned array submitted, one
//! task cancelled mid-run and submitted again, the shards merged, the merge
//! compared with the one-process sweep byte for byte. Without Slurm (or not
//! as root) it is skipped with a warning; with `CI` set that is a failure
//! (`.ci/run` installs `slurm-wlm` and `munge`).

#![allow(clippy::unwrap_used)] // Test helpers: a panic is the failure report.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::time::{Duration, Instant};

use crate::common::flockfield;

/// The programs the cluster needs.
const TOOLS: [&str; 8] = [
    "munged",
    "slurmctld",
    "slurmd",
    "sbatch",
    "squeue",
    "scancel",
    "scontrol",
    "sinfo",
];

/// A one-node Slurm cluster in a temporary folder, shut down when dropped.
struct Cluster {
    dir: tempfile::TempDir,
    conf: PathBuf,
}

fn on_path(program: &str) -> bool {
    std::env::var_os("PATH")
        .is_some_and(|path| std::env::split_paths(&path).any(|dir| dir.join(program).is_file()))
        || ["/usr/sbin", "/usr/bin", "/sbin"]
            .iter()
            .any(|dir| Path::new(dir).join(program).is_file())
}

/// A free TCP port (bound, then let go).
fn free_port() -> u16 {
    std::net::TcpListener::bind("127.0.0.1:0")
        .unwrap()
        .local_addr()
        .unwrap()
        .port()
}

fn text(output: &Output) -> String {
    format!(
        "{}{}",
        String::from_utf8_lossy(&output.stdout),
        String::from_utf8_lossy(&output.stderr)
    )
}

/// Waits up to `secs` for `done`, saying what it waited for.
fn wait_until(what: &str, secs: u64, cluster: &Cluster, mut done: impl FnMut() -> bool) {
    let started = Instant::now();
    while !done() {
        assert!(
            started.elapsed() < Duration::from_secs(secs),
            "waited {secs} s for {what}\n{}",
            cluster.logs()
        );
        std::thread::sleep(Duration::from_millis(20));
    }
}

impl Cluster {
    /// Starts the cluster, or says why it cannot (a missing tool, not root).
    fn start() -> Result<Self, String> {
        if let Some(missing) = TOOLS.iter().find(|tool| !on_path(tool)) {
            return Err(format!(
                "`{missing}` is not installed (apt-get install slurm-wlm munge)"
            ));
        }
        let id = Command::new("id")
            .arg("-u")
            .output()
            .map_err(|e| e.to_string())?;
        if String::from_utf8_lossy(&id.stdout).trim() != "0" {
            return Err("a one-node Slurm here needs root".to_owned());
        }
        let dir = tempfile::tempdir().map_err(|e| e.to_string())?;
        let d = dir.path();
        for sub in ["munge", "state", "spool"] {
            std::fs::create_dir(d.join(sub)).map_err(|e| e.to_string())?;
        }
        // munged's key: 1024 random bytes, readable by root alone.
        let key = d.join("munge/munge.key");
        let mut bytes = vec![0u8; 1024];
        std::fs::File::open("/dev/urandom")
            .and_then(|mut random| std::io::Read::read_exact(&mut random, &mut bytes))
            .map_err(|e| e.to_string())?;
        std::fs::write(&key, &bytes).map_err(|e| e.to_string())?;
        use std::os::unix::fs::PermissionsExt as _;
        std::fs::set_permissions(&key, std::fs::Permissions::from_mode(0o600))
            .map_err(|e| e.to_string())?;
        let socket = d.join("munge/munge.socket.2");
        let munged = Command::new("munged")
            .arg(format!("--key-file={}", key.display()))
            .arg(format!("--socket={}", socket.display()))
            .arg(format!(
                "--pid-file={}",
                d.join("munge/munged.pid").display()
            ))
            .arg(format!(
                "--log-file={}",
                d.join("munge/munged.log").display()
            ))
            .arg(format!(
                "--seed-file={}",
                d.join("munge/munged.seed").display()
            ))
            .arg("--force")
            .output()
            .map_err(|e| e.to_string())?;
        if !munged.status.success() {
            return Err(format!("munged did not start: {}", text(&munged)));
        }
        let host = Command::new("hostname")
            .arg("-s")
            .output()
            .map_err(|e| e.to_string())?;
        let host = String::from_utf8_lossy(&host.stdout).trim().to_owned();
        let cpus = std::thread::available_parallelism().map_or(1, usize::from);
        let conf = d.join("slurm.conf");
        let path = |name: &str| d.join(name).display().to_string();
        std::fs::write(
            &conf,
            format!(
                "ClusterName=flockfield-test\nSlurmctldHost={host}\nSlurmUser=root\nSlurmdUser=root\n\
                 AuthType=auth/munge\nCredType=cred/munge\nAuthInfo=socket={socket}\n\
                 StateSaveLocation={state}\nSlurmdSpoolDir={spool}\n\
                 SlurmctldPidFile={ctld_pid}\nSlurmdPidFile={d_pid}\n\
                 SlurmctldLogFile={ctld_log}\nSlurmdLogFile={d_log}\n\
                 SlurmctldPort={ctld_port}\nSlurmdPort={d_port}\n\
                 ProctrackType=proctrack/linuxproc\nTaskPlugin=task/none\n\
                 SelectType=select/cons_tres\nSelectTypeParameters=CR_CPU\n\
                 SchedulerType=sched/backfill\nReturnToService=2\nMpiDefault=none\n\
                 SlurmdParameters=config_overrides\nKillWait=5\n\
                 JobAcctGatherType=jobacct_gather/none\nAccountingStorageType=accounting_storage/none\n\
                 NodeName={host} CPUs={cpus} State=UNKNOWN\n\
                 PartitionName=test Nodes={host} Default=YES MaxTime=INFINITE State=UP\n",
                socket = socket.display(),
                state = path("state"),
                spool = path("spool"),
                ctld_pid = path("slurmctld.pid"),
                d_pid = path("slurmd.pid"),
                ctld_log = path("slurmctld.log"),
                d_log = path("slurmd.log"),
                ctld_port = free_port(),
                d_port = free_port(),
            ),
        )
        .map_err(|e| e.to_string())?;
        let cluster = Self { dir, conf };
        for daemon in ["slurmctld", "slurmd"] {
            let started = cluster
                .command(daemon)
                .arg("-f")
                .arg(&cluster.conf)
                .output();
            match started {
                Ok(output) if output.status.success() => {}
                Ok(output) => return Err(format!("{daemon} did not start: {}", text(&output))),
                Err(error) => return Err(format!("{daemon} did not start: {error}")),
            }
        }
        wait_until("the node to be idle", 60, &cluster, || {
            cluster
                .command("sinfo")
                .args(["-h", "-o", "%T"])
                .output()
                .is_ok_and(|output| String::from_utf8_lossy(&output.stdout).trim() == "idle")
        });
        Ok(cluster)
    }

    /// `program` with this cluster's configuration.
    fn command(&self, program: &str) -> Command {
        let mut command = Command::new(program);
        command.env("SLURM_CONF", &self.conf);
        command
    }

    /// Runs `program args` and returns its stdout, failing on an error.
    fn run(&self, program: &str, args: &[&str]) -> String {
        let output = self.command(program).args(args).output().unwrap();
        assert!(
            output.status.success(),
            "{program} {args:?}: {}",
            text(&output)
        );
        String::from_utf8_lossy(&output.stdout).into_owned()
    }

    /// The array tasks of `job` still queued or running ("5_1", "5_[2-3]").
    fn tasks_of(&self, job: &str) -> String {
        self.run("squeue", &["-h", "-r", "-j", job, "-o", "%i"])
            .trim()
            .to_owned()
    }

    /// The daemons' logs' tails, for a failure's message.
    fn logs(&self) -> String {
        ["slurmctld.log", "slurmd.log"]
            .iter()
            .map(|name| {
                let text = std::fs::read_to_string(self.dir.path().join(name)).unwrap_or_default();
                let tail: Vec<&str> = text.lines().rev().take(15).collect();
                format!(
                    "--- {name}\n{}",
                    tail.into_iter().rev().collect::<Vec<_>>().join("\n")
                )
            })
            .collect::<Vec<_>>()
            .join("\n")
    }
}

impl Drop for Cluster {
    fn drop(&mut self) {
        // Stops slurmctld and every slurmd; then munged.
        let _ = self.command("scontrol").arg("shutdown").output();
        let pid = std::fs::read_to_string(self.dir.path().join("munge/munged.pid"));
        std::thread::sleep(Duration::from_millis(500));
        for pid_file in ["slurmctld.pid", "slurmd.pid"] {
            if let Ok(pid) = std::fs::read_to_string(self.dir.path().join(pid_file)) {
                let _ = Command::new("kill").arg(pid.trim()).output();
            }
        }
        if let Ok(pid) = pid {
            let _ = Command::new("kill").arg(pid.trim()).output();
        }
    }
}

/// Whole rows in a shard's partial file.
fn partial_rows(shard: &Path) -> usize {
    std::fs::read(shard.join("sweep.partial.csv")).map_or(0, |bytes| {
        bytes
            .iter()
            .filter(|&&b| b == b'\n')
            .count()
            .saturating_sub(1)
    })
}

fn status_of(plan: &Path) -> String {
    let output = flockfield().arg("sweep-status").arg(plan).output().unwrap();
    assert!(output.status.success(), "{}", text(&output));
    String::from_utf8_lossy(&output.stdout).into_owned()
}

/// The sweep: 2400 Table-1 cells, four shards of 600 (about 5 s each here).
const AXES: [&str; 4] = [
    "--vary",
    "gains.alpha=0.2:2:60",
    "--vary",
    "gains.beta=0.002:0.05:40:log",
];

#[test]
fn a_planned_sweep_on_slurm_with_a_task_cancelled_and_resubmitted_merges_to_the_local_sweep() {
    let cluster = match Cluster::start() {
        Ok(cluster) => cluster,
        Err(why) if std::env::var_os("CI").is_some() => {
            panic!("CI is set but there is no Slurm to test on: {why}")
        }
        Err(why) => {
            eprintln!("warning: the Slurm test is skipped: {why}");
            return;
        }
    };
    let work = tempfile::tempdir().unwrap();
    let plan = work.path().join("plan");
    let planned = flockfield()
        .args(["sweep", "arrowhead"])
        .args(AXES)
        .args(["--plan", "slurm", "--shards", "4", "--out"])
        .arg(&plan)
        .output()
        .unwrap();
    assert!(planned.status.success(), "{}", text(&planned));
    let said = text(&planned);
    for needle in [
        "planned 2400 cells in 4 shards",
        "core-hours",
        "--time",
        "submit:   sbatch",
    ] {
        assert!(said.contains(needle), "`{needle}` not in:\n{said}");
    }
    let plan = plan.canonicalize().unwrap();
    let script = plan.join("sweep.sbatch");
    let script_text = std::fs::read_to_string(&script).unwrap();
    assert!(script_text.contains("#SBATCH --array=0-3"), "{script_text}");
    let script = script.to_str().unwrap();

    // The whole submission is one sbatch.
    let job = cluster
        .run("sbatch", &["--parsable", script])
        .trim()
        .to_owned();
    let cancelled = plan.join("shard_1");
    wait_until("shard 1's first rows", 120, &cluster, || {
        partial_rows(&cancelled) >= 10
    });
    let running = status_of(&plan);
    assert!(running.contains("2400 cells in 4 shards"), "{running}");
    assert!(running.contains("running"), "{running}");
    cluster.run("scancel", &[&format!("{job}_1")]);
    wait_until("task 1 to go", 60, &cluster, || {
        !cluster
            .tasks_of(&job)
            .split_whitespace()
            .any(|task| task == format!("{job}_1"))
    });
    let kept = partial_rows(&cancelled);
    assert!(
        (10..600).contains(&kept),
        "the cancel was to come mid-run: shard 1 has {kept} of 600 rows"
    );
    wait_until("the other tasks", 180, &cluster, || {
        cluster.tasks_of(&job).is_empty()
    });
    let before = status_of(&plan);
    assert!(before.contains(&format!("{kept} / 600")), "{before}");
    // The refused merge names what is missing.
    let merge = flockfield().arg("sweep-merge").arg(&plan).output().unwrap();
    assert!(!merge.status.success());
    assert!(
        text(&merge).contains(&format!(
            "shard 1/4 ({}) has {kept} of 600 cells",
            cancelled.display()
        )),
        "{}",
        text(&merge)
    );

    // Task 1 again: it resumes, losing no finished cell.
    let again = cluster
        .run("sbatch", &["--parsable", "--array=1", script])
        .trim()
        .to_owned();
    wait_until("task 1 resubmitted", 180, &cluster, || {
        cluster.tasks_of(&again).is_empty()
    });
    let log = std::fs::read_to_string(plan.join("logs/shard_1.out")).unwrap();
    assert!(
        log.contains(&format!("{kept} of 600 cells already done")),
        "{log}"
    );
    let done = status_of(&plan);
    assert!(done.contains("2400 / 2400"), "{done}");

    let merged = flockfield().arg("sweep-merge").arg(&plan).output().unwrap();
    assert!(merged.status.success(), "{}", text(&merged));
    let local = work.path().join("local");
    let one = flockfield()
        .args(["sweep", "arrowhead"])
        .args(AXES)
        .arg("--out")
        .arg(&local)
        .output()
        .unwrap();
    assert!(one.status.success(), "{}", text(&one));
    assert!(
        std::fs::read(plan.join("sweep.csv")).unwrap()
            == std::fs::read(local.join("sweep.csv")).unwrap(),
        "the merged Slurm sweep differs from the one-process sweep"
    );
}
