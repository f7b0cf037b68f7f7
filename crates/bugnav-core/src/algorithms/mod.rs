//! The behaviours, one file each, named as the paper names them.
//!
//! Every behaviour is a [`crate::Controller`]: a state machine (a Rust enum, matched
//! exhaustively) over the shared [`crate::wall_follower`].
//!
//! | file | behaviour | paper |
//! |---|---|---|
//! | [`wf`] | wall following only | section 3.3, Fig. 11a; reference 3.2 |

pub mod wf;

/// Rotation towards the goal ends when the bearing is within this, rad (reference 3.1).
pub const BEARING_TOLERANCE: f64 = 0.05;
