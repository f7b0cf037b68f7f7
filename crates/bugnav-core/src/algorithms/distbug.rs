//! DistBug of Kamon and Rivlin (1997), basic version (no reversal criterion), adapted
//! to this robot (docs/survey.md, "DistBug").
//!
//! DistBug uses its range sensor to leave an obstacle early: while following the
//! boundary from the hit point H it keeps `d_min`, the smallest distance to the target
//! seen since H, and the free range F towards the target. It leaves as soon as the
//! target is within free range (`d(x) - F <= 0`) or as soon as going straight could
//! bring it at least `STEP` closer than any point of this boundary so far
//! (`d(x) - F <= d_min - STEP`), so that successive hit points get closer by at least
//! `STEP`. Back at H, with no such point on the whole loop, the target is unreachable.
//! At a hit it chooses the local direction from the slope of the wall: the way round
//! whose tangent points more nearly at the target.
//!
//! ```text
//!              bearing ok                  hit (d_hat < d_ref + 0.1): H, d_min := d(H),
//! RotateToGoal ----------> Forward ---------------------------------------> WallFollowing(side)
//!      ^                                     side from the wall's slope      |       |
//!      +-------- d(x) - F <= 0  or  d(x) - F <= d_min - STEP ----------------+       | back at H
//!                                                                                    v (latched)
//!                                                                               UNREACHABLE
//! ```
//!
//! Adaptations: F is [`free_range`] in the direction of the target, which this robot
//! can measure only within its front wedge or along a side ray; elsewhere F is taken as
//! 0 ("not free"), so in practice it leaves where the target sweeps into view, at outer
//! corners. F is counted from the hit threshold d_ref + 0.1 m, not the body: the robot
//! stops that short of a wall, so only the rest is progress (without this the leave test
//! fires on the hit itself, where F is about the hit distance). The wall's slope is the
//! RANSAC wall angle of the hit test. Reconstruction: `STEP` = 0.5 m (the original's
//! value is not known to us). The "extended" DistBug's reversal criterion is not
//! implemented.
//!
//! Recognition failures (the paper's section 4.3, [`RecognitionFailures`]) act on the
//! one match of a stored point, the return to H: a false positive ends the run as
//! unreachable wherever the robot is; a false negative misses the pass at H, so the
//! robot goes round once more (the latch is spent). The false-negative draw is held from
//! the hit, as Alg1's per-segment model has it.

use super::BEARING_TOLERANCE;
use super::common::{Phase, Recognition, RecognitionFailures, stream_seeds, turn_towards};
use super::primitives::hit_distance;
use super::primitives::{StoredPoint, free_range};
use crate::controller::{Controller, Events, Observation, Twist};
use crate::geometry::{Vec2, wrap_angle};
use crate::ransac::fit_wall;
use crate::real::Real;
use crate::rng::Pcg32;
use crate::sensors::Side;
use crate::wall_follower::{FollowerConstants, WallFollower};

pub use super::common::State;

/// The least progress a leave must promise over the best point of this boundary, m
/// (reconstruction).
pub const STEP: Real = 0.5;

/// The local direction at a hit, from the wall's fitted angle `alpha` (the RANSAC
/// estimate: the wall's slope in the frame of the rays, 0 when square to the heading)
/// and the target's bearing: the side whose tangent along the wall makes the smaller
/// angle with the bearing. Going round to the left keeps the wall on the right.
/// A tie keeps the default, wall on the left.
///
/// ```
/// use bugnav_core::{Side, algorithms::distbug::choose_side};
/// // A wall square to the heading, the target a little to the right: go right.
/// assert_eq!(choose_side(0.0, -0.2), Side::Left);
/// assert_eq!(choose_side(0.0, 0.2), Side::Right);
/// // A wall whose left end is farther away: its left tangent points ahead-left.
/// assert_eq!(choose_side(0.5, 0.0), Side::Right);
/// assert_eq!(choose_side(0.0, 0.0), Side::Left);
/// ```
pub fn choose_side(alpha: Real, bearing: Real) -> Side {
    let half_pi = crate::real::consts::FRAC_PI_2;
    let left = crate::real::fabs(wrap_angle(half_pi - alpha - bearing));
    let right = crate::real::fabs(wrap_angle(-half_pi - alpha - bearing));
    if left < right {
        Side::Right
    } else {
        Side::Left
    }
}

/// DistBug's leave test (its "range condition"): with F the free range towards the
/// target beyond the hit threshold `d_hit` ([`free_range`]; 0 where the robot cannot see
/// that way), leave if the target is within free range, `d(x) - F <= 0`, or going
/// straight promises a point [`STEP`] closer than `d_min`, the best of this boundary:
/// `d(x) - F <= d_min - STEP`. Shared with CautiousBug.
///
/// ```
/// use bugnav_core::{Observation, algorithms::distbug::range_leave};
/// let obs = Observation::empty(); // open space, target 10 m straight ahead
/// assert!(range_leave(&obs, 0.5, 12.0)); // d - F = 10 - 1.5 <= 12 - 0.5
/// assert!(!range_leave(&obs, 0.5, 8.0)); // 8.5 > 8 - 0.5
/// ```
pub fn range_leave(obs: &Observation, d_hit: Real, d_min: Real) -> bool {
    let d = obs.target.range;
    let free = free_range(&obs.scan, obs.target.bearing).map_or(0.0, |f| (f - d_hit).max(0.0));
    d - free <= 0.0 || d - free <= d_min - STEP
}

/// DistBug (basic).
///
/// ```
/// use bugnav_core::{Controller, Observation, algorithms::distbug::DistBug};
/// let mut b = DistBug::with_defaults(1);
/// b.step(&Observation::empty());
/// assert_eq!(b.state_label(), "forward");
/// assert!(!b.unreachable());
/// ```
#[derive(Clone, Debug)]
pub struct DistBug {
    phase: Phase<State>,
    follower: WallFollower,
    ransac: Pcg32,
    recognition: Recognition,
    side: Side,
    hit: StoredPoint,
    d_min: Real,
    last_bearing: Real,
    unreachable: bool,
    events: Events,
}

impl DistBug {
    /// DistBug with the bugs' follower constants and perfect recognition.
    pub fn with_defaults(seed: u64) -> Self {
        Self::new(FollowerConstants::BUGS, RecognitionFailures::NONE, seed)
    }

    /// DistBug with the given follower constants and recognition failures; `seed`
    /// seeds the RANSAC fit and, in a stream of its own, the failures.
    pub fn new(params: FollowerConstants, failures: RecognitionFailures, seed: u64) -> Self {
        let (ransac, recognition) = stream_seeds(seed);
        DistBug {
            phase: Phase::new(State::RotateToGoal),
            follower: WallFollower::new(params),
            ransac: Pcg32::new(ransac),
            recognition: Recognition::new(failures, recognition),
            side: Side::Left,
            hit: StoredPoint::new(Vec2::ZERO),
            d_min: Real::INFINITY,
            last_bearing: 0.0,
            unreachable: false,
            events: Events::NONE,
        }
    }

    /// The current state.
    pub fn state(&self) -> State {
        self.phase.state
    }

    /// The side of the wall being followed (the local direction chosen at the last hit).
    pub fn side(&self) -> Side {
        self.side
    }
}

impl Controller for DistBug {
    fn step(&mut self, obs: &Observation) -> Twist {
        let p = self.follower.params();
        let d_hit = hit_distance(&p);
        self.events = Events::NONE;
        if self.unreachable {
            return Twist::STOP;
        }
        let x = obs.position;
        let d = obs.target.range;
        match self.phase.state {
            State::RotateToGoal => {
                if crate::real::fabs(obs.target.bearing) < BEARING_TOLERANCE {
                    self.phase.enter(State::Forward, obs.tick);
                }
            }
            State::Forward => {
                if let Some(wall) = fit_wall(&obs.scan, &mut self.ransac)
                    && wall.nearer_than(d_hit)
                {
                    self.hit = StoredPoint::new(x);
                    self.d_min = d;
                    self.recognition.start_segment();
                    self.side = choose_side(wall.angle, obs.target.bearing);
                    self.events.hit = true;
                    self.phase.enter(State::WallFollowing, obs.tick);
                }
            }
            State::WallFollowing => {
                if self.recognition.while_following(self.hit.update(x)) {
                    self.unreachable = true;
                    return Twist::STOP;
                }
                if range_leave(obs, d_hit, self.d_min) {
                    self.last_bearing = obs.target.bearing;
                    self.follower.restart();
                    self.events.leave = true;
                    self.phase.enter(State::RotateToGoal, obs.tick);
                }
                self.d_min = self.d_min.min(d);
            }
        }
        match self.phase.state {
            State::RotateToGoal => turn_towards(&p, self.last_bearing),
            State::Forward => Twist::new(p.forward_speed, 0.0),
            State::WallFollowing => self.follower.follow(self.side, obs),
        }
    }

    fn state_label(&self) -> &'static str {
        if self.unreachable {
            return "unreachable";
        }
        self.phase.state.label(&self.follower)
    }

    fn events(&self) -> Events {
        self.events
    }

    fn unreachable(&self) -> bool {
        self.unreachable
    }
}
