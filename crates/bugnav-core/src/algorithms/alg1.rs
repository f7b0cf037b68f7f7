//! Alg1 of Sankaranarayanan and Vidyasagar (paper section 2.2, Fig. 2d; pseudo-code
//! Alg. 4; reference section 3.2, `alg_1`).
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
//! As run: hit points enter the list only when the robot leaves (the current hit point
//! is never "recognised"); both the leave test and the recognition test run every
//! wall-following tick, the second overriding the first; a reversal right at a hit just
//! flips the side, with no turn. Recognition can fail (paper section 4.3): see
//! [`RecognitionFailures`], drawn from the controller's own seeded stream.
//!
//! One plain bug fixed: on the tick of a reversal at a hit, the authors' code fed the
//! old side's rays to the follower together with the new side; here the follower always
//! gets the rays of the side it follows.

use super::BEARING_TOLERANCE;
use super::com::HIT_MARGIN;
use super::common::{
    HIT_POINT_CAPACITY, HitPoint, HitPointList, MLine, Recognition, RecognitionFailures, away_from,
    reversal_complete, reversal_turn, start_as_hit_point, stream_seeds, turn_towards,
    wall_distance,
};
use crate::controller::{Controller, Events, Observation, Twist};
use crate::geometry::Vec2;
use crate::rng::Pcg32;
use crate::sensors::Side;
use crate::wall_follower::{WallFollower, WallFollowerParams, WfInputs};

/// M-line tolerance, rad (the code's slope tolerance 0.02).
pub const M_LINE_TOLERANCE: f64 = 0.01;
/// The leave and reversal tests' "away from H" margin, m.
pub const AWAY_MARGIN: f64 = 0.5;

/// The states of Alg1.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum State {
    /// Turning in place towards the target.
    RotateToGoal,
    /// Driving straight at the target.
    Forward,
    /// Following the obstacle's boundary.
    WallFollowing,
    /// Turning about (the paper's "change_local_direction").
    Rotate180,
    /// One more tick of the turn.
    TurnComp,
}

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
    state: State,
    state_start: u32,
    side: Side,
    follower: WallFollower,
    ransac: Pcg32,
    recognition: Recognition,
    m_line: MLine,
    hit: HitPoint,
    hit_points: HitPointList<HIT_POINT_CAPACITY>,
    reversed_in_segment: bool,
    reversal_heading: f64,
    last_bearing: f64,
    events: Events,
}

impl Alg1 {
    /// Alg1 as run, with the given recognition failures.
    pub fn as_run(failures: RecognitionFailures, seed: u64) -> Self {
        Self::new(WallFollowerParams::BUGS, failures, seed)
    }

    /// Alg1 with the given follower constants and recognition failures; `seed` seeds
    /// its RANSAC and recognition streams.
    pub fn new(params: WallFollowerParams, failures: RecognitionFailures, seed: u64) -> Self {
        let (ransac, recognition) = stream_seeds(seed);
        Alg1 {
            state: State::RotateToGoal,
            state_start: 0,
            side: Side::Left,
            follower: WallFollower::new(params),
            ransac: Pcg32::new(ransac),
            recognition: Recognition::new(failures, recognition),
            m_line: MLine::new(Vec2::new(1.0, 0.0)),
            hit: start_as_hit_point(Vec2::ZERO, f64::INFINITY),
            hit_points: HitPointList::new(),
            reversed_in_segment: false,
            reversal_heading: 0.0,
            last_bearing: 0.0,
            events: Events::NONE,
        }
    }

    /// The current state.
    pub fn state(&self) -> State {
        self.state
    }

    /// The side of the wall being followed.
    pub fn side(&self) -> Side {
        self.side
    }

    fn enter(&mut self, s: State, tick: u32) {
        self.state = s;
        self.state_start = tick;
    }
}

impl Controller for Alg1 {
    fn step(&mut self, obs: &Observation) -> Twist {
        let p = *self.follower.params();
        self.events = Events::NONE;
        if obs.tick == 0 {
            self.m_line = MLine::new(obs.target.rel);
            self.hit = start_as_hit_point(obs.position, obs.target.range);
        }
        match self.state {
            State::RotateToGoal => {
                if libm::fabs(obs.target.bearing) < BEARING_TOLERANCE {
                    self.reversed_in_segment = false;
                    self.side = Side::Left;
                    self.enter(State::Forward, obs.tick);
                }
            }
            State::Forward => {
                if wall_distance(&obs.scan, &mut self.ransac) < p.d_ref + HIT_MARGIN {
                    self.hit = HitPoint {
                        position: obs.position,
                        range: obs.target.range,
                    };
                    self.events.hit = true;
                    if self
                        .recognition
                        .at_hit(self.hit_points.any_matches(obs.position))
                    {
                        self.reversed_in_segment = true;
                        self.side = self.side.flipped();
                        self.events.reversal = true;
                    }
                    self.enter(State::WallFollowing, obs.tick);
                }
            }
            State::WallFollowing => {
                if self.m_line.contains(obs.target.rel, M_LINE_TOLERANCE)
                    && obs.target.range < self.hit.range
                    && away_from(self.hit.position, obs.position, AWAY_MARGIN)
                {
                    self.last_bearing = obs.target.bearing;
                    self.follower.restart();
                    self.hit_points.push(self.hit.position);
                    self.events.leave = true;
                    self.enter(State::RotateToGoal, obs.tick);
                }
                let recognised = self
                    .recognition
                    .while_following(self.hit_points.any_matches(obs.position));
                if recognised
                    && !self.reversed_in_segment
                    && away_from(self.hit.position, obs.position, AWAY_MARGIN)
                {
                    self.follower.restart();
                    self.side = self.side.flipped();
                    self.reversal_heading = obs.heading;
                    self.events.reversal = true;
                    self.enter(State::Rotate180, obs.tick);
                }
            }
            State::Rotate180 => {
                if reversal_complete(self.reversal_heading, obs.heading) {
                    self.reversed_in_segment = true;
                    self.enter(State::TurnComp, obs.tick);
                }
            }
            State::TurnComp => self.enter(State::WallFollowing, obs.tick),
        }
        match self.state {
            State::RotateToGoal => turn_towards(&p, self.last_bearing),
            State::Forward => Twist::new(p.forward_speed, 0.0),
            State::WallFollowing => self.follower.step(
                self.side,
                WfInputs::from_scan(&obs.scan, self.side, obs.heading, obs.tick),
            ),
            State::Rotate180 | State::TurnComp => reversal_turn(&p, self.side),
        }
    }

    fn state_label(&self) -> &'static str {
        match self.state {
            State::RotateToGoal => "rotate_to_goal",
            State::Forward => "forward",
            State::WallFollowing => self.follower.state().label(),
            State::Rotate180 => "rotate_180",
            State::TurnComp => "turn_comp",
        }
    }

    fn events(&self) -> Events {
        self.events
    }
}
