//! Progress of a run on stderr: an indicatif bar with an ETA on a
//! terminal, plain log lines every ~10 s elsewhere (batch logs).

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use std::io::IsTerminal;
use std::time::{Duration, Instant};

/// How a run reports its progress.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum ProgressMode {
    /// A bar when stderr is a terminal, log lines otherwise.
    #[default]
    Auto,
    /// Always a bar (on stderr).
    Bar,
    /// Plain log lines on stderr every ~10 s.
    Log,
    /// Nothing.
    Quiet,
}

/// Ticks of the bar over the run's physical time.
const BAR_TICKS: u64 = 10_000;

/// A progress reporter over the physical time `t_start .. t_end`.
#[derive(Debug)]
pub struct Progress {
    mode: ProgressMode,
    bar: Option<ProgressBar>,
    label: String,
    t_start: f64,
    t_end: f64,
    started: Instant,
    last_log: Instant,
    log_every: Duration,
    steps_at_start: Option<u64>,
}

/// Format a duration in seconds as `1h02m03s`, `2m05s` or `7s`.
pub fn format_duration(s: f64) -> String {
    if !s.is_finite() || s < 0.0 {
        return "?".into();
    }
    let s = s.round() as u64;
    let (h, m, sec) = (s / 3600, (s / 60) % 60, s % 60);
    if h > 0 {
        format!("{h}h{m:02}m{sec:02}s")
    } else if m > 0 {
        format!("{m}m{sec:02}s")
    } else {
        format!("{sec}s")
    }
}

impl Progress {
    /// Start reporting; `Auto` resolves to `Bar` or `Log` by whether stderr
    /// is a terminal.
    pub fn new(mode: ProgressMode, label: &str, t_start: f64, t_end: f64) -> Progress {
        let mode = match mode {
            ProgressMode::Auto => {
                if std::io::stderr().is_terminal() {
                    ProgressMode::Bar
                } else {
                    ProgressMode::Log
                }
            }
            m => m,
        };
        let bar = if mode == ProgressMode::Bar {
            let bar = ProgressBar::with_draw_target(Some(BAR_TICKS), ProgressDrawTarget::stderr());
            let style = ProgressStyle::with_template(
                "{prefix} [{elapsed_precise}] {wide_bar} {percent:>3}% ETA {eta} {msg}",
            )
            .expect("the template is valid");
            bar.set_style(style);
            bar.set_prefix(label.to_string());
            Some(bar)
        } else {
            None
        };
        let now = Instant::now();
        Progress {
            mode,
            bar,
            label: label.to_string(),
            t_start,
            t_end,
            started: now,
            last_log: now,
            log_every: Duration::from_secs(10),
            steps_at_start: None,
        }
    }

    /// The resolved mode (never `Auto`).
    pub fn mode(&self) -> ProgressMode {
        self.mode
    }

    /// Change the interval of log lines (default 10 s).
    pub fn set_log_interval(&mut self, every: Duration) {
        self.log_every = every;
    }

    fn fraction(&self, t: f64) -> f64 {
        let span = self.t_end - self.t_start;
        if span > 0.0 {
            ((t - self.t_start) / span).clamp(0.0, 1.0)
        } else {
            1.0
        }
    }

    /// Report the state after a step; cheap when nothing is due.
    pub fn update(&mut self, t: f64, steps: u64, dt: f64) {
        let first = *self.steps_at_start.get_or_insert(steps);
        match self.mode {
            ProgressMode::Bar => {
                if let Some(bar) = &self.bar {
                    bar.set_position((self.fraction(t) * BAR_TICKS as f64) as u64);
                    if self.last_log.elapsed() >= Duration::from_millis(200) {
                        self.last_log = Instant::now();
                        bar.set_message(format!("t = {t:.4} s, step {steps}, dt {dt:.2e} s"));
                    }
                }
            }
            ProgressMode::Log if self.last_log.elapsed() >= self.log_every => {
                self.last_log = Instant::now();
                eprintln!("{}", self.log_line(t, steps, first, dt));
            }
            _ => {}
        }
    }

    /// The log line for the state after a step.
    fn log_line(&self, t: f64, steps: u64, first: u64, dt: f64) -> String {
        let wall = self.started.elapsed().as_secs_f64();
        let frac = self.fraction(t);
        let rate = (steps - first) as f64 / wall.max(1e-9);
        // Remaining physical time at this session's pace.
        let done = t - self.t_start;
        let eta = if done > 0.0 {
            wall * (self.t_end - t).max(0.0) / done
        } else {
            f64::NAN
        };
        format!(
            "[{}] t = {:.4} / {:.4} s ({:.1} %), step {}, dt {:.2e} s, {:.1} steps/s, elapsed {}, ETA {}",
            self.label,
            t,
            self.t_end,
            100.0 * frac,
            steps,
            dt,
            rate,
            format_duration(wall),
            format_duration(eta)
        )
    }

    /// Close the bar (or write a last log line) with the run's status.
    pub fn finish(&mut self, status: &str, t: f64, steps: u64) {
        match self.mode {
            ProgressMode::Bar => {
                if let Some(bar) = self.bar.take() {
                    bar.set_position((self.fraction(t) * BAR_TICKS as f64) as u64);
                    bar.abandon_with_message(format!("{status}: t = {t:.4} s, {steps} steps"));
                }
            }
            ProgressMode::Log => {
                eprintln!(
                    "[{}] {status}: t = {t:.4} s, {steps} steps, wall {}",
                    self.label,
                    format_duration(self.started.elapsed().as_secs_f64())
                );
            }
            _ => {}
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn durations() {
        assert_eq!(format_duration(7.2), "7s");
        assert_eq!(format_duration(125.0), "2m05s");
        assert_eq!(format_duration(3723.0), "1h02m03s");
        assert_eq!(format_duration(f64::NAN), "?");
    }

    #[test]
    fn bar_mode_runs_through() {
        // The template parses and updates do not panic (hidden off a terminal).
        let mut p = Progress::new(ProgressMode::Bar, "case", 0.0, 1.0);
        assert_eq!(p.mode(), ProgressMode::Bar);
        for k in 0..5 {
            p.update(0.2 * k as f64, k, 1e-4);
        }
        p.finish("completed", 1.0, 5);
        let auto = Progress::new(ProgressMode::Auto, "case", 0.0, 1.0);
        assert_ne!(auto.mode(), ProgressMode::Auto);
    }

    #[test]
    fn fraction_and_log_line() {
        let p = Progress::new(ProgressMode::Quiet, "case", 2.0, 12.0);
        assert_eq!(p.fraction(7.0), 0.5);
        assert_eq!(p.fraction(-1.0), 0.0);
        assert_eq!(p.fraction(20.0), 1.0);
        let line = p.log_line(7.0, 150, 50, 1e-4);
        assert!(
            line.starts_with("[case] t = 7.0000 / 12.0000 s (50.0 %), step 150"),
            "{line}"
        );
    }
}
