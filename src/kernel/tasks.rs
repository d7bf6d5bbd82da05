//! How a pass splits into rayon tasks: whole blocks of the ledger's sums, few enough that waking
//! a thread pays, and one per thread of the simulation's share of its pool (and a short rest).

use std::sync::atomic::{AtomicUsize, Ordering};

use super::energy::BLOCK;

/// The least pairs per rayon task: below this a pass runs in one task, because waking a second
/// thread costs more than it saves. Measured on case P of the benchmark (2,695 pore springs,
/// 1,500 elements) on two threads: 8,192 (one task) 2.9 s, 2,048 2.3 s, 1,024 1.74 s, 512 1.79 s.
pub const MIN_PAIRS_PER_TASK: usize = 1024;

/// The least elements per rayon task ([`MIN_PAIRS_PER_TASK`]: both were divided by eight
/// together). The packing of the kinematics splits as the element pass does, so that on two
/// threads each packs the elements it has just integrated: the state stays in its core's
/// caches, where one task packing them all read the other thread's half of it across the
/// cores at every step.
pub const MIN_ELEMENTS_PER_TASK: usize = 512;

/// Length of the chunks a pass over `n` items splits into, in whole blocks of the ledger's sums
/// ([`BLOCK`]) and at least `min` items each: on one thread one chunk; on more, each thread's
/// share rounded to the nearest block, so that the last chunk may be a short one more, which
/// the thread free first takes (case P's 2,692 pore springs on two threads: 1,280 + 1,280 + 132,
/// where rounding up gave 1,536 + 1,156). Every item is computed on its own and the sums are
/// taken block by block, so the partition changes no bit of the result, whatever the thread
/// count.
pub fn chunk_len(n: usize, min: usize, threads: usize) -> usize {
    let least = min.max(1).div_ceil(BLOCK) * BLOCK;
    if threads <= 1 {
        return least.max(n.div_ceil(BLOCK) * BLOCK);
    }
    let share = n.div_ceil(threads);
    least.max((share + BLOCK / 2) / BLOCK * BLOCK)
}

/// How many simulations run side by side, as counted by whoever runs them (the pipeline counts
/// its running stages): each step's passes split into the current rayon pool's threads divided
/// by that count, so that two stages on two cores each run their passes in one task instead of
/// handing half of every pass to a thread that the other stage keeps busy. A simulation without
/// a count splits into all of its pool's threads. The results do not depend on it
/// ([`chunk_len`]).
#[derive(Clone, Copy, Debug, Default)]
pub struct PoolShare(Option<&'static AtomicUsize>);

impl PoolShare {
    /// A share of the cores among the simulations `count` counts.
    pub fn counted(count: &'static AtomicUsize) -> PoolShare {
        PoolShare(Some(count))
    }

    /// The threads a pass may split into now: the current pool's, divided by the simulations
    /// counted (at least one).
    pub fn threads(&self) -> usize {
        let pool = rayon::current_num_threads().max(1);
        match self.0 {
            Some(count) => (pool / count.load(Ordering::Relaxed).max(1)).max(1),
            None => pool,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn chunks_are_whole_blocks_a_threads_share_to_the_nearest_and_never_below_the_least() {
        assert_eq!(chunk_len(2692, 1024, 2), 1280);
        assert_eq!(chunk_len(1500, 512, 2), 768);
        assert_eq!(chunk_len(2600, 256, 1), 2816);
        assert_eq!(chunk_len(2692, 1024, 1), 2816);
        assert_eq!(chunk_len(100, 1024, 2), 1024);
        assert_eq!(chunk_len(100_000, 512, 4), 25_088);
        assert_eq!(chunk_len(0, 1024, 0), 1024);
    }

    #[test]
    fn a_counted_share_divides_the_pool_among_the_running_simulations() {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(2)
            .build()
            .unwrap();
        static COUNT: AtomicUsize = AtomicUsize::new(0);
        let count = &COUNT;
        let share = PoolShare::counted(count);
        let threads = || pool.install(|| share.threads());
        assert_eq!(threads(), 2, "nothing counted yet: the whole pool");
        count.store(1, Ordering::Relaxed);
        assert_eq!(threads(), 2);
        count.store(2, Ordering::Relaxed);
        assert_eq!(threads(), 1);
        count.store(3, Ordering::Relaxed);
        assert_eq!(threads(), 1, "never below one thread");
        assert_eq!(pool.install(|| PoolShare::default().threads()), 2);
    }
}
