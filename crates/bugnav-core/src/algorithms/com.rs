//! Com, the "common sense" algorithm of Lumelsky and Stepanov (paper section 2.2,
//! Fig. 2a; pseudo-code Alg. 1; docs/as-run.md section 3.2, `com_bug`), and the engine of
//! Com1 ([`super::com1`]), which adds one condition.
//!
//! ```text
//!              bearing ok                 hit (d_hat < d_ref + 0.1): store H
//! RotateToGoal ----------> Forward ------------------------------------> WallFollowing
//!      ^   \______________ wall ahead (d_hat < d_ref + 0.1) __________________^ |
//!      |                                                                        |
//!      +---- leave: the way towards T is free, away from H by 0.05 ------------+
//!            [Com1: and d(x, T) < d(H, T)]
//! ```
//!
//! "The way towards T is free" is, as the authors coded it, "the front ray on the wall
//! side reads out of range" (as-run 10.6): an outer corner or the end of a wall. The
//! target direction itself is never examined; the only check is that a wall seen by
//! RANSAC while turning back sends the robot straight back to wall following.
//! Com has no memory: in the trap of the paper's Fig. 3(a) it circles forever.

use super::BEARING_TOLERANCE;
pub use super::common::State;
use super::common::{
    CornerTurn, HitPoint, Phase, away_from, start_as_hit_point, stream_seeds, wall_nearer,
};
use crate::controller::{Controller, Events, Observation, Twist};
use crate::real::Real;
use crate::rng::Pcg32;
use crate::sensors::{MAX_RANGE, Side};
use crate::wall_follower::{FollowerConstants, WallFollower};

/// The leave test's "away from H" margin, m.
pub const LEAVE_MARGIN: Real = 0.05;
/// The hit threshold above `d_ref`: hit when `d_hat < d_ref + 0.1`.
pub const HIT_MARGIN: Real = 0.1;

/// Which of the two algorithms this is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Variant {
    /// Com: leave as soon as the way is free.
    Com,
    /// Com1: leave only where the range to the target is below the range at the hit.
    Com1,
}

/// Com (or Com1).
///
/// ```
/// use bugnav_core::{Controller, Observation, algorithms::com::Com};
/// let mut com = Com::as_run(1);
/// com.step(&Observation::empty());
/// assert_eq!(com.state_label(), "forward"); // the target is straight ahead
/// ```
#[derive(Clone, Debug)]
pub struct Com {
    variant: Variant,
    phase: Phase<State>,
    follower: WallFollower,
    ransac: Pcg32,
    hit: HitPoint,
    last_bearing: Real,
    first_rotation: bool,
    events: Events,
}

impl Com {
    /// Com as run: left-hand wall following with the bugs' constants.
    pub fn as_run(seed: u64) -> Self {
        Self::new(Variant::Com, FollowerConstants::BUGS, seed)
    }

    /// Com or Com1 with the given follower constants; `seed` seeds the RANSAC fit.
    pub fn new(variant: Variant, params: FollowerConstants, seed: u64) -> Self {
        Com {
            variant,
            phase: Phase::new(State::RotateToGoal),
            follower: WallFollower::new(params),
            ransac: Pcg32::new(stream_seeds(seed).0),
            hit: start_as_hit_point(Default::default(), Real::INFINITY),
            last_bearing: 0.0,
            first_rotation: true,
            events: Events::NONE,
        }
    }

    /// The current state.
    pub fn state(&self) -> State {
        self.phase.state
    }

    /// How Com turns back to the target: straight 23 ticks of 10 Hz (2.3 s), then an arc of
    /// d_ref + 0.2; Com1 straight 20 ticks (2.0 s), arc d_ref + 0.4 (as-run 3.1, 4.1).
    fn corner(&self) -> CornerTurn {
        let d_ref = self.follower.params().d_ref;
        match self.variant {
            Variant::Com => CornerTurn {
                straight_ticks: 23,
                arc_radius: d_ref + 0.2,
            },
            Variant::Com1 => CornerTurn {
                straight_ticks: 20,
                arc_radius: d_ref + 0.4,
            },
        }
    }
}

impl Controller for Com {
    fn step(&mut self, obs: &Observation) -> Twist {
        const SIDE: Side = Side::Left;
        let p = self.follower.params();
        self.events = Events::NONE;
        if obs.tick == 0 {
            self.hit = start_as_hit_point(obs.position, obs.target.range);
        }
        match self.phase.state {
            State::RotateToGoal => {
                let mut next = None;
                if crate::real::fabs(obs.target.bearing) < BEARING_TOLERANCE {
                    next = Some(State::Forward);
                }
                if wall_nearer(&obs.scan, &mut self.ransac, p.d_ref + HIT_MARGIN) {
                    next = Some(State::WallFollowing);
                }
                if let Some(s) = next {
                    self.first_rotation = false;
                    self.phase.enter(s, obs.tick);
                }
            }
            State::Forward => {
                if wall_nearer(&obs.scan, &mut self.ransac, p.d_ref + HIT_MARGIN) {
                    self.hit = HitPoint {
                        position: obs.position,
                        range: obs.target.range,
                    };
                    self.events.hit = true;
                    self.phase.enter(State::WallFollowing, obs.tick);
                }
            }
            State::WallFollowing => {
                let way_is_free = obs.scan.front(SIDE) >= MAX_RANGE;
                let closer = match self.variant {
                    Variant::Com => true,
                    Variant::Com1 => obs.target.range < self.hit.range,
                };
                if way_is_free && closer && away_from(self.hit.position, obs.position, LEAVE_MARGIN)
                {
                    self.last_bearing = obs.target.bearing;
                    self.follower.restart();
                    self.events.leave = true;
                    self.phase.enter(State::RotateToGoal, obs.tick);
                }
            }
        }
        match self.phase.state {
            State::RotateToGoal => {
                let elapsed = self.phase.elapsed(obs.tick);
                self.corner()
                    .twist(&p, SIDE, self.first_rotation, self.last_bearing, elapsed)
            }
            State::Forward => Twist::new(p.forward_speed, 0.0),
            State::WallFollowing => self.follower.follow(SIDE, obs),
        }
    }

    fn state_label(&self) -> &'static str {
        self.phase.state.label(&self.follower)
    }

    fn events(&self) -> Events {
        self.events
    }
}
