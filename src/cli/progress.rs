//! Progress of long stages. A stage that has run for about a second shows where it is: on a
//! terminal an indicatif bar per stage, `press  [=====>    ] damping to rest, t = 0.31 s / at
//! most 0.80 s  3s`, cleared when the stage ends so that its completion line follows it
//! cleanly (log lines are printed above the bars); without a terminal a timestamped line at
//! each quarter. Stages shorter than that show nothing.

use std::collections::HashMap;
use std::io::IsTerminal;
use std::sync::Mutex;
use std::time::{Duration, Instant, SystemTime, UNIX_EPOCH};

use indicatif::{MultiProgress, ProgressBar, ProgressDrawTarget, ProgressStyle};

use crate::stages::Tick;

/// Wall time after which a stage shows its progress.
const WORTH_SHOWING: Duration = Duration::from_millis(1000);

/// One stage's progress.
struct Shown {
    started: Instant,
    bar: Option<ProgressBar>,
    quarter: u64,
}

/// Shows the progress of the stages of one run.
pub struct Progress {
    terminal: bool,
    quiet: bool,
    bars: MultiProgress,
    stages: Mutex<HashMap<String, Shown>>,
}

/// Where a tick says the stage is, in words: `damping to rest, t = 0.31 s / at most 0.80 s`.
pub fn describe(tick: &Tick) -> String {
    let mut out = tick.phase.to_string();
    if let (Some(t), Some(until)) = (tick.time_s, tick.until_s) {
        if !out.is_empty() {
            out.push_str(", ");
        }
        out.push_str(&format!("t = {t:.2} s / at most {until:.2} s"));
    } else if tick.total > 0 {
        if !out.is_empty() {
            out.push(' ');
        }
        out.push_str(&format!("{} of {}", tick.done, tick.total));
    }
    out
}

/// A UTC timestamp, `2026-12-18T03:40:01Z`.
pub fn timestamp(t: SystemTime) -> String {
    let s = t.duration_since(UNIX_EPOCH).map_or(0, |d| d.as_secs()) as i64;
    let (days, rem) = (s.div_euclid(86_400), s.rem_euclid(86_400));
    // civil from days (Howard Hinnant's algorithm)
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z.rem_euclid(146_097);
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let day = doy - (153 * mp + 2) / 5 + 1;
    let month = if mp < 10 { mp + 3 } else { mp - 9 };
    let year = yoe + era * 400 + i64::from(month <= 2);
    format!(
        "{year:04}-{month:02}-{day:02}T{:02}:{:02}:{:02}Z",
        rem / 3600,
        rem % 3600 / 60,
        rem % 60
    )
}

impl Progress {
    /// Progress for a run; `quiet` shows none.
    pub fn new(quiet: bool) -> Progress {
        let terminal = std::io::stderr().is_terminal();
        let target = if terminal && !quiet {
            ProgressDrawTarget::stderr()
        } else {
            ProgressDrawTarget::hidden()
        };
        Progress {
            terminal,
            quiet,
            bars: MultiProgress::with_draw_target(target),
            stages: Mutex::new(HashMap::new()),
        }
    }

    /// Prints a log line above the bars.
    pub fn line(&self, line: &str) {
        if self.terminal {
            self.bars.suspend(|| eprintln!("{line}"));
        } else {
            eprintln!("{line}");
        }
    }

    /// A stage reached `tick`, or ended (`None`).
    pub fn advance(&self, stage: &str, tick: Option<Tick>) {
        if self.quiet {
            return;
        }
        let mut stages = self.stages.lock().unwrap_or_else(|e| e.into_inner());
        let Some(tick) = tick else {
            if let Some(Shown { bar: Some(bar), .. }) = stages.remove(stage) {
                bar.finish_and_clear();
            }
            return;
        };
        let shown = stages.entry(stage.to_string()).or_insert_with(|| Shown {
            started: Instant::now(),
            bar: None,
            quarter: 0,
        });
        if shown.started.elapsed() < WORTH_SHOWING || tick.total == 0 {
            return;
        }
        let done = tick.done.min(tick.total);
        if self.terminal {
            let bar = shown.bar.get_or_insert_with(|| {
                let bar = self.bars.add(ProgressBar::new(tick.total));
                let style =
                    ProgressStyle::with_template("{prefix:<16} [{bar:30}] {msg}  {elapsed}")
                        .unwrap_or_else(|_| ProgressStyle::default_bar());
                bar.set_style(style.progress_chars("=> "));
                bar.set_prefix(stage.to_string());
                bar
            });
            bar.set_length(tick.total);
            bar.set_position(done);
            bar.set_message(describe(&tick));
        } else {
            let quarter = done * 4 / tick.total;
            if quarter > shown.quarter {
                shown.quarter = quarter;
                eprintln!(
                    "{} {stage:<16} {}%: {}",
                    timestamp(SystemTime::now()),
                    quarter * 25,
                    describe(&tick)
                );
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_tick_reads_as_phase_and_simulated_time() {
        let t = Tick::units(3, 8).at("damping to rest", 0.31, 0.8);
        assert_eq!(describe(&t), "damping to rest, t = 0.31 s / at most 0.80 s");
        assert_eq!(
            describe(&Tick::units(2, 11).doing("trying offsets")),
            "trying offsets 2 of 11"
        );
    }

    #[test]
    fn timestamps_are_utc() {
        let t = UNIX_EPOCH + Duration::from_secs(1_797_565_201);
        assert_eq!(timestamp(t), "2026-12-18T03:40:01Z");
        assert_eq!(timestamp(UNIX_EPOCH), "1970-01-01T00:00:00Z");
    }
}
