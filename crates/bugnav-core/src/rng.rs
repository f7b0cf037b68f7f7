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

    /// Fills `out` with draws, one [`Below::sample`] after another.
    ///
    /// ```
    /// use bugnav_core::rng::{Below, Pcg32};
    /// let (mut a, mut b) = (Pcg32::new(5), Pcg32::new(5));
    /// let seven = Below::new(7);
    /// let mut draws = [0u32; 50];
    /// seven.fill(&mut a, &mut draws);
    /// assert!(draws.iter().all(|&d| d == seven.sample(&mut b)));
    /// assert_eq!(a, b);
    /// ```
    pub fn fill(&self, rng: &mut Pcg32, out: &mut [u32]) {
        for d in out {
            *d = self.sample(rng);
        }
    }

    /// [`Below::fill`] with AVX2: the same draws, and the stream left in the same place,
    /// eight at a time. The eight next states go as the lanes of two vectors, each lane
    /// stepping eight states at once (`s -> s M^8 + c (M + 1) (M^2 + 1) (M^4 + 1)`), so
    /// that the generator's multiplications no longer wait on one another: for bulk
    /// draws, such as a report's bootstrap resamples (a few times faster there). A group
    /// of eight in which a word would be rejected is drawn one by one instead, as
    /// [`Below::sample`] draws it.
    ///
    /// # Safety
    /// The CPU must have AVX2.
    ///
    /// ```
    /// use bugnav_core::rng::{Below, Pcg32};
    /// # #[cfg(target_arch = "x86_64")]
    /// if std::arch::is_x86_feature_detected!("avx2") {
    ///     let (mut a, mut b) = (Pcg32::new(5), Pcg32::new(5));
    ///     let seven = Below::new(7);
    ///     let mut draws = [0u32; 50];
    ///     // SAFETY: the CPU has AVX2 (just checked).
    ///     unsafe { seven.fill_avx2(&mut a, &mut draws) };
    ///     assert!(draws.iter().all(|&d| d == seven.sample(&mut b)));
    ///     assert_eq!(a, b);
    /// }
    /// ```
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    pub unsafe fn fill_avx2(&self, rng: &mut Pcg32, out: &mut [u32]) {
        use core::arch::x86_64::*;
        // The states k steps on: s_k = s_0 M^k + c_k, c_1 = c, c_2k = c_k (M^k + 1).
        let mut mk = [MULT; 4]; // M, M^2, M^4, M^8
        let mut ck = [rng.inc; 4];
        for i in 1..4 {
            mk[i] = mk[i - 1].wrapping_mul(mk[i - 1]);
            ck[i] = ck[i - 1].wrapping_mul(mk[i - 1]).wrapping_add(ck[i - 1]);
        }
        let low32 = _mm256_set1_epi64x(0xffff_ffff);
        let (m8_lo, m8_hi) = (
            _mm256_set1_epi64x(mk[3] as u32 as i64),
            _mm256_set1_epi64x((mk[3] >> 32) as i64),
        );
        let c8 = _mm256_set1_epi64x(ck[3] as i64);
        let n = _mm256_set1_epi64x(i64::from(self.n));
        let threshold = _mm256_set1_epi64x(i64::from(self.threshold));
        // The four 64-bit lanes' low halves, in order, as 32-bit values.
        let low_halves = _mm256_setr_epi32(0, 2, 4, 6, 1, 3, 5, 7);
        // XSH RR of four states: ((s >> 18) ^ s) >> 27, rotated right by s >> 59 as 32
        // bits (the low half doubled into the high one, then shifted); then Lemire's
        // word * n, and whether a low half falls under the threshold (a rejection).
        let draw4 = |s: __m256i| -> (__m256i, __m256i) {
            let x = _mm256_srli_epi64::<27>(_mm256_xor_si256(_mm256_srli_epi64::<18>(s), s));
            let x = _mm256_and_si256(x, low32);
            let doubled = _mm256_or_si256(x, _mm256_slli_epi64::<32>(x));
            let word = _mm256_srlv_epi64(doubled, _mm256_srli_epi64::<59>(s));
            let m = _mm256_mul_epu32(word, n);
            let under = _mm256_cmpgt_epi64(threshold, _mm256_and_si256(m, low32));
            let draws = _mm256_permutevar8x32_epi32(_mm256_srli_epi64::<32>(m), low_halves);
            (draws, under)
        };
        // s M^8 + c8, lane by lane: the low product and the two cross products.
        let step8 = |s: __m256i| -> __m256i {
            let lo = _mm256_mul_epu32(s, m8_lo);
            let cross = _mm256_add_epi64(
                _mm256_mul_epu32(_mm256_srli_epi64::<32>(s), m8_lo),
                _mm256_mul_epu32(s, m8_hi),
            );
            _mm256_add_epi64(_mm256_add_epi64(lo, _mm256_slli_epi64::<32>(cross)), c8)
        };
        let mut done = 0;
        while out.len() - done >= 8 {
            let mut s = [rng.state; 8];
            for k in 1..8 {
                s[k] = s[k - 1].wrapping_mul(MULT).wrapping_add(rng.inc);
            }
            let lanes =
                |q: &[u64]| _mm256_setr_epi64x(q[0] as i64, q[1] as i64, q[2] as i64, q[3] as i64);
            let (mut first, mut second) = (lanes(&s[..4]), lanes(&s[4..]));
            let mut rejected = false;
            while out.len() - done >= 8 {
                let ((da, ua), (db, ub)) = (draw4(first), draw4(second));
                let under = _mm256_or_si256(ua, ub);
                if _mm256_testz_si256(under, under) == 0 {
                    rejected = true;
                    break;
                }
                // SAFETY: `done + 8 <= out.len()`.
                unsafe {
                    let at = out.as_mut_ptr().add(done).cast::<__m128i>();
                    _mm_storeu_si128(at, _mm256_castsi256_si128(da));
                    _mm_storeu_si128(at.add(1), _mm256_castsi256_si128(db));
                }
                done += 8;
                (first, second) = (step8(first), step8(second));
            }
            // The state of the next word not yet used: the first lane's.
            rng.state = _mm256_extract_epi64::<0>(first) as u64;
            if rejected {
                for d in &mut out[done..done + 8] {
                    *d = self.sample(rng);
                }
                done += 8;
            }
        }
        for d in &mut out[done..] {
            *d = self.sample(rng);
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
    extern crate std;
    use super::*;
    use std::{vec, vec::Vec};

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
    fn below_fill_avx2_is_sample_after_sample_rejections_included() {
        #[cfg(target_arch = "x86_64")]
        {
            if !std::arch::is_x86_feature_detected!("avx2") {
                std::eprintln!("no AVX2 here: Below::fill_avx2 not tested");
                return;
            }
            // 2^31 + 1 rejects nearly half the words (most groups of eight fall back to
            // one by one), 3 and 4 000 almost none, 1 never; lengths around the
            // groups of eight; streams from fresh seeds and further on.
            for n in [1, 3, 4_000, (1 << 31) + 1, u32::MAX] {
                let below = Below::new(n);
                for len in (0..26).chain([64, 1_001]) {
                    for skip in 0..3 {
                        let seed = u64::from(n) ^ len as u64;
                        let (mut bulk, mut one) = (Pcg32::new(seed), Pcg32::new(seed));
                        for _ in 0..skip {
                            bulk.next_u32();
                            one.next_u32();
                        }
                        let mut draws = vec![0u32; len];
                        // SAFETY: the CPU has AVX2 (checked above).
                        unsafe { below.fill_avx2(&mut bulk, &mut draws) };
                        let expected: Vec<u32> = (0..len).map(|_| below.sample(&mut one)).collect();
                        assert_eq!(draws, expected, "n {n}, {len} draws");
                        assert_eq!(bulk, one, "n {n}, {len} draws: the stream's place");
                    }
                }
            }
        }
    }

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
