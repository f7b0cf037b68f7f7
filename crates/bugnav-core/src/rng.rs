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
        let hi = self.next_u32();
        unit_f64(hi, self.next_u32())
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
        let (u1, u2) = self.next_normal_draws();
        normal_of(u1, u2)
    }

    /// The two draws [`Pcg32::next_normal`] makes, as [`normal_of`] takes them: one less
    /// the first (in (0, 1], so that the logarithm stays finite) and the second. Drawn
    /// first and transformed later, in a batch ([`normals_avx2`]), they give the same
    /// normals from the same stream.
    pub fn next_normal_draws(&mut self) -> (f64, f64) {
        let u1 = 1.0 - self.next_f64();
        (u1, self.next_f64())
    }

    /// A uniform integer in `0..n` (n > 0), without modulo bias (Lemire's method).
    pub fn below(&mut self, n: u32) -> u32 {
        Below::new(n).sample(self)
    }
}

/// [`Pcg32::next_f64`]'s draw from its two words, in the order they come: 27 bits of the
/// first and 26 of the second, as a multiple of 2^-53 in [0, 1) (for words made in bulk,
/// [`Pcg32::fill_u32`]).
///
/// ```
/// use bugnav_core::rng::{Pcg32, unit_f64};
/// let (mut a, mut b) = (Pcg32::new(2), Pcg32::new(2));
/// let hi = b.next_u32();
/// assert_eq!(a.next_f64(), unit_f64(hi, b.next_u32()));
/// ```
#[inline]
pub fn unit_f64(hi: u32, lo: u32) -> f64 {
    let (hi, lo) = (u64::from(hi >> 5), u64::from(lo >> 6));
    ((hi << 26) | lo) as f64 * (1.0 / (1u64 << 53) as f64)
}

/// Box-Muller's standard normal from its two draws ([`Pcg32::next_normal_draws`]):
/// `sqrt(-2 ln u1) cos(2 pi u2)`, with `libm`'s logarithm and square root and
/// [`crate::trig::cos`].
///
/// ```
/// use bugnav_core::rng::{Pcg32, normal_of};
/// let (mut a, mut b) = (Pcg32::new(9), Pcg32::new(9));
/// let (u1, u2) = b.next_normal_draws();
/// assert_eq!(a.next_normal().to_bits(), normal_of(u1, u2).to_bits());
/// ```
#[inline]
pub fn normal_of(u1: f64, u2: f64) -> f64 {
    libm::sqrt(-2.0 * libm::log(u1)) * crate::trig::cos(2.0 * core::f64::consts::PI * u2)
}

/// [`normal_of`] of each pair `(u1[k], u2[k])` into `out[k]`, bit for bit, four at a
/// time with AVX2: the logarithm (`libm`'s, which has no branch for these arguments),
/// the square root and the cosine ([`crate::trig`]'s, both quadrants' kernels in every
/// lane) side by side, where one at a time each waits on the last and a random angle's
/// quadrant is mispredicted every other time (a ring of 120 noisy rays takes 120 a
/// tick). A lane either function would take another path for (about one in a million)
/// is done by [`normal_of`]. The slices must be of one length.
///
/// ```
/// use bugnav_core::rng::{Pcg32, normal_of, normals_avx2};
/// if std::arch::is_x86_feature_detected!("avx2") {
///     let mut rng = Pcg32::new(4);
///     let (u1, u2): (Vec<f64>, Vec<f64>) = (0..9).map(|_| rng.next_normal_draws()).unzip();
///     let mut out = [0.0; 9];
///     // SAFETY: the CPU has AVX2 (just checked).
///     unsafe { normals_avx2(&u1, &u2, &mut out) };
///     for k in 0..9 {
///         assert_eq!(out[k].to_bits(), normal_of(u1[k], u2[k]).to_bits());
///     }
/// }
/// ```
///
/// # Safety
/// The CPU must have AVX2.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
pub unsafe fn normals_avx2(u1: &[f64], u2: &[f64], out: &mut [f64]) {
    use core::arch::x86_64::*;
    assert!(u1.len() == out.len() && u2.len() == out.len());
    let whole = out.len() / 4 * 4;
    for k in (0..whole).step_by(4) {
        // SAFETY: k + 4 <= the slices' length, and the loads and the store are unaligned.
        let (a, b) = unsafe {
            (
                _mm256_loadu_pd(u1.as_ptr().add(k)),
                _mm256_loadu_pd(u2.as_ptr().add(k)),
            )
        };
        // SAFETY: the CPU has AVX2 (this function's contract).
        let (ln, left_ln) = unsafe { log4_avx2(a) };
        let magnitude = _mm256_sqrt_pd(_mm256_mul_pd(_mm256_set1_pd(-2.0), ln));
        let angle = _mm256_mul_pd(_mm256_set1_pd(2.0 * core::f64::consts::PI), b);
        // SAFETY: the CPU has AVX2 (this function's contract).
        let (cos, left_cos) = unsafe { crate::trig::cos4_avx2(angle) };
        // SAFETY: as the loads.
        unsafe { _mm256_storeu_pd(out.as_mut_ptr().add(k), _mm256_mul_pd(magnitude, cos)) };
        let left = _mm256_movemask_pd(_mm256_castsi256_pd(_mm256_or_si256(left_ln, left_cos)));
        if left != 0 {
            for j in (0..4).filter(|j| left >> j & 1 == 1) {
                out[k + j] = normal_out_of_line(u1[k + j], u2[k + j]);
            }
        }
    }
    for k in whole..out.len() {
        out[k] = normal_out_of_line(u1[k], u2[k]);
    }
}

/// [`normal_of`], called from [`normals_avx2`] rather than inlined into it: `libm`'s
/// square root is SSE2 assembly, and an SSE instruction among AVX ones stalls the CPU
/// (`bench/avx_mixing.py` refuses a build that has one).
#[cfg(target_arch = "x86_64")]
#[inline(never)]
fn normal_out_of_line(u1: f64, u2: f64) -> f64 {
    normal_of(u1, u2)
}

/// `libm::log` of four doubles with AVX2, its bits for every normal positive finite `x`
/// (its one path there, operation for operation); the second value has all bits set in
/// the other lanes (zero, subnormal, negative, infinite, NaN), left to `libm::log`.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
#[inline]
unsafe fn log4_avx2(
    x: core::arch::x86_64::__m256d,
) -> (core::arch::x86_64::__m256d, core::arch::x86_64::__m256i) {
    use core::arch::x86_64::*;
    // libm's (FreeBSD's e_log.c) constants, by their bits.
    const LN2_HI: f64 = f64::from_bits(0x3FE6_2E42_FEE0_0000);
    const LN2_LO: f64 = f64::from_bits(0x3DEA_39EF_3579_3C76);
    const LG1: f64 = f64::from_bits(0x3FE5_5555_5555_5593);
    const LG2: f64 = f64::from_bits(0x3FD9_9999_9997_FA04);
    const LG3: f64 = f64::from_bits(0x3FD2_4924_9422_9359);
    const LG4: f64 = f64::from_bits(0x3FCC_71C5_1D8E_78AF);
    const LG5: f64 = f64::from_bits(0x3FC7_4664_96CB_03DE);
    const LG6: f64 = f64::from_bits(0x3FC3_9A09_D078_C69F);
    const LG7: f64 = f64::from_bits(0x3FC2_F112_DF3E_5244);
    let (c, w64) = (_mm256_set1_pd, _mm256_set1_epi64x);
    let (add, sub, mul) = (_mm256_add_pd, _mm256_sub_pd, _mm256_mul_pd);
    let ui = _mm256_castpd_si256(x);
    let hx = _mm256_srli_epi64::<32>(ui); // the high word, sign included
    let left = _mm256_or_si256(
        _mm256_cmpgt_epi64(w64(0x0010_0000), hx),
        _mm256_cmpgt_epi64(hx, w64(0x7fef_ffff)),
    );
    // Reduce x into [sqrt(2)/2, sqrt(2)]: x = 2^k (1 + f).
    let hx = _mm256_add_epi64(hx, w64(0x3ff0_0000 - 0x3fe6_a09e));
    let k = _mm256_srli_epi64::<20>(hx); // k + 0x3ff, 0 < k + 0x3ff < 2^11
    let hx = _mm256_add_epi64(_mm256_and_si256(hx, w64(0x000f_ffff)), w64(0x3fe6_a09e));
    let ui = _mm256_or_si256(
        _mm256_slli_epi64::<32>(hx),
        _mm256_and_si256(ui, w64(0xffff_ffff)),
    );
    let x = _mm256_castsi256_pd(ui);
    let f = sub(x, c(1.0));
    let hfsq = mul(mul(c(0.5), f), f);
    let s = _mm256_div_pd(f, add(c(2.0), f));
    let z = mul(s, s);
    let w = mul(z, z);
    let t1 = mul(w, add(c(LG2), mul(w, add(c(LG4), mul(w, c(LG6))))));
    let t2 = mul(
        z,
        add(
            c(LG1),
            mul(w, add(c(LG3), mul(w, add(c(LG5), mul(w, c(LG7)))))),
        ),
    );
    let r = add(t2, t1);
    // SAFETY: the CPU has AVX2 (this function's contract).
    let dk = sub(unsafe { crate::trig::small_int_to_f64(k) }, c(1023.0));
    let ln = add(
        add(sub(add(mul(s, add(hfsq, r)), mul(dk, c(LN2_LO))), hfsq), f),
        mul(dk, c(LN2_HI)),
    );
    (ln, left)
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
        let low32 = _mm256_set1_epi64x(0xffff_ffff);
        let n = _mm256_set1_epi64x(i64::from(self.n));
        let threshold = _mm256_set1_epi64x(i64::from(self.threshold));
        // Lemire's word * n of four words, and whether a low half falls under the
        // threshold (a rejection).
        let draw4 = |s: __m256i| -> (__m256i, __m256i) {
            let m = _mm256_mul_epu32(xsh_rr4(s), n);
            let under = _mm256_cmpgt_epi64(threshold, _mm256_and_si256(m, low32));
            (low_halves(_mm256_srli_epi64::<32>(m)), under)
        };
        let step8 = Step8::of(rng);
        let mut done = 0;
        while out.len() - done >= 8 {
            let (mut first, mut second) = step8.lanes(rng);
            let mut rejected = false;
            while out.len() - done >= 8 {
                let ((da, ua), (db, ub)) = (draw4(first), draw4(second));
                let under = _mm256_or_si256(ua, ub);
                if _mm256_testz_si256(under, under) == 0 {
                    rejected = true;
                    break;
                }
                // SAFETY: `done + 8 <= out.len()`.
                unsafe { store8(out, done, da, db) };
                done += 8;
                (first, second) = (step8.step(first), step8.step(second));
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

impl Pcg32 {
    /// Fills `out` with words, one [`Pcg32::next_u32`] after another.
    ///
    /// ```
    /// use bugnav_core::rng::Pcg32;
    /// let (mut a, mut b) = (Pcg32::new(5), Pcg32::new(5));
    /// let mut words = [0u32; 9];
    /// a.fill_u32(&mut words);
    /// assert!(words.iter().all(|&w| w == b.next_u32()));
    /// assert_eq!(a, b);
    /// ```
    pub fn fill_u32(&mut self, out: &mut [u32]) {
        for w in out {
            *w = self.next_u32();
        }
    }

    /// [`Pcg32::fill_u32`] with AVX2, eight words at a time as [`Below::fill_avx2`] draws
    /// them (the eight next states as lanes, each stepping eight states at once): the
    /// same words, and the stream left in the same place. A stream's words then come
    /// without each step waiting on the last (a noisy ring's draws, a few hundred a tick).
    ///
    /// # Safety
    /// The CPU must have AVX2.
    ///
    /// ```
    /// use bugnav_core::rng::Pcg32;
    /// # #[cfg(target_arch = "x86_64")]
    /// if std::arch::is_x86_feature_detected!("avx2") {
    ///     let (mut a, mut b) = (Pcg32::new(5), Pcg32::new(5));
    ///     let mut words = [0u32; 21];
    ///     // SAFETY: the CPU has AVX2 (just checked).
    ///     unsafe { a.fill_u32_avx2(&mut words) };
    ///     assert!(words.iter().all(|&w| w == b.next_u32()));
    ///     assert_eq!(a, b);
    /// }
    /// ```
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    pub unsafe fn fill_u32_avx2(&mut self, out: &mut [u32]) {
        let step8 = Step8::of(self);
        let whole = out.len() / 8 * 8;
        if whole > 0 {
            let (mut first, mut second) = step8.lanes(self);
            for done in (0..whole).step_by(8) {
                let (a, b) = (low_halves(xsh_rr4(first)), low_halves(xsh_rr4(second)));
                // SAFETY: `done + 8 <= out.len()`.
                unsafe { store8(out, done, a, b) };
                (first, second) = (step8.step(first), step8.step(second));
            }
            self.state = core::arch::x86_64::_mm256_extract_epi64::<0>(first) as u64;
        }
        self.fill_u32(&mut out[whole..]);
    }
}

/// A stream's step of eight states, `s -> s M^8 + c (M + 1) (M^2 + 1) (M^4 + 1)`, as
/// AVX2 lanes: for [`Below::fill_avx2`] and [`Pcg32::fill_u32_avx2`].
#[cfg(target_arch = "x86_64")]
#[derive(Clone, Copy)]
struct Step8 {
    m8_lo: core::arch::x86_64::__m256i,
    m8_hi: core::arch::x86_64::__m256i,
    c8: core::arch::x86_64::__m256i,
}

#[cfg(target_arch = "x86_64")]
impl Step8 {
    /// `rng`'s step of eight. The states k steps on: s_k = s_0 M^k + c_k, c_1 = c,
    /// c_2k = c_k (M^k + 1).
    #[target_feature(enable = "avx2")]
    #[inline]
    fn of(rng: &Pcg32) -> Step8 {
        use core::arch::x86_64::*;
        let mut mk = [MULT; 4]; // M, M^2, M^4, M^8
        let mut ck = [rng.inc; 4];
        for i in 1..4 {
            mk[i] = mk[i - 1].wrapping_mul(mk[i - 1]);
            ck[i] = ck[i - 1].wrapping_mul(mk[i - 1]).wrapping_add(ck[i - 1]);
        }
        Step8 {
            m8_lo: _mm256_set1_epi64x(mk[3] as u32 as i64),
            m8_hi: _mm256_set1_epi64x((mk[3] >> 32) as i64),
            c8: _mm256_set1_epi64x(ck[3] as i64),
        }
    }

    /// `rng`'s next eight states, in order, as the lanes of two vectors.
    #[target_feature(enable = "avx2")]
    #[inline]
    fn lanes(&self, rng: &Pcg32) -> (core::arch::x86_64::__m256i, core::arch::x86_64::__m256i) {
        use core::arch::x86_64::*;
        let mut s = [rng.state; 8];
        for k in 1..8 {
            s[k] = s[k - 1].wrapping_mul(MULT).wrapping_add(rng.inc);
        }
        let lanes =
            |q: &[u64]| _mm256_setr_epi64x(q[0] as i64, q[1] as i64, q[2] as i64, q[3] as i64);
        (lanes(&s[..4]), lanes(&s[4..]))
    }

    /// Each lane eight states on: `s M^8 + c8` (the low product and the two cross
    /// products).
    #[target_feature(enable = "avx2")]
    #[inline]
    fn step(&self, s: core::arch::x86_64::__m256i) -> core::arch::x86_64::__m256i {
        use core::arch::x86_64::*;
        let lo = _mm256_mul_epu32(s, self.m8_lo);
        let cross = _mm256_add_epi64(
            _mm256_mul_epu32(_mm256_srli_epi64::<32>(s), self.m8_lo),
            _mm256_mul_epu32(s, self.m8_hi),
        );
        _mm256_add_epi64(
            _mm256_add_epi64(lo, _mm256_slli_epi64::<32>(cross)),
            self.c8,
        )
    }
}

/// PCG's output (XSH RR) of four states: ((s >> 18) ^ s) >> 27, rotated right by
/// s >> 59 as 32 bits (the low half doubled into the high one, then shifted); the word in
/// each 64-bit lane's low half.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
#[inline]
fn xsh_rr4(s: core::arch::x86_64::__m256i) -> core::arch::x86_64::__m256i {
    use core::arch::x86_64::*;
    let x = _mm256_srli_epi64::<27>(_mm256_xor_si256(_mm256_srli_epi64::<18>(s), s));
    let x = _mm256_and_si256(x, _mm256_set1_epi64x(0xffff_ffff));
    let doubled = _mm256_or_si256(x, _mm256_slli_epi64::<32>(x));
    _mm256_srlv_epi64(doubled, _mm256_srli_epi64::<59>(s))
}

/// The four 64-bit lanes' low halves, in order, as the low four 32-bit values.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
#[inline]
fn low_halves(x: core::arch::x86_64::__m256i) -> core::arch::x86_64::__m256i {
    use core::arch::x86_64::*;
    _mm256_permutevar8x32_epi32(x, _mm256_setr_epi32(0, 2, 4, 6, 1, 3, 5, 7))
}

/// `out[at..at + 8]`: the low four 32-bit values of `a`, then of `b`.
///
/// # Safety
/// `at + 8 <= out.len()`, and the CPU must have AVX2.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
#[inline]
unsafe fn store8(
    out: &mut [u32],
    at: usize,
    a: core::arch::x86_64::__m256i,
    b: core::arch::x86_64::__m256i,
) {
    use core::arch::x86_64::*;
    debug_assert!(at + 8 <= out.len());
    // SAFETY: the caller's: eight words from `at` are in `out`; the stores are unaligned.
    unsafe {
        let p = out.as_mut_ptr().add(at).cast::<__m128i>();
        _mm_storeu_si128(p, _mm256_castsi256_si128(a));
        _mm_storeu_si128(p.add(1), _mm256_castsi256_si128(b));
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

    #[cfg(target_arch = "x86_64")]
    fn has_avx2() -> bool {
        std::arch::is_x86_feature_detected!("avx2")
    }

    /// [`normals_avx2`] against [`normal_of`] on `u1`, `u2`, bit for bit, at every offset
    /// of the batch (so that each pair is tried in every lane and in the scalar tail).
    #[cfg(target_arch = "x86_64")]
    fn check_normals(u1: &[f64], u2: &[f64]) {
        let mut out = std::vec![0.0; u1.len()];
        // SAFETY: the callers checked the CPU has AVX2.
        unsafe { normals_avx2(u1, u2, &mut out) };
        for k in 0..u1.len() {
            let want = normal_of(u1[k], u2[k]);
            assert!(
                out[k].to_bits() == want.to_bits() || (out[k].is_nan() && want.is_nan()),
                "u1 {:#018x} u2 {:#018x}: {} against {}",
                u1[k].to_bits(),
                u2[k].to_bits(),
                out[k],
                want
            );
        }
    }

    #[cfg(target_arch = "x86_64")]
    #[test]
    fn the_batched_normals_are_next_normal_s_bit_for_bit() {
        if !has_avx2() {
            return;
        }
        // Four million draws as the streams make them.
        let mut rng = Pcg32::new(0x6e6f_726d);
        let (u1, u2): (std::vec::Vec<f64>, std::vec::Vec<f64>) =
            (0..4_000_001).map(|_| rng.next_normal_draws()).unzip();
        check_normals(&u1, &u2);
        // And where the two functions change paths: u1 of 1 (a draw of 0), the least,
        // and either side of powers of two; angles about every multiple of pi/4 (the
        // quadrants' edges and the near-multiples of pi/2 left to the scalar code), the
        // tiny ones and 0; and arguments the streams never make (negative, zero,
        // subnormal, huge, infinite, NaN).
        let mut edge_u1 = std::vec![1.0, 1.0 - f64::EPSILON / 2.0, f64::EPSILON / 2.0, 0.5, 0.25];
        for e in 1..60 {
            let x = 1.0 / (1u64 << e) as f64;
            edge_u1.extend([x, x.next_up(), x.next_down()]);
        }
        edge_u1.extend([
            0.0,
            -0.0,
            -1.0,
            f64::MIN_POSITIVE,
            f64::MIN_POSITIVE / 3.0,
            1e300,
        ]);
        edge_u1.extend([
            f64::INFINITY,
            f64::NAN,
            2.0,
            core::f64::consts::FRAC_1_SQRT_2,
            core::f64::consts::SQRT_2,
        ]);
        let mut edge_u2 = std::vec![0.0, -0.0, 1e-300, 1e-12, 1e-9, 1.0, -0.25, 1.125, 3.0];
        edge_u2.extend([f64::NAN, f64::INFINITY]);
        for k in 0..=8 {
            let mut x = k as f64 / 8.0;
            for _ in 0..2_000 {
                x = x.next_up();
                edge_u2.push(x);
            }
            let mut x = k as f64 / 8.0;
            for _ in 0..2_000 {
                x = x.next_down();
                edge_u2.push(x);
            }
        }
        let (mut a, mut b) = (std::vec::Vec::new(), std::vec::Vec::new());
        for (i, &x) in edge_u1.iter().enumerate() {
            for (j, &y) in edge_u2.iter().enumerate() {
                if (i + j) % 7 == 0 || edge_u1.len() * edge_u2.len() < 50_000 {
                    a.push(x);
                    b.push(y);
                }
            }
        }
        // Every edge angle with an ordinary u1, and every edge u1 with an ordinary angle.
        for &y in &edge_u2 {
            a.push(0.3);
            b.push(y);
        }
        for &x in &edge_u1 {
            a.push(x);
            b.push(0.3);
        }
        check_normals(&a, &b);
    }

    /// The batch's logarithm and cosine on their own, on arguments of every magnitude
    /// (random bit patterns), against `libm::log` and [`crate::trig::cos`].
    #[cfg(target_arch = "x86_64")]
    #[test]
    #[allow(clippy::disallowed_methods)] // libm's bits are what is checked
    fn the_batch_s_logarithm_and_cosine_are_the_scalar_ones() {
        use core::arch::x86_64::*;
        if !has_avx2() {
            return;
        }
        let mut rng = Pcg32::new(0x006c_6f67);
        for case in 0..2_000_000u32 {
            let x: [f64; 4] = core::array::from_fn(|_| match case % 3 {
                0 => f64::from_bits(rng.next_u64()),
                1 => f64::from_bits(rng.next_u64() >> 1 | 0x3fe0_0000_0000_0000) * 6.3,
                _ => rng.next_f64() * core::f64::consts::TAU,
            });
            // SAFETY: the CPU has AVX2 (checked above).
            let (ln, left_ln, cos, left_cos) = unsafe {
                let v = _mm256_loadu_pd(x.as_ptr());
                let (ln, left_ln) = log4_avx2(v);
                let (cos, left_cos) = crate::trig::cos4_avx2(v);
                let (mut a, mut b) = ([0.0; 4], [0.0; 4]);
                _mm256_storeu_pd(a.as_mut_ptr(), ln);
                _mm256_storeu_pd(b.as_mut_ptr(), cos);
                let mask = |m: __m256i| _mm256_movemask_pd(_mm256_castsi256_pd(m));
                (a, mask(left_ln), b, mask(left_cos))
            };
            for k in 0..4 {
                if left_ln >> k & 1 == 0 {
                    assert_eq!(ln[k].to_bits(), libm::log(x[k]).to_bits(), "log {:e}", x[k]);
                } else {
                    assert!(
                        !(x[k] >= f64::MIN_POSITIVE && x[k] <= f64::MAX),
                        "log {:e}",
                        x[k]
                    );
                }
                if left_cos >> k & 1 == 0 {
                    let want = crate::trig::cos(x[k]);
                    assert_eq!(cos[k].to_bits(), want.to_bits(), "cos {:e}", x[k]);
                }
            }
        }
    }

    #[cfg(target_arch = "x86_64")]
    #[test]
    fn fill_u32_avx2_is_next_u32_after_next_u32() {
        if !has_avx2() {
            return;
        }
        for (seed, len) in (0..200u64).map(|k| (k * 7919, (k * 37 % 101) as usize)) {
            let (mut a, mut b) = (Pcg32::new(seed), Pcg32::new(seed));
            let mut words = std::vec![0u32; len];
            // SAFETY: the CPU has AVX2 (checked above).
            unsafe { a.fill_u32_avx2(&mut words) };
            let want: std::vec::Vec<u32> = (0..len).map(|_| b.next_u32()).collect();
            assert_eq!(words, want, "seed {seed}, {len} words");
            assert_eq!(a, b, "the stream ends where it did");
        }
    }
}
