//! Bug2 of Lumelsky and Stepanov (paper section 2.2, Fig. 2c; pseudo-code Alg. 3;
//! docs/as-run.md section 3.2, `bug_2`).
//!
//! Bug2 follows an obstacle until it meets the **M-line** (start to target) again at a
//! point closer to the target than where it hit, then heads for the target.
//!
//! ```text
//!              bearing ok             hit (d_hat < d_ref): store H, d(H, T)
//! RotateToGoal ----------> Forward -----------------------------------------> WallFollowing
//!      ^                                                                          |
//!      +--- leave: on the M-line, d(x, T) < d(H, T), away from H by 0.5 ---------+
//! ```
//!
//! As run: the hit threshold is `d_hat < d_ref` (not d_ref + 0.1 as the other bugs);
//! the turn back to the target is in place, towards the side the target was on when
//! leaving, with no check for walls; the M-line tolerance is the code's slope tolerance
//! 0.1, i.e. 0.05 rad (see [`super::common::MLine`] for the one fix: the authors' slope
//! test was only correct for a diagonal M-line).

use super::BEARING_TOLERANCE;
pub use super::common::State;
use super::common::{
    HitPoint, MLine, away_from, start_as_hit_point, stream_seeds, turn_towards, wall_nearer,
};
use crate::controller::{Controller, Events, Observation, Twist};
use crate::geometry::Vec2;
use crate::real::Real;
use crate::rng::Pcg32;
use crate::sensors::Side;
use crate::wall_follower::{FollowerConstants, WallFollower};

/// M-line tolerance, rad (the code's slope tolerance 0.1).
pub const M_LINE_TOLERANCE: Real = 0.05;
/// The leave test's "away from H" margin, m.
pub const LEAVE_MARGIN: Real = 0.5;

/// Bug2.
///
/// ```
/// use bugnav_core::{Controller, Observation, algorithms::bug2::Bug2};
/// let mut b = Bug2::as_run(1);
/// b.step(&Observation::empty());
/// assert_eq!(b.state_label(), "forward");
/// ```
#[derive(Clone, Debug)]
pub struct Bug2 {
    state: State,
    follower: WallFollower,
    ransac: Pcg32,
    m_line: MLine,
    hit: HitPoint,
    last_bearing: Real,
    events: Events,
}

impl Bug2 {
    /// Bug2 as run: left-hand wall following with the bugs' constants.
    pub fn as_run(seed: u64) -> Self {
        Self::new(FollowerConstants::BUGS, seed)
    }

    /// Bug2 with the given follower constants; `seed` seeds the RANSAC fit.
    pub fn new(params: FollowerConstants, seed: u64) -> Self {
        Bug2 {
            state: State::RotateToGoal,
            follower: WallFollower::new(params),
            ransac: Pcg32::new(stream_seeds(seed).0),
            m_line: MLine::new(Vec2::new(1.0, 0.0)),
            hit: start_as_hit_point(Vec2::ZERO, Real::INFINITY),
            last_bearing: 0.0,
            events: Events::NONE,
        }
    }

    /// The current state.
    pub fn state(&self) -> State {
        self.state
    }
}

impl Controller for Bug2 {
    fn step(&mut self, obs: &Observation) -> Twist {
        const SIDE: Side = Side::Left;
        let p = self.follower.params();
        self.events = Events::NONE;
        if obs.tick == 0 {
            self.m_line = MLine::new(obs.target.rel);
            self.hit = start_as_hit_point(obs.position, obs.target.range);
        }
        match self.state {
            State::RotateToGoal => {
                if crate::real::fabs(obs.target.bearing) < BEARING_TOLERANCE {
                    self.state = State::Forward;
                }
            }
            State::Forward => {
                if wall_nearer(&obs.scan, &mut self.ransac, p.d_ref) {
                    self.hit = HitPoint {
                        position: obs.position,
                        range: obs.target.range,
                    };
                    self.events.hit = true;
                    self.state = State::WallFollowing;
                }
            }
            State::WallFollowing => {
                if self.m_line.contains(obs.target.rel, M_LINE_TOLERANCE)
                    && obs.target.range < self.hit.range
                    && away_from(self.hit.position, obs.position, LEAVE_MARGIN)
                {
                    self.last_bearing = obs.target.bearing;
                    self.follower.restart();
                    self.events.leave = true;
                    self.state = State::RotateToGoal;
                }
            }
        }
        match self.state {
            State::RotateToGoal => turn_towards(&p, self.last_bearing),
            State::Forward => Twist::new(p.forward_speed, 0.0),
            State::WallFollowing => self.follower.follow(SIDE, obs),
        }
    }

    fn state_label(&self) -> &'static str {
        self.state.label(&self.follower)
    }

    fn events(&self) -> Events {
        self.events
    }
}
