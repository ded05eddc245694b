//! `slosh sweep slurm` against a real one-node Slurm: munged, slurmctld
//! and slurmd started here (no systemd) with a slurm.conf of the test's
//! own in a temporary folder, a 4-task array submitted, waited for and
//! collected, one case made to fail and resubmitted. Skips with a note
//! where the Slurm and munge binaries are absent (`.ci/run` installs them)
//! or the test does not run as root.

use std::net::TcpListener;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::{Duration, Instant};

mod common;
mod sweep_common;
use sweep_common::{ok, run_json, status, status_file, write_sweep};

const BINARIES: [&str; 6] = [
    "/usr/sbin/munged",
    "/usr/sbin/slurmctld",
    "/usr/sbin/slurmd",
    "/usr/bin/sbatch",
    "/usr/bin/squeue",
    "/usr/bin/scontrol",
];

/// A free TCP port on the loopback interface.
fn free_port() -> u16 {
    TcpListener::bind("127.0.0.1:0")
        .unwrap()
        .local_addr()
        .unwrap()
        .port()
}

fn sh(cmd: &mut Command) -> String {
    let out = cmd.output().unwrap();
    assert!(
        out.status.success(),
        "{cmd:?}: {}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8_lossy(&out.stdout).to_string()
}

/// A one-node cluster in a folder; stopped on drop.
struct Cluster {
    dir: PathBuf,
    conf: PathBuf,
}

impl Cluster {
    fn start(dir: &Path) -> Cluster {
        let d = dir.to_path_buf();
        let munge = d.join("munge");
        for sub in ["munge", "state", "spool", "log"] {
            std::fs::create_dir_all(d.join(sub)).unwrap();
        }
        // munged insists on a key only it reads and a socket folder all
        // may enter.
        let mut key = vec![0u8; 1024];
        std::io::Read::read_exact(&mut std::fs::File::open("/dev/urandom").unwrap(), &mut key)
            .unwrap();
        std::fs::write(munge.join("munge.key"), key).unwrap();
        sh(Command::new("chown")
            .args(["-R", "munge:munge"])
            .arg(&munge));
        sh(Command::new("chmod")
            .arg("0400")
            .arg(munge.join("munge.key")));
        sh(Command::new("chmod").arg("0755").arg(&munge).arg(&d));
        let socket = munge.join("munge.socket");
        sh(Command::new("runuser")
            .args(["-u", "munge", "--", "/usr/sbin/munged"])
            .arg(format!("--key-file={}", munge.join("munge.key").display()))
            .arg(format!("--socket={}", socket.display()))
            .arg(format!("--pid-file={}", munge.join("munged.pid").display()))
            .arg(format!("--log-file={}", munge.join("munged.log").display()))
            .arg(format!(
                "--seed-file={}",
                munge.join("munged.seed").display()
            )));
        let host = std::fs::read_to_string("/proc/sys/kernel/hostname").unwrap();
        let host = host.trim().split('.').next().unwrap().to_string();
        let conf = d.join("slurm.conf");
        let p = |s: &str| d.join(s).display().to_string();
        std::fs::write(
            &conf,
            format!(
                "ClusterName=slosh-test\n\
                 SlurmctldHost={host}(127.0.0.1)\n\
                 SlurmctldPort={}\nSlurmdPort={}\n\
                 SlurmUser=root\nSlurmdUser=root\n\
                 AuthType=auth/munge\nCredType=cred/munge\nAuthInfo=socket={}\n\
                 StateSaveLocation={}\nSlurmdSpoolDir={}\n\
                 SlurmctldPidFile={}\nSlurmdPidFile={}\n\
                 SlurmctldLogFile={}\nSlurmdLogFile={}\n\
                 ProctrackType=proctrack/linuxproc\nTaskPlugin=task/none\n\
                 SelectType=select/cons_tres\nSelectTypeParameters=CR_Core_Memory\n\
                 JobAcctGatherType=jobacct_gather/none\nAccountingStorageType=accounting_storage/none\n\
                 JobCompType=jobcomp/none\nMpiDefault=none\nReturnToService=2\n\
                 SchedulerType=sched/backfill\nMinJobAge=300\nKillWait=10\n\
                 NodeName={host} NodeAddr=127.0.0.1 CPUs=2 RealMemory=4000 State=UNKNOWN\n\
                 PartitionName=debug Nodes={host} Default=YES MaxTime=INFINITE State=UP\n",
                free_port(),
                free_port(),
                socket.display(),
                p("state"),
                p("spool"),
                p("slurmctld.pid"),
                p("slurmd.pid"),
                p("log/slurmctld.log"),
                p("log/slurmd.log"),
            ),
        )
        .unwrap();
        let cluster = Cluster { dir: d, conf };
        sh(Command::new("/usr/sbin/slurmctld")
            .arg("-f")
            .arg(&cluster.conf)
            .arg("-i"));
        sh(Command::new("/usr/sbin/slurmd")
            .arg("-f")
            .arg(&cluster.conf));
        // Wait for the node to register.
        let t0 = Instant::now();
        loop {
            let out = cluster
                .cmd("sinfo")
                .args(["-h", "-o", "%T"])
                .output()
                .unwrap();
            if String::from_utf8_lossy(&out.stdout).trim() == "idle" {
                break;
            }
            assert!(
                t0.elapsed() < Duration::from_secs(60),
                "the node never became idle: {}",
                cluster.logs()
            );
            std::thread::sleep(Duration::from_millis(200));
        }
        cluster
    }

    fn cmd(&self, program: &str) -> Command {
        let mut c = Command::new(program);
        c.env("SLURM_CONF", &self.conf);
        c
    }

    fn logs(&self) -> String {
        ["log/slurmctld.log", "log/slurmd.log"]
            .iter()
            .map(|f| std::fs::read_to_string(self.dir.join(f)).unwrap_or_default())
            .collect::<Vec<_>>()
            .join("\n")
    }

    /// Submit a script; returns the job id.
    fn submit(&self, script: &Path) -> String {
        sh(self.cmd("sbatch").arg("--parsable").arg(script))
            .trim()
            .split(';')
            .next()
            .unwrap()
            .to_string()
    }

    /// Wait until the job (all its array tasks) has left the queue.
    fn wait(&self, job: &str) {
        let t0 = Instant::now();
        loop {
            let out = sh(self.cmd("squeue").args(["-h", "-j", job]));
            if out.trim().is_empty() {
                return;
            }
            assert!(
                t0.elapsed() < Duration::from_secs(180),
                "job {job} still queued: {out}\n{}",
                self.logs()
            );
            std::thread::sleep(Duration::from_millis(300));
        }
    }
}

impl Drop for Cluster {
    fn drop(&mut self) {
        let _ = self.cmd("scontrol").arg("shutdown").output();
        std::thread::sleep(Duration::from_millis(500));
        let _ = Command::new("runuser")
            .args(["-u", "munge", "--", "/usr/sbin/munged", "--stop"])
            .arg(format!(
                "--socket={}",
                self.dir.join("munge/munge.socket").display()
            ))
            .output();
    }
}

#[test]
fn a_job_array_runs_the_study_and_a_failed_case_is_resubmitted() {
    let missing: Vec<&str> = BINARIES
        .iter()
        .copied()
        .filter(|b| !Path::new(b).exists())
        .collect();
    if !missing.is_empty() {
        eprintln!(
            "note: skipping the Slurm test: {} not installed (apt-get install slurmctld slurmd slurm-client munge)",
            missing.join(", ")
        );
        return;
    }
    let uid = sh(Command::new("id").arg("-u"));
    if uid.trim() != "0" {
        eprintln!("note: skipping the Slurm test: it starts munged and slurmd, which needs root");
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let cluster = Cluster::start(&dir.path().join("slurm"));
    let study = dir.path().join("study");
    let sweep = write_sweep(
        dir.path(),
        "",
        "base = \"base.toml\"\n[[axis]]\nmotion.rotation.frequency = [0.5, 1.0, 1.5, 2.0]\n",
    );
    let st = study.to_str().unwrap();
    ok(&["sweep", "plan", sweep.to_str().unwrap(), "-o", st]);
    // Case 2 cannot write its run folder: a file stands in its place.
    std::fs::create_dir_all(study.join("runs")).unwrap();
    std::fs::write(study.join("runs/c002"), "in the way").unwrap();
    ok(&["sweep", "slurm", st, "--max-parallel", "2"]);
    let script = study.join("slurm.sh");
    let text = std::fs::read_to_string(&script).unwrap();
    assert!(text.contains("#SBATCH --array=0-3%2"), "{text}");
    assert!(text.contains("--index \"$SLURM_ARRAY_TASK_ID\""), "{text}");
    let job = cluster.submit(&script);
    cluster.wait(&job);

    let v = status(&study);
    let states: Vec<&str> = v.iter().map(|c| c["state"].as_str().unwrap()).collect();
    assert_eq!(
        states,
        ["completed", "completed", "failed", "completed"],
        "{v:?}\n{}",
        cluster.logs()
    );
    assert!(
        v[2]["cause"].as_str().unwrap().contains("runs/c002"),
        "{v:?}"
    );
    assert_eq!(status_file(&study, "c001")["slurm_job"], format!("{job}_1"));
    ok(&["sweep", "collect", st]);
    let results = std::fs::read_to_string(study.join("results.csv")).unwrap();
    assert_eq!(results.lines().count(), 5, "{results}");

    // The estimate of the script's comments against the runs: the step at
    // rest bounds the run's step from above, and the liquid's speed
    // (|u| << c0 here) shortens it by c0 / (c0 + |u|max) only, so the run
    // takes at least as many steps and not 10 % more.
    for (id, line) in text.lines().filter_map(|l| {
        let mut w = l.trim_start_matches('#').split_whitespace();
        let id = w.next()?;
        (id.starts_with('c') && id[1..].parse::<u32>().is_ok())
            .then(|| (id.to_string(), l.to_string()))
    }) {
        if id == "c002" {
            continue;
        }
        let est: f64 = line.split_whitespace().nth(4).unwrap().parse().unwrap();
        let steps = run_json(&study, &id)["steps"].as_f64().unwrap();
        assert!(
            steps >= est && steps <= 1.1 * est,
            "{id}: {steps} steps, estimated {est}: {line}"
        );
    }

    // Clear the way and resubmit only what is not completed.
    std::fs::remove_file(study.join("runs/c002")).unwrap();
    ok(&["sweep", "slurm", st, "--retry-failed"]);
    let text = std::fs::read_to_string(&script).unwrap();
    assert!(text.contains("#SBATCH --array=2%1"), "{text}");
    assert!(text.contains("--retry-failed"), "{text}");
    let job2 = cluster.submit(&script);
    cluster.wait(&job2);
    let v = status(&study);
    let states: Vec<&str> = v.iter().map(|c| c["state"].as_str().unwrap()).collect();
    assert_eq!(states, ["completed"; 4], "{v:?}\n{}", cluster.logs());
    let c2 = status_file(&study, "c002");
    assert_eq!(c2["attempts"], 2);
    assert_eq!(c2["slurm_job"], format!("{job2}_2"));
    assert_eq!(status_file(&study, "c000")["attempts"], 1);
    drop(cluster);
}
