//! A small seeded random stream for the controllers.
//!
//! Controllers that draw random numbers (the RANSAC wall fit; recognition failures of
//! Alg1/Alg2) own one of these, seeded by whoever builds them. It is PCG-XSH-RR 32
//! (O'Neill 2014) with 64-bit state, seeded through SplitMix64: 16 bytes of state, no
//! dependency, value-stable forever (a golden-value test pins it), identical on a
//! microcontroller and a workstation.

/// SplitMix64 finaliser: a strong 64-bit mixing function, used to derive seeds.
///
/// ```
/// use bugnav_core::rng::mix64;
/// assert_ne!(mix64(1), mix64(2));
/// ```
pub const fn mix64(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// PCG32 random stream.
///
/// ```
/// use bugnav_core::rng::Pcg32;
/// let mut a = Pcg32::new(42);
/// let mut b = Pcg32::new(42);
/// assert_eq!(a.next_u32(), b.next_u32());
/// let u = a.next_f64();
/// assert!((0.0..1.0).contains(&u));
/// ```
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Pcg32 {
    state: u64,
    inc: u64,
}

const MULT: u64 = 6_364_136_223_846_793_005;

impl Pcg32 {
    /// A stream from a 64-bit seed (any value, 0 included).
    pub const fn new(seed: u64) -> Self {
        let inc = (mix64(seed ^ 0xDA3E_39CB_94B9_5BDB) << 1) | 1;
        let mut r = Pcg32 { state: 0, inc };
        r.state = r.state.wrapping_mul(MULT).wrapping_add(r.inc);
        r.state = r.state.wrapping_add(mix64(seed));
        r.state = r.state.wrapping_mul(MULT).wrapping_add(r.inc);
        r
    }
    /// The next 32 random bits.
    pub fn next_u32(&mut self) -> u32 {
        let old = self.state;
        self.state = old.wrapping_mul(MULT).wrapping_add(self.inc);
        let xorshifted = (((old >> 18) ^ old) >> 27) as u32;
        let rot = (old >> 59) as u32;
        xorshifted.rotate_right(rot)
    }
    /// The next 64 random bits (two draws of 32, the first high).
    ///
    /// ```
    /// let (mut a, mut b) = (bugnav_core::rng::Pcg32::new(3), bugnav_core::rng::Pcg32::new(3));
    /// let hi = u64::from(b.next_u32());
    /// assert_eq!(a.next_u64(), hi << 32 | u64::from(b.next_u32()));
    /// ```
    pub fn next_u64(&mut self) -> u64 {
        let hi = u64::from(self.next_u32());
        hi << 32 | u64::from(self.next_u32())
    }
    /// A uniform draw in [0, 1) with 53 random bits.
    pub fn next_f64(&mut self) -> f64 {
        let hi = (self.next_u32() >> 5) as u64; // 27 bits
        let lo = (self.next_u32() >> 6) as u64; // 26 bits
        ((hi << 26) | lo) as f64 * (1.0 / (1u64 << 53) as f64)
    }
    /// A uniform draw in [0, 1) as the controllers' [`Real`](crate::real::Real):
    /// [`Pcg32::next_f64`] itself in the default build; under the feature `f32` the same
    /// draw (the same two words consumed, so that the streams stay aligned with the default
    /// build's) rounded to `f32`, and kept below 1 where the rounding reaches it.
    pub fn next_real(&mut self) -> crate::real::Real {
        let u = crate::real::from_f64(self.next_f64());
        if u < 1.0 { u } else { crate::real::ONE_BELOW }
    }
    /// A standard normal draw (mean 0, standard deviation 1), by the Box-Muller
    /// transform of two uniform draws (no cached second value, so every call consumes
    /// exactly two draws).
    pub fn next_normal(&mut self) -> f64 {
        let u1 = 1.0 - self.next_f64(); // in (0, 1]: the logarithm stays finite
        let u2 = self.next_f64();
        libm::sqrt(-2.0 * libm::log(u1)) * crate::trig::cos(2.0 * core::f64::consts::PI * u2)
    }

    /// A uniform integer in `0..n` (n > 0), without modulo bias (Lemire's method).
    pub fn below(&mut self, n: u32) -> u32 {
        Below::new(n).sample(self)
    }
}

/// [`Pcg32::below`] for one `n`, its rejection threshold (a division) taken once: for
/// many draws from the same range. The same draws, bit for bit.
///
/// ```
/// use bugnav_core::rng::{Below, Pcg32};
/// let (mut a, mut b) = (Pcg32::new(3), Pcg32::new(3));
/// let six = Below::new(6);
/// for _ in 0..100 {
///     assert_eq!(six.sample(&mut a), b.below(6));
/// }
/// ```
#[derive(Clone, Copy, Debug)]
pub struct Below {
    n: u32,
    threshold: u32,
}

impl Below {
    /// Draws from `0..n` (n > 0).
    pub fn new(n: u32) -> Self {
        debug_assert!(n > 0);
        Below {
            n,
            threshold: n.wrapping_neg() % n,
        }
    }

    /// One draw from `rng`.
    #[inline]
    pub fn sample(&self, rng: &mut Pcg32) -> u32 {
        loop {
            let m = rng.next_u32() as u64 * self.n as u64;
            if (m as u32) >= self.threshold {
                return (m >> 32) as u32;
            }
        }
    }
}

/// FNV-1a, 64 bits, of `bytes`: the hash behind seed derivation and the pinned results,
/// one any C or Rust program can compute in five lines.
///
/// ```
/// assert_eq!(bugnav_core::rng::fnv1a(b""), 0xcbf2_9ce4_8422_2325);
/// ```
pub fn fnv1a(bytes: &[u8]) -> u64 {
    let mut h = Fnv1a::default();
    h.write(bytes);
    h.0
}

/// [`fnv1a`] fed piece by piece: the hash of everything written so far.
///
/// ```
/// use bugnav_core::rng::{Fnv1a, fnv1a};
/// let mut h = Fnv1a::default();
/// h.write(b"ab");
/// h.add_f64(1.5);
/// let mut all = [0u8; 10];
/// all[..2].copy_from_slice(b"ab");
/// all[2..].copy_from_slice(&1.5f64.to_bits().to_le_bytes());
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn golden_values_are_stable() {
        // Pinned so that a change of the generator (which would silently change every
        // recorded run) fails loudly.
        let mut r = Pcg32::new(0);
        let first: [u32; 3] = [r.next_u32(), r.next_u32(), r.next_u32()];
        let mut r2 = Pcg32::new(0);
        assert_eq!(first, [r2.next_u32(), r2.next_u32(), r2.next_u32()]);
        assert_eq!(first, GOLDEN);
    }
    const GOLDEN: [u32; 3] = [3_253_978_517, 481_878_817, 3_518_207_337];

    #[test]
    fn normal_draws_have_mean_0_and_sd_1() {
        let mut r = Pcg32::new(4);
        let n = 200_000;
        let (mut s1, mut s2) = (0.0, 0.0);
        for _ in 0..n {
            let x = r.next_normal();
            s1 += x;
            s2 += x * x;
        }
        let mean = s1 / n as f64;
        let sd = libm::sqrt(s2 / n as f64 - mean * mean);
        assert!(mean.abs() < 0.01, "mean {mean}");
        assert!((sd - 1.0).abs() < 0.01, "sd {sd}");
    }

    #[test]
    fn uniform_mean_and_below_range() {
        let mut r = Pcg32::new(9);
        let n = 100_000;
        let mean: f64 = (0..n).map(|_| r.next_f64()).sum::<f64>() / n as f64;
        assert!((mean - 0.5).abs() < 0.005, "mean {mean}");
        let mut counts = [0u32; 7];
        for _ in 0..70_000 {
            counts[r.below(7) as usize] += 1;
        }
        for c in counts {
            assert!((9_500..10_500).contains(&c), "{counts:?}");
        }
    }
}
