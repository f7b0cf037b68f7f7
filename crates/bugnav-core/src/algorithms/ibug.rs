//! IBug, the intensity bug of Taylor and LaValle (ICRA 2009; Autonomous Robots 2014;
//! paper section 2.4; docs/survey.md, "IBug").
//!
//! IBug needs no coordinates at all: no position, no odometry, no clock. It senses the
//! strength of a signal sent from the goal (highest at the goal) and the direction it
//! comes from, and it has a contact sensor. It faces the beacon and drives; at an
//! obstacle it stores the intensity there, i_H, and follows the boundary until the
//! intensity, having risen, starts to fall (a local maximum along the boundary) at a
//! value above i_H; then it faces the beacon again.
//!
//! ```text
//!            |beacon bearing| < 0.05           hit: i_H := i
//! FaceBeacon --------------------> Go ---------------------------> WallFollowing
//!    |   ^                                                          ^    |
//!    |   +---- local maximum of i along the boundary, i > i_H ------+----+
//!    +---- wall ahead while turning: blocked, i_H := i (a re-hit) --+
//! ```
//!
//! bugnav reads only [`Observation::beacon`] (measured from the true pose), the range
//! sensors and the heading-free wall follower, never the position estimate or the
//! target reading: odometry noise cannot change its runs. Adaptations (docs/survey.md):
//! the intensity is `1 / (1 + d^2)` of the true range, with the run's
//! distance-to-target noise on the range; samples are taken every tick and smoothed by a
//! 3-tap median, a maximum being `m[k-1] > m[k-2]` and `m[k-1] >= m[k]`; a wall ahead
//! while turning to the beacon after a leave is an immediate re-hit (new i_H, same
//! side); the contact is the wall estimate `d_hat < d_ref + 0.1`; wall following is
//! left-handed, always.

use super::BEARING_TOLERANCE;
use super::common::{Phase, stream_seeds};
use super::primitives::{hit_distance, wall_ahead};
use crate::controller::{Controller, Events, Observation, Twist};
use crate::real::Real;
use crate::rng::Pcg32;
use crate::sensors::Side;
use crate::wall_follower::{FollowerConstants, WallFollower};

/// IBug's states.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum State {
    /// Turning in place to face the beacon.
    FaceBeacon,
    /// Driving straight at the beacon.
    Go,
    /// Following the boundary, watching the intensity.
    WallFollowing,
}

/// The median of three.
fn median3(a: Real, b: Real, c: Real) -> Real {
    a.max(b).min(a.min(b).max(c))
}

/// IBug.
///
/// ```
/// use bugnav_core::{Controller, Observation, algorithms::ibug::IBug};
/// use bugnav_core::wall_follower::FollowerConstants;
/// let mut b = IBug::new(FollowerConstants::BUGS, 1);
/// b.step(&Observation::empty()); // beacon straight ahead
/// assert_eq!(b.state_label(), "go");
/// ```
#[derive(Clone, Debug)]
pub struct IBug {
    phase: Phase<State>,
    follower: WallFollower,
    ransac: Pcg32,
    /// Intensity at the current hit, i_H.
    hit_intensity: Real,
    /// The last three raw samples (oldest first) and the last two medians.
    raw: [Real; 3],
    smoothed: [Real; 2],
    samples: u32,
    events: Events,
}

impl IBug {
    /// IBug with the given follower constants; `seed` seeds its RANSAC stream.
    pub fn new(params: FollowerConstants, seed: u64) -> Self {
        IBug {
            phase: Phase::new(State::FaceBeacon),
            follower: WallFollower::new(params),
            ransac: Pcg32::new(stream_seeds(seed).0),
            hit_intensity: 0.0,
            raw: [0.0; 3],
            smoothed: [0.0; 2],
            samples: 0,
            events: Events::NONE,
        }
    }

    /// The current state.
    pub fn state(&self) -> State {
        self.phase.state
    }

    /// The intensity at the current (last) hit, i_H.
    pub fn hit_intensity(&self) -> Real {
        self.hit_intensity
    }

    /// Starts following at intensity `i`: i_H := i, a fresh sample history.
    fn hit(&mut self, i: Real, tick: u32) {
        self.hit_intensity = i;
        self.samples = 0;
        self.events.hit = true;
        self.phase.enter(State::WallFollowing, tick);
    }

    /// Feeds one sample; true at a local maximum of the smoothed intensity.
    fn local_maximum(&mut self, i: Real) -> bool {
        self.raw = [self.raw[1], self.raw[2], i];
        self.samples += 1;
        if self.samples < 3 {
            return false;
        }
        let m = median3(self.raw[0], self.raw[1], self.raw[2]);
        let [m2, m1] = self.smoothed;
        self.smoothed = [m1, m];
        self.samples >= 5 && m1 > m2 && m1 >= m
    }
}

impl Controller for IBug {
    fn step(&mut self, obs: &Observation) -> Twist {
        let p = self.follower.params();
        self.events = Events::NONE;
        let i = obs.beacon.intensity;
        let d_hit = hit_distance(&p);
        match self.phase.state {
            State::FaceBeacon => {
                if crate::real::fabs(obs.beacon.bearing) < BEARING_TOLERANCE {
                    self.phase.enter(State::Go, obs.tick);
                } else if obs.tick > 0 && wall_ahead(&obs.scan, &mut self.ransac, d_hit) {
                    self.hit(i, obs.tick);
                }
            }
            State::Go => {
                if wall_ahead(&obs.scan, &mut self.ransac, d_hit) {
                    self.hit(i, obs.tick);
                }
            }
            State::WallFollowing => {
                if self.local_maximum(i) && i > self.hit_intensity {
                    self.follower.restart();
                    self.events.leave = true;
                    self.phase.enter(State::FaceBeacon, obs.tick);
                }
            }
        }
        match self.phase.state {
            State::FaceBeacon => Twist::new(
                0.0,
                if obs.beacon.bearing > 0.0 {
                    p.turn_rate
                } else {
                    -p.turn_rate
                },
            ),
            State::Go => Twist::new(p.forward_speed, 0.0),
            State::WallFollowing => self.follower.follow(Side::Left, obs),
        }
    }

    fn state_label(&self) -> &'static str {
        match self.phase.state {
            State::FaceBeacon => "face_beacon",
            State::Go => "go",
            State::WallFollowing => self.follower.state().label(),
        }
    }

    fn events(&self) -> Events {
        self.events
    }
}
