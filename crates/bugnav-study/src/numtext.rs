//! Numbers as the results files write them, appended to a byte buffer without
//! allocating.
//!
//! Why: a trajectory row holds a dozen floats and up to 120 ray readings, and a
//! 3000-tick run writes tens of thousands of them. Rust's `Display` for `f64` (Grisu with
//! a Dragon fallback, through `core::fmt`'s padding machinery) costs about 900
//! instructions a float, and `to_string` an allocation each: together most of what
//! `bugnav run` spent writing its files. [`push_float_field`] gets the same shortest
//! round-trip digits from the `zmij` crate (Schubfach, about 150 instructions) and lays
//! them out exactly as `Display` does, so that every byte of every file stays the same (a
//! test compares it with `Display` on over a million values).
//!
//! The two agree on the digits but for one rule: a value exactly half-way between its
//! two shortest candidates (`1.00000762939453125`, between `1.0000076293945312` and
//! `...313`) is rounded to even by zmij and away from zero by `Display`.
//! [`push_float_field`] finds such values (they have short exact expansions) and writes
//! `Display`'s choice.

/// Appends `x` as [`crate::output::float_field`] writes it: `Display`'s text (the
/// shortest digits that read back to the same bits, never in exponent notation) with
/// `.0` added when it has no decimal point; `NaN`, `inf`, `-inf`.
///
/// ```
/// let mut b = Vec::new();
/// bugnav_study::numtext::push_float_field(&mut b, 1e-7);
/// b.push(b' ');
/// bugnav_study::numtext::push_float_field(&mut b, -1e16);
/// assert_eq!(b, b"0.0000001 -10000000000000000.0");
/// ```
pub fn push_float_field(out: &mut Vec<u8>, x: f64) {
    if !x.is_finite() {
        out.extend_from_slice(if x.is_nan() {
            b"NaN"
        } else if x > 0.0 {
            b"inf"
        } else {
            b"-inf"
        });
        return;
    }
    let mut buffer = zmij::Buffer::new();
    let text = buffer.format_finite(x).as_bytes();
    // zmij writes magnitudes from 1e-5 to below 1e16 in plain decimal notation, with
    // `.0` after whole numbers: exactly float_field's text, unless `x` lies exactly
    // half-way between its two nearest shortest candidates (see `upper_of_tie`). Smaller
    // and larger magnitudes come in exponent notation, which Display never uses.
    // zmij's plain range, told from the value (as cheap as a comparison): the shortest
    // digits of a double at or above the double 1e-5 are at least 1e-5, and those of
    // one below the double 1e16 are below it (the tests check both sides).
    let plain = x == 0.0 || (1e-5..1e16).contains(&x.abs());
    debug_assert_eq!(plain, !text.contains(&b'e'), "{x:e}");
    let tie = short_dyadic(x);
    if plain && tie.is_none() {
        out.extend_from_slice(text);
        return;
    }
    let (negative, mut digits, mut exponent) = parse_decimal(text);
    if let Some(exact) = tie
        && let Some(up) = upper_of_tie(exact, digits, exponent)
    {
        (digits, exponent) = up;
    }
    push_plain(out, negative, digits, exponent);
}

/// `|x|` as `(n, j)` with `|x| = n / 10^j` exactly, when its exact decimal expansion has
/// at most 18 significant digits and at least one after the point (`|x| = m / 2^j` with
/// `m` odd, so `n = m 5^j`). Only such a value can lie exactly half-way between two
/// candidates of 17 digits or fewer. Nearly every value of a trajectory has fifty-odd
/// binary digits after the point, and is refused at the first test.
#[inline]
fn short_dyadic(x: f64) -> Option<(u128, i32)> {
    let bits = x.to_bits();
    let biased = ((bits >> 52) & 0x7ff) as i32;
    if biased == 0 {
        return None; // zero, or subnormal: over a thousand binary digits after the point
    }
    let significand = (bits & ((1 << 52) - 1)) | (1 << 52);
    let zeros = significand.trailing_zeros();
    let j = 1075 - biased - zeros as i32;
    if !(1..=25).contains(&j) {
        return None;
    }
    let n = u128::from(significand >> zeros) * 5u128.pow(j as u32);
    (n < 10u128.pow(18)).then_some((n, j))
}

/// The tie rule, where zmij and `Display` differ. When `x = n / 10^j` (`n` ends in 5,
/// see [`short_dyadic`]) is exactly half-way between the two shortest candidates
/// `n / 10` and `n / 10 + 1` (in units of `10^(1-j)`), `Display` (Dragon's shortest
/// mode) takes the one of larger magnitude and zmij (Schubfach) the even one. Given
/// zmij's `digits * 10^exponent`, returns `Display`'s digits and exponent where they
/// differ: where zmij took the lower candidate.
#[cold]
fn upper_of_tie((n, j): (u128, i32), digits: u64, exponent: i32) -> Option<(u64, i32)> {
    let unit = 1 - j; // the exponent of the candidates' last digit
    let lower = n / 10;
    let shift = exponent - unit;
    // zmij's digits in units of 10^unit (it strips no zeros, but a whole number may
    // carry fewer digits than the candidates).
    if !(0..=18).contains(&shift) {
        return None;
    }
    let scaled = u128::from(digits) * 10u128.pow(shift as u32);
    (scaled == lower).then(|| ((lower + 1) as u64, unit))
}

/// zmij's text (`-D.DDDeN`, `DDD.DD`, `0.000DD`, `DD.0`, ...) as its sign, significant
/// digits and the decimal exponent of the last of them.
fn parse_decimal(text: &[u8]) -> (bool, u64, i32) {
    let (negative, text) = match text.split_first() {
        Some((b'-', rest)) => (true, rest),
        _ => (false, text),
    };
    let (mantissa, mut exponent) = match text.iter().position(|&c| c == b'e') {
        Some(e) => {
            let written = std::str::from_utf8(&text[e + 1..]).expect("ASCII");
            let written = written.strip_prefix('+').unwrap_or(written);
            (
                &text[..e],
                written.parse().expect("zmij writes an exponent"),
            )
        }
        None => (text, 0),
    };
    let mut digits = 0u64;
    let mut after_point = false;
    for &c in mantissa {
        if c == b'.' {
            after_point = true;
        } else {
            digits = digits * 10 + u64::from(c - b'0');
            exponent -= i32::from(after_point);
        }
    }
    (negative, digits, exponent)
}

/// Lays out `digits * 10^exponent` as `Display` does (plain decimal notation, the
/// shortest digits, no trailing zeros after the point) with `.0` after a whole number.
#[cold]
fn push_plain(out: &mut Vec<u8>, negative: bool, mut digits: u64, mut exponent: i32) {
    if negative {
        out.push(b'-');
    }
    if digits == 0 {
        out.extend_from_slice(b"0.0");
        return;
    }
    while digits.is_multiple_of(10) {
        digits /= 10;
        exponent += 1;
    }
    let mut text = Vec::with_capacity(20);
    push_u64(&mut text, digits);
    let len = text.len() as i32;
    // How many digits stand before the decimal point (none or fewer than none: zeros
    // after it first).
    let before_point = len + exponent;
    if before_point <= 0 {
        out.extend_from_slice(b"0.");
        out.resize(out.len() + (-before_point) as usize, b'0');
        out.extend_from_slice(&text);
    } else if before_point >= len {
        out.extend_from_slice(&text);
        out.resize(out.len() + (before_point - len) as usize, b'0');
        out.extend_from_slice(b".0");
    } else {
        let (whole, fraction) = text.split_at(before_point as usize);
        out.extend_from_slice(whole);
        out.push(b'.');
        out.extend_from_slice(fraction);
    }
}

/// Appends `n` in decimal (as `Display` writes it), without `core::fmt`.
pub fn push_u64(out: &mut Vec<u8>, mut n: u64) {
    let mut digits = [0u8; 20];
    let mut at = digits.len();
    loop {
        at -= 1;
        digits[at] = b'0' + (n % 10) as u8;
        n /= 10;
        if n == 0 {
            break;
        }
    }
    out.extend_from_slice(&digits[at..]);
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The formatter this module replaces: Display, plus `.0` without a point.
    fn float_field_display(x: f64) -> String {
        let mut s = x.to_string();
        if x.is_finite() && !s.contains('.') {
            s.push_str(".0");
        }
        s
    }

    fn fast(x: f64) -> String {
        let mut b = Vec::new();
        push_float_field(&mut b, x);
        String::from_utf8(b).expect("ASCII")
    }

    fn check(x: f64) {
        let (want, got) = (float_field_display(x), fast(x));
        assert_eq!(got, want, "bits {:#018x}", x.to_bits());
    }

    use bugnav_core::rng::Pcg32;

    #[test]
    fn edge_cases_read_as_display_writes_them() {
        let cases = [
            0.0,
            -0.0,
            1.0,
            -1.0,
            0.1,
            56.8,
            -3.0,
            1e-7,
            1e-5,
            1.5e-5,
            9.99999e-6,
            1e-4,
            1e15,
            9.999999999999998e15,
            1e16,
            -1e16,
            1.2345e16,
            1e17,
            1e21,
            1e22,
            1e23,
            1e300,
            f64::MAX,
            f64::MIN,
            f64::MIN_POSITIVE,
            f64::MIN_POSITIVE / 2.0,
            f64::from_bits(1),
            -f64::from_bits(1),
            f64::EPSILON,
            std::f64::consts::PI,
            123456789012345680.0,
            0.30000000000000004,
            2f64.powi(53),
            2f64.powi(-1074),
            // Exactly half-way between two shortest candidates: Display rounds away from
            // zero (zmij alone would round to even).
            f64::from_bits(0xc307_e5f8_2f39_10fa), // -840847321408031.25
            1.0 + 1.0 / 131072.0,
            -(1.0 + 1.0 / 131072.0),
            f64::NAN,
            -f64::NAN,
            f64::INFINITY,
            f64::NEG_INFINITY,
        ];
        for x in cases {
            check(x);
        }
        assert_eq!(fast(1e-7), "0.0000001");
        assert_eq!(fast(1e16), "10000000000000000.0");
        assert_eq!(fast(-0.0), "-0.0");
        assert_eq!(fast(f64::NAN), "NaN");
        assert_eq!(fast(f64::NEG_INFINITY), "-inf");
    }

    /// Every power of ten and its neighbours, where the layout switches.
    #[test]
    fn powers_of_ten_and_their_neighbours_read_as_display_writes_them() {
        for k in -324..=308 {
            let x: f64 = format!("1e{k}").parse().unwrap();
            for y in [x, x.next_up(), x.next_down(), -x, 5.0 * x, 1.25 * x] {
                check(y);
            }
        }
    }

    /// Random bit patterns (every exponent, subnormals, both zeros, NaNs) and values as
    /// trajectories hold them (|x| < 1000, 1 to 17 significant digits): 1.6 million in all.
    #[test]
    fn a_million_values_read_as_display_writes_them() {
        let mut rng = Pcg32::new(0x5eed);
        for _ in 0..400_000 {
            let bits = rng.next_u64();
            check(f64::from_bits(bits));
            // Subnormals and tiny values: a random exponent field of 0 or nearly.
            check(f64::from_bits(bits & 0x800f_ffff_ffff_ffff));
        }
        for _ in 0..400_000 {
            let r = rng.next_u64();
            let digits = 1 + (r % 17) as i32;
            // A value with `digits` significant digits and at most 3 before the point.
            let int_digits = ((r >> 8) % 4) as i32;
            let mantissa = (rng.next_u64() % 10u64.pow(digits as u32)) as f64;
            let mut x: f64 = format!("{mantissa}e{}", int_digits - digits)
                .parse()
                .unwrap();
            if r >> 63 == 1 {
                x = -x;
            }
            check(x);
            // And an arbitrary double of that size (all 17 digits).
            let y = (rng.next_u64() as f64 / u64::MAX as f64 - 0.5) * 2000.0;
            check(y);
        }
    }

    /// Values with short exact expansions (`m / 2^j`, `m` odd, at most 18 significant
    /// digits), where ties between two shortest candidates happen.
    #[test]
    fn values_with_short_expansions_and_ties_read_as_display_writes_them() {
        let mut rng = Pcg32::new(0x71e5);
        let mut ties = 0;
        for _ in 0..200_000 {
            let j = 1 + (rng.next_u64() % 25) as u32;
            // The largest odd m that keeps m 5^j below 10^18 (and m below 2^53).
            let most = (10u128.pow(18) / 5u128.pow(j)).min(1 << 53) as u64;
            let m = (rng.next_u64() % most) | 1;
            let x = m as f64 / 2f64.powi(j as i32);
            let x = if rng.next_u64() & 1 == 1 { -x } else { x };
            check(x);
            // Where zmij's own text differs from Display's (a tie that zmij rounds to
            // even), the correction was needed.
            let x_abs = x.abs();
            if (1e-5..1e16).contains(&x_abs)
                && zmij::Buffer::new().format(x) != float_field_display(x)
            {
                ties += 1;
            }
        }
        assert!(
            ties > 10_000,
            "{ties} ties that zmij alone rounds otherwise"
        );
    }

    #[test]
    fn integers_read_as_display_writes_them() {
        let mut rng = Pcg32::new(7);
        for n in (0..1000).chain([u64::MAX, u64::MAX - 1, 10u64.pow(19)]) {
            let mut b = Vec::new();
            push_u64(&mut b, n);
            assert_eq!(b, n.to_string().as_bytes());
        }
        for _ in 0..10_000 {
            let n = rng.next_u64() >> (rng.next_u64() % 64);
            let mut b = Vec::new();
            push_u64(&mut b, n);
            assert_eq!(b, n.to_string().as_bytes());
        }
    }
}
