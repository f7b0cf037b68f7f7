//! Alg1 of Sankaranarayanan and Vidyasagar (paper section 2.2, Fig. 2d; pseudo-code
//! Alg. 4; docs/as-run.md section 3.2, `alg_1`).
//!
//! Alg1 is Bug2 with a memory of hit points: when it comes back to a hit point it has
//! stored, it reverses its local wall-following direction (a 180 degree turn), so that
//! it does not go round the same obstacle the same way twice.
//!
//! ```text
//!              bearing ok: s = left    hit: store H; at a stored hit point, reverse s
//! RotateToGoal -------------> Forward -------------------------------------------> WallFollowing
//!      ^                                                                   |    ^      |
//!      +-- leave: on the M-line (0.01 rad), closer, away from H by 0.5; ---+    |      |
//!          store H                                                              |      |
//!                        TurnComp <-- |heading change| > 3.04 -- Rotate180 <----+------+
//!                        (one tick)  -------------------------->  at a stored hit point,
//!                                                                 once per segment, away from H
//! ```
//!
//! As run: both the leave test and the recognition test run every wall-following tick,
//! the second overriding the first. The reversal itself (hit points stored on leaving,
//! a flip at a hit, a turnaround while following, recognition failures of the paper's
//! section 4.3) is Alg2's too: see [`Reversal`].
//!
//! One plain bug fixed: on the tick of a reversal at a hit, the authors' code fed the
//! old side's rays to the follower together with the new side; here the follower always
//! gets the rays of the side it follows.

use super::BEARING_TOLERANCE;
use super::com::HIT_MARGIN;
pub use super::common::ReversingState as State;
use super::common::{
    HitPoint, LeaveBearing, MLine, RecognitionFailures, Reversal, away_from, start_as_hit_point,
    stream_seeds, turn_towards, wall_nearer,
};
use crate::controller::{Controller, Events, Observation, Twist};
use crate::geometry::Vec2;
use crate::real::Real;
use crate::rng::Pcg32;
use crate::sensors::Side;
use crate::wall_follower::{FollowerConstants, WallFollower};

/// M-line tolerance, rad (the code's slope tolerance 0.02).
pub const M_LINE_TOLERANCE: Real = 0.01;
/// The leave test's "away from H" margin, m.
pub const LEAVE_MARGIN: Real = 0.5;

/// Alg1.
///
/// ```
/// use bugnav_core::{Controller, Observation, algorithms::alg1::Alg1};
/// use bugnav_core::algorithms::common::RecognitionFailures;
/// let mut a = Alg1::as_run(RecognitionFailures::NONE, 1);
/// a.step(&Observation::empty());
/// assert_eq!(a.state_label(), "forward");
/// ```
#[derive(Clone, Debug)]
pub struct Alg1 {
    /// The state: no timer beside it (the code's `t0`), which Alg1 never reads (Alg2
    /// does, for its corner turn).
    state: State,
    follower: WallFollower,
    ransac: Pcg32,
    reversal: Reversal,
    m_line: MLine,
    hit: HitPoint,
    last_bearing: LeaveBearing,
    events: Events,
}

impl Alg1 {
    /// Alg1 as run, with the given recognition failures.
    pub fn as_run(failures: RecognitionFailures, seed: u64) -> Self {
        Self::new(FollowerConstants::BUGS, failures, seed)
    }

    /// Alg1 with the given follower constants and recognition failures; `seed` seeds
    /// its RANSAC and recognition streams.
    pub fn new(params: FollowerConstants, failures: RecognitionFailures, seed: u64) -> Self {
        let (ransac, recognition) = stream_seeds(seed);
        Alg1 {
            state: State::RotateToGoal,
            follower: WallFollower::new(params),
            ransac: Pcg32::new(ransac),
            reversal: Reversal::new(failures, recognition),
            m_line: MLine::new(Vec2::new(1.0, 0.0)),
            hit: start_as_hit_point(Vec2::ZERO, Real::INFINITY),
            last_bearing: LeaveBearing::NONE,
            events: Events::NONE,
        }
    }

    /// The current state.
    pub fn state(&self) -> State {
        self.state
    }

    /// The side of the wall being followed (the local direction).
    pub fn side(&self) -> Side {
        self.reversal.side()
    }
}

impl Controller for Alg1 {
    fn step(&mut self, obs: &Observation) -> Twist {
        let p = self.follower.params();
        self.events = Events::NONE;
        if obs.tick == 0 {
            self.m_line = MLine::new(obs.target.rel);
            self.hit = start_as_hit_point(obs.position, obs.target.range);
        }
        match self.state {
            State::RotateToGoal => {
                if crate::real::fabs(obs.target.bearing) < BEARING_TOLERANCE {
                    self.reversal.new_segment();
                    self.state = State::Forward;
                }
            }
            State::Forward => {
                if wall_nearer(&obs.scan, &mut self.ransac, p.d_ref + HIT_MARGIN) {
                    self.hit = HitPoint {
                        position: obs.position,
                        range: obs.target.range,
                    };
                    self.events.hit = true;
                    self.events.reversal = self.reversal.at_hit(obs.position);
                    self.state = State::WallFollowing;
                }
            }
            State::WallFollowing => {
                if self.m_line.contains(obs.target.rel, M_LINE_TOLERANCE)
                    && obs.target.range < self.hit.range
                    && away_from(self.hit.position, obs.position, LEAVE_MARGIN)
                {
                    self.last_bearing = LeaveBearing::of(obs.target.bearing);
                    self.follower.restart();
                    self.reversal.remember(self.hit.position);
                    self.events.leave = true;
                    self.state = State::RotateToGoal;
                }
                if self
                    .reversal
                    .while_following(obs.position, self.hit.position, obs.heading)
                {
                    self.follower.restart();
                    self.events.reversal = true;
                    self.state = State::Rotate180;
                }
            }
            State::Rotate180 => {
                if self.reversal.turn_complete(obs.heading) {
                    self.state = State::TurnComp;
                }
            }
            State::TurnComp => self.state = State::WallFollowing,
        }
        let side = self.reversal.side();
        match self.state {
            State::RotateToGoal => turn_towards(&p, self.last_bearing.bearing()),
            State::Forward => Twist::new(p.forward_speed, 0.0),
            State::WallFollowing => self.follower.follow(side, obs),
            State::Rotate180 | State::TurnComp => self.reversal.turn(&p),
        }
    }

    fn state_label(&self) -> &'static str {
        self.state.label(&self.follower)
    }

    fn events(&self) -> Events {
        self.events
    }
}
