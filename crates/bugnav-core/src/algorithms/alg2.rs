//! Alg2 of Sankaranarayanan and Vidyasagar (paper section 2.2; pseudo-code Alg. 5;
//! docs/as-run.md section 3.2, `alg_2`).
//!
//! Alg2 is Com1 with a memory of hit points, as Alg1 is Bug2 with one: it leaves where
//! the way to the target is free and it is closer than at the hit, and reverses its
//! local direction when it comes back to a stored hit point.
//!
//! ```text
//!              bearing ok: s = left     hit: store H, d(H, T); at a stored hit point, reverse s
//! RotateToGoal -------------> Forward -------------------------------------------> WallFollowing
//!      |  ^  \_____ else, wall ahead (d_hat < d_ref + 0.1) _____________________^ ^   |  |
//!      |  +-- leave: way towards T free, d(x, T) < d(H, T), away from H by 0.05; ---+---+  |
//!      |      store H                                                              |      |
//!                          TurnComp <-- |heading change| > 3.04 -- Rotate180 <------+------+
//!                          (one tick) ------------------------->   at a stored hit point,
//!                                                                   once per segment, away from H
//! ```
//!
//! As run: in wall following the recognition test runs first and the leave test second
//! (which can override it), the leave test reading the front ray of the side followed at
//! the start of the tick; the turn back to the target is Com's corner logic with an arc
//! of d_ref + 0.3. The reversal machinery is Alg1's: see [`Reversal`].

use super::BEARING_TOLERANCE;
use super::com::{HIT_MARGIN, LEAVE_MARGIN};
pub use super::common::ReversingState as State;
use super::common::{
    CornerTurn, HitPoint, LeaveBearing, Phase, RecognitionFailures, Reversal, away_from,
    start_as_hit_point, stream_seeds, wall_nearer,
};
use crate::controller::{Controller, Events, Observation, Twist};
use crate::geometry::Vec2;
use crate::real::Real;
use crate::rng::Pcg32;
use crate::sensors::{MAX_RANGE, Side};
use crate::wall_follower::{FollowerConstants, WallFollower};

/// Alg2.
///
/// ```
/// use bugnav_core::{Controller, Observation, algorithms::alg2::Alg2};
/// use bugnav_core::algorithms::common::RecognitionFailures;
/// let mut a = Alg2::as_run(RecognitionFailures::NONE, 1);
/// a.step(&Observation::empty());
/// assert_eq!(a.state_label(), "forward");
/// ```
#[derive(Clone, Debug)]
pub struct Alg2 {
    phase: Phase<State>,
    follower: WallFollower,
    ransac: Pcg32,
    reversal: Reversal,
    hit: HitPoint,
    last_bearing: LeaveBearing,
    first_rotation: bool,
    events: Events,
}

impl Alg2 {
    /// Alg2 as run, with the given recognition failures.
    pub fn as_run(failures: RecognitionFailures, seed: u64) -> Self {
        Self::new(FollowerConstants::BUGS, failures, seed)
    }

    /// Alg2 with the given follower constants and recognition failures; `seed` seeds
    /// its RANSAC and recognition streams.
    pub fn new(params: FollowerConstants, failures: RecognitionFailures, seed: u64) -> Self {
        let (ransac, recognition) = stream_seeds(seed);
        Alg2 {
            phase: Phase::new(State::RotateToGoal),
            follower: WallFollower::new(params),
            ransac: Pcg32::new(ransac),
            reversal: Reversal::new(failures, recognition),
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

    /// The side of the wall being followed (the local direction).
    pub fn side(&self) -> Side {
        self.reversal.side()
    }

    /// The turn back to the target: straight 23 ticks of 10 Hz (2.3 s), then an arc of d_ref + 0.3.
    fn corner(&self) -> CornerTurn {
        CornerTurn {
            straight_ticks: 23,
            arc_radius: self.follower.params().d_ref + 0.3,
        }
    }
}

impl Controller for Alg2 {
    fn step(&mut self, obs: &Observation) -> Twist {
        let p = self.follower.params();
        self.events = Events::NONE;
        if obs.tick == 0 {
            self.hit = start_as_hit_point(obs.position, obs.target.range);
        }
        match self.phase.state {
            State::RotateToGoal => {
                if crate::real::fabs(obs.target.bearing) < BEARING_TOLERANCE {
                    self.first_rotation = false;
                    self.reversal.new_segment();
                    self.phase.enter(State::Forward, obs.tick);
                } else if wall_nearer(&obs.scan, &mut self.ransac, p.d_ref + HIT_MARGIN) {
                    self.first_rotation = false;
                    self.phase.enter(State::WallFollowing, obs.tick);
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
                    self.phase.enter(State::WallFollowing, obs.tick);
                }
            }
            State::WallFollowing => {
                let front = obs.scan.front(self.reversal.side()); // before any reversal this tick
                if self
                    .reversal
                    .while_following(obs.position, self.hit.position, obs.heading)
                {
                    self.follower.restart();
                    self.events.reversal = true;
                    self.phase.enter(State::Rotate180, obs.tick);
                }
                if front >= MAX_RANGE
                    && obs.target.range < self.hit.range
                    && away_from(self.hit.position, obs.position, LEAVE_MARGIN)
                {
                    self.last_bearing = LeaveBearing::of(obs.target.bearing);
                    self.follower.restart();
                    self.reversal.remember(self.hit.position);
                    self.events.leave = true;
                    self.phase.enter(State::RotateToGoal, obs.tick);
                }
            }
            State::Rotate180 => {
                if self.reversal.turn_complete(obs.heading) {
                    self.phase.enter(State::TurnComp, obs.tick);
                }
            }
            State::TurnComp => self.phase.enter(State::WallFollowing, obs.tick),
        }
        let side = self.reversal.side();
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
            State::Rotate180 | State::TurnComp => self.reversal.turn(&p),
        }
    }

    fn state_label(&self) -> &'static str {
        self.phase.state.label(&self.follower)
    }

    fn events(&self) -> Events {
        self.events
    }
}
