//! The Pledge algorithm (Abelson and diSessa, *Turtle Geometry*; attributed to John
//! Pledge; paper section 2.1; docs/survey.md, "Pledge").
//!
//! A maze solver with no notion of the target: it keeps one preferred heading and, while
//! following a wall, an **unwrapped** count of how much it has turned since the hit. It
//! leaves the wall only when that count is back at zero, i.e. when it has undone every
//! turn the wall forced on it. A full loop counts 2 pi, not 0: that is what lets it out
//! of a spiral or G-shaped trap where "leave when facing the preferred heading" circles.
//!
//! ```text
//!            |heading - theta_p| < 0.05        hit (d_hat < d_ref + 0.1): turned := 0
//! TurnToHeading ------------------> Go ----------------------------------> WallFollowing
//!      ^                                                                        |
//!      +---- |turned| < 5 deg and the way along theta_p clear (> d_hit + 0.2) ---+
//!            theta_p := the beacon's bearing now
//! ```
//!
//! Adaptations to this robot (docs/survey.md): the preferred heading is the start's
//! bearing to the beacon at the target (the original's "fixed oblique direction"; taken
//! from the beacon so that no position estimate is read); the counter integrates the
//! wrapped heading change of each tick; the leave test needs the front clear along the
//! preferred heading as well, so that a robot parallel to a wall does not "leave" into
//! the next one; wall following is left-handed. And at each leave the preferred heading
//! is re-aimed at the beacon (its bearing then, still no position estimate): a heading
//! fixed at the start misses a point goal in open space (in `one_wall.toml` it passes
//! 1.5 m off the target, outside the 1 m goal disc, and then circles the arena). The
//! leave test itself is the original's: the unwrapped counter back at 0 relative to the
//! heading at the hit, so the spiral and G traps are escaped as before.

use super::BEARING_TOLERANCE;
use super::common::{Phase, stream_seeds};
use super::primitives::free_range;
use super::primitives::{hit_distance, wall_ahead};
use crate::controller::{Controller, Events, Observation, Twist};
use crate::geometry::wrap_angle;
use crate::real::Real;
use crate::rng::Pcg32;
use crate::sensors::Side;
use crate::wall_follower::{FollowerConstants, WallFollower};

/// The counter must be within this of zero to leave, rad (5 degrees).
pub const LEAVE_TOLERANCE: Real = 5.0 * crate::real::consts::PI / 180.0;
/// The way along the preferred heading must be free beyond d_hit by this, m.
pub const CLEAR_MARGIN: Real = 0.2;

/// Pledge's states.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum State {
    /// Turning in place to the preferred heading.
    TurnToHeading,
    /// Driving straight along the preferred heading.
    Go,
    /// Following the wall, counting the turning.
    WallFollowing,
}

/// Pledge.
///
/// ```
/// use bugnav_core::{Controller, Observation, algorithms::pledge::Pledge};
/// use bugnav_core::wall_follower::FollowerConstants;
/// let mut p = Pledge::new(FollowerConstants::BUGS, 1);
/// p.step(&Observation::empty()); // beacon straight ahead: go at once
/// assert_eq!(p.state_label(), "go");
/// assert_eq!(p.turned(), 0.0);
/// ```
#[derive(Clone, Debug)]
pub struct Pledge {
    phase: Phase<State>,
    follower: WallFollower,
    ransac: Pcg32,
    /// The preferred heading theta_p, world frame, rad.
    preferred: Real,
    /// The unwrapped total turning since the last hit, rad (left positive).
    turned: Real,
    last_heading: Real,
    events: Events,
}

impl Pledge {
    /// Pledge with the given follower constants; `seed` seeds its RANSAC stream.
    pub fn new(params: FollowerConstants, seed: u64) -> Self {
        Pledge {
            phase: Phase::new(State::TurnToHeading),
            follower: WallFollower::new(params),
            ransac: Pcg32::new(stream_seeds(seed).0),
            preferred: 0.0,
            turned: 0.0,
            last_heading: 0.0,
            events: Events::NONE,
        }
    }

    /// The current state.
    pub fn state(&self) -> State {
        self.phase.state
    }

    /// The turn counter: unwrapped turning since the last hit, rad (0 outside walls).
    pub fn turned(&self) -> Real {
        self.turned
    }

    /// The preferred heading, rad: the beacon's bearing at the start, then at the last
    /// leave.
    pub fn preferred_heading(&self) -> Real {
        self.preferred
    }
}

impl Controller for Pledge {
    fn step(&mut self, obs: &Observation) -> Twist {
        let p = self.follower.params();
        self.events = Events::NONE;
        if obs.tick == 0 {
            self.preferred = wrap_angle(obs.heading + obs.beacon.bearing);
        }
        let off = wrap_angle(self.preferred - obs.heading); // theta_p relative to the heading
        let d_hit = hit_distance(&p);
        match self.phase.state {
            State::TurnToHeading => {
                if crate::real::fabs(off) < BEARING_TOLERANCE {
                    self.phase.enter(State::Go, obs.tick);
                }
            }
            State::Go => {
                if wall_ahead(&obs.scan, &mut self.ransac, d_hit) {
                    self.turned = 0.0;
                    self.last_heading = obs.heading;
                    self.events.hit = true;
                    self.phase.enter(State::WallFollowing, obs.tick);
                }
            }
            State::WallFollowing => {
                self.turned += wrap_angle(obs.heading - self.last_heading);
                self.last_heading = obs.heading;
                let clear = free_range(&obs.scan, off).is_some_and(|f| f > d_hit + CLEAR_MARGIN);
                if crate::real::fabs(self.turned) < LEAVE_TOLERANCE && clear {
                    // Adaptation: aim again at the beacon (see the module doc).
                    self.preferred = wrap_angle(obs.heading + obs.beacon.bearing);
                    self.follower.restart();
                    self.events.leave = true;
                    self.phase.enter(State::TurnToHeading, obs.tick);
                }
            }
        }
        match self.phase.state {
            State::TurnToHeading => {
                let off = wrap_angle(self.preferred - obs.heading);
                Twist::new(0.0, if off > 0.0 { p.turn_rate } else { -p.turn_rate })
            }
            State::Go => Twist::new(p.forward_speed, 0.0),
            State::WallFollowing => self.follower.follow(Side::Left, obs),
        }
    }

    fn state_label(&self) -> &'static str {
        match self.phase.state {
            State::TurnToHeading => "turn_to_heading",
            State::Go => "go",
            State::WallFollowing => self.follower.state().label(),
        }
    }

    fn events(&self) -> Events {
        self.events
    }
}
