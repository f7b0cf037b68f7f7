//! TangentBug of Kamon, Rivlin and Rimon (1996, 1998) on the omnidirectional robot
//! (docs/survey.md, "TangentBug"), and, with inserted waypoints, InsertBug's engine
//! ([`super::insertbug`]).
//!
//! The robot sees all round to R = 2 m. The endpoints of the range function's
//! continuity intervals are the nodes of its local tangent graph.
//!
//! ```text
//!                  MOTION_TO_GOAL: straight at T if free to min(R, d),
//!                  else at the node O of least h = d(x, O) + d(O, T)
//!                      |                                  ^
//!   h stops decreasing |  or a wall within d_hit ahead    | d_reach < d_followed
//!                      v                                  |
//!                  BOUNDARY_FOLLOWING (side of the last node), d_followed
//!                      |
//!                      | back at the point following began, no leave
//!                      v
//!                  UNREACHABLE
//! ```
//!
//! - `d_followed` is the least distance to T of the followed wall's points sensed since
//!   following began; `d_reach` that of the point where the free corridor towards T
//!   ends (0 when T itself is in free view). Leaving needs `d_reach < d_followed`, so
//!   every leave promises progress, and a whole loop without one means T is enclosed.
//! - [ADAPT] Nodes are aimed at not on the wall but 0.5 m beside it, on the free side
//!   (the reference implementation's clearance point). "h stops decreasing" is: `h` above
//!   its running minimum by 0.05 m for 3 ticks in a row, or no new minimum lower by 0.05 m
//!   for 3 s (around an obstacle that rings T, h is flat, never rising). From there the
//!   robot drives at T until the wall is within d_hit ahead, the bugs' hit, and follows it
//!   with the survey's wall follower. Points of the followed wall are those sensed within
//!   1 m of the body. The loop test is the survey's stored-point match (0.5 m, armed
//!   1 m away).

use super::primitives::{StoredPoint, hit_distance, wall_ahead};
use super::range::{
    Decision, LiveRing, Waypoints, bearing_to, decide, driving, for_each_sensed_reading,
    free_towards_target, sensed_point, steer,
};
use crate::controller::{Controller, Events, Observation, Twist};
use crate::geometry::Vec2;
use crate::real::Real;
use crate::rng::Pcg32;
use crate::sensors::BODY_RADIUS;
use crate::sensors::{MAX_RANGE, Side};
use crate::wall_follower::{FollowerConstants, WallFollower};

use super::common::stream_seeds;

/// Hysteresis of the "h rises" test, m.
pub const H_HYSTERESIS: Real = 0.05;
/// Ticks in a row h must stay above its minimum plus the hysteresis.
pub const H_RISE_TICKS: u8 = 3;
/// Ticks of the authors' 10 Hz loop without a new minimum of h (by the hysteresis) after
/// which h has "stopped decreasing": 3 s.
pub const H_STALL_TICKS: u32 = 30;
/// Wall points within this of the body count as the followed obstacle's, m.
pub const FOLLOWED_WITHIN: Real = 1.0;
/// The least free range towards T a leave needs beyond the hit distance, m: room to move.
pub const LEAVE_ROOM: Real = 0.1;

/// The states.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum State {
    /// Straight at T, or at the best node.
    MotionToGoal,
    /// Trapped: at T until the wall is close enough to follow.
    ToWall,
    /// Following the blocking obstacle.
    BoundaryFollowing,
}

/// Running minimum of h with the rise and stall tests.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HTracker {
    min: Real,
    rises: u8,
    since_min: u32,
}

impl HTracker {
    /// Nothing seen yet.
    pub const fn new() -> Self {
        HTracker {
            min: Real::INFINITY,
            rises: 0,
            since_min: 0,
        }
    }
    /// Feeds this decision's h; true when h has stopped decreasing (risen above its
    /// minimum plus [`H_HYSTERESIS`] `H_RISE_TICKS` times in a row, or no new minimum for
    /// `stall` decisions).
    ///
    /// ```
    /// use bugnav_core::algorithms::tangentbug::HTracker;
    /// let mut h = HTracker::new();
    /// assert!(!h.trapped(5.0, 30.0) && !h.trapped(4.0, 30.0));
    /// assert!(!h.trapped(4.1, 30.0) && !h.trapped(4.1, 30.0));
    /// assert!(h.trapped(4.1, 30.0)); // three rises in a row
    /// ```
    pub fn trapped(&mut self, h: Real, stall: Real) -> bool {
        if h < self.min - H_HYSTERESIS {
            self.min = h;
            self.since_min = 0;
        } else {
            self.min = self.min.min(h);
            self.since_min += 1;
        }
        if h > self.min + H_HYSTERESIS {
            self.rises += 1;
        } else {
            self.rises = 0;
        }
        self.rises >= H_RISE_TICKS || self.since_min as Real >= stall
    }
}

impl Default for HTracker {
    fn default() -> Self {
        Self::new()
    }
}

/// The boundary-following half shared by TangentBug, InsertBug and the wedge-robot
/// versions: `d_followed`, the leave test `d_reach < d_followed`, and the loop test.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Boundary {
    /// Least distance to T of the followed wall's points since following began, m.
    pub d_followed: Real,
    anchor: StoredPoint,
}

impl Boundary {
    /// Following begins at `x`.
    pub fn start(x: Vec2) -> Self {
        Boundary {
            d_followed: Real::INFINITY,
            anchor: StoredPoint::new(x),
        }
    }

    /// One tick of following; the answer says what to do.
    pub fn update(&mut self, obs: &Observation, d_hit: Real) -> BoundaryStep {
        let target = obs.position + obs.target.rel;
        self.d_followed = nearest_followed(obs, target, self.d_followed);
        if let Some(free) = free_towards_target(obs) {
            let d = obs.target.range;
            let d_reach = if free >= MAX_RANGE.min(d) {
                (d - MAX_RANGE).max(0.0)
            } else {
                d - free
            };
            if d_reach < self.d_followed && free > d_hit + LEAVE_ROOM {
                return BoundaryStep::Leave;
            }
        }
        if self.anchor.update(obs.position) {
            return BoundaryStep::Looped;
        }
        BoundaryStep::Follow
    }
}

/// `d_followed` lowered to the least distance to `target` of the wall points sensed
/// this tick within [`FOLLOWED_WITHIN`] (those of [`for_each_sensed_reading`], in its
/// order), out of line (docs/embedded.md, "Footprint").
#[inline(never)]
fn nearest_followed(obs: &Observation, target: Vec2, mut d_followed: Real) -> Real {
    // A point seen at range d is at least `|T - x| - (radius + d)` from T: where that
    // is already beyond d_followed (with room for rounding), the point cannot lower
    // it and its sine and cosine are not taken. The minimum is the same, bit for bit.
    let from_here = (target - obs.position).norm();
    // (In `f32`, the feature `f32`, rounding is some 1e-7 of the distances, not 1e-16.)
    let slack = if crate::real::IS_F32 { 1e-5 } else { 1e-9 } * (1.0 + from_here);
    // The ray's angle (on the ring a division) is worked out only for a point that can
    // lower it.
    for_each_sensed_reading(obs, FOLLOWED_WITHIN, |ray, d| {
        if from_here - (BODY_RADIUS + d) > d_followed + slack {
            return;
        }
        d_followed = d_followed.min((target - sensed_point(obs, ray.angle(), d)).norm());
    });
    d_followed
}

/// [`decide`] on this tick's ring, out of line: its walk of the ring's endpoints keeps
/// its own frame rather than adding to TangentBug's step's (docs/embedded.md,
/// "Footprint").
#[inline(never)]
fn decide_apart(obs: &Observation, target: Vec2, waypoints: Waypoints) -> Decision {
    decide(&LiveRing::of(obs), target, waypoints)
}

/// What [`Boundary::update`] found.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BoundaryStep {
    /// Keep following.
    Follow,
    /// `d_reach < d_followed`: leave towards T.
    Leave,
    /// Back where following began without a leave: T is unreachable.
    Looped,
}

/// TangentBug (or InsertBug, by its [`Waypoints`]).
///
/// ```
/// use bugnav_core::{Controller, Observation, sensors::Range, algorithms::tangentbug::TangentBug};
/// let ring = [Range::OutOfRange; 120];
/// let mut b = TangentBug::with_defaults(1);
/// let cmd = b.step(&Observation { ring: &ring, ..Observation::empty() });
/// assert!(cmd.v > 0.0); // the target is in free view, straight ahead
/// assert_eq!(b.state_label(), "motion_to_goal");
/// ```
#[derive(Clone, Debug)]
pub struct TangentBug {
    state: State,
    waypoints: Waypoints,
    follower: WallFollower,
    ransac: Pcg32,
    side: Side,
    h: HTracker,
    boundary: Boundary,
    unreachable: bool,
    events: Events,
}

impl TangentBug {
    /// TangentBug with the bugs' follower constants.
    pub fn with_defaults(seed: u64) -> Self {
        Self::new(FollowerConstants::BUGS, seed)
    }

    /// TangentBug with the given follower constants; `seed` seeds the RANSAC hit test.
    pub fn new(params: FollowerConstants, seed: u64) -> Self {
        Self::with_waypoints(params, Waypoints::Tangent { clearance: 0.5 }, seed)
    }

    /// The engine with the given way of placing waypoints (InsertBug's).
    pub fn with_waypoints(params: FollowerConstants, waypoints: Waypoints, seed: u64) -> Self {
        TangentBug {
            state: State::MotionToGoal,
            waypoints,
            follower: WallFollower::new(params),
            ransac: Pcg32::new(stream_seeds(seed).0),
            side: Side::Left,
            h: HTracker::new(),
            boundary: Boundary::start(Vec2::ZERO),
            unreachable: false,
            events: Events::NONE,
        }
    }

    /// The current state.
    pub fn state(&self) -> State {
        self.state
    }

    fn follow(&mut self, obs: &Observation) {
        self.boundary = Boundary::start(obs.position);
        self.follower.restart();
        self.events.hit = true;
        self.state = State::BoundaryFollowing;
    }
}

impl Controller for TangentBug {
    fn step(&mut self, obs: &Observation) -> Twist {
        let p = self.follower.params();
        let d_hit = hit_distance(&p);
        self.events = Events::NONE;
        if self.unreachable {
            return Twist::STOP;
        }
        let target = obs.position + obs.target.rel;
        match self.state {
            State::MotionToGoal => {
                if wall_ahead(&obs.scan, &mut self.ransac, d_hit) {
                    self.follow(obs);
                } else {
                    let decision = decide_apart(obs, target, self.waypoints);
                    let (h, bearing) = match decision {
                        Decision::Goal => (obs.target.range, obs.target.bearing),
                        Decision::Node {
                            aim, h, wall_side, ..
                        } => {
                            self.side = wall_side;
                            (h, bearing_to(obs, aim))
                        }
                        Decision::Blocked => (Real::INFINITY, obs.target.bearing),
                    };
                    if self.h.trapped(h, p.as_run_ticks(H_STALL_TICKS)) {
                        self.state = State::ToWall;
                    } else {
                        return steer(&p, bearing);
                    }
                }
            }
            State::ToWall => {
                if driving(obs.target.bearing) && wall_ahead(&obs.scan, &mut self.ransac, d_hit) {
                    self.follow(obs);
                }
            }
            State::BoundaryFollowing => match self.boundary.update(obs, d_hit) {
                BoundaryStep::Follow => {}
                BoundaryStep::Leave => {
                    self.events.leave = true;
                    self.h = HTracker::new();
                    self.state = State::MotionToGoal;
                    return steer(&p, obs.target.bearing);
                }
                BoundaryStep::Looped => {
                    self.unreachable = true;
                    return Twist::STOP;
                }
            },
        }
        match self.state {
            State::MotionToGoal | State::ToWall => steer(&p, obs.target.bearing),
            State::BoundaryFollowing => self.follower.follow(self.side, obs),
        }
    }

    fn state_label(&self) -> &'static str {
        if self.unreachable {
            return "unreachable";
        }
        match self.state {
            State::MotionToGoal => "motion_to_goal",
            State::ToWall => "to_wall",
            State::BoundaryFollowing => self.follower.state().label(),
        }
    }

    fn events(&self) -> Events {
        self.events
    }

    fn unreachable(&self) -> bool {
        self.unreachable
    }
}
