//! The controllers' floating-point type, [`Real`]: `f64` by default, `f32` with the
//! feature `f32`.
//!
//! **Why.** The Cortex-M4F that bugnav's controllers are meant for has a single-precision
//! FPU only: every `f64` operation there is a software routine of tens of instructions.
//! The default build keeps `f64`, so that the controllers compute the authors'
//! double-precision comparisons (docs/as-run.md section 2) with their exact meaning and the
//! same bits on every target; every pinned result is taken in it. The feature `f32`
//! trades that for speed and size on the microcontroller: the controllers then compute in
//! `f32`, on the FPU. Their decisions are no longer bit-identical to the default build's
//! (a comparison can fall the other way), but the study's success rates agree
//! (`bench/f32_agreement.sh`, README "On a microcontroller").
//!
//! **How.** The core names [`Real`] instead of `f64`, takes its constants from
//! [`consts`] and its functions from here, which dispatch to `libm`'s `f64` functions
//! (sines and cosines to [`crate::trig`], `libm`'s bits) in the default build and to
//! `libm`'s `f32` ones (`atan2f`, `sqrtf`, ...; sines and cosines to [`crate::trig32`])
//! under the feature. In the default build
//! every function here is the very call the core made before, so the results are the
//! same bits. What the simulator computes stays `f64` in both builds (its world is
//! [`crate::geometry::double`] and [`crate::sensors::double`]); it converts at the
//! boundary with [`from_f64`] and [`to_f64`], no-ops in the default build.
//!
//! Exact integers, bit tricks and the random streams ([`crate::rng::Pcg32`] draws `f64`;
//! [`crate::rng::Pcg32::next_real`] converts) are not affected.

#[cfg(not(feature = "f32"))]
mod imp {
    /// The controllers' float: `f64` (the default build).
    pub type Real = f64;
    /// The constants of [`Real`] (`core::f64::consts`).
    pub use core::f64::consts;

    pub use crate::trig::{cos, sin, sincos};
    pub use libm::{asin, atan, atan2, ceil, copysign, fabs, floor, fmod, hypot, log, round, sqrt};
}

#[cfg(feature = "f32")]
mod imp {
    /// The controllers' float: `f32` (the feature `f32`).
    pub type Real = f32;
    /// The constants of [`Real`] (`core::f32::consts`).
    pub use core::f32::consts;

    // Sines and cosines from the core's own single-precision method (crate::trig32):
    // `libm`'s `sinf` and `cosf` reduce in `f64` and link the large-argument reduction.
    pub use crate::trig32::{cos, sin, sincos};
    pub use libm::{
        asinf as asin, atan2f as atan2, atanf as atan, ceilf as ceil, copysignf as copysign,
        fabsf as fabs, floorf as floor, fmodf as fmod, hypotf as hypot, logf as log,
        roundf as round, sqrtf as sqrt,
    };
}

pub use imp::*;

/// Whether the controllers compute in `f32` (the feature `f32`).
pub const IS_F32: bool = cfg!(feature = "f32");

/// The largest [`Real`] below 1 (`1 - 2^-53` or `1 - 2^-24`): where a uniform draw in
/// [0, 1) rounds to 1 in `f32`, [`crate::rng::Pcg32::next_real`] gives this instead.
pub const ONE_BELOW: Real = 1.0 - Real::EPSILON / 2.0;

/// A simulator's `f64` as a [`Real`]: the identity in the default build, rounding to the
/// nearest `f32` under the feature.
#[inline]
#[allow(clippy::unnecessary_cast)] // the identity in the default build, a rounding under `f32`
pub const fn from_f64(x: f64) -> Real {
    x as Real
}

/// A [`Real`] as the simulator's `f64`: the identity in the default build, exact widening
/// under the feature.
#[inline]
#[allow(clippy::unnecessary_cast)] // the identity in the default build, a widening under `f32`
pub const fn to_f64(x: Real) -> f64 {
    x as f64
}
