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

/// FNV-1a, 64 bit: a stable hash of bytes, for keys derived from names and values
/// (std's `DefaultHasher` is not stable across releases).
///
/// ```
/// assert_eq!(bugnav_sim::seeds::fnv1a(b""), 0xcbf2_9ce4_8422_2325);
/// ```
pub fn fnv1a(bytes: &[u8]) -> u64 {
    let mut h = Fnv1a::default();
    h.write(bytes);
    h.0
}

/// [`fnv1a`] fed piece by piece: the hash of everything written so far.
///
/// ```
/// use bugnav_sim::seeds::{Fnv1a, fnv1a};
/// let mut h = Fnv1a::default();
/// h.write(b"ab");
/// h.add_f64(1.5);
/// let mut all = b"ab".to_vec();
/// all.extend(1.5f64.to_bits().to_le_bytes());
/// assert_eq!(h.0, fnv1a(&all));
/// ```
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Fnv1a(pub u64);

impl Default for Fnv1a {
    fn default() -> Self {
        Fnv1a(0xcbf2_9ce4_8422_2325)
    }
}

impl Fnv1a {
    /// Adds bytes.
    pub fn write(&mut self, bytes: &[u8]) {
        for b in bytes {
            self.0 = (self.0 ^ u64::from(*b)).wrapping_mul(0x0100_0000_01b3);
        }
    }

    /// Adds a float's eight bytes, little-endian (its exact bits).
    pub fn add_f64(&mut self, v: f64) {
        self.write(&v.to_bits().to_le_bytes());
    }
}
