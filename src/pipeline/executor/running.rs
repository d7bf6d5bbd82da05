//! Who runs beside whom: the stages making their objects in this process, for the timings a
//! stage may call its own ([`Beside`]), and a backend's running stages, for the share of the
//! threads each stage's passes split into ([`Counted`], `kernel::PoolShare`).

use std::sync::atomic::{AtomicU64, AtomicUsize, Ordering};

/// Stages making their objects in this process now, and how many ever started.
static RUNNING: AtomicUsize = AtomicUsize::new(0);
static STARTED: AtomicU64 = AtomicU64::new(0);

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

/// A stage counted among its backend's running stages while it lives (see `kernel::PoolShare`).
pub(super) struct Counted<'a>(&'a AtomicUsize);

impl Counted<'_> {
    pub(super) fn count(users: &AtomicUsize) -> Counted<'_> {
        users.fetch_add(1, Ordering::SeqCst);
        Counted(users)
    }
}

impl Drop for Counted<'_> {
    fn drop(&mut self) {
        self.0.fetch_sub(1, Ordering::SeqCst);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_stage_is_counted_while_it_lives_even_when_it_panics() {
        let users = AtomicUsize::new(0);
        {
            let _a = Counted::count(&users);
            assert_eq!(users.load(Ordering::SeqCst), 1);
            let _b = Counted::count(&users);
            assert_eq!(users.load(Ordering::SeqCst), 2);
        }
        assert_eq!(users.load(Ordering::SeqCst), 0);
        let panicked = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
            let _c = Counted::count(&users);
            panic!("a stage's bug");
        }));
        assert!(panicked.is_err());
        assert_eq!(users.load(Ordering::SeqCst), 0);
    }
}
