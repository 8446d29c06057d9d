//! Progress of a batch of runs on stderr: a bar with the run's name and an ETA on a
//! terminal, and one line per finished run when stderr is a log (CI, `2>log`), so a long
//! evaluation is never silent.

use std::io::IsTerminal;
use std::time::{Duration, Instant};

/// Progress of `total` runs of one named batch.
pub struct BatchProgress {
    name: String,
    total: u64,
    done: u64,
    started: Instant,
    bar: Option<indicatif::ProgressBar>,
}

impl BatchProgress {
    /// Progress of `name` (e.g. "eval 7 scenarios × 20 seeds") over `total` runs: a bar
    /// when stderr is a terminal, else a line per finished run.
    pub fn new(name: impl Into<String>, total: u64) -> Self {
        let name = name.into();
        let bar = std::io::stderr().is_terminal().then(|| {
            let bar = indicatif::ProgressBar::new(total);
            bar.set_style(
                indicatif::ProgressStyle::with_template(
                    "{prefix} [{bar:30}] {pos}/{len} {msg} ({elapsed}, ETA {eta})",
                )
                .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
            );
            bar.set_prefix(name.clone());
            bar
        });
        if bar.is_none() {
            eprintln!("{name}: {total} runs");
        }
        Self {
            name,
            total,
            done: 0,
            started: Instant::now(),
            bar,
        }
    }

    /// One more run finished: `what` names it (scenario and seed), `outcome` says how it
    /// went ("ok", the failure classes, the error).
    pub fn finished(&mut self, what: &str, outcome: &str) {
        self.done += 1;
        match &self.bar {
            Some(bar) => {
                bar.set_message(format!("{what}: {outcome}"));
                bar.inc(1);
            }
            None => eprintln!(
                "{}: {}/{} {what}: {outcome} ({} elapsed, ETA {})",
                self.name,
                self.done,
                self.total,
                human_duration(self.started.elapsed()),
                human_duration(self.eta()),
            ),
        }
    }

    /// Time left at the mean pace so far.
    fn eta(&self) -> Duration {
        if self.done == 0 {
            return Duration::ZERO;
        }
        let left = self.total.saturating_sub(self.done) as f64;
        Duration::from_secs_f64(self.started.elapsed().as_secs_f64() / self.done as f64 * left)
    }

    /// The batch is over: the bar goes, and where the results went is said.
    pub fn wrote(self, outputs: &[&std::path::Path]) {
        if let Some(bar) = &self.bar {
            bar.finish_and_clear();
        }
        let names: Vec<String> = outputs.iter().map(|p| p.display().to_string()).collect();
        eprintln!(
            "{}: {} runs in {}, wrote {}",
            self.name,
            self.done,
            human_duration(self.started.elapsed()),
            names.join(" and ")
        );
    }
}

/// `1h02m`, `4m05s`, `12s`.
pub fn human_duration(d: Duration) -> String {
    let s = d.as_secs();
    match (s / 3600, s / 60 % 60, s % 60) {
        (0, 0, sec) => format!("{sec}s"),
        (0, min, sec) => format!("{min}m{sec:02}s"),
        (h, min, _) => format!("{h}h{min:02}m"),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn durations_read_as_people_write_them() {
        assert_eq!(human_duration(Duration::from_secs(12)), "12s");
        assert_eq!(human_duration(Duration::from_secs(245)), "4m05s");
        assert_eq!(human_duration(Duration::from_secs(3720)), "1h02m");
    }

    #[test]
    fn the_eta_is_the_mean_pace_times_what_is_left() {
        let mut p = BatchProgress {
            name: "t".into(),
            total: 4,
            done: 0,
            started: Instant::now() - Duration::from_secs(10),
            bar: None,
        };
        assert_eq!(p.eta(), Duration::ZERO);
        p.done = 1;
        let eta = p.eta().as_secs_f64();
        assert!((eta - 30.0).abs() < 0.5, "{eta}");
    }
}
