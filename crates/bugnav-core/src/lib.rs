//! # bugnav-core: the controllers, and nothing else
//!
//! This crate holds what a robot running a bug algorithm would carry on board: the
//! interface between sensors and controller ([`Observation`] in, [`Twist`] out), the
//! shared wall follower ([`wall_follower`], paper section 3.3 and appendix B) and the
//! behaviours built on it ([`algorithms`]).
//!
//! **Design decisions, and why.**
//! - `#![no_std]` and no heap: the paper's point is that bug algorithms fit a tiny robot
//!   (a 30 g drone's Cortex-M4F). The crate builds for `thumbv7em-none-eabihf`; CI checks it.
//! - It knows nothing of the simulator: it never sees the map, the true position or the
//!   target's true location. Everything a controller may use arrives in an [`Observation`];
//!   the simulator (crate `bugnav-sim`) is one producer of observations, a real robot another.
//! - All maths is `f64` through explicit [`libm`] calls, so the host simulation and a
//!   microcontroller compute bit-identical controller outputs, and so the authors' literal
//!   double-precision comparisons (docs/as-run.md section 2) keep their exact meaning.
//!   The float type is named [`real::Real`]: `f64`, or with the feature `f32` single
//!   precision, for a microcontroller whose FPU has no double ([`real`] says what changes).
//!   Sines and cosines go through [`trig`], `libm`'s bits for every angle bugnav meets
//!   without `libm`'s large-argument reduction (kilobytes of code and tables on a firmware).
//! - Randomness (the RANSAC fit, later recognition failures) comes from a seeded
//!   [`rng::Pcg32`] owned by the controller: same seed, same run.
//!
//! Units: metres, radians, ticks. Commands are in the authors' "twist units"
//! (see [`Twist`]); the simulator scales them to SI.
//!
//! ```
//! use bugnav_core::{Controller, Observation, algorithms::wf::WallFollowOnly};
//! let mut wf = WallFollowOnly::as_run(7);
//! let obs = Observation::empty();
//! let cmd = wf.step(&obs);
//! assert!(cmd.v.is_finite() && cmd.w.is_finite());
//! ```
#![no_std]
#![deny(missing_docs)]

pub mod algorithms;
pub mod controller;
pub mod geometry;
pub mod ransac;
pub mod real;
pub mod rng;
pub mod sensors;
pub mod trig;
pub mod trig32;
pub mod wall_follower;

pub use controller::{BeaconReading, Controller, Events, Observation, TargetReading, Twist};
pub use geometry::Vec2;
pub use sensors::{Range, Scan, Side};
