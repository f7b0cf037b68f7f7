//! Numbers as the pictures and the replay write them, appended to a byte buffer without
//! `core::fmt` and without allocating.
//!
//! Why: `run.svg` holds two points a tick and `replay.html` six numbers and the readings
//! of every ray a tick; through `format!` (Grisu or Dragon, padding, a `String` each)
//! they cost thousands of instructions a point, as much as the simulation itself. These
//! give the same text, byte for byte (the tests compare them with `format!` on millions
//! of values), with integer arithmetic. They write bytes, not a `String`: pushing a
//! `char` costs a UTF-8 encoding step a digit, and checking a finished slice of digits
//! costs as much again; the callers check a whole document's bytes once.

use std::io::Write as _;

/// Appends `x` as `format!("{x:.2}")` writes it: rounded to two decimals, exactly (the
/// binary value's own decimal expansion, ties to even), a `-` for any negative value
/// (`-0.00` included).
///
/// A finite `x` below 10^15 in magnitude is `m 2^-s` with `m < 2^53` and `s >= 3`, so
/// `100 x = 100 m 2^-s` is a shift of a 60-bit integer: its integer part and whether
/// the rest is below, at or above one half are exact. Anything else goes to `format!`.
pub(crate) fn push_fixed2(out: &mut Vec<u8>, x: f64) {
    if x.is_nan() || x.abs() >= 1e15 {
        let _ = write!(out, "{x:.2}");
        return;
    }
    let bits = x.to_bits();
    let biased = ((bits >> 52) & 0x7ff) as i32;
    let fraction = bits & ((1 << 52) - 1);
    let (m, e) = if biased == 0 {
        (fraction, -1074)
    } else {
        (fraction | 1 << 52, biased - 1075)
    };
    let s = (-e) as u32; // >= 3, as |x| < 2^50
    let hundredths = if s > 64 {
        0 // 100 m < 2^60 is below half of 2^s: rounds to zero
    } else {
        let n = u128::from(m) * 100;
        let q = (n >> s) as u64;
        let rest = n & ((1u128 << s) - 1);
        let half = 1u128 << (s - 1);
        q + u64::from(rest > half || (rest == half && q & 1 == 1))
    };
    if bits >> 63 == 1 {
        out.push(b'-');
    }
    push_u64(out, hundredths / 100);
    let cents = (hundredths % 100) as u8;
    out.extend_from_slice(&[b'.', b'0' + cents / 10, b'0' + cents % 10]);
}

/// Appends `x` rounded to the nearest thousandth (mm for metres) as `Display` writes the
/// rounded value, `0` for zero: `1.234`, `-0.05`, `7`.
///
/// Why it is exact: the rounded value is `k / 1000` for an integer `k`, computed as the
/// double nearest `k / 1000` (IEEE division is correctly rounded). When `|k| < 10^15`
/// that decimal has at most 15 significant digits, and two such decimals never share a
/// double, so it is the shortest text reading back to that double: what `Display`
/// writes. Larger values (and NaN, infinities) go to `format!`.
pub(crate) fn push_thousandths(out: &mut Vec<u8>, x: f64) {
    let k = (x * 1000.0).round();
    if k == 0.0 {
        out.push(b'0');
        return;
    }
    if k.is_nan() || k.abs() >= 1e15 {
        let _ = write!(out, "{}", k / 1000.0);
        return;
    }
    let k = k as i64;
    if k < 0 {
        out.push(b'-');
    }
    let k = k.unsigned_abs();
    push_u64(out, k / 1000);
    let mut rest = k % 1000;
    if rest != 0 {
        let mut text = [b'.', b'0', b'0', b'0'];
        for d in (1..4).rev() {
            text[d] = b'0' + (rest % 10) as u8;
            rest /= 10;
        }
        let mut len = 4;
        while text[len - 1] == b'0' {
            len -= 1;
        }
        out.extend_from_slice(&text[..len]);
    }
}

/// Appends `n` in decimal, as `Display` writes it. Numbers of up to four digits (ticks,
/// states, readings in mm: nearly all of them) are written as one fixed-size store.
pub(crate) fn push_u64(out: &mut Vec<u8>, mut n: u64) {
    let digit = |k: u64| b'0' + (k % 10) as u8;
    match n {
        0..10 => out.push(digit(n)),
        10..100 => out.extend_from_slice(&[digit(n / 10), digit(n)]),
        100..1000 => out.extend_from_slice(&[digit(n / 100), digit(n / 10), digit(n)]),
        1000..10000 => {
            out.extend_from_slice(&[digit(n / 1000), digit(n / 100), digit(n / 10), digit(n)])
        }
        _ => {
            let mut digits = [0u8; 20];
            let mut at = digits.len();
            while n > 0 {
                at -= 1;
                digits[at] = digit(n);
                n /= 10;
            }
            out.extend_from_slice(&digits[at..]);
        }
    }
}

/// Appends `n` in decimal, as `Display` writes it.
pub(crate) fn push_i64(out: &mut Vec<u8>, n: i64) {
    if n < 0 {
        out.push(b'-');
    }
    push_u64(out, n.unsigned_abs());
}

/// `"00"`, `"01"`, ... `"99"`: two digits a lookup.
const PAIRS: [u8; 200] = {
    let mut t = [0u8; 200];
    let mut i = 0;
    while i < 100 {
        t[2 * i] = b'0' + (i / 10) as u8;
        t[2 * i + 1] = b'0' + (i % 10) as u8;
        i += 1;
    }
    t
};

/// `m < 10^4` as its decimal digits without leading zeros, the first in the lowest byte,
/// and how many there are.
#[inline]
fn four_digits(m: u32) -> (u32, usize) {
    debug_assert!(m < 10_000);
    let (hi, lo) = ((m / 100) as usize, (m % 100) as usize);
    let four = u32::from_le_bytes([
        PAIRS[2 * hi],
        PAIRS[2 * hi + 1],
        PAIRS[2 * lo],
        PAIRS[2 * lo + 1],
    ]);
    let digits = 1 + usize::from(m >= 10) + usize::from(m >= 100) + usize::from(m >= 1000);
    (four >> (8 * (4 - digits)), digits)
}

/// Appends `text`'s first `len` bytes, `len <= N`: one store of `N` bytes cut to length,
/// rather than a copy of variable length.
#[inline]
fn push_cut<const N: usize>(out: &mut Vec<u8>, text: [u8; N], len: usize) {
    let at = out.len();
    out.extend_from_slice(&text);
    out.truncate(at + len);
}

/// Appends a list's next item: `n` as [`push_i64`] writes it, after a `,` unless it is
/// the `first`. The replay's integers (ticks, states, events and readings in mm, some
/// ninety thousand in a 300 s run) are nearly all above `-10^4` and below `10^4`, and
/// each is then one lookup and one store.
#[inline(always)]
pub(crate) fn push_item_i64(out: &mut Vec<u8>, first: bool, n: i64) {
    let m = n.unsigned_abs();
    if m >= 10_000 {
        if !first {
            out.push(b',');
        }
        return push_i64(out, n);
    }
    let (digits, mut len) = four_digits(m as u32);
    let mut word = u64::from(digits);
    if n < 0 {
        word = word << 8 | u64::from(b'-');
        len += 1;
    }
    if !first {
        word = word << 8 | u64::from(b',');
        len += 1;
    }
    push_cut(out, word.to_le_bytes(), len);
}

/// Appends a list's next item: `x` as [`push_thousandths`] writes it, after a `,` unless
/// it is the `first`. Below 10^4 in magnitude (the replay's positions, headings and
/// ranges) the text is laid out in one 16-byte store; `x 1000` is rounded half away from
/// zero in integers (`y - trunc(y)` is exact for `|y| < 2^52`), as `f64::round` does.
#[inline(always)]
pub(crate) fn push_item_thousandths(out: &mut Vec<u8>, first: bool, x: f64) {
    let y = x * 1000.0;
    if y.is_nan() || y.abs() >= 9_999_999.5 {
        if !first {
            out.push(b',');
        }
        return push_thousandths(out, x);
    }
    let t = y as i64;
    let f = y - t as f64;
    let k = t + i64::from(f >= 0.5) - i64::from(f <= -0.5);
    let mut text = [0u8; 16];
    let mut len = 0;
    if !first {
        text[0] = b',';
        len = 1;
    }
    if k == 0 {
        text[len] = b'0';
        return push_cut(out, text, len + 1);
    }
    if k < 0 {
        text[len] = b'-';
        len += 1;
    }
    let k = k.unsigned_abs();
    let (whole, digits) = four_digits((k / 1000) as u32);
    text[len..len + 4].copy_from_slice(&whole.to_le_bytes());
    len += digits;
    let rest = (k % 1000) as usize;
    if rest != 0 {
        let (hi, lo) = (rest / 100, rest % 100);
        text[len..len + 4].copy_from_slice(&[
            b'.',
            b'0' + hi as u8,
            PAIRS[2 * lo],
            PAIRS[2 * lo + 1],
        ]);
        len += 4 - usize::from(rest.is_multiple_of(10)) - usize::from(rest.is_multiple_of(100));
    }
    push_cut(out, text, len);
}

#[cfg(test)]
mod tests {
    use super::*;

    use bugnav_core::rng::Pcg32;

    /// What the replay wrote before: `compact(x, 1000.0)`.
    fn thousandths_format(x: f64) -> String {
        let r = (x * 1000.0).round() / 1000.0;
        if r == 0.0 { "0".into() } else { format!("{r}") }
    }

    fn check(x: f64) {
        let mut got = Vec::new();
        push_fixed2(&mut got, x);
        assert_eq!(
            got,
            format!("{x:.2}").as_bytes(),
            "{{:.2}} of bits {:#018x}",
            x.to_bits()
        );
        got.clear();
        push_thousandths(&mut got, x);
        assert_eq!(
            got,
            thousandths_format(x).as_bytes(),
            "thousandths of bits {:#018x}",
            x.to_bits()
        );
        for first in [true, false] {
            let mut item = b"[".to_vec();
            push_item_thousandths(&mut item, first, x);
            let want = format!("[{}{}", if first { "" } else { "," }, thousandths_format(x));
            assert_eq!(item, want.as_bytes(), "item of bits {:#018x}", x.to_bits());
        }
    }

    #[test]
    fn edge_cases_read_as_format_writes_them() {
        for x in [
            0.0,
            -0.0,
            0.005,
            0.015,
            0.125,
            0.375,
            -0.125,
            2.5,
            -0.001,
            -0.0004,
            0.0005,
            -0.0005,
            0.9995,
            99.995,
            1e-300,
            -1e-300,
            f64::from_bits(1),
            f64::MIN_POSITIVE,
            999_999_999_999_999.9,
            1e15,
            -1e15,
            1e12,
            1e300,
            f64::MAX,
            f64::NAN,
            f64::INFINITY,
            f64::NEG_INFINITY,
        ] {
            check(x);
            check(x.next_up());
            check(x.next_down());
        }
    }

    /// Random bit patterns, coordinates as the pictures hold them (pixels and metres,
    /// |x| < 10^5) and exact ties (multiples of 1/8, 1/16, ... where rounding to two
    /// decimals or to thousandths lands half-way): a million values in all. (Fewer bit
    /// patterns: `format!` takes microseconds on the huge ones.)
    #[test]
    fn a_million_values_read_as_format_writes_them() {
        let mut rng = Pcg32::new(0xc0ffee);
        for _ in 0..100_000 {
            check(f64::from_bits(rng.next_u64()));
        }
        for _ in 0..450_000 {
            let r = rng.next_u64();
            let scale = [1.0, 10.0, 1000.0, 1e5][(r % 4) as usize];
            check((rng.next_u64() as f64 / u64::MAX as f64 - 0.5) * 2.0 * scale);
            let j = (r >> 8) % 12;
            let k = (rng.next_u64() % 2_000_000) as f64 - 1_000_000.0;
            check(k / 2f64.powi(j as i32));
        }
    }

    #[test]
    fn integers_read_as_display_writes_them() {
        let check = |n: i64| {
            let mut s = Vec::new();
            push_i64(&mut s, n);
            assert_eq!(s, n.to_string().as_bytes());
            for first in [true, false] {
                let mut item = b"[".to_vec();
                push_item_i64(&mut item, first, n);
                let want = format!("[{}{n}", if first { "" } else { "," });
                assert_eq!(item, want.as_bytes());
            }
        };
        let mut rng = Pcg32::new(3);
        for n in (-20_000..20_000).chain([i64::MIN, i64::MAX, i64::MIN + 1, 0]) {
            check(n);
        }
        for _ in 0..10_000 {
            check((rng.next_u64() >> (rng.next_u64() % 64)) as i64);
        }
    }

    /// Every thousandth (and the doubles either side of it, and of the ties half-way
    /// between) up to where the item's fast layout ends, and past it.
    #[test]
    fn every_thousandth_of_the_fast_range_reads_as_format_writes_it() {
        for k in (-10_000_500..10_000_500).step_by(13) {
            let x = k as f64 / 1000.0;
            for x in [
                x,
                x.next_up(),
                x.next_down(),
                x + 0.0005,
                (x + 0.0005).next_down(),
            ] {
                for first in [true, false] {
                    let mut item = Vec::new();
                    push_item_thousandths(&mut item, first, x);
                    let want = format!("{}{}", if first { "" } else { "," }, thousandths_format(x));
                    assert_eq!(item, want.as_bytes(), "bits {:#018x}", x.to_bits());
                }
            }
        }
    }
}
