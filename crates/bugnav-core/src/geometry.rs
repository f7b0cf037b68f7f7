//! Minimal 2-D vector maths for the controllers (no dependency, `no_std`).
//!
//! Two copies of the same code: [`Vec2`] and [`wrap_angle`] compute in the controllers'
//! [`Real`] (`f64`, or `f32` with the feature `f32`), [`double::Vec2`] and
//! [`double::wrap_angle`] always in `f64`, for the simulator's world, which stays double
//! precision whatever the controllers compute in ([`crate::real`]). In the default build the
//! two are distinct types with the same operations, so that a missing conversion at the
//! boundary is a compile error in either build. A macro writes both from one text, so
//! that they cannot drift apart.

use core::ops::{Add, Mul, Neg, Sub};

use crate::real::Real;

/// The vector type and the angle wrap for one float type `$F`, with that type's square
/// root, sine and cosine, `fabs`, `fmod`, pi and 2 pi.
macro_rules! plane {
    (
        $F:ty, sqrt: $sqrt:path, sincos: $sincos:path, fabs: $fabs:path, fmod: $fmod:path,
        pi: $pi:expr, tau: $tau:expr, vec_doc: [$(#[$vec_doc:meta])*], wrap_doc: [$(#[$wrap_doc:meta])*]
    ) => {
        /// A point or vector in the plane, metres.
        $(#[$vec_doc])*
        #[derive(Clone, Copy, Debug, Default, PartialEq)]
        pub struct Vec2 {
            /// x coordinate, m.
            pub x: $F,
            /// y coordinate, m.
            pub y: $F,
        }

        impl Vec2 {
            /// The vector (x, y).
            pub const fn new(x: $F, y: $F) -> Self {
                Self { x, y }
            }
            /// The zero vector.
            pub const ZERO: Vec2 = Vec2::new(0.0, 0.0);
            /// Unit vector at angle `a` (rad, anticlockwise from +x).
            pub fn from_angle(a: $F) -> Self {
                // `sincos` reduces the argument once and gives `cos`'s and `sin`'s bits.
                let (s, c) = $sincos(a);
                Self::new(c, s)
            }
            /// Dot product.
            pub fn dot(self, o: Vec2) -> $F {
                self.x * o.x + self.y * o.y
            }
            /// z component of the cross product.
            pub fn cross(self, o: Vec2) -> $F {
                self.x * o.y - self.y * o.x
            }
            /// Squared length.
            pub fn norm2(self) -> $F {
                self.dot(self)
            }
            /// Length.
            pub fn norm(self) -> $F {
                $sqrt(self.norm2())
            }
            /// This vector rotated by `a` radians anticlockwise.
            pub fn rotated(self, a: $F) -> Self {
                let (s, c) = $sincos(a);
                self.rotated_sc(s, c)
            }
            /// The vector rotated by the angle whose sine and cosine are `s` and `c`:
            /// [`Vec2::rotated`] for callers that turn several vectors by one angle and take its
            /// sine and cosine once (the module's `sincos` gives the same bits as `sin` and `cos`).
            pub fn rotated_sc(self, s: $F, c: $F) -> Self {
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
        impl Mul<$F> for Vec2 {
            type Output = Vec2;
            fn mul(self, k: $F) -> Vec2 {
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
        $(#[$wrap_doc])*
        ///
        pub fn wrap_angle(a: $F) -> $F {
            const PI: $F = $pi;
            const TAU: $F = $tau;
            if a > -PI && a <= PI {
                return a;
            }
            let x = a + PI;
            // `fmod` is exact, and within two turns so is a subtraction (Sterbenz's lemma:
            // `x - TAU` is exact for `x` in [TAU/2, 2 TAU]), which leaves `fmod`'s remainder
            // (under a turn, with the sign of `x`) without its bit-by-bit loop. Where the two
            // zeros differ (`x = -TAU`), `r <= 0` treats them alike.
            let mut r = if $fabs(x) < TAU {
                x
            } else if (TAU..2.0 * TAU).contains(&x) {
                x - TAU
            } else if x <= -TAU && x > -2.0 * TAU {
                x + TAU
            } else {
                $fmod(x, TAU)
            };
            if r <= 0.0 {
                r += TAU;
            }
            r - PI
        }
    };
}

plane!(
    Real, sqrt: crate::real::sqrt, sincos: crate::real::sincos, fabs: crate::real::fabs,
    fmod: crate::real::fmod, pi: crate::real::consts::PI, tau: crate::real::consts::TAU,
    vec_doc: [
        #[doc = ""]
        #[doc = "The controllers' vector, in [`Real`]."]
        #[doc = ""]
        #[doc = "```"]
        #[doc = "use bugnav_core::Vec2;"]
        #[doc = "let v = Vec2::new(3.0, 4.0);"]
        #[doc = "assert_eq!(v.norm(), 5.0);"]
        #[doc = "```"]
    ],
    wrap_doc: [
        #[doc = ""]
        #[doc = "```"]
        #[doc = "use bugnav_core::{geometry::wrap_angle, real::consts::PI};"]
        #[doc = "assert!((wrap_angle(3.5) - (3.5 - 2.0 * PI)).abs() < 1e-6);"]
        #[doc = "assert_eq!(wrap_angle(PI), PI);"]
        #[doc = "```"]
    ]
);

/// The simulator's plane: the same vector and angle wrap, always in `f64` (module
/// documentation), with the conversions to and from the controllers' [`Real`] ones.
pub mod double {
    use core::ops::{Add, Mul, Neg, Sub};

    plane!(
        f64, sqrt: libm::sqrt, sincos: crate::trig::sincos, fabs: libm::fabs, fmod: libm::fmod,
        pi: core::f64::consts::PI, tau: core::f64::consts::TAU,
        vec_doc: [
            #[doc = ""]
            #[doc = "The simulator's vector, always `f64`."]
        ],
        wrap_doc: []
    );

    impl Vec2 {
        /// This vector as the controllers' [`super::Vec2`]: the same in the default build,
        /// each coordinate rounded to the nearest `f32` under the feature `f32`.
        pub const fn to_real(self) -> super::Vec2 {
            super::Vec2::new(crate::real::from_f64(self.x), crate::real::from_f64(self.y))
        }
    }

    /// The controllers' vector in the simulator's `f64` (exact in both builds).
    impl From<super::Vec2> for Vec2 {
        fn from(v: super::Vec2) -> Self {
            Vec2::new(crate::real::to_f64(v.x), crate::real::to_f64(v.y))
        }
    }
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
            let want = wrap_angle_by_fmod(a).to_bits();
            assert_eq!(super::double::wrap_angle(a).to_bits(), want, "{a:e}");
            // The controllers' copy, where it is the same type.
            #[cfg(not(feature = "f32"))]
            assert_eq!(super::wrap_angle(a).to_bits(), want, "{a:e}");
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

    /// `rotated` by an angle is the rotation by that angle's sine and cosine taken apart
    /// (`sin` and `cos`, not the one `sincos` it calls), bit for bit, in both copies:
    /// callers that take the sine and cosine once and call `rotated_sc` turn vectors
    /// exactly as `rotated` does.
    #[test]
    fn rotated_is_the_rotation_by_sin_and_cos_taken_apart() {
        let mut rng = Pcg32::new(0x0070_7274);
        for k in 0..200_000u32 {
            let u = rng.next_f64();
            let a = match k % 3 {
                0 => (u - 0.5) * 8.0,
                1 => (u - 0.5) * 200.0,
                _ => (u - 0.5) * 1e-6,
            };
            let (x, y) = ((rng.next_f64() - 0.5) * 40.0, (rng.next_f64() - 0.5) * 40.0);
            let v = super::double::Vec2::new(x, y);
            let (s, c) = (crate::trig::sin(a), crate::trig::cos(a));
            let want = super::double::Vec2::new(c * x - s * y, s * x + c * y);
            let got = v.rotated(a);
            assert_eq!(
                (got.x.to_bits(), got.y.to_bits()),
                (want.x.to_bits(), want.y.to_bits()),
                "{a}"
            );
            let (ar, xr, yr) = (
                crate::real::from_f64(a),
                crate::real::from_f64(x),
                crate::real::from_f64(y),
            );
            let v = super::Vec2::new(xr, yr);
            let (s, c) = (crate::real::sin(ar), crate::real::cos(ar));
            let want = super::Vec2::new(c * xr - s * yr, s * xr + c * yr);
            let got = v.rotated(ar);
            assert_eq!(
                (got.x.to_bits(), got.y.to_bits()),
                (want.x.to_bits(), want.y.to_bits()),
                "{ar}"
            );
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
