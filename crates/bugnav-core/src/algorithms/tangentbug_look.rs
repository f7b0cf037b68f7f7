//! TangentBug on the paper's wedge robot, with a look-around at each decision
//! (docs/survey.md, "TangentBug" and "Look-around").
//!
//! [ADAPT] TangentBug assumes a sensor that sees all round. The wedge robot gets that view
//! only by stopping and turning once in place (P10), merging each tick's wedge into a
//! ring of 120 bins; it does so before every motion-to-goal decision: at the start,
//! when something appears within 2 m on the way to T, on reaching a node's waypoint, and
//! after each leave. Between decisions, and while following a boundary, it sees only
//! the wedge. It is [`super::wedgebug`]'s engine with [`Looking::Full`]: the same node
//! choice and boundary following, but a whole turn where WedgeBug turns only as far as
//! the decision needs. Slower than TangentBug on the ring robot by the turns.

use super::wedgebug::{Looking, WedgeBug};
use crate::wall_follower::FollowerConstants;

/// TangentBug with look-around.
///
/// ```
/// use bugnav_core::{Controller, Observation, algorithms::tangentbug_look};
/// let mut b = tangentbug_look::new(FollowerConstants::BUGS, 1);
/// # use bugnav_core::wall_follower::FollowerConstants;
/// b.step(&Observation::empty());
/// assert_eq!(b.state_label(), "scanning"); // looks all round first
/// ```
pub fn new(params: FollowerConstants, seed: u64) -> WedgeBug {
    WedgeBug::new(params, Looking::Full, seed)
}
