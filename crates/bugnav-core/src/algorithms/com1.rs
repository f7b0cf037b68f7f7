//! Com1 (Class1) of Sankaranarayanan and Vidyasagar (paper section 2.2, Fig. 2d;
//! pseudo-code Alg. 2; docs/as-run.md section 3.2). The authors' controller for it is
//! `i_bug`, which the paper's figures label Com1 (as-run 10.12).
//!
//! Com1 is Com with one memory: the distance from its last hit point to the target,
//! `d(H, T)`. It leaves an obstacle only where the way is free **and** it is closer to
//! the target than at the hit, which rules out Com's endless circling. Its state machine
//! is Com's ([`super::com`]), with that extra condition and its own corner constants
//! (straight 20 ticks, arc of d_ref + 0.4):
//!
//! ```text
//! WallFollowing --(way towards T free) and d(x, T) < d(H, T), away from H--> RotateToGoal
//! ```
//!
//! On re-entering wall following from RotateToGoal (a wall seen while turning), `d(H, T)`
//! is kept from the earlier hit, as in the code.

use super::com::{Com, Variant};
use crate::wall_follower::FollowerConstants;

/// Com1 as run: left-hand wall following with the bugs' constants; `seed` seeds RANSAC.
///
/// ```
/// use bugnav_core::{Controller, Observation};
/// let mut c = bugnav_core::algorithms::com1::as_run(1);
/// c.step(&Observation::empty());
/// assert_eq!(c.state_label(), "forward");
/// ```
pub fn as_run(seed: u64) -> Com {
    Com::new(Variant::Com1, FollowerConstants::BUGS, seed)
}
