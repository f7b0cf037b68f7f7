//! Seed derivation: every random stream of a run is derived from the user's seed and a
//! fixed purpose code, never from the order in which things run.

use bugnav_core::rng::mix64;

/// What a derived stream is for. The codes are part of the file formats' meaning:
/// never renumber them.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[repr(u64)]
pub enum Purpose {
    /// The controller's own stream (RANSAC, recognition failures).
    Controller = 1,
    /// The environment generator's streams.
    Environment = 2,
    /// The noise sources of a run.
    Noise = 3,
}

/// Derives a 64-bit seed from a base seed, a purpose and any number of keys
/// (environment, algorithm, noise level, trial, ...).
///
/// ```
/// use bugnav_sim::seeds::{derive, Purpose};
/// assert_eq!(derive(7, Purpose::Controller, &[1, 2]), derive(7, Purpose::Controller, &[1, 2]));
/// assert_ne!(derive(7, Purpose::Controller, &[1, 2]), derive(7, Purpose::Controller, &[2, 1]));
/// ```
pub fn derive(seed: u64, purpose: Purpose, keys: &[u64]) -> u64 {
    let mut h = mix64(seed ^ mix64(purpose as u64));
    for &k in keys {
        h = mix64(h ^ k);
    }
    h
}

/// FNV-1a: the hash of seed derivation, kept in the core (no_std, shared with the C
/// interface).
pub use bugnav_core::rng::{Fnv1a, fnv1a};
