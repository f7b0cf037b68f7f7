//! Sine and cosine for the controllers: `libm`'s bits, without its large-argument path.
//!
//! **Why this module.** Every trajectory of bugnav is pinned bit for bit, so the core has
//! taken its sines and cosines from the `libm` crate (the same bits on a PC, in the browser
//! and on a Cortex-M4F). `libm::sin`, `cos` and `sincos` reduce an argument beyond pi/4 with
//! `rem_pio2`, which has two paths: a medium one (Cody-Waite, pi/2 in three parts) for
//! |x| < 2^20 pi/2, and beyond it the Payne-Hanek reduction `rem_pio2_large`: several KB
//! of code and tables and a stack frame of over 800 bytes on the M4F, linked into every firmware
//! that calls a sine although bugnav's angles never exceed a few tens of radians.
//!
//! [`sin`], [`cos`] and [`sincos`] are the same fdlibm method, written for that domain:
//! the kernel polynomials on [-pi/4, pi/4] (the same coefficients, evaluated in the same
//! order), the same reduction for |x| up to 9pi/4 (one subtraction of a multiple of pi/2,
//! kept in two parts) and the same medium reduction beyond it, and no large path. So they
//! give **exactly `libm`'s bits for every finite |x| < 2^20 pi/2** ([`MEDIUM_LIMIT`]) and
//! for NaN and the infinities (`x - x`, a NaN, as `libm` answers); the tests compare tens
//! of millions of arguments and every boundary of the method with `to_bits`. (`libm`
//! itself leaves the medium path at a slightly smaller |x|, where the high word of |x|
//! reaches that of 2^20 pi/2: from there to 2^20 pi/2 the medium reduction is still exact
//! to 151 bits, and the tests check its results there against `libm`'s large path too.)
//!
//! **Beyond 2^20 pi/2** (1 647 099.3) the argument is first reduced by 2pi as a double
//! ([`core::f64::consts::TAU`]) with `libm::fmod`: `sin(x) = sin(fmod(x, TAU))`, and
//! likewise `cos` and `sincos`. `fmod` is exact, small (the core links it anyway) and
//! deterministic (the same bits on every target), but `TAU` is not the true 2 pi, so the
//! result there is **not** `libm`'s, nor the sine of x rounded: the angle is off by
//! about |x| 2^-54 radians.
//! bugnav never goes there: its headings, bearings and ray angles stay within a few
//! turns. The simulator (crate `bugnav-sim`) takes its sines from here too, so that
//! whatever it computes two ways (a scan culled and cast by brute force) agrees for any
//! angle, a huge one included.
//!
//! Floating-point exception flags (`libm` raises inexact and underflow for tiny
//! arguments through volatile reads) are not reproduced: nothing in bugnav reads them.

/// The end of the range where these functions give `libm`'s bits: the double nearest
/// 2^20 pi/2 (0x413921FB54442D18, 1 647 099.329...). |x| >= this goes through the
/// `fmod` fallback (module documentation).
pub const MEDIUM_LIMIT: f64 = f64::from_bits(0x4139_21FB_5444_2D18);

// The kernels' coefficients (fdlibm's k_sin.c and k_cos.c): minimax polynomials for
// sin x = x + x^3 (S1 + x^2 S2 + ...) and cos x = 1 - x^2/2 + x^4 (C1 + x^2 C2 + ...)
// on [-pi/4, pi/4], error below 2^-58.
const S1: f64 = f64::from_bits(0xBFC5_5555_5555_5549);
const S2: f64 = f64::from_bits(0x3F81_1111_1110_F8A6);
const S3: f64 = f64::from_bits(0xBF2A_01A0_19C1_61D5);
const S4: f64 = f64::from_bits(0x3EC7_1DE3_57B1_FE7D);
const S5: f64 = f64::from_bits(0xBE5A_E5E6_8A2B_9CEB);
const S6: f64 = f64::from_bits(0x3DE5_D93A_5ACF_D57C);
const C1: f64 = f64::from_bits(0x3FA5_5555_5555_554C);
const C2: f64 = f64::from_bits(0xBF56_C16C_16C1_5177);
const C3: f64 = f64::from_bits(0x3EFA_01A0_19CB_1590);
const C4: f64 = f64::from_bits(0xBE92_7E4F_809C_52AD);
const C5: f64 = f64::from_bits(0x3E21_EE9E_BDB4_B1C4);
const C6: f64 = f64::from_bits(0xBDA8_FAE9_BE88_38D4);

// The reduction's constants (fdlibm's e_rem_pio2.c): 2/pi to 53 bits, and pi/2 split into
// three parts of 33 bits (P1, P2, P3, each with trailing zeros so that n P_i is exact for
// n < 2^20), each with the double nearest the rest of pi/2 after it (P1T, P2T, P3T).
const INV_PIO2: f64 = f64::from_bits(0x3FE4_5F30_6DC9_C883);
const P1: f64 = f64::from_bits(0x3FF9_21FB_5440_0000);
const P1T: f64 = f64::from_bits(0x3DD0_B461_1A62_6331);
const P2: f64 = f64::from_bits(0x3DD0_B461_1A60_0000);
const P2T: f64 = f64::from_bits(0x3BA3_198A_2E03_7073);
const P3: f64 = f64::from_bits(0x3BA3_198A_2E00_0000);
const P3T: f64 = f64::from_bits(0x397B_839A_2520_49C1);
/// 1.5 2^52: adding and subtracting it rounds a double below 2^51 to an integer (to
/// nearest, ties to even).
const TO_INT: f64 = 1.5 / f64::EPSILON;

/// The high 32 bits of |x| (sign cleared): the method's range tests read only these.
fn high_word(x: f64) -> u32 {
    (x.to_bits() >> 32) as u32 & 0x7fff_ffff
}

/// The result for a NaN or an infinite x: `x - x`, a NaN, as `libm` computes it (so with
/// the bits it gives: a NaN's payload, quieted, or the default NaN for an infinity).
#[allow(clippy::eq_op)] // x - x is the point: it is not 0 for these
fn not_a_number(x: f64) -> f64 {
    x - x
}

/// sin(x + y) for |x| <= pi/4, y a tail below half an ulp of x (fdlibm's `__kernel_sin`
/// with `iy = 1`).
fn kernel_sin(x: f64, y: f64) -> f64 {
    let z = x * x;
    let w = z * z;
    let r = S2 + z * (S3 + z * S4) + z * w * (S5 + z * S6);
    let v = z * x;
    x - ((z * (0.5 * y - v * r) - y) - v * S1)
}

/// sin x for |x| <= pi/4 with no tail (`__kernel_sin` with `iy = 0`).
fn kernel_sin_exact(x: f64) -> f64 {
    let z = x * x;
    let w = z * z;
    let r = S2 + z * (S3 + z * S4) + z * w * (S5 + z * S6);
    let v = z * x;
    x + v * (S1 + z * r)
}

/// cos(x + y) for |x| <= pi/4 (fdlibm's `__kernel_cos`; y = 0 for an exact argument).
fn kernel_cos(x: f64, y: f64) -> f64 {
    let z = x * x;
    let w = z * z;
    let r = z * (C1 + z * (C2 + z * C3)) + w * w * (C4 + z * (C5 + z * C6));
    let hz = 0.5 * z;
    let w = 1.0 - hz;
    w + (((1.0 - w) - hz) + (z * r - x * y))
}

/// x = n pi/2 + (y0 + y1) with |y0 + y1| <= about pi/4, for pi/4 < |x| < [`MEDIUM_LIMIT`]
/// (`ix` its high word, [`high_word`]): fdlibm's `__ieee754_rem_pio2` without the large
/// path.
fn reduce(x: f64, ix: u32) -> (i32, f64, f64) {
    if ix <= 0x401c_463b {
        // |x| <~ 9pi/4: n is 1 to 4 (by the high word alone), and x - n pi/2 in one
        // round of two parts is good to 85 bits, unless x is near pi/2, pi, 3pi/2 or
        // 2pi, where the cancellation needs the medium reduction's further rounds.
        if (ix & 0xfffff) != 0x921fb && ix != 0x4012_d97c {
            let n = if ix <= 0x4002_d97c {
                1 // |x| <~ 3pi/4
            } else if ix <= 0x400f_6a7a {
                2 // |x| <~ 5pi/4
            } else if ix <= 0x4015_fdbc {
                3 // |x| <~ 7pi/4
            } else {
                4
            };
            let n = if x < 0.0 { -n } else { n };
            // n P1 and n P1T as fdlibm's folded constants: exact, resp. the same rounding.
            // (x - (-a) is x + a, bit for bit, so one expression serves both signs.)
            let (p, pt) = (f64::from(n) * P1, f64::from(n) * P1T);
            let z = x - p;
            let y0 = z - pt;
            return (n, y0, (z - y0) - pt);
        }
    }
    medium(x, ix)
}

/// The medium reduction (Cody-Waite): n = rint(x 2/pi), and x - n pi/2 with pi/2 in up to
/// three parts, a further part taken only when the previous left too few good bits.
/// Exact to 151 bits for |x| < 2^20 pi/2 (n P1, n P2, n P3 are exact there).
fn medium(x: f64, ix: u32) -> (i32, f64, f64) {
    let f_n = (x * INV_PIO2 + TO_INT) - TO_INT;
    let n = f_n as i32;
    let mut r = x - f_n * P1;
    let mut w = f_n * P1T; // first round: good to 85 bits
    let mut y0 = r - w;
    let ex = (ix >> 20) as i32;
    let exponent = |y: f64| (y.to_bits() >> 52) as i32 & 0x7ff;
    if ex - exponent(y0) > 16 {
        // second round: good to 118 bits
        let t = r;
        w = f_n * P2;
        r = t - w;
        w = f_n * P2T - ((t - r) - w);
        y0 = r - w;
        if ex - exponent(y0) > 49 {
            // third round: 151 bits, enough for every double in the range
            let t = r;
            w = f_n * P3;
            r = t - w;
            w = f_n * P3T - ((t - r) - w);
            y0 = r - w;
        }
    }
    (n, y0, (r - y0) - w)
}

/// True for a finite x with |x| >= [`MEDIUM_LIMIT`] (an integer comparison: the M4F
/// compares doubles in software).
fn beyond_limit(x: f64) -> bool {
    x.to_bits() & !(1 << 63) >= MEDIUM_LIMIT.to_bits()
}

/// The fallback beyond [`MEDIUM_LIMIT`]: x modulo 2pi as a double (`fmod`: exact, with the
/// sign of x), whose sine and cosine the functions then take. Not `libm`'s result (module
/// documentation); bugnav's angles never come here.
#[cold]
#[inline(never)]
fn fold_beyond_limit(x: f64) -> f64 {
    libm::fmod(x, core::f64::consts::TAU)
}

/// sin x: `libm::sin`'s bits for every finite |x| < 2^20 pi/2 and for NaN and the
/// infinities (module documentation for beyond).
///
/// ```
/// use bugnav_core::trig;
/// assert_eq!(trig::sin(1.0).to_bits(), libm::sin(1.0).to_bits());
/// assert_eq!(trig::sin(-0.0).to_bits(), (-0.0f64).to_bits());
/// assert!(trig::sin(f64::INFINITY).is_nan());
/// ```
pub fn sin(x: f64) -> f64 {
    let ix = high_word(x);
    if ix <= 0x3fe9_21fb {
        // |x| <~ pi/4; below 2^-26 sin x rounds to x itself.
        return if ix < 0x3e50_0000 {
            x
        } else {
            kernel_sin_exact(x)
        };
    }
    if ix >= 0x7ff0_0000 {
        return not_a_number(x);
    }
    if beyond_limit(x) {
        return sin(fold_beyond_limit(x));
    }
    let (n, y0, y1) = reduce(x, ix);
    match n & 3 {
        0 => kernel_sin(y0, y1),
        1 => kernel_cos(y0, y1),
        2 => -kernel_sin(y0, y1),
        _ => -kernel_cos(y0, y1),
    }
}

/// cos x: `libm::cos`'s bits for every finite |x| < 2^20 pi/2 and for NaN and the
/// infinities (module documentation for beyond).
///
/// ```
/// use bugnav_core::trig;
/// assert_eq!(trig::cos(2.5).to_bits(), libm::cos(2.5).to_bits());
/// assert_eq!(trig::cos(0.0), 1.0);
/// ```
pub fn cos(x: f64) -> f64 {
    let ix = high_word(x);
    if ix <= 0x3fe9_21fb {
        // |x| <~ pi/4; below 2^-27 sqrt 2, cos x rounds to 1.
        return if ix < 0x3e46_a09e {
            1.0
        } else {
            kernel_cos(x, 0.0)
        };
    }
    if ix >= 0x7ff0_0000 {
        return not_a_number(x);
    }
    if beyond_limit(x) {
        return cos(fold_beyond_limit(x));
    }
    let (n, y0, y1) = reduce(x, ix);
    match n & 3 {
        0 => kernel_cos(y0, y1),
        1 => -kernel_sin(y0, y1),
        2 => -kernel_cos(y0, y1),
        _ => kernel_sin(y0, y1),
    }
}

/// (sin x, cos x), reducing x once: `libm::sincos`'s bits (which are `libm::sin`'s and
/// `libm::cos`'s) for every finite |x| < 2^20 pi/2 and for NaN and the infinities.
///
/// ```
/// use bugnav_core::trig;
/// let (s, c) = trig::sincos(-7.25);
/// assert_eq!((s.to_bits(), c.to_bits()), (trig::sin(-7.25).to_bits(), trig::cos(-7.25).to_bits()));
/// ```
pub fn sincos(x: f64) -> (f64, f64) {
    let ix = high_word(x);
    if ix <= 0x3fe9_21fb {
        if ix < 0x3e46_a09e {
            return (x, 1.0);
        }
        return (kernel_sin_exact(x), kernel_cos(x, 0.0));
    }
    if ix >= 0x7ff0_0000 {
        let nan = not_a_number(x);
        return (nan, nan);
    }
    if beyond_limit(x) {
        return sincos(fold_beyond_limit(x));
    }
    let (n, y0, y1) = reduce(x, ix);
    let (s, c) = (kernel_sin(y0, y1), kernel_cos(y0, y1));
    match n & 3 {
        0 => (s, c),
        1 => (c, -s),
        2 => (-s, -c),
        _ => (-c, s),
    }
}

/// Four cosines side by side with AVX2, for a batch of angles in [0, 2pi) (Box-Muller's
/// `cos(2 pi u)`, [`crate::rng::normals_avx2`]): [`cos`]'s bits, the same operations in
/// the same order in each lane, for every `x` that takes [`cos`]'s direct paths (|x| <=
/// pi/4, or one subtraction of n pi/2 for n = 1 to 4). The scalar code branches on the
/// quadrant, which a random angle mispredicts every other time; here every lane computes
/// both kernels and keeps its quadrant's. The second value has all bits set in the lanes
/// left to [`cos`] (negative, beyond 9pi/4, not finite, or near a multiple of pi/2 where
/// [`reduce`] takes the medium reduction: about one angle in a million).
///
/// # Safety
/// The CPU must have AVX2.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
#[inline]
pub(crate) unsafe fn cos4_avx2(
    x: core::arch::x86_64::__m256d,
) -> (core::arch::x86_64::__m256d, core::arch::x86_64::__m256i) {
    use core::arch::x86_64::*;
    let c = _mm256_set1_pd;
    let w64 = _mm256_set1_epi64x;
    let bits = _mm256_castpd_si256(x);
    // `high_word`: the high 32 bits, sign cleared, one per 64-bit lane.
    let ix = _mm256_and_si256(_mm256_srli_epi64::<32>(bits), w64(0x7fff_ffff));
    let above = |k: i64| _mm256_cmpgt_epi64(ix, w64(k)); // all ones where ix > k
    let small = _mm256_cmpgt_epi64(w64(0x3fe9_21fc), ix); // ix <= 0x3fe9_21fb
    let tiny = _mm256_cmpgt_epi64(w64(0x3e46_a09e), ix);
    let near = _mm256_or_si256(
        _mm256_cmpeq_epi64(_mm256_and_si256(ix, w64(0xfffff)), w64(0x921fb)),
        _mm256_cmpeq_epi64(ix, w64(0x4012_d97c)),
    );
    let negative = _mm256_cmpgt_epi64(_mm256_setzero_si256(), bits);
    let left = _mm256_or_si256(
        negative,
        _mm256_andnot_si256(small, _mm256_or_si256(near, above(0x401c_463b))),
    );
    // `reduce`'s n (1 to 4 by the high word), 0 where |x| <= pi/4: x - 0 pi/2 is x and
    // the tail 0, the arguments `cos` gives the kernel there.
    let n = _mm256_sub_epi64(
        _mm256_sub_epi64(
            _mm256_sub_epi64(w64(1), above(0x4002_d97c)),
            above(0x400f_6a7a),
        ),
        above(0x4015_fdbc),
    );
    let n = _mm256_andnot_si256(small, n);
    // SAFETY: the CPU has AVX2 (this function's contract).
    let f_n = unsafe { small_int_to_f64(n) };
    let (p, pt) = (_mm256_mul_pd(f_n, c(P1)), _mm256_mul_pd(f_n, c(P1T)));
    let z = _mm256_sub_pd(x, p);
    let y0 = _mm256_sub_pd(z, pt);
    let y1 = _mm256_sub_pd(_mm256_sub_pd(z, y0), pt);
    let (add, sub, mul) = (_mm256_add_pd, _mm256_sub_pd, _mm256_mul_pd);
    // `kernel_cos(y0, y1)`
    let z = mul(y0, y0);
    let w = mul(z, z);
    let r = add(
        mul(z, add(c(C1), mul(z, add(c(C2), mul(z, c(C3)))))),
        mul(mul(w, w), add(c(C4), mul(z, add(c(C5), mul(z, c(C6)))))),
    );
    let hz = mul(c(0.5), z);
    let w1 = sub(c(1.0), hz);
    let kc = add(
        w1,
        add(sub(sub(c(1.0), w1), hz), sub(mul(z, r), mul(y0, y1))),
    );
    // `kernel_sin(y0, y1)`
    let r = add(
        add(c(S2), mul(z, add(c(S3), mul(z, c(S4))))),
        mul(mul(z, w), add(c(S5), mul(z, c(S6)))),
    );
    let v = mul(z, y0);
    let ks = sub(
        y0,
        sub(
            sub(mul(z, sub(mul(c(0.5), y1), mul(v, r))), y1),
            mul(v, c(S1)),
        ),
    );
    // Quadrant n & 3: 0 cos, 1 -sin, 2 -cos, 3 sin.
    let q = _mm256_and_si256(n, w64(3));
    let odd = _mm256_castsi256_pd(_mm256_cmpeq_epi64(_mm256_and_si256(q, w64(1)), w64(1)));
    let flip = _mm256_or_si256(_mm256_cmpeq_epi64(q, w64(1)), _mm256_cmpeq_epi64(q, w64(2)));
    let kept = _mm256_blendv_pd(kc, ks, odd);
    let signed = _mm256_xor_pd(kept, _mm256_and_pd(_mm256_castsi256_pd(flip), c(-0.0)));
    let result = _mm256_blendv_pd(signed, c(1.0), _mm256_castsi256_pd(tiny));
    (result, left)
}

/// Each lane's integer (0 <= n < 2^31 in the low bits) as a double, exactly: AVX2 has
/// no conversion from 64-bit integers, so `2^52 + n` is built from its bits and `2^52`
/// taken away.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
#[inline]
pub(crate) unsafe fn small_int_to_f64(
    n: core::arch::x86_64::__m256i,
) -> core::arch::x86_64::__m256d {
    use core::arch::x86_64::*;
    const TWO_52: f64 = 4_503_599_627_370_496.0;
    let biased = _mm256_or_si256(n, _mm256_set1_epi64x(TWO_52.to_bits() as i64));
    _mm256_sub_pd(_mm256_castsi256_pd(biased), _mm256_set1_pd(TWO_52))
}

#[cfg(test)]
#[allow(clippy::disallowed_methods)] // libm is what these functions are compared with
mod tests {
    //! Every comparison is of bits (`to_bits`): sine, cosine and both halves of `sincos`
    //! against `libm`'s three functions, for x and -x.
    use super::{MEDIUM_LIMIT, cos, sin, sincos};
    use crate::rng::Pcg32;
    use core::f64::consts::{FRAC_PI_2, FRAC_PI_4, TAU};

    /// Checks x and -x; returns 2 (the arguments checked).
    fn check(x: f64) -> u64 {
        for x in [x, -x] {
            let (s, c) = sincos(x);
            let (ls, lc) = libm::sincos(x);
            let want = [libm::sin(x), libm::cos(x), ls, lc];
            let got = [sin(x), cos(x), s, c];
            for (name, (g, w)) in ["sin", "cos", "sincos.0", "sincos.1"]
                .iter()
                .zip(got.iter().zip(want))
            {
                assert_eq!(
                    g.to_bits(),
                    w.to_bits(),
                    "{name}({x:e}) = {g:e}, libm {w:e} (x bits {:#018x})",
                    x.to_bits()
                );
            }
        }
        2
    }

    /// The double `d` ulps from the positive double `x` (towards zero when negative).
    fn ulps(x: f64, d: i64) -> f64 {
        f64::from_bits(x.to_bits().wrapping_add_signed(d))
    }

    /// A magnitude whose base-2 logarithm is uniform in [lo, hi) binade by binade (the
    /// binade uniform among the whole ones, the significand uniform within it), below `max`.
    fn log_uniform(rng: &mut Pcg32, lo: i32, hi: i32, max: f64) -> f64 {
        loop {
            let e = lo + (rng.next_u32() % (hi - lo) as u32) as i32;
            let m = f64::from_bits(0x3ff0_0000_0000_0000 | (rng.next_u64() >> 12));
            // 2^e as a product of two normal powers of two: exact, or the subnormal rounded.
            let x = m
                * f64::from_bits(((1023 + e / 2) as u64) << 52)
                * f64::from_bits(((1023 + e - e / 2) as u64) << 52);
            if x < max && x > 0.0 {
                return x;
            }
        }
    }

    /// `n` arguments from a fixed seed: a quarter log-uniform from the smallest subnormal
    /// to 2^20 pi/2, half log-uniform from 2^-28 (the polynomials and every reduction),
    /// a quarter uniform below 64 rad (bugnav's own angles). Each is checked with both signs.
    fn random_arguments(n: u64) {
        let mut rng = Pcg32::new(0x7219);
        let mut checked = 0;
        for k in 0..n / 2 {
            let x = match k % 4 {
                0 => log_uniform(&mut rng, -1074, 21, MEDIUM_LIMIT),
                1 | 2 => log_uniform(&mut rng, -28, 21, MEDIUM_LIMIT),
                _ => 64.0 * rng.next_f64(),
            };
            checked += check(x);
        }
        assert_eq!(checked, n);
    }

    /// 12 million arguments (6 million magnitudes, both signs), about 2 s: `libm` is
    /// optimised in test builds too (the workspace's Cargo.toml).
    #[test]
    fn twelve_million_random_arguments_give_libm_bits() {
        random_arguments(12_000_000);
    }

    #[test]
    fn boundaries_give_libm_bits() {
        let mut n = 0;
        // Zeros, subnormals, the smallest normals.
        for x in [
            0.0,
            f64::from_bits(1),
            f64::from_bits(2),
            f64::from_bits(0x000f_ffff_ffff_ffff),
            f64::MIN_POSITIVE,
        ] {
            n += check(x);
        }
        // Each high-word threshold of the method, its first and last double and their
        // neighbours: 2^-27 sqrt 2 and 2^-26 (the tiny cases), pi/4 (no reduction),
        // 3pi/4, 5pi/4, 7pi/4, 9pi/4 (n = 1 to 4), the near-multiple words of pi/2, pi,
        // 3pi/2 and 2pi, and libm's end of the medium path.
        for word in [
            0x3e46_a09e_u64,
            0x3e50_0000,
            0x3fe9_21fb,
            0x4002_d97c,
            0x400f_6a7a,
            0x4015_fdbc,
            0x401c_463b,
            0x3ff9_21fb,
            0x4009_21fb,
            0x4012_d97c,
            0x4019_21fb,
            0x4139_21fb,
        ] {
            // (The last double of 2^20 pi/2's high word is beyond the limit.)
            let last = if word == 0x4139_21fb {
                MEDIUM_LIMIT.to_bits() - 4
            } else {
                (word << 32) | 0xffff_ffff
            };
            for base in [word << 32, last] {
                for d in -3..=3 {
                    n += check(ulps(f64::from_bits(base), d));
                }
            }
        }
        // pi/4, 3pi/4, ..., 9pi/4 and 2^20 pi/2 as doubles, within 8 ulps.
        for x in [
            FRAC_PI_4,
            3.0 * FRAC_PI_4,
            5.0 * FRAC_PI_4,
            7.0 * FRAC_PI_4,
            9.0 * FRAC_PI_4,
            ulps(MEDIUM_LIMIT, -9),
        ] {
            for d in -8..=8 {
                n += check(ulps(x, d));
            }
        }
        assert_eq!(n, 10 + 12 * 2 * 7 * 2 + 6 * 17 * 2);
    }

    /// Near n pi/2 the reduction cancels most of x's bits (where the medium path's second
    /// and third rounds work): every n up to 4096 and every 97th up to 2^20, within 8
    /// ulps of the double nearest n pi/2.
    #[test]
    fn multiples_of_pi_over_2_and_their_neighbours_give_libm_bits() {
        let mut n = 0;
        let mut k = 1u32;
        while k < 1 << 20 {
            let x = f64::from(k) * FRAC_PI_2;
            for d in -8..=8 {
                n += check(ulps(x, d));
            }
            k += if k < 4096 { 1 } else { 97 };
        }
        assert!(n > 350_000, "{n}");
    }

    /// From 1 647 099 (where the high word of x reaches 2^20 pi/2's) `libm` leaves its
    /// medium path for the large one; these functions keep the medium reduction up to
    /// 2^20 pi/2, and it must agree: 2 million arguments there.
    #[test]
    fn the_last_third_radian_below_the_limit_gives_libm_large_path_bits() {
        let lo = f64::from_bits(0x4139_21fb_0000_0000);
        let span = MEDIUM_LIMIT.to_bits() - lo.to_bits();
        let mut rng = Pcg32::new(20);
        let mut n = 0;
        for _ in 0..1_000_000 {
            n += check(f64::from_bits(lo.to_bits() + rng.next_u64() % span));
        }
        assert_eq!(n, 2_000_000);
    }

    #[test]
    fn nan_and_infinities_give_libm_bits() {
        let nans = [
            f64::NAN,
            -f64::NAN,
            f64::from_bits(0x7ff0_0000_0000_0001),
            f64::from_bits(0xfff4_0000_dead_beef),
        ];
        for x in nans.into_iter().chain([f64::INFINITY, f64::NEG_INFINITY]) {
            let (s, c) = sincos(x);
            let (ls, lc) = libm::sincos(x);
            assert!(sin(x).is_nan() && cos(x).is_nan() && s.is_nan() && c.is_nan());
            assert_eq!(sin(x).to_bits(), libm::sin(x).to_bits());
            assert_eq!(cos(x).to_bits(), libm::cos(x).to_bits());
            assert_eq!((s.to_bits(), c.to_bits()), (ls.to_bits(), lc.to_bits()));
        }
    }

    /// Beyond 2^20 pi/2: the documented fallback, sin(fmod(x, 2pi)) and its cosine, close
    /// to the true values while |x| 2^-52 is small, and a sine and a cosine always.
    #[test]
    fn beyond_the_limit_the_fallback_reduces_by_two_pi_first() {
        let mut rng = Pcg32::new(21);
        for k in 0..20_000 {
            let x = if k < 10 {
                [
                    MEDIUM_LIMIT,
                    ulps(MEDIUM_LIMIT, 1),
                    1e300,
                    f64::MAX,
                    f64::from_bits(0x43b0_0000_0000_0000),
                    1e22,
                    3e9,
                    1e7,
                    7e15,
                    1e10,
                ][k]
            } else {
                log_uniform(&mut rng, 21, 1024, f64::MAX)
            };
            for x in [x, -x] {
                let r = libm::fmod(x, TAU);
                let (s, c) = sincos(x);
                assert_eq!(
                    (sin(x).to_bits(), cos(x).to_bits()),
                    (sin(r).to_bits(), cos(r).to_bits()),
                    "{x:e}"
                );
                assert_eq!(
                    (s.to_bits(), c.to_bits()),
                    (sin(r).to_bits(), cos(r).to_bits()),
                    "{x:e}"
                );
                assert!(
                    s.abs() <= 1.0 && c.abs() <= 1.0 && (s * s + c * c - 1.0).abs() < 1e-15,
                    "{x:e}"
                );
                if x.abs() < 1e9 {
                    let tol = x.abs() * 2e-16 + 1e-15;
                    assert!(
                        (s - libm::sin(x)).abs() < tol && (c - libm::cos(x)).abs() < tol,
                        "{x:e}"
                    );
                }
            }
        }
    }

    /// Every double from 1 647 099 to 2^20 pi/2 (1.4 billion, both signs by symmetry of
    /// the method): about 15 minutes in release,
    /// `cargo test --release -p bugnav-core trig -- --ignored`.
    #[test]
    #[ignore = "exhaustive, about 15 minutes in release"]
    fn every_double_in_the_last_third_radian_gives_libm_bits() {
        let lo = 0x4139_21fb_0000_0000u64;
        for b in lo..MEDIUM_LIMIT.to_bits() {
            let x = f64::from_bits(b);
            let (s, c) = sincos(x);
            let (ls, lc) = (libm::sin(x).to_bits(), libm::cos(x).to_bits());
            assert!(
                s.to_bits() == ls
                    && c.to_bits() == lc
                    && sin(x).to_bits() == ls
                    && cos(x).to_bits() == lc,
                "{x:e} ({b:#018x})"
            );
        }
    }
}
