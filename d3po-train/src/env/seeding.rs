//! Random number generators of the native environments.
//!
//! Each environment owns one [`ChaCha8Rng`]. As in Gymnasium, an environment
//! that was never seeded draws from OS entropy, `reset(Some(seed))` replaces
//! the generator with one seeded from `seed`, and `reset(None)` continues the
//! current stream. The streams are *not* NumPy's PCG64 streams, so a given
//! seed produces different random episodes here and in MO-Gymnasium; only the
//! distributions agree.

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

/// A generator from OS entropy (an environment nobody seeded yet).
pub(crate) fn unseeded() -> ChaCha8Rng {
    ChaCha8Rng::from_os_rng()
}

/// Applies the reset convention: a seed replaces the generator, `None` keeps it.
pub(crate) fn reseed(rng: &mut ChaCha8Rng, seed: Option<u64>) {
    if let Some(seed) = seed {
        *rng = ChaCha8Rng::seed_from_u64(seed);
    }
}
