//! `slosh sweep run`: one case in this process (`--index`, what a Slurm
//! array task runs), or a pool of `-j N` such processes.
//!
//! Each case runs in its own process (this binary, `sweep run --index`),
//! which calls the same function as `slosh run`. A process per case
//! because the run driver's interrupt flag and rayon's thread pool are
//! per process: one case's stop or thread count never touches another,
//! a crash or an out-of-memory kill takes one case only, and the local
//! pool runs each case exactly as a Slurm task does.
//!
//! Safety against being killed: a case is done only when its `run.json`
//! says `completed`; the case's process holds `status/cNNN.lock` while it
//! runs, so a second runner leaves it alone; the pool keeps a pipe to each
//! child's stdin, and a child whose pipe closes (the pool stopped, or was
//! killed outright) stops at its next step with a checkpoint, status
//! `interrupted`, which the next `sweep run` resumes.

use super::state::{host_name, now_s, try_lock, view, State, StatusFile};
use super::study::{Entry, Study};
use crate::cmd_run::{RunArgs, CASE_COPY};
use anyhow::{bail, Context, Result};
use slosh_run::checkpoint::CHECKPOINT;
use slosh_run::output::{RunReport, RunStatus, RUN_JSON};
use std::io::Read;
use std::path::Path;
use std::process::{Child, ChildStdin, Command, Stdio};
use std::time::{Duration, Instant};

/// How a case runs (shared by the pool and a single case).
#[derive(Debug, Clone, Default)]
pub struct CaseOptions {
    /// Threads of the case (rayon's pool); `None`: Slurm's
    /// `SLURM_CPUS_PER_TASK`, else every core.
    pub threads: Option<usize>,
    /// Run failed cases again, from the start.
    pub retry_failed: bool,
    /// `slosh run`'s backend (`auto`, `cpu`, `gpu`).
    pub backend: String,
    /// Wall seconds between checkpoints (default: the scene's).
    pub checkpoint_interval: Option<f64>,
}

/// Run case `index` in this process; returns its state afterwards.
/// `stop_on_eof`: stop (with a checkpoint) when stdin closes, as the pool
/// asks of its children.
pub fn run_one(study: &Study, index: usize, o: &CaseOptions, stop_on_eof: bool) -> Result<State> {
    let e = study.entry(index)?;
    let Some(_lock) = try_lock(&study.lock_path(e))? else {
        let who = StatusFile::read(&study.status_path(e))?
            .map(|s| format!(" (pid {} on {})", s.pid, s.host))
            .unwrap_or_default();
        bail!("case {index} ({}) is running in another process{who}", e.id);
    };
    let before = view(study, e, true)?;
    match before.state {
        State::Completed => {
            println!("case {index} ({}): already completed", e.id);
            return Ok(State::Completed);
        }
        State::Failed if !o.retry_failed => bail!(
            "case {index} ({}) failed: {}; use --retry-failed to run it again",
            e.id,
            before.cause
        ),
        _ => {}
    }
    let run_dir = study.run_dir(e);
    let resume = before.state == State::Interrupted
        && run_dir.join(CHECKPOINT).is_file()
        && run_dir.join(CASE_COPY).is_file();
    let threads = o.threads.or_else(|| {
        std::env::var("SLURM_CPUS_PER_TASK")
            .ok()
            .and_then(|s| s.parse().ok())
    });
    if let Some(n) = threads {
        // Fails only when a pool exists already (not in this process).
        let _ = rayon::ThreadPoolBuilder::new()
            .num_threads(n.max(1))
            .build_global();
    }
    if stop_on_eof {
        std::thread::spawn(|| {
            let mut buf = [0u8; 64];
            let mut stdin = std::io::stdin();
            while matches!(stdin.read(&mut buf), Ok(n) if n > 0) {}
            slosh_run::request_interrupt();
        });
    }
    let status_path = study.status_path(e);
    let mut status = StatusFile {
        index,
        id: e.id.clone(),
        state: State::Running,
        cause: if resume {
            "resuming".into()
        } else {
            "running".into()
        },
        attempts: before.status.as_ref().map_or(0, |s| s.attempts) + 1,
        host: host_name(),
        pid: std::process::id(),
        slurm_job: slurm_job(),
        started: now_s(),
        finished: None,
        resumed: resume,
    };
    status.write(&status_path)?;
    println!(
        "case {index} ({}): {} [{}], {} rayon threads",
        e.id,
        if resume {
            "resuming from its checkpoint"
        } else {
            "starting"
        },
        study.describe(e),
        rayon::current_num_threads()
    );
    let args = RunArgs {
        input: (!resume).then(|| study.scene_path(e)),
        output: (!resume).then(|| run_dir.clone()),
        t_end: None,
        max_steps: None,
        resume: resume.then(|| run_dir.clone()),
        // A fresh start replaces what an earlier attempt left.
        force: !resume,
        progress: "log".into(),
        checkpoint_interval: o.checkpoint_interval,
        backend: Some(o.backend.clone()),
        adapter: None,
        list_adapters: false,
        no_report: false,
    };
    let started = std::time::SystemTime::now();
    let result = crate::cmd_run::run(args);
    // The outcome: run.json when this attempt wrote it, else the error.
    let report = written_since(&run_dir.join(RUN_JSON), started);
    let (state, cause) = match (&report, &result) {
        (Some(r), _) if r.status != RunStatus::Running => (
            match r.status {
                RunStatus::Completed => State::Completed,
                RunStatus::Failed => State::Failed,
                _ => State::Interrupted,
            },
            r.cause.clone(),
        ),
        (_, Err(err)) => {
            let cause = format!("{err:#}");
            if slosh_run::interrupt_requested() {
                (State::Interrupted, format!("stopped: {cause}"))
            } else {
                (State::Failed, cause)
            }
        }
        (_, Ok(())) => (State::Failed, "the run left no closed run.json".into()),
    };
    status.state = state;
    status.cause = cause.clone();
    status.finished = Some(now_s());
    status.write(&status_path)?;
    match state {
        State::Completed => Ok(state),
        _ => bail!("case {index} ({}) {}: {cause}", e.id, state.as_str()),
    }
}

/// `SLURM_ARRAY_JOB_ID_SLURM_ARRAY_TASK_ID` (or `SLURM_JOB_ID`).
fn slurm_job() -> Option<String> {
    let var = |k: &str| std::env::var(k).ok();
    match (var("SLURM_ARRAY_JOB_ID"), var("SLURM_ARRAY_TASK_ID")) {
        (Some(j), Some(t)) => Some(format!("{j}_{t}")),
        _ => var("SLURM_JOB_ID"),
    }
}

/// The run report at `path` if it was written at or after `since`.
fn written_since(path: &Path, since: std::time::SystemTime) -> Option<RunReport> {
    let modified = std::fs::metadata(path).ok()?.modified().ok()?;
    if modified < since {
        return None;
    }
    RunReport::read(path).ok()
}

/// A child process running one case.
struct Worker {
    index: usize,
    child: Child,
    /// Dropping it closes the child's stdin: the child stops.
    stdin: Option<ChildStdin>,
    start: Instant,
}

/// Run every case that is not completed (nor failed, unless asked), `jobs`
/// at a time; returns how many cases are completed at the end.
pub fn run_pool(study: &Study, jobs: usize, o: &CaseOptions) -> Result<usize> {
    slosh_run::install_interrupt_handler();
    let n = study.len();
    let cores = std::thread::available_parallelism().map_or(1, |c| c.get());
    let jobs = jobs.max(1);
    let threads = o.threads.unwrap_or((cores / jobs).max(1));
    let mut todo = Vec::new();
    let mut done = 0;
    for e in &study.manifest.entries {
        let v = view(study, e, false)?;
        match v.state {
            State::Completed => done += 1,
            State::Running => eprintln!("{}: running elsewhere ({}); left alone", e.id, v.cause),
            State::Failed if !o.retry_failed => eprintln!(
                "{}: failed ({}); left alone (--retry-failed runs it again)",
                e.id, v.cause
            ),
            State::Interrupted => {
                eprintln!("{}: interrupted ({}); resuming", e.id, v.cause);
                todo.push(e.index);
            }
            _ => todo.push(e.index),
        }
    }
    eprintln!(
        "slosh sweep run: {n} cases, {done} completed, {} to run, {jobs} at a time, {threads} threads each",
        todo.len()
    );
    std::fs::create_dir_all(study.root.join("logs"))?;
    let exe = std::env::current_exe().context("finding the slosh binary")?;
    let mut queue = todo.into_iter();
    let mut workers: Vec<Worker> = Vec::new();
    let mut last_note = Instant::now();
    let t0 = Instant::now();
    let mut stopping = false;
    loop {
        if slosh_run::interrupt_requested() && !stopping {
            stopping = true;
            eprintln!(
                "slosh sweep run: stopping; {} running case(s) write a checkpoint",
                workers.len()
            );
            for w in &mut workers {
                w.stdin = None;
            }
        }
        while !stopping && workers.len() < jobs {
            let Some(index) = queue.next() else { break };
            let e = study.entry(index)?;
            workers.push(spawn(&exe, study, e, threads, o)?);
            eprintln!("  start  {} [{}]", e.id, study.describe(e));
        }
        if workers.is_empty() {
            break;
        }
        std::thread::sleep(Duration::from_millis(100));
        let mut k = 0;
        while k < workers.len() {
            if workers[k].child.try_wait()?.is_some() {
                let w = workers.swap_remove(k);
                let e = study.entry(w.index)?;
                let v = view(study, e, false)?;
                if v.state == State::Completed {
                    done += 1;
                }
                eprintln!(
                    "  {:<11} {} in {:.1} s ({done}/{n} completed): {}",
                    v.state.as_str(),
                    e.id,
                    w.start.elapsed().as_secs_f64(),
                    v.cause
                );
            } else {
                k += 1;
            }
        }
        if last_note.elapsed() > Duration::from_secs(60) {
            last_note = Instant::now();
            let ids: Vec<&str> = workers
                .iter()
                .map(|w| study.manifest.entries[w.index].id.as_str())
                .collect();
            eprintln!(
                "  [{:.0} s] {done}/{n} completed; running {}",
                t0.elapsed().as_secs_f64(),
                ids.join(", ")
            );
        }
    }
    let all = done == n;
    eprintln!(
        "slosh sweep run: {done}/{n} completed in {:.1} s{}",
        t0.elapsed().as_secs_f64(),
        if all {
            String::new()
        } else {
            format!(
                "; see slosh sweep status {} (run again to resume)",
                study.root.display()
            )
        }
    );
    Ok(done)
}

/// Start `slosh sweep run <study> --index i` with its output in the
/// case's log.
fn spawn(exe: &Path, study: &Study, e: &Entry, threads: usize, o: &CaseOptions) -> Result<Worker> {
    let log_path = study.log_path(e);
    let mut log = std::fs::OpenOptions::new()
        .create(true)
        .append(true)
        .open(&log_path)
        .with_context(|| format!("opening {}", log_path.display()))?;
    use std::io::Write;
    writeln!(
        log,
        "== slosh sweep run: case {} ({}) at {:.0} (Unix s)",
        e.index,
        e.id,
        now_s()
    )?;
    let mut cmd = Command::new(exe);
    cmd.arg("sweep")
        .arg("run")
        .arg(&study.root)
        .arg("--index")
        .arg(e.index.to_string())
        .arg("--threads")
        .arg(threads.to_string())
        .arg("--backend")
        .arg(&o.backend)
        .arg("--stop-on-eof");
    if o.retry_failed {
        cmd.arg("--retry-failed");
    }
    if let Some(c) = o.checkpoint_interval {
        cmd.arg("--checkpoint-interval").arg(c.to_string());
    }
    let mut child = cmd
        .stdin(Stdio::piped())
        .stdout(log.try_clone()?)
        .stderr(log)
        .spawn()
        .with_context(|| format!("starting {}", exe.display()))?;
    Ok(Worker {
        index: e.index,
        stdin: child.stdin.take(),
        child,
        start: Instant::now(),
    })
}
