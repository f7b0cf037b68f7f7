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

/// The most memory any behaviour's whole state may take, bytes (checked by a test that
/// prints every size). Most behaviours fit in [`STATE_BUDGET`]; the wall follower takes 72
/// bytes of it (its constants are shared, [`crate::wall_follower::FollowerConstants`]).
/// Those above it, and why (each is listed, with its size, in the test
/// `every_controller_state_fits_in_the_budget_or_is_a_known_exception`): beside the
/// follower, Alg1 and Alg2 keep [`common::HIT_POINT_CAPACITY`] hit points (128 bytes in
/// single precision, [`common::StoredPosition`]; runs of the paper's study fill all 16),
/// two random streams (32), the current hit point with its range (24) and the
/// recognition's probabilities (16), Alg1 also its M-line (16); Rev1 keeps
/// [`rev1::REV_CAPACITY`] (hit point, latch, side) triples (72 bytes with their flags and
/// indices) and its sign-change M-line test (48); WedgeBug and TangentBug-with-look-around
/// keep, while they look, the decision scan, 120 bins in millimetres and its origin (256
/// bytes alone). Fewer points, or positions or bins coarser than these, would change
/// results.
pub const MAX_STATE_BYTES: usize = 512;

/// The memory a behaviour's whole state should fit in, bytes: what a small
/// microcontroller can spare for one controller (see [`MAX_STATE_BYTES`] for those that
/// do not).
pub const STATE_BUDGET: usize = 256;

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

    /// The behaviours above [`STATE_BUDGET`], with their size on a 64-bit host (see
    /// [`MAX_STATE_BYTES`] for why): none may grow, and any other must fit.
    const OVER_BUDGET: [(&str, usize); 5] = [
        ("alg1", 328),
        ("alg2", 312),
        ("rev1", 320),
        ("tangentbug-look", 400),
        ("wedgebug", 400),
    ];

    #[test]
    fn every_controller_state_fits_in_the_budget_or_is_a_known_exception() {
        for &(name, bytes) in STATE_BYTES {
            match OVER_BUDGET.iter().find(|(n, _)| *n == name) {
                Some(&(_, known)) => {
                    assert!(bytes <= known, "{name}: {bytes} bytes, up from {known}")
                }
                None => assert!(
                    bytes <= STATE_BUDGET,
                    "{name}: {bytes} bytes, over the budget of {STATE_BUDGET}"
                ),
            }
        }
        for (name, _) in OVER_BUDGET {
            assert!(state_bytes(name).is_some(), "{name} is not a behaviour");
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
