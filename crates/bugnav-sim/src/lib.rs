//! # bugnav-sim: the 2-D world the controllers are tested in
//!
//! A kinematic simulation of the paper's set-up (section 3.2; docs/as-run.md section 1): a
//! FootBot-sized disc with differential drive, 24 single-beam range sensors, dead
//! reckoning, and walls that block it. It is built to be *exact* (geometric ray casts and
//! swept-disc collisions, no time-step tunnelling, never an overlap) and *fast* (a
//! uniform grid limits every query to nearby walls; no allocation per tick), and it is
//! deterministic: no clock, no global state, no threads inside an episode.
//!
//! Layout, from the ground up:
//! - [`geometry`]: segments, discs, rays and the exact queries on them;
//! - [`map`]: the native TOML map format and its validation;
//! - [`world`]: a map compiled into segments with the grid;
//! - [`robot`], [`sensors`], [`odometry`]: the robot's body, range ring and dead reckoning;
//!   [`batch`]: the rays of a scan cast in SIMD batches;
//! - [`episode`]: the control loop of one run;
//! - [`registry`]: the behaviours known by name; [`seeds`]: seed derivation;
//! - [`trig`]: the heading's sine and cosine, once a tick.
//!
//! It deliberately knows nothing of statistics, studies or pictures.
//!
//! ```
//! use bugnav_sim::{Map, World, episode::{run_episode, EpisodeConfig}, registry};
//! let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../examples/maps/room_box.toml");
//! let world = World::new(Map::load(path).unwrap());
//! let mut wf = registry::find("wf").unwrap().build(&registry::ControllerParams::default());
//! let result = run_episode(&world, wf.as_mut(), &EpisodeConfig { time_limit: 5.0, ..Default::default() });
//! assert_eq!(result.ticks, 50);
//! ```
#![deny(missing_docs)]

pub mod batch;
pub mod episode;
pub mod geometry;
pub mod idealised;
pub mod map;
pub mod noise;
pub mod odometry;
pub mod registry;
pub mod robot;
pub mod seeds;
pub mod sensors;
pub mod trig;
pub mod world;

pub use map::{Map, MapError};
pub use world::World;
