//! Alg2 of Sankaranarayanan and Vidyasagar (paper section 2.2; pseudo-code Alg. 5;
//! reference section 3.2, `alg_2`).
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
//! of d_ref + 0.3. Recognition failures as in [`super::alg1`].

use super::BEARING_TOLERANCE;
use super::com::{HIT_MARGIN, LEAVE_MARGIN};
use super::common::{
    CornerTurn, HIT_POINT_CAPACITY, HitPoint, HitPointList, Recognition, RecognitionFailures,
    away_from, reversal_complete, reversal_turn, start_as_hit_point, stream_seeds, wall_distance,
};
use crate::controller::{Controller, Events, Observation, Twist};
use crate::geometry::Vec2;
use crate::rng::Pcg32;
use crate::sensors::{MAX_RANGE, Side};
use crate::wall_follower::{WallFollower, WallFollowerParams, WfInputs};

/// The reversal test's "away from H" margin, m.
pub const REVERSAL_MARGIN: f64 = 0.5;

/// The states of Alg2.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum State {
    /// Turning (or arcing around the corner) back towards the target.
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
    state: State,
    state_start: u32,
    side: Side,
    follower: WallFollower,
    ransac: Pcg32,
    recognition: Recognition,
    hit: HitPoint,
    hit_points: HitPointList<HIT_POINT_CAPACITY>,
    reversed_in_segment: bool,
    reversal_heading: f64,
    last_bearing: f64,
    first_rotation: bool,
    events: Events,
}

impl Alg2 {
    /// Alg2 as run, with the given recognition failures.
    pub fn as_run(failures: RecognitionFailures, seed: u64) -> Self {
        Self::new(WallFollowerParams::BUGS, failures, seed)
    }

    /// Alg2 with the given follower constants and recognition failures; `seed` seeds
    /// its RANSAC and recognition streams.
    pub fn new(params: WallFollowerParams, failures: RecognitionFailures, seed: u64) -> Self {
        let (ransac, recognition) = stream_seeds(seed);
        Alg2 {
            state: State::RotateToGoal,
            state_start: 0,
            side: Side::Left,
            follower: WallFollower::new(params),
            ransac: Pcg32::new(ransac),
            recognition: Recognition::new(failures, recognition),
            hit: start_as_hit_point(Vec2::ZERO, f64::INFINITY),
            hit_points: HitPointList::new(),
            reversed_in_segment: false,
            reversal_heading: 0.0,
            last_bearing: 0.0,
            first_rotation: true,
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

    /// The turn back to the target: straight 23 ticks, then an arc of d_ref + 0.3.
    fn corner(&self) -> CornerTurn {
        CornerTurn {
            straight_ticks: 23,
            arc_radius: self.follower.params().d_ref + 0.3,
        }
    }

    fn enter(&mut self, s: State, tick: u32) {
        self.state = s;
        self.state_start = tick;
    }
}

impl Controller for Alg2 {
    fn step(&mut self, obs: &Observation) -> Twist {
        let p = *self.follower.params();
        self.events = Events::NONE;
        if obs.tick == 0 {
            self.hit = start_as_hit_point(obs.position, obs.target.range);
        }
        match self.state {
            State::RotateToGoal => {
                if libm::fabs(obs.target.bearing) < BEARING_TOLERANCE {
                    self.first_rotation = false;
                    self.reversed_in_segment = false;
                    self.side = Side::Left;
                    self.enter(State::Forward, obs.tick);
                } else if wall_distance(&obs.scan, &mut self.ransac) < p.d_ref + HIT_MARGIN {
                    self.first_rotation = false;
                    self.enter(State::WallFollowing, obs.tick);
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
                let front = obs.scan.front(self.side); // before any reversal this tick
                let recognised = self
                    .recognition
                    .while_following(self.hit_points.any_matches(obs.position));
                if recognised
                    && !self.reversed_in_segment
                    && away_from(self.hit.position, obs.position, REVERSAL_MARGIN)
                {
                    self.follower.restart();
                    self.side = self.side.flipped();
                    self.reversal_heading = obs.heading;
                    self.events.reversal = true;
                    self.enter(State::Rotate180, obs.tick);
                }
                if front >= MAX_RANGE
                    && obs.target.range < self.hit.range
                    && away_from(self.hit.position, obs.position, LEAVE_MARGIN)
                {
                    self.last_bearing = obs.target.bearing;
                    self.follower.restart();
                    self.hit_points.push(self.hit.position);
                    self.events.leave = true;
                    self.enter(State::RotateToGoal, obs.tick);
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
            State::RotateToGoal => {
                let elapsed = obs.tick - self.state_start;
                self.corner().twist(
                    &p,
                    self.side,
                    self.first_rotation,
                    self.last_bearing,
                    elapsed,
                )
            }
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
