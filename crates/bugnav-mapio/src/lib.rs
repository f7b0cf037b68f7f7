//! # bugnav-mapio: map files in and out
//!
//! Occupancy rasters ([`grid::Grid`]) and the file formats robotics labs keep maps in:
//! plain images (PNG, PGM) with the resolution, origin and axis convention given by the
//! caller (or by bugnav's own PNG metadata), and ROS map_server maps (a YAML file naming
//! a PGM or PNG image).
//!
//! Design: readers never panic, whatever the bytes; every problem is an
//! [`error::EnvError`] of one line that names the file. This crate knows nothing of
//! bugnav's native map format, the simulator or the generator: it turns files into
//! rasters and back.
#![deny(missing_docs)]

pub mod error;
pub mod fileio;
pub mod grid;
pub mod image;
pub mod mapserver;
pub mod options;

pub use error::EnvError;
pub use grid::{Cell, Grid};
pub use image::{write_atomic, write_synced};
pub use options::{Axes, Endpoints, ImageOptions, WallColor};
