//! The behaviours, one file each, named as the paper names them.
//!
//! Every behaviour is a [`crate::Controller`]: a state machine (a Rust enum, matched
//! exhaustively) over the shared [`crate::wall_follower`].
//!
//! | file | behaviour | paper |
//! |---|---|---|
//! | [`wf`] | wall following only | section 3.3, Fig. 11a; as-run 3.2 |
//! | [`com`] | Com, the "common sense" algorithm | section 2.2, Alg. 1 |
//! | [`com1`] | Com1 (Class1; the authors' `i_bug`) | section 2.2, Alg. 2 |
//! | [`bug2`] | Bug2 | section 2.2, Alg. 3 |
//! | [`alg1`] | Alg1 | section 2.2, Alg. 4 |
//! | [`alg2`] | Alg2 | section 2.2, Alg. 5 |
//! | [`bug1`] | Bug1 (Lumelsky & Stepanov), original semantics | docs/survey.md, "Bug1" |
//! | [`bug2_original`] | Bug2 with Lumelsky's semantics | docs/survey.md, "Bug2, original semantics" |
//! | [`distbug`] | DistBug (Kamon & Rivlin), basic | docs/survey.md, "DistBug" |
//! | [`rev1`] | Rev1 (Horiuchi and Noborio) | section 2.2; docs/survey.md |
//! | [`rev2`] | Rev2 (Horiuchi and Noborio) | section 2.2; docs/survey.md |
//! | [`pledge`] | the Pledge algorithm | section 2.1; docs/survey.md |
//! | [`random_walk`] | the random walker | section 2.1; docs/survey.md |
//! | [`ibug`] | IBug, the intensity bug (Taylor and LaValle) | section 2.4; docs/survey.md |
//! | [`sgba`] | SGBA, single robot, bearing mode | docs/survey.md, "SGBA" |
//! | [`tangentbug`] | TangentBug (Kamon, Rivlin and Rimon), omnidirectional | docs/survey.md, "TangentBug" |
//! | [`tangentbug_look`] | TangentBug on the wedge robot, with look-around | docs/survey.md, "TangentBug" |
//! | [`wedgebug`] | WedgeBug (Laubach and Burdick) [R] | docs/survey.md, "WedgeBug" |
//! | [`insertbug`] | InsertBug (Xu and Tang) [R] | docs/survey.md, "InsertBug" |
//! | [`visbug21`] | VisBug-21 (Lumelsky and Skewis), omnidirectional | docs/survey.md, "VisBug-21" |
//! | [`randombug`] | RandomBug (Xu) [R], omnidirectional | docs/survey.md, "RandomBug" |
//! | [`cautiousbug`] | CautiousBug (Magid and Rivlin) [R] | docs/survey.md, "CautiousBug" |
//! | [`fuzzybug`] | FuzzyBug (Lee, Adams and Ryoo) [R] | docs/survey.md, "FuzzyBug" |
//!
//! [`behaviour`] builds every one of them by name, in one place (the simulator's registry,
//! the C interface and the firmware all construct them there).
//!
//! [`common`] holds what they share, written once; [`primitives`] and [`range`] the
//! survey's building blocks.

use crate::real::Real;

pub mod alg1;
pub mod alg2;
pub mod behaviour;
pub mod bug1;
pub mod bug2;
pub mod bug2_original;
pub mod cautiousbug;
pub mod com;
pub mod com1;
pub mod common;
pub mod distbug;
pub mod fuzzybug;
pub mod ibug;
pub mod insertbug;
pub mod pledge;
pub mod primitives;
pub mod random_walk;
pub mod randombug;
pub mod range;
pub mod rev1;
pub mod rev2;
pub mod sgba;
pub mod tangentbug;
pub mod tangentbug_look;
pub mod visbug21;
pub mod wedgebug;
pub mod wf;

/// Rotation towards the goal ends when the bearing is within this, rad (as-run 3.1).
pub const BEARING_TOLERANCE: Real = 0.05;

/// The memory a behaviour's whole state fits in, bytes: what a small microcontroller can
/// spare for one controller. Every behaviour fits (a test prints every size and checks
/// it); the wall follower takes 72 bytes of it (its constants are shared,
/// [`crate::wall_follower::FollowerConstants`]).
///
/// The largest five, and how they fit:
///
/// - Alg1 (256) and Alg2 (248) keep, beside the follower, [`common::HIT_POINT_CAPACITY`]
///   hit points in 16-bit fixed point ([`common::CompactPosition`], 64 bytes: in single
///   precision they took 128, and runs of the paper's study fill all 16), two random
///   streams (32), the current hit point with its range (24) and the recognition's
///   probabilities (16); Alg1 also its M-line (16), and no timer (it never reads one).
/// - Rev1 (256) keeps [`rev1::REV_CAPACITY`] (hit point, latch, side) triples (38 bytes,
///   the points in fixed point), its sign-change M-line test (48), and its current hit
///   point and leave point in single precision.
/// - WedgeBug and TangentBug-with-look-around (256 each) keep, while they look, the
///   decision scan ([`range::DecisionScan`]: 120 bins of 10 bits in steps of 2 mm, and
///   its origin, 168 bytes), and the wall follower only while they follow a boundary,
///   in the same bytes.
///
/// The fixed-point hit points and the 2 mm bins change results, rarely (README, "Memory");
/// the other savings change none.
pub const STATE_BUDGET: usize = 256;

/// The most memory any behaviour's whole state may take, bytes: [`STATE_BUDGET`], which
/// every behaviour now fits.
pub const MAX_STATE_BYTES: usize = STATE_BUDGET;

/// The size of each behaviour's whole state, bytes, by registered name: the memory it
/// needs on a robot (`bugnav algos` prints it; a test keeps it under
/// [`MAX_STATE_BYTES`], and the simulator's registry test checks that every registered
/// behaviour is listed).
///
/// ```
/// let (name, bytes) = bugnav_core::algorithms::STATE_BYTES[0];
/// assert_eq!(name, "wf");
/// assert!(bytes > 0 && bytes <= bugnav_core::algorithms::MAX_STATE_BYTES);
/// ```
pub const STATE_BYTES: &[(&str, usize)] = {
    use core::mem::size_of;
    &[
        ("wf", size_of::<wf::WallFollowOnly>()),
        ("com", size_of::<com::Com>()),
        ("com1", size_of::<com::Com>()),
        ("bug2", size_of::<bug2::Bug2>()),
        ("alg1", size_of::<alg1::Alg1>()),
        ("alg2", size_of::<alg2::Alg2>()),
        ("bug1", size_of::<bug1::Bug1>()),
        ("bug2-original", size_of::<bug2_original::Bug2Original>()),
        ("distbug", size_of::<distbug::DistBug>()),
        ("rev1", size_of::<rev1::Rev1>()),
        ("rev2", size_of::<rev2::Rev2>()),
        ("pledge", size_of::<pledge::Pledge>()),
        ("random-walk", size_of::<random_walk::RandomWalk>()),
        ("ibug", size_of::<ibug::IBug>()),
        ("sgba", size_of::<sgba::Sgba>()),
        ("tangentbug", size_of::<tangentbug::TangentBug>()),
        ("tangentbug-look", size_of::<wedgebug::WedgeBug>()),
        ("wedgebug", size_of::<wedgebug::WedgeBug>()),
        ("insertbug", size_of::<tangentbug::TangentBug>()),
        ("visbug21", size_of::<visbug21::VisBug21>()),
        ("randombug", size_of::<randombug::RandomBug>()),
        ("cautiousbug", size_of::<cautiousbug::CautiousBug>()),
        ("fuzzybug", size_of::<fuzzybug::FuzzyBug>()),
    ]
};

/// The state size of a registered behaviour, bytes (see [`STATE_BYTES`]).
pub fn state_bytes(name: &str) -> Option<usize> {
    STATE_BYTES
        .iter()
        .find(|(n, _)| *n == name)
        .map(|(_, b)| *b)
}

#[cfg(test)]
mod tests {
    extern crate std;
    use super::*;
    use core::mem::size_of;

    #[test]
    fn every_controller_state_fits_in_max_state_bytes() {
        let parts = [
            (
                "(wall follower)",
                size_of::<crate::wall_follower::WallFollower>(),
            ),
            (
                "(hit-point list)",
                size_of::<common::HitPointList<{ common::HIT_POINT_CAPACITY }>>(),
            ),
        ];
        for &(name, bytes) in STATE_BYTES.iter().chain(&parts) {
            std::println!("size_of {name:<18} {bytes:>4} bytes");
            assert!(bytes <= MAX_STATE_BYTES, "{name}: {bytes} bytes");
        }
    }

    #[test]
    fn every_controller_state_fits_in_the_budget() {
        for &(name, bytes) in STATE_BYTES {
            assert!(
                bytes <= STATE_BUDGET,
                "{name}: {bytes} bytes, over the budget of {STATE_BUDGET}"
            );
        }
        let parts = [
            size_of::<crate::wall_follower::WallFollower>(),
            size_of::<common::HitPointList<{ common::HIT_POINT_CAPACITY }>>(),
            size_of::<rev1::RevMemory>(),
            size_of::<range::DecisionScan>(),
        ];
        assert!(parts[0] <= 72, "the wall follower: {} bytes", parts[0]);
        std::println!("follower, hit points, Rev memory, decision scan: {parts:?} bytes");
    }
}
