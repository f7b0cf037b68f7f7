//! Rev2 of Horiuchi and Noborio (ICRA 2001; paper sections 2.2 and 2.5; docs/survey.md,
//! "Rev1 and Rev2").
//!
//! Rev2 is to Alg2 what Rev1 is to Alg1: Alg2's leave rule (the way towards the target
//! is free and the robot is closer than at the hit point) with Rev1's alternating local
//! direction and list of (hit point, side): see [`super::rev1`], whose memory, reversal
//! and unreachable verdict ([`RevCore`]) it shares.
//!
//! ```text
//!              bearing ok            hit: side by the alternation rule
//! RotateToGoal -------------> Forward -------------------------------------> WallFollowing
//!      |  ^  \___ else, wall ahead (d_hat < d_ref + 0.1): same side and H ___^ ^  |  |
//!      |  +-- leave: free towards the target, d(x) < d(H), 0.05 from H -------------+  |
//!                        TurnComp <-- |heading change| > 3.04 -- Rotate180 <-- stored point,
//!                        (one tick) ------------------------------------------> once a segment
//! back at H after a reversal: unreachable
//! ```
//!
//! The turn back to the target is Alg2's corner turn ([`CornerTurn`]). Reconstruction:
//! as [`super::rev1`] (matching, one reversal a segment, the termination). Recognition
//! failures act as in Rev1, on every match of a stored hit point ([`RevCore`]): the
//! revisit test at a hit, and the reversals and the return to H while following.
//!
//! Adaptation: "free towards the target" is the free range along the target's bearing
//! ([`free_range`], a corridor as wide as the robot) reaching the sensor's range or the
//! target, not the authors' proxy for Alg2 (the front ray of the followed side out of
//! range). That proxy fires whenever the robot turns away from a wall, wherever the
//! target is: in `examples/maps/reversal.toml` it made Rev2 leave while turning in place
//! with the target behind it, drive a loop in the open, and hit the comb again inside a
//! pocket, where the alternation and a reversal sent it round the whole arena border
//! until the time limit (docs/survey.md, "Rev1 and Rev2").

use super::BEARING_TOLERANCE;
use super::com::LEAVE_MARGIN;
pub use super::common::ReversingState as State;
use super::common::{
    CornerTurn, HitPoint, LeaveBearing, Phase, RecognitionFailures, away_from, start_as_hit_point,
    stream_seeds,
};
use super::primitives::free_range;
use super::primitives::{hit_distance, wall_ahead};
use super::rev1::RevCore;
use crate::controller::{Controller, Events, Observation, Twist};
use crate::geometry::Vec2;
use crate::real::Real;
use crate::rng::Pcg32;
use crate::sensors::{MAX_RANGE, Side};
use crate::wall_follower::{FollowerConstants, WallFollower};

/// Rev2's "the way towards the target is free": the free range along the target's
/// bearing ([`free_range`], the robot's own corridor) reaches the sensor's range, or
/// the target itself. Undefined (the target outside the wedge and off the side rays)
/// counts as not free.
pub fn toward_target_is_free(obs: &Observation) -> bool {
    free_range(&obs.scan, obs.target.bearing).is_some_and(|f| f >= MAX_RANGE.min(obs.target.range))
}

/// Rev2.
///
/// ```
/// use bugnav_core::{Controller, Observation, algorithms::rev2::Rev2};
/// use bugnav_core::wall_follower::FollowerConstants;
/// use bugnav_core::Side;
/// use bugnav_core::algorithms::common::RecognitionFailures;
/// let mut r = Rev2::new(FollowerConstants::BUGS, Side::Left, RecognitionFailures::NONE, 1);
/// r.step(&Observation::empty());
/// assert_eq!(r.state_label(), "forward");
/// ```
#[derive(Clone, Debug)]
pub struct Rev2 {
    phase: Phase<State>,
    follower: WallFollower,
    ransac: Pcg32,
    core: RevCore,
    hit: HitPoint,
    last_bearing: LeaveBearing,
    first_rotation: bool,
    events: Events,
}

impl Rev2 {
    /// Rev2 with the given follower constants, first side and recognition failures;
    /// `seed` seeds its RANSAC stream and, separately, the failures.
    pub fn new(
        params: FollowerConstants,
        first_side: Side,
        failures: RecognitionFailures,
        seed: u64,
    ) -> Self {
        let (ransac, recognition) = stream_seeds(seed);
        Rev2 {
            phase: Phase::new(State::RotateToGoal),
            follower: WallFollower::new(params),
            ransac: Pcg32::new(ransac),
            core: RevCore::new(first_side, failures, recognition),
            hit: start_as_hit_point(Vec2::ZERO, Real::INFINITY),
            last_bearing: LeaveBearing::NONE,
            first_rotation: true,
            events: Events::NONE,
        }
    }

    /// The current state.
    pub fn state(&self) -> State {
        self.phase.state
    }

    /// The side followed (or last followed).
    pub fn side(&self) -> Side {
        self.core.memory.side()
    }

    /// Alg2's turn back to the target.
    fn corner(&self) -> CornerTurn {
        CornerTurn {
            straight_ticks: 23,
            arc_radius: self.follower.params().d_ref + 0.3,
        }
    }
}

impl Controller for Rev2 {
    fn step(&mut self, obs: &Observation) -> Twist {
        let p = self.follower.params();
        self.events = Events::NONE;
        if obs.tick == 0 {
            self.hit = start_as_hit_point(obs.position, obs.target.range);
        }
        let d_hit = hit_distance(&p);
        match self.phase.state {
            State::RotateToGoal => {
                if crate::real::fabs(obs.target.bearing) < BEARING_TOLERANCE {
                    self.first_rotation = false;
                    self.phase.enter(State::Forward, obs.tick);
                } else if !self.first_rotation && wall_ahead(&obs.scan, &mut self.ransac, d_hit) {
                    self.phase.enter(State::WallFollowing, obs.tick);
                }
            }
            State::Forward => {
                if wall_ahead(&obs.scan, &mut self.ransac, d_hit) {
                    self.hit = HitPoint {
                        position: obs.position,
                        range: obs.target.range,
                    };
                    self.core.at_hit(obs.position);
                    self.events.hit = true;
                    self.phase.enter(State::WallFollowing, obs.tick);
                }
            }
            State::WallFollowing => {
                if toward_target_is_free(obs)
                    && obs.target.range < self.hit.range
                    && away_from(self.hit.position, obs.position, LEAVE_MARGIN)
                {
                    self.last_bearing = LeaveBearing::of(obs.target.bearing);
                    self.follower.restart();
                    self.events.leave = true;
                    self.phase.enter(State::RotateToGoal, obs.tick);
                } else if self
                    .core
                    .while_following(obs.position, self.hit.position, obs.heading)
                {
                    self.follower.restart();
                    self.events.reversal = true;
                    self.phase.enter(State::Rotate180, obs.tick);
                }
            }
            State::Rotate180 => {
                if self.core.turn().complete(obs.heading) {
                    self.phase.enter(State::TurnComp, obs.tick);
                }
            }
            State::TurnComp => self.phase.enter(State::WallFollowing, obs.tick),
        }
        let side = self.core.memory.side();
        match self.phase.state {
            State::RotateToGoal => {
                let elapsed = self.phase.elapsed(obs.tick);
                self.corner().twist(
                    &p,
                    side,
                    self.first_rotation,
                    self.last_bearing.bearing(),
                    elapsed,
                )
            }
            State::Forward => Twist::new(p.forward_speed, 0.0),
            State::WallFollowing => self.follower.follow(side, obs),
            State::Rotate180 | State::TurnComp => self.core.turn().twist(&p),
        }
    }

    fn state_label(&self) -> &'static str {
        self.phase.state.label(&self.follower)
    }

    fn events(&self) -> Events {
        self.events
    }

    fn unreachable(&self) -> bool {
        self.core.unreachable
    }
}
