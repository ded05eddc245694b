//! The state of each case: its run folder's `run.json` (the only proof
//! of `completed`), its status file (the last attempt, and the errors that
//! come before a run folder exists), and its lock (held while it runs).
//! `slosh sweep status` prints them.

use super::study::{Entry, Study};
use anyhow::{Context, Result};
use serde::{Deserialize, Serialize};
use slosh_run::output::{RunReport, RunStatus, RUN_JSON};
use std::fs::{File, OpenOptions, TryLockError};
use std::path::Path;
use std::time::{SystemTime, UNIX_EPOCH};

/// What a case is, as `slosh sweep status` says it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum State {
    /// `run.json` says `completed`.
    Completed,
    /// A guard stopped the run, or the case could not be run (the cause
    /// says which); re-run only with `--retry-failed`.
    Failed,
    /// Stopped (interrupted, or killed: `run.json` still says `running`
    /// and nobody holds the lock); resumes from its checkpoint.
    Interrupted,
    /// A process holds the case's lock.
    Running,
    /// Never started.
    Missing,
}

impl State {
    /// The state as written.
    pub fn as_str(self) -> &'static str {
        match self {
            State::Completed => "completed",
            State::Failed => "failed",
            State::Interrupted => "interrupted",
            State::Running => "running",
            State::Missing => "missing",
        }
    }
}

/// `status/cNNN.json`: the last attempt at a case, written atomically by
/// the process that runs it (at its start and at its end).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StatusFile {
    /// Case index.
    pub index: usize,
    /// Case id.
    pub id: String,
    /// `running` during an attempt, then its outcome.
    pub state: State,
    /// One line: why the attempt ended so.
    pub cause: String,
    /// Attempts so far, this one included.
    pub attempts: u32,
    /// Host of the attempt.
    pub host: String,
    /// Process id of the attempt.
    pub pid: u32,
    /// Slurm job and array task (`JOB_TASK`), when run under Slurm.
    pub slurm_job: Option<String>,
    /// Start of the attempt (Unix seconds).
    pub started: f64,
    /// End of the attempt (Unix seconds); absent while it runs.
    pub finished: Option<f64>,
    /// Whether the attempt resumed from a checkpoint.
    pub resumed: bool,
}

impl StatusFile {
    /// Read a status file, `None` when there is none.
    pub fn read(path: &Path) -> Result<Option<StatusFile>> {
        match std::fs::read_to_string(path) {
            Ok(t) => Ok(Some(
                serde_json::from_str(&t).with_context(|| format!("reading {}", path.display()))?,
            )),
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(None),
            Err(e) => Err(e).with_context(|| format!("reading {}", path.display())),
        }
    }

    /// Write it atomically.
    pub fn write(&self, path: &Path) -> Result<()> {
        let text = serde_json::to_string_pretty(self)?;
        slosh_case::fsutil::write_atomic(path, text.as_bytes())
            .with_context(|| format!("writing {}", path.display()))
    }
}

/// Seconds since the Unix epoch.
pub fn now_s() -> f64 {
    SystemTime::now()
        .duration_since(UNIX_EPOCH)
        .map_or(0.0, |d| d.as_secs_f64())
}

/// This machine's host name.
pub fn host_name() -> String {
    std::fs::read_to_string("/proc/sys/kernel/hostname")
        .or_else(|_| std::fs::read_to_string("/etc/hostname"))
        .map(|s| s.trim().to_string())
        .unwrap_or_else(|_| "unknown".into())
}

/// The exclusive lock of a case, held while the file lives.
pub struct CaseLock {
    _file: File,
}

/// Take a case's lock without waiting; `None` when another process
/// holds it.
pub fn try_lock(path: &Path) -> Result<Option<CaseLock>> {
    if let Some(dir) = path.parent() {
        std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    }
    let file = OpenOptions::new()
        .create(true)
        .truncate(false)
        .write(true)
        .open(path)
        .with_context(|| format!("opening {}", path.display()))?;
    match file.try_lock() {
        Ok(()) => Ok(Some(CaseLock { _file: file })),
        Err(TryLockError::WouldBlock) => Ok(None),
        Err(TryLockError::Error(e)) => {
            Err(e).with_context(|| format!("locking {}", path.display()))
        }
    }
}

/// Whether some process holds the lock at `path` (a missing file: no).
fn is_locked(path: &Path) -> Result<bool> {
    if !path.exists() {
        return Ok(false);
    }
    Ok(try_lock(path)?.is_none())
}

/// Everything known about a case.
#[derive(Debug, Clone, Serialize)]
pub struct CaseView {
    /// Index.
    pub index: usize,
    /// Id.
    pub id: String,
    /// State.
    pub state: State,
    /// One line: why it is in that state.
    pub cause: String,
    /// Physical time reached and the end time (s), from `run.json`.
    pub t: Option<f64>,
    /// End time (s).
    pub t_end: Option<f64>,
    /// Wall time of the run over all its sessions (s), from `run.json`.
    pub wall_s: Option<f64>,
    /// The last attempt.
    pub status: Option<StatusFile>,
}

/// The state of a case. With `ignore_lock` (the process that holds the
/// lock asks) a held lock does not mean `running`.
pub fn view(study: &Study, e: &Entry, ignore_lock: bool) -> Result<CaseView> {
    let status = StatusFile::read(&study.status_path(e))?;
    let run_json = study.run_dir(e).join(RUN_JSON);
    let report = if run_json.is_file() {
        Some(RunReport::read(&run_json).with_context(|| format!("case {}", e.index))?)
    } else {
        None
    };
    let mut v = CaseView {
        index: e.index,
        id: e.id.clone(),
        state: State::Missing,
        cause: String::new(),
        t: report.as_ref().map(|r| r.t),
        t_end: report.as_ref().map(|r| r.t_end),
        wall_s: report.as_ref().map(|r| r.wall_s),
        status: status.clone(),
    };
    if !ignore_lock && is_locked(&study.lock_path(e))? {
        v.state = State::Running;
        v.cause = match &status {
            Some(s) => format!("pid {} on {}", s.pid, s.host),
            None => "locked".into(),
        };
        return Ok(v);
    }
    if let Some(r) = &report {
        if r.status == RunStatus::Completed {
            v.state = State::Completed;
            v.cause = r.cause.clone();
            return Ok(v);
        }
    }
    // The last attempt's outcome, when it has one and ended.
    if let Some(s) = &status {
        match s.state {
            State::Failed | State::Interrupted if s.finished.is_some() => {
                v.state = s.state;
                v.cause = s.cause.clone();
                return Ok(v);
            }
            State::Running => {
                // Nobody holds the lock: the process died without a word.
                v.state = State::Interrupted;
                v.cause = format!(
                    "killed (attempt {} by pid {} on {} ended without closing)",
                    s.attempts, s.pid, s.host
                );
                return Ok(v);
            }
            _ => {}
        }
    }
    match &report {
        Some(r) => {
            v.state = match r.status {
                RunStatus::Failed => State::Failed,
                _ => State::Interrupted,
            };
            v.cause = match r.status {
                RunStatus::Running => "killed (run.json still says running)".into(),
                _ => r.cause.clone(),
            };
        }
        None => v.cause = "not started".into(),
    }
    Ok(v)
}

/// `slosh sweep status`: one line per case, or JSON.
pub fn print_status(study: &Study, json: bool) -> Result<()> {
    let views: Vec<CaseView> = study
        .manifest
        .entries
        .iter()
        .map(|e| view(study, e, false))
        .collect::<Result<_>>()?;
    if json {
        println!("{}", serde_json::to_string_pretty(&views)?);
        return Ok(());
    }
    let count = |s: State| views.iter().filter(|v| v.state == s).count();
    println!(
        "{}: {} cases: {} completed, {} failed, {} running, {} interrupted, {} missing",
        study.root.display(),
        views.len(),
        count(State::Completed),
        count(State::Failed),
        count(State::Running),
        count(State::Interrupted),
        count(State::Missing)
    );
    for (v, e) in views.iter().zip(&study.manifest.entries) {
        let progress = match (v.t, v.t_end, v.wall_s) {
            (Some(t), Some(end), Some(w)) => format!("t = {t:.4}/{end:.4} s, {w:.1} s wall; "),
            _ => String::new(),
        };
        println!(
            "  {:<6} {:<11} {progress}{}   [{}]",
            v.id,
            v.state.as_str(),
            v.cause,
            study.describe(e)
        );
    }
    Ok(())
}
