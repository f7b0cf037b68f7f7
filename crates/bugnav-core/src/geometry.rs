//! Minimal 2-D vector maths for the controllers (no dependency, `no_std`).

use core::ops::{Add, Mul, Neg, Sub};

/// A point or vector in the plane, metres.
///
/// ```
/// use bugnav_core::Vec2;
/// let v = Vec2::new(3.0, 4.0);
/// assert_eq!(v.norm(), 5.0);
/// ```
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Vec2 {
    /// x coordinate, m.
    pub x: f64,
    /// y coordinate, m.
    pub y: f64,
}

impl Vec2 {
    /// The vector (x, y).
    pub const fn new(x: f64, y: f64) -> Self {
        Self { x, y }
    }
    /// The zero vector.
    pub const ZERO: Vec2 = Vec2::new(0.0, 0.0);
    /// Unit vector at angle `a` (rad, anticlockwise from +x).
    pub fn from_angle(a: f64) -> Self {
        // `sincos` reduces the argument once and gives `cos`'s and `sin`'s bits.
        let (s, c) = crate::trig::sincos(a);
        Self::new(c, s)
    }
    /// Dot product.
    pub fn dot(self, o: Vec2) -> f64 {
        self.x * o.x + self.y * o.y
    }
    /// z component of the cross product.
    pub fn cross(self, o: Vec2) -> f64 {
        self.x * o.y - self.y * o.x
    }
    /// Squared length.
    pub fn norm2(self) -> f64 {
        self.dot(self)
    }
    /// Length.
    pub fn norm(self) -> f64 {
        libm::sqrt(self.norm2())
    }
    /// This vector rotated by `a` radians anticlockwise.
    pub fn rotated(self, a: f64) -> Self {
        let (s, c) = crate::trig::sincos(a);
        self.rotated_sc(s, c)
    }
    /// The vector rotated by the angle whose sine and cosine are `s` and `c`:
    /// [`Vec2::rotated`] for callers that turn several vectors by one angle and take its
    /// sine and cosine once ([`crate::trig::sincos`] gives the same bits as `sin` and `cos`).
    ///
    /// ```
    /// use bugnav_core::geometry::Vec2;
    /// let (s, c) = bugnav_core::trig::sincos(0.3);
    /// assert_eq!(Vec2::new(1.0, 2.0).rotated_sc(s, c), Vec2::new(1.0, 2.0).rotated(0.3));
    /// ```
    pub fn rotated_sc(self, s: f64, c: f64) -> Self {
        Self::new(c * self.x - s * self.y, s * self.x + c * self.y)
    }
    /// The vector turned 90 degrees anticlockwise.
    pub fn perp(self) -> Self {
        Self::new(-self.y, self.x)
    }
    /// True when both coordinates are finite.
    pub fn is_finite(self) -> bool {
        self.x.is_finite() && self.y.is_finite()
    }
}

impl Add for Vec2 {
    type Output = Vec2;
    fn add(self, o: Vec2) -> Vec2 {
        Vec2::new(self.x + o.x, self.y + o.y)
    }
}
impl Sub for Vec2 {
    type Output = Vec2;
    fn sub(self, o: Vec2) -> Vec2 {
        Vec2::new(self.x - o.x, self.y - o.y)
    }
}
impl Mul<f64> for Vec2 {
    type Output = Vec2;
    fn mul(self, k: f64) -> Vec2 {
        Vec2::new(self.x * k, self.y * k)
    }
}
impl Neg for Vec2 {
    type Output = Vec2;
    fn neg(self) -> Vec2 {
        Vec2::new(-self.x, -self.y)
    }
}

/// Wraps an angle to (-pi, pi], the convention of the ARGoS positioning sensor
/// (docs/as-run.md section 1.2, item 4).
///
/// ```
/// use bugnav_core::geometry::wrap_angle;
/// assert!((wrap_angle(3.5) - (3.5 - 2.0 * core::f64::consts::PI)).abs() < 1e-12);
/// assert_eq!(wrap_angle(core::f64::consts::PI), core::f64::consts::PI);
/// ```
pub fn wrap_angle(a: f64) -> f64 {
    use core::f64::consts::{PI, TAU};
    if a > -PI && a <= PI {
        return a;
    }
    let x = a + PI;
    // `fmod` is exact, and within two turns so is a subtraction (Sterbenz's lemma:
    // `x - TAU` is exact for `x` in [TAU/2, 2 TAU]), which leaves `fmod`'s remainder
    // (under a turn, with the sign of `x`) without its bit-by-bit loop. Where the two
    // zeros differ (`x = -TAU`), `r <= 0` treats them alike.
    let mut r = if libm::fabs(x) < TAU {
        x
    } else if (TAU..2.0 * TAU).contains(&x) {
        x - TAU
    } else if x <= -TAU && x > -2.0 * TAU {
        x + TAU
    } else {
        libm::fmod(x, TAU)
    };
    if r <= 0.0 {
        r += TAU;
    }
    r - PI
}

#[cfg(test)]
mod tests {
    use crate::rng::Pcg32;

    /// `wrap_angle` as it was written first, all through `fmod`.
    fn wrap_angle_by_fmod(a: f64) -> f64 {
        use core::f64::consts::PI;
        if a > -PI && a <= PI {
            return a;
        }
        let mut r = libm::fmod(a + PI, 2.0 * PI);
        if r <= 0.0 {
            r += 2.0 * PI;
        }
        r - PI
    }

    #[test]
    fn wrap_angle_is_the_fmod_reduction_bit_for_bit() {
        use core::f64::consts::{PI, TAU};
        let mut rng = Pcg32::new(41);
        let check = |a: f64| {
            assert_eq!(
                super::wrap_angle(a).to_bits(),
                wrap_angle_by_fmod(a).to_bits(),
                "{a:e}"
            );
        };
        for _ in 0..400_000 {
            check((rng.next_f64() - 0.5) * 8.0 * TAU);
            check((rng.next_f64() - 0.5) * 1e6);
        }
        // Each edge of the fast paths, and its neighbours.
        for edge in [
            PI,
            3.0 * PI,
            5.0 * PI,
            -3.0 * PI,
            -5.0 * PI,
            TAU - PI,
            -TAU - PI,
        ] {
            for k in -4i64..=4 {
                check(f64::from_bits((edge.to_bits() as i64 + k) as u64));
            }
        }
        for a in [f64::INFINITY, f64::NEG_INFINITY, 1e300, -1e300] {
            check(a);
        }
    }

    /// The simulator takes sines and cosines through `libm::sincos` where both are
    /// needed: it must give `libm::sin`'s and `libm::cos`'s bits, or every trajectory
    /// would move (the controllers' `trig::sincos` is checked against all three in
    /// `trig`'s tests).
    #[test]
    #[allow(clippy::disallowed_methods)] // libm is what is tested
    fn sincos_gives_sin_s_and_cos_s_bits() {
        let mut rng = Pcg32::new(12);
        for k in 0..300_000u32 {
            let u = rng.next_f64();
            let x = match k % 3 {
                0 => (u - 0.5) * 8.0,
                1 => (u - 0.5) * 2e4,
                _ => f64::from_bits((u64::from(rng.next_u32()) << 32) | u64::from(rng.next_u32())),
            };
            if x.is_nan() {
                continue;
            }
            let (s, c) = libm::sincos(x);
            assert_eq!(s.to_bits(), libm::sin(x).to_bits(), "sin {x:e}");
            assert_eq!(c.to_bits(), libm::cos(x).to_bits(), "cos {x:e}");
        }
    }
}
