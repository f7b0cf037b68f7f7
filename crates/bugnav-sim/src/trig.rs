//! The heading's sine and cosine, taken once a tick rather than four times.
//!
//! A tick asks for the same heading's trigonometry several times: the range scan turns
//! its rays by the heading, the episode turns the target into the robot's frame by minus
//! the heading, and the robot's motion needs the heading before and after the tick's
//! turn (paper section 3.2: the arc of a differential drive), whose second is the next
//! tick's heading. [`TrigMemo`] keeps the last two angles' `sincos` and gives them back
//! for the same angle, bit for bit; nothing else changes.
//!
//! The sines are the controllers' own, [`bugnav_core::trig`], as everywhere in the
//! simulator (the core's `Vec2::from_angle` and `rotated` take them too, so the scans
//! turned either way agree for any heading): `libm`'s bits for every angle below
//! 2^20 pi/2, without its large-argument reduction.

use bugnav_core::trig;

/// The [`trig::sincos`] of the last two angles asked for, matched by their bits.
///
/// ```
/// use bugnav_sim::trig::TrigMemo;
/// let mut memo = TrigMemo::default();
/// assert_eq!(memo.sincos(0.3), libm::sincos(0.3));
/// assert_eq!(memo.sincos(0.3), bugnav_core::trig::sincos(0.3)); // from the memo
/// // The angle's negative has the negated sine and the same cosine, bit for bit.
/// let (s, c) = memo.sincos_of_negative(0.3);
/// assert_eq!((s.to_bits(), c.to_bits()), {
///     let (s, c) = bugnav_core::trig::sincos(-0.3);
///     (s.to_bits(), c.to_bits())
/// });
/// ```
#[derive(Clone, Copy, Debug, Default)]
pub struct TrigMemo {
    /// The angles' bits and their sine and cosine; `None` until asked.
    slots: [Option<(u64, (f64, f64))>; 2],
    /// The slot the next new angle goes to.
    next: usize,
}

impl TrigMemo {
    /// `trig::sincos(x)`: from the memo if `x` (its bits) is one of the last two asked.
    #[inline]
    pub fn sincos(&mut self, x: f64) -> (f64, f64) {
        let bits = x.to_bits();
        for (key, sc) in self.slots.iter().flatten() {
            if *key == bits {
                return *sc;
            }
        }
        let sc = trig::sincos(x);
        self.slots[self.next] = Some((bits, sc));
        self.next ^= 1;
        sc
    }

    /// `trig::sincos(-x)`, from `x`'s: the sine is odd and the cosine even to the bit
    /// for every finite angle (the argument reduction is symmetric, the fallback's `fmod`
    /// too; a test checks a million angles); a NaN or an infinity is passed on as it is.
    #[inline]
    pub fn sincos_of_negative(&mut self, x: f64) -> (f64, f64) {
        if !x.is_finite() {
            // NaN's signs do not follow the identity: the negative's own.
            return trig::sincos(-x);
        }
        let (s, c) = self.sincos(x);
        (-s, c)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_memo_gives_trig_s_bits_and_its_negative_is_trig_s_too() {
        let mut memo = TrigMemo::default();
        let mut state = 0x9e37_79b9_7f4a_7c15u64;
        let mut next = || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            state
        };
        let bits = |(s, c): (f64, f64)| (s.to_bits(), c.to_bits());
        for k in 0..1_000_000u64 {
            // Headings over (-4 pi, 4 pi), multiples of pi/4 and their neighbours, and
            // now and then any finite angle at all.
            let x = match k % 4 {
                0 | 1 => (next() as f64 / u64::MAX as f64 - 0.5) * 8.0 * std::f64::consts::PI,
                2 => {
                    let q = (next() % 33) as f64 - 16.0;
                    let x = q * std::f64::consts::FRAC_PI_4;
                    f64::from_bits(x.to_bits().wrapping_add(next() % 5).wrapping_sub(2))
                }
                _ => f64::from_bits(next() & !(0x7ffu64 << 52) | ((next() % 0x7ff) << 52)),
            };
            if !x.is_finite() {
                // The neighbours of 0 below it are NaNs: the negative is trig's own.
                assert_eq!(
                    bits(memo.sincos_of_negative(x)),
                    bits(trig::sincos(-x)),
                    "-{x:e}"
                );
                continue;
            }
            assert_eq!(bits(memo.sincos(x)), bits(trig::sincos(x)), "{x:e}");
            assert_eq!(bits(memo.sincos(x)), bits(trig::sincos(x)), "{x:e} again");
            assert_eq!(
                bits(memo.sincos_of_negative(x)),
                bits(trig::sincos(-x)),
                "-{x:e}"
            );
        }
    }

    #[test]
    fn it_keeps_two_angles() {
        let mut memo = TrigMemo::default();
        memo.sincos(1.0);
        memo.sincos(2.0);
        assert!(
            memo.slots
                .iter()
                .flatten()
                .any(|(k, _)| *k == 1f64.to_bits())
        );
        memo.sincos(3.0);
        assert!(
            !memo
                .slots
                .iter()
                .flatten()
                .any(|(k, _)| *k == 1f64.to_bits())
        );
        assert_eq!(memo.sincos(2.0), trig::sincos(2.0));
    }
}
