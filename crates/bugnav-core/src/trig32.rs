//! Sine and cosine in single precision, for the feature `f32` ([`crate::real`]).
//!
//! **Why this module.** `libm`'s `sinf` and `cosf` reduce their argument with
//! `rem_pio2f`, which computes in `f64` (software routines on the Cortex-M4F, the cost the
//! feature exists to remove) and links the large-argument reduction (`rem_pio2_large`: a
//! 776-byte stack frame on the M4F, over the firmware's 512-byte budget, and its tables),
//! although bugnav's angles never leave a few turns. The default build does not use this
//! module: its sines are [`crate::trig`]'s, `libm`'s bits.
//!
//! **The method** is fdlibm's, all in `f32`: for |x| <= pi/4 the kernels directly; up to
//! [`MEDIUM_LIMIT`] one Cody-Waite reduction by the nearest multiple n of pi/2, with pi/2
//! in a 17-bit head (so that n times it is exact for |n| < 128) and its tail; beyond, the
//! argument is first reduced by 2 pi with `fmodf` (exact, and small), as [`crate::trig`]
//! does beyond its own limit. The kernels are FreeBSD's single-precision minimax
//! polynomials on [-pi/4, pi/4] (`k_sinf.c`, `k_cosf.c`, musl's `__sindf`/`__cosdf`; their
//! coefficients rounded to `f32`), evaluated in `f32`. The results are not `libm::sinf`'s bits: they are within a few
//! ulps of them (the tests bound the difference), which the controllers, whose `f32`
//! build is not bit-identical to anything else, do not need.

/// The end of the one-step reduction: 2^7 pi/2 (201.06...). Beyond it (and for the
/// infinities and NaN) the argument goes through `fmodf` first.
pub const MEDIUM_LIMIT: f32 = 128.0 * core::f32::consts::FRAC_PI_2;

// FreeBSD's k_sinf.c and k_cosf.c (their error on [-pi/4, pi/4] is below 2^-28 in exact
// arithmetic, far under f32's rounding).
const S1: f32 = -0.166_666_67;
const S2: f32 = 0.008_333_329;
const S3: f32 = -0.000_198_393_35;
const S4: f32 = 0.000_002_718_311_5;
const C0: f32 = -0.5;
const C1: f32 = 0.041_666_623;
const C2: f32 = -0.001_388_676_4;
const C3: f32 = 0.000_024_390_449;

// e_rem_pio2f.c's split of pi/2: a head of 17 significant bits (0x3fc90f80), so that
// n * PIO2_1 is exact for |n| < 2^7, and the float nearest the rest.
const PIO2_1: f32 = f32::from_bits(0x3fc9_0f80);
const PIO2_1T: f32 = f32::from_bits(0x3735_4443);
const INV_PIO2: f32 = core::f32::consts::FRAC_2_PI;

/// sin x for |x| <= pi/4.
fn k_sin(x: f32) -> f32 {
    // Below 2^-12, x^3/6 is under half an ulp of x: x itself (and -0 stays -0).
    if libm::fabsf(x) < 1.0 / 4096.0 {
        return x;
    }
    let z = x * x;
    x + x * z * (S1 + z * (S2 + z * (S3 + z * S4)))
}

/// cos x for |x| <= pi/4.
fn k_cos(x: f32) -> f32 {
    let z = x * x;
    // (k_cosf's C0 is -0.4999999973: -0.5 in f32.)
    1.0 + C0 * z + z * z * (C1 + z * (C2 + z * C3))
}

/// `x` reduced to `r` in about [-pi/4, pi/4] with `x = n pi/2 + r`: the quadrant `n mod 4`
/// and `r`. NaN and the infinities give a NaN `r`.
fn reduce(x: f32) -> (u32, f32) {
    let x = if libm::fabsf(x) < MEDIUM_LIMIT {
        x
    } else {
        // Exact; within (-2 pi, 2 pi), so below MEDIUM_LIMIT (NaN for NaN and infinities).
        libm::fmodf(x, core::f32::consts::TAU)
    };
    if libm::fabsf(x) <= core::f32::consts::FRAC_PI_4 {
        return (0, x);
    }
    let n = libm::roundf(x * INV_PIO2);
    let r = (x - n * PIO2_1) - n * PIO2_1T;
    // n is an integer of magnitude at most 128 here (or NaN, which casts to 0).
    ((n as i32).rem_euclid(4) as u32, r)
}

/// The sine of `x` (radians), in `f32`.
pub fn sin(x: f32) -> f32 {
    sincos(x).0
}

/// The cosine of `x` (radians), in `f32`.
pub fn cos(x: f32) -> f32 {
    sincos(x).1
}

/// The sine and the cosine of `x`, with one reduction: the same as [`sin`] and [`cos`].
pub fn sincos(x: f32) -> (f32, f32) {
    let (q, r) = reduce(x);
    let (s, c) = (k_sin(r), k_cos(r));
    match q {
        0 => (s, c),
        1 => (c, -s),
        2 => (-s, -c),
        _ => (-c, s),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::Pcg32;

    /// The distance between two floats in units in the last place (of the finer one).
    fn ulps(a: f32, b: f32) -> f64 {
        let (a, b) = (f64::from(a), f64::from(b));
        let unit = f64::from(f32::EPSILON) * a.abs().max(b.abs()).max(f64::from(f32::MIN_POSITIVE));
        (a - b).abs() / unit
    }

    /// Within a few ulps of the exact value (`libm`'s double sine of the same `f32`, an
    /// error of 2^-53 beside the f32's 2^-24), plus the reduction's error for large
    /// arguments (n pi/2 in f32 arithmetic: an absolute error of a few 1e-7 times n).
    #[test]
    #[allow(clippy::disallowed_methods)] // libm's double sine is the reference
    fn sin_and_cos_are_within_a_few_ulps_of_the_exact_values() {
        let mut rng = Pcg32::new(32);
        for k in 0..2_000_000u32 {
            let u = rng.next_f64();
            let x = match k % 4 {
                0 => ((u - 0.5) * 2.0 * core::f64::consts::PI) as f32,
                1 => ((u - 0.5) * 40.0) as f32,
                2 => ((u - 0.5) * 2.0 * f64::from(MEDIUM_LIMIT)) as f32,
                _ => ((u - 0.5) * 2e5) as f32,
            };
            let (s, c) = sincos(x);
            assert_eq!(
                (s.to_bits(), c.to_bits()),
                (sin(x).to_bits(), cos(x).to_bits())
            );
            let (want_s, want_c) = (libm::sin(f64::from(x)), libm::cos(f64::from(x)));
            // Absolute error of the reduction: about |x| 2^-24 beyond the first turn,
            // since the reduced argument carries the rounding of x - n pi/2.
            let slack = if x.abs() <= 7.0 {
                0.0
            } else {
                4e-8 * f64::from(x.abs())
            };
            for (got, want) in [(s, want_s), (c, want_c)] {
                let err = (f64::from(got) - want).abs();
                assert!(
                    err <= 3.0 * f64::from(f32::EPSILON) * want.abs().max(1e-3) + slack,
                    "{x:e}: {got:e} vs {want:e} ({:.1} ulps)",
                    ulps(got, want as f32)
                );
            }
        }
    }

    #[test]
    fn the_special_values() {
        assert_eq!(sin(0.0).to_bits(), 0.0f32.to_bits());
        assert_eq!(sin(-0.0).to_bits(), (-0.0f32).to_bits());
        assert_eq!(cos(0.0), 1.0);
        for x in [f32::NAN, f32::INFINITY, f32::NEG_INFINITY] {
            assert!(sin(x).is_nan() && cos(x).is_nan());
        }
        // The quadrant boundaries are continuous.
        for k in -8i32..=8 {
            let x = k as f32 * core::f32::consts::FRAC_PI_4;
            let below = f32::from_bits(x.to_bits().wrapping_sub(1));
            let above = f32::from_bits(x.to_bits().wrapping_add(1));
            for (a, b) in [(below, x), (x, above)] {
                if a.is_finite() && b.is_finite() {
                    assert!((sin(a) - sin(b)).abs() < 1e-6 && (cos(a) - cos(b)).abs() < 1e-6);
                }
            }
        }
    }
}
