//! Progress of long stages: an indicatif bar per stage when stderr is a terminal, plain log
//! lines at each quarter otherwise (and nothing for stages too short to matter).

use std::collections::HashMap;
use std::io::IsTerminal;
use std::sync::Mutex;

use indicatif::{MultiProgress, ProgressBar, ProgressStyle};

/// Shows the progress of the stages of one run.
pub struct Progress {
    terminal: bool,
    quiet: bool,
    bars: MultiProgress,
    stages: Mutex<HashMap<String, (Option<ProgressBar>, u64)>>,
}

/// Stages with fewer units than this show no progress.
const WORTH_SHOWING: u64 = 50_000;

impl Progress {
    /// Progress for a run; `quiet` shows none.
    pub fn new(quiet: bool) -> Progress {
        Progress {
            terminal: std::io::stderr().is_terminal(),
            quiet,
            bars: MultiProgress::new(),
            stages: Mutex::new(HashMap::new()),
        }
    }

    /// A stage reached `done` of `total`.
    pub fn advance(&self, stage: &str, done: u64, total: u64) {
        if self.quiet || total < WORTH_SHOWING {
            return;
        }
        let mut stages = self.stages.lock().unwrap_or_else(|e| e.into_inner());
        let entry = stages.entry(stage.to_string()).or_insert_with(|| {
            let bar = self.terminal.then(|| {
                let bar = self.bars.add(ProgressBar::new(total));
                let style = ProgressStyle::with_template(
                    "{prefix:<16} [{bar:30}] {pos}/{len} {elapsed} ETA {eta}",
                )
                .unwrap_or_else(|_| ProgressStyle::default_bar());
                bar.set_style(style);
                bar.set_prefix(stage.to_string());
                bar
            });
            (bar, 0)
        });
        match &entry.0 {
            Some(bar) => {
                bar.set_position(done);
                if done >= total {
                    bar.finish_and_clear();
                }
            }
            None => {
                let quarter = done * 4 / total;
                if quarter > entry.1 {
                    entry.1 = quarter;
                    eprintln!("{stage:<16} {}% ({done}/{total})", quarter * 25);
                }
            }
        }
    }
}
