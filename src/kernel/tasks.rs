//! How a pass splits into rayon tasks: whole blocks of the ledger's sums, few enough that waking
//! a thread pays.

use super::energy::BLOCK;

/// The least pairs per rayon task: below this a pass runs in one task, because waking a second
/// thread costs more than it saves. Measured on case P of the benchmark (2,695 pore springs,
/// 1,500 elements) on two threads: 8,192 (one task) 2.9 s, 2,048 2.3 s, 1,024 1.74 s, 512 1.79 s.
pub const MIN_PAIRS_PER_TASK: usize = 1024;

/// Length of the chunks a pass over `n` items splits into: one chunk per thread, at least
/// `min` items each, in whole blocks of the ledger's sums ([`BLOCK`]). Every item is computed on
/// its own and the sums are taken block by block, so the partition changes no bit of the result,
/// whatever the thread count.
pub fn chunk_len(n: usize, min: usize) -> usize {
    let c = min
        .max(n.div_ceil(rayon::current_num_threads().max(1)))
        .max(1);
    c.div_ceil(BLOCK) * BLOCK
}
