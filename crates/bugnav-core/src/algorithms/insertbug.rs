//! InsertBug of Xu and Tang (2013): TangentBug with a safety margin, navigating by
//! waypoints inserted at a safe distance from the obstacles it sees (docs/survey.md,
//! "InsertBug").
//!
//! [R] Only the idea is published in what we could read. Each node `O` of TangentBug's
//! local tangent graph is replaced by the waypoint `W(O) = O + d_s n`, `n` the unit vector
//! square to the ray that saw `O`, on the free side, `d_s` = [`SAFETY_MARGIN`]; the robot
//! steers straight at the waypoint of least `d(x, W) + d(W, T)`, re-planning every tick
//! (so on arrival and whenever a better waypoint appears). Boundary following and the
//! leave and loop tests are TangentBug's ([`super::tangentbug`]). Runs on the
//! omnidirectional robot.

use super::range::Waypoints;
use super::tangentbug::TangentBug;
use crate::real::Real;
use crate::wall_follower::FollowerConstants;

/// The safety margin `d_s`: the wall follower's `d_ref`, m.
pub const SAFETY_MARGIN: Real = 0.4;

/// InsertBug.
///
/// ```
/// use bugnav_core::{Controller, Observation, sensors::Range, algorithms::insertbug};
/// use bugnav_core::wall_follower::FollowerConstants;
/// let ring = [Range::OutOfRange; 120];
/// let mut b = insertbug::new(FollowerConstants::BUGS, 1);
/// assert!(b.step(&Observation { ring: &ring, ..Observation::empty() }).v > 0.0);
/// ```
pub fn new(params: FollowerConstants, seed: u64) -> TangentBug {
    TangentBug::with_waypoints(
        params,
        Waypoints::Inserted {
            margin: SAFETY_MARGIN,
        },
        seed,
    )
}
