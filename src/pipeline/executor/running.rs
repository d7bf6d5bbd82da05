//! Who runs beside whom: the stages making their objects in this process, for the timings a
//! stage may call its own ([`Beside`]) and for the share of the threads each stage's passes
//! split into ([`stages_running`], `kernel::PoolShare`).

use std::sync::atomic::{AtomicU64, AtomicUsize, Ordering};

/// Stages making their objects in this process now, and how many ever started.
static RUNNING: AtomicUsize = AtomicUsize::new(0);
static STARTED: AtomicU64 = AtomicU64::new(0);

/// The stages making their objects in this process now (a stage counts while its [`Beside`]
/// lives).
pub(super) fn stages_running() -> &'static AtomicUsize {
    &RUNNING
}

/// Whether a stage ran alone in this process: no other stage running when it started and none
/// started before it ended. Its wall and CPU seconds and peak memory are its own only then (two
/// stages side by side share the cores, the process's CPU clock and its memory high-water mark,
/// which each stage resets as it starts). Dropped, the stage no longer counts as running.
pub(super) struct Beside {
    others_at_start: usize,
    started_as: u64,
}

impl Beside {
    pub(super) fn start() -> Beside {
        Beside {
            others_at_start: RUNNING.fetch_add(1, Ordering::SeqCst),
            started_as: STARTED.fetch_add(1, Ordering::SeqCst) + 1,
        }
    }

    pub(super) fn alone(&self) -> bool {
        self.others_at_start == 0 && STARTED.load(Ordering::SeqCst) == self.started_as
    }
}

impl Drop for Beside {
    fn drop(&mut self) {
        RUNNING.fetch_sub(1, Ordering::SeqCst);
    }
}
