//! # bugnav-env: the environments of a study
//!
//! - [`generator`]: the paper's procedural indoor environment generator (Fig. 9), seeded;
//! - [`raster`]: native maps to occupancy rasters and back;
//! - [`astar`]: the A* optimum that trajectory lengths are normalised by;
//! - [`argos`]: export of a map as an ARGoS experiment, to cross-check it there;
//! - [`load`]: reading and writing a map in any supported format, chosen by extension.
//!
//! It builds on `bugnav-sim`'s native map format and `bugnav-mapio`'s file formats, and
//! knows nothing of controllers or statistics.
#![deny(missing_docs)]

pub mod argos;
pub mod astar;
pub mod generator;
pub mod load;
pub mod raster;
