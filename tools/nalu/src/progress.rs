//! Progress of the tools' long steps on stderr: an indicatif bar on a terminal, and where
//! stderr is a pipe or a log file (CI, `nohup`, a job queue) a plain line every
//! [`PLAIN_INTERVAL`] with the elapsed time, what is done and an estimate of what is left, so a
//! long run is never silent (issue 32). A step shorter than the interval prints nothing there.

use std::io::IsTerminal as _;
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use indicatif::{ProgressBar, ProgressStyle};

/// Seconds between two plain progress lines.
pub const PLAIN_INTERVAL: Duration = Duration::from_secs(5);

/// A progress report over `len` steps; cheap to clone, shareable between threads.
#[derive(Clone)]
pub struct Progress(Arc<Kind>);

enum Kind {
    Bar(ProgressBar),
    Plain(Mutex<Plain>),
    Hidden,
}

struct Plain {
    prefix: String,
    unit: String,
    len: u64,
    done: u64,
    message: String,
    started: Instant,
    last_line: Instant,
}

impl Plain {
    fn line(&self) -> String {
        let elapsed = self.started.elapsed().as_secs_f64();
        let left = if self.done > 0 && self.done < self.len {
            let eta = elapsed * (self.len - self.done) as f64 / self.done as f64;
            format!(", about {} left", clock(eta))
        } else {
            String::new()
        };
        let pct = if self.len > 0 {
            100.0 * self.done as f64 / self.len as f64
        } else {
            0.0
        };
        let msg = if self.message.is_empty() {
            String::new()
        } else {
            format!(" ({})", self.message)
        };
        format!(
            "nalu: {}: {} of {} {} ({pct:.0} %) after {}{left}{msg}",
            self.prefix,
            self.done,
            self.len,
            self.unit,
            clock(elapsed)
        )
    }

    fn maybe_print(&mut self) {
        if self.last_line.elapsed() >= PLAIN_INTERVAL {
            self.last_line = Instant::now();
            eprintln!("{}", self.line());
        }
    }
}

/// `seconds` as `42 s`, `3 min 05 s` or `1 h 02 min`.
fn clock(seconds: f64) -> String {
    let s = seconds.max(0.0).round() as u64;
    match s {
        0..60 => format!("{s} s"),
        60..3600 => format!("{} min {:02} s", s / 60, s % 60),
        _ => format!("{} h {:02} min", s / 3600, s / 60 % 60),
    }
}

impl Progress {
    /// A report over `len` `unit`s named `prefix`: a bar when stderr is a terminal, plain
    /// lines otherwise, nothing when `!show`.
    pub fn new(len: u64, prefix: &str, unit: &str, show: bool) -> Self {
        let kind = if !show {
            Kind::Hidden
        } else if std::io::stderr().is_terminal() {
            let style = ProgressStyle::with_template(
                "{prefix:>8} [{elapsed_precise}] {bar:36.cyan/blue} {pos}/{len} (eta {eta}) {msg}",
            )
            .unwrap_or_else(|_| ProgressStyle::default_bar());
            Kind::Bar(
                ProgressBar::new(len)
                    .with_style(style)
                    .with_prefix(prefix.to_string()),
            )
        } else {
            let now = Instant::now();
            Kind::Plain(Mutex::new(Plain {
                prefix: prefix.to_string(),
                unit: unit.to_string(),
                len,
                done: 0,
                message: String::new(),
                started: now,
                last_line: now,
            }))
        };
        Self(Arc::new(kind))
    }

    fn plain(&self, f: impl FnOnce(&mut Plain)) {
        if let Kind::Plain(p) = &*self.0 {
            if let Ok(mut p) = p.lock() {
                f(&mut p);
            }
        }
    }

    /// `done` steps are done.
    pub fn set_position(&self, done: u64) {
        match &*self.0 {
            Kind::Bar(b) => b.set_position(done),
            _ => self.plain(|p| {
                p.done = done;
                p.maybe_print();
            }),
        }
    }

    /// `n` more steps are done.
    pub fn inc(&self, n: u64) {
        match &*self.0 {
            Kind::Bar(b) => b.inc(n),
            _ => self.plain(|p| {
                p.done += n;
                p.maybe_print();
            }),
        }
    }

    /// What the current step is.
    pub fn set_message(&self, message: impl Into<String>) {
        let message = message.into();
        match &*self.0 {
            Kind::Bar(b) => b.set_message(message),
            _ => self.plain(|p| p.message = message),
        }
    }

    /// Ends the report: the bar is cleared; a plain report that printed anything says it is
    /// done.
    pub fn finish_and_clear(&self) {
        match &*self.0 {
            Kind::Bar(b) => b.finish_and_clear(),
            _ => self.plain(|p| {
                if p.last_line != p.started {
                    eprintln!(
                        "nalu: {}: {} {} done in {}",
                        p.prefix,
                        p.done,
                        p.unit,
                        clock(p.started.elapsed().as_secs_f64())
                    );
                }
            }),
        }
    }
}

/// [`Progress`] over `len` `unit`s for the tools' own long steps (always shown).
pub fn terminal_bar(len: u64, prefix: &str, unit: &str) -> Progress {
    Progress::new(len, prefix, unit, true)
}

/// Settles `r` for `seconds` (the scene's `sim.settle_s`, up to a minute) with a
/// [`terminal_bar`] in tenths of a second simulated; says first when a dense groom is simulated
/// through guides chosen from its strands.
pub fn settle_with_bar(r: &mut hair_engine::Renderer, seconds: f64) -> anyhow::Result<()> {
    let g = r.geometry();
    if g.loaded_strand_count > g.guides.guide_count() {
        eprintln!(
            "nalu: simulating {} guides chosen from the groom's {} strands (sim.guide_count)",
            g.guides.guide_count(),
            g.loaded_strand_count
        );
    }
    let bar = terminal_bar(
        (seconds * 10.0).ceil() as u64,
        "settling",
        "tenths of a second simulated",
    );
    r.settle_with_progress(seconds, |t| bar.set_position((t * 10.0).round() as u64))?;
    bar.finish_and_clear();
    Ok(())
}

/// Runs `f` (a step of unknown length, such as building a scene) with its elapsed time shown:
/// a spinner on a terminal, else a plain line every [`PLAIN_INTERVAL`] while it runs.
pub fn with_spinner<T>(message: &str, f: impl FnOnce() -> T) -> T {
    if std::io::stderr().is_terminal() {
        let style = ProgressStyle::with_template("{spinner} [{elapsed_precise}] {msg}")
            .unwrap_or_else(|_| ProgressStyle::default_spinner());
        let s = ProgressBar::new_spinner()
            .with_style(style)
            .with_message(message.to_string());
        s.enable_steady_tick(Duration::from_millis(120));
        let out = f();
        s.finish_and_clear();
        return out;
    }
    let started = Instant::now();
    let (done, wait) = std::sync::mpsc::channel::<()>();
    std::thread::scope(|scope| {
        scope.spawn(move || {
            while let Err(std::sync::mpsc::RecvTimeoutError::Timeout) = wait.recv_timeout(PLAIN_INTERVAL) {
                eprintln!(
                    "nalu: {message}: still at it after {}",
                    clock(started.elapsed().as_secs_f64())
                );
            }
        });
        let out = f();
        drop(done);
        out
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_plain_line_says_what_is_done_and_what_is_left() {
        let now = Instant::now();
        let p = Plain {
            prefix: "settling".into(),
            unit: "steps".into(),
            len: 600,
            done: 150,
            message: String::new(),
            started: now - Duration::from_secs(30),
            last_line: now,
        };
        let line = p.line();
        assert!(
            line.contains("150 of 600 steps (25 %)")
                && line.contains("after 30 s")
                && line.contains("about 1 min 30 s left"),
            "{line}"
        );
        assert_eq!(clock(3725.0), "1 h 02 min");
    }
}
