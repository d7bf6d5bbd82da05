//! Seeded uniform numbers for the stages that draw them (a packing's placement, a random
//! barrier). Every stream is a ChaCha8 generator seeded with the stage's derived seed, drawn
//! in a fixed order, so results do not depend on the thread count or the platform.

use rand_chacha::ChaCha8Rng;
use rand_chacha::rand_core::Rng;

/// A uniform draw in [0, 1) from the top 53 bits of one u64 (the same on every platform).
pub fn uniform(rng: &mut ChaCha8Rng) -> f64 {
    (rng.next_u64() >> 11) as f64 / (1u64 << 53) as f64
}
