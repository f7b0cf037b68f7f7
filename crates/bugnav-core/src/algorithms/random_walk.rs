//! The random walker (Evans 2017, as the paper cites it in section 2.1; docs/survey.md,
//! "Random walk").
//!
//! The simplest maze "solver": drive straight; on meeting an obstacle turn by an
//! arbitrary oblique angle and drive straight again. It knows nothing of the target and
//! has no termination: it reaches the goal by luck, if at all.
//!
//! ```text
//!          hit (nearest wedge ray < d_ref + 0.1): draw a turn
//! Forward ------------------------------------------------> Turn
//!    ^                                                        |
//!    +-- turn done and front clear (> d_hit + 0.2); else draw --+
//!        again (after 8 draws: turn pi)
//! ```
//!
//! Reconstruction (the sources give only "an arbitrary and oblique direction";
//! docs/survey.md): the turn is drawn uniformly from [pi/4, 7pi/4] (never straight on,
//! never exactly back) and made in place in the shorter sense; the hit is the nearest
//! wedge reading (a bump sensor needs no wall fit); after the turn the front must be
//! clear, else it draws again, at most 8 times, then turns pi. The draws come from a
//! [`Pcg32`] seeded from the controller's seed.

use super::BEARING_TOLERANCE;
use super::common::{Phase, stream_seeds};
use super::primitives::hit_distance;
use crate::controller::{Controller, Observation, Twist};
use crate::geometry::wrap_angle;
use crate::real::Real;
use crate::real::consts::PI;
use crate::rng::Pcg32;
use crate::wall_follower::FollowerConstants;

/// After the turn the nearest wedge reading must exceed d_hit by this, m.
pub const CLEAR_MARGIN: Real = 0.2;
/// Draws per hit before falling back to a half turn.
pub const MAX_DRAWS: u32 = 8;

/// The random walker's states.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum State {
    /// Driving straight.
    Forward,
    /// Turning in place to a drawn heading.
    Turn,
}

/// The random walker.
///
/// ```
/// use bugnav_core::{Controller, Observation, Twist, algorithms::random_walk::RandomWalk};
/// use bugnav_core::wall_follower::FollowerConstants;
/// let mut r = RandomWalk::new(FollowerConstants::BUGS, 7);
/// assert_eq!(r.step(&Observation::empty()), Twist::new(1.0, 0.0)); // open space: straight on
/// ```
#[derive(Clone, Debug)]
pub struct RandomWalk {
    phase: Phase<State>,
    /// The robot's constants (d_ref, speeds), shared with the follower's.
    params: FollowerConstants,
    rng: Pcg32,
    /// The heading the current turn ends at, world frame, rad.
    goal_heading: Real,
    draws: u32,
}

impl RandomWalk {
    /// A random walker with the robot's constants (d_ref, speeds); `seed` seeds its
    /// stream of turns.
    pub fn new(params: FollowerConstants, seed: u64) -> Self {
        RandomWalk {
            phase: Phase::new(State::Forward),
            params,
            rng: Pcg32::new(stream_seeds(seed).1),
            goal_heading: 0.0,
            draws: 0,
        }
    }

    /// The current state.
    pub fn state(&self) -> State {
        self.phase.state
    }

    /// Draws the next turn from `heading`: uniform in [pi/4, 7pi/4], or pi once
    /// [`MAX_DRAWS`] have failed.
    fn draw(&mut self, heading: Real) {
        let turn = if self.draws < MAX_DRAWS {
            PI / 4.0 + self.rng.next_real() * (1.5 * PI)
        } else {
            PI
        };
        self.draws += 1;
        self.goal_heading = wrap_angle(heading + turn);
    }
}

impl Controller for RandomWalk {
    fn step(&mut self, obs: &Observation) -> Twist {
        let p = self.params.params();
        let d_hit = hit_distance(&p);
        let nearest = obs.scan.closest_in_wedge();
        match self.phase.state {
            State::Forward => {
                if nearest < d_hit {
                    self.draws = 0;
                    self.draw(obs.heading);
                    self.phase.enter(State::Turn, obs.tick);
                }
            }
            State::Turn => {
                if crate::real::fabs(wrap_angle(self.goal_heading - obs.heading))
                    < BEARING_TOLERANCE
                {
                    if nearest > d_hit + CLEAR_MARGIN || self.draws > MAX_DRAWS {
                        self.phase.enter(State::Forward, obs.tick);
                    } else {
                        self.draw(obs.heading);
                    }
                }
            }
        }
        match self.phase.state {
            State::Forward => Twist::new(p.forward_speed, 0.0),
            State::Turn => {
                let off = wrap_angle(self.goal_heading - obs.heading);
                Twist::new(0.0, if off > 0.0 { p.turn_rate } else { -p.turn_rate })
            }
        }
    }

    fn state_label(&self) -> &'static str {
        match self.phase.state {
            State::Forward => "forward",
            State::Turn => "turn",
        }
    }
}
