//! VisBug-21 of Lumelsky and Skewis (1988, 1990), on the omnidirectional robot
//! (docs/survey.md, "VisBug-21").
//!
//! VisBug-21 is Bug2 with vision: it keeps Bug2's bookkeeping (the M-line, the hit
//! point H) but, while following an obstacle, takes a shortcut to any M-line point it
//! can see and reach that is closer to the target than H, instead of following the
//! boundary round to it. Its intermediate targets stay on Bug2's path, so its path is
//! Bug2's with stretches replaced by straight free segments.
//!
//! ```text
//!            hit (d_hat < d_ref + 0.1): H, d(H)
//! ToTarget -----------------------------------> WallFollowing (wall on the left)
//!    ^                                           |        |
//!    |  at P                                     |        | back at H, no shortcut
//!    +----------- ToPoint(P) <-------------------+        v (latched)
//!                   visible M-line point P, |PT| < |HT|, UNREACHABLE
//!                   corridor to P free
//! ```
//!
//! [ADAPT] The survey's implementation of the procedure Compute T_i-21: Bug2 plus its two
//! shortcut rules. (1) While following, the M-line is searched from T backwards in 0.1 m
//! steps for the point P closest to T that lies within the sensor's reach, is closer to
//! T than H by 0.1 m, and can be reached by a corridor as wide as the robot, free to the
//! hit distance beyond P
//! ([`ring_free_range`](super::range::ring_free_range)); the robot leaves and drives straight to P, then goes on along
//! the M-line as Bug2 does. (2) On the M-line, the view showing the line blocked ahead
//! is the coming hit point: the robot drives on to it. The book's "main semiplane"
//! condition is left out (the closer-than-H rule alone keeps the targets on Bug2's
//! path for the obstacles of our maps). Shortcuts lead at least 0.5 m; nearer, Bug2's
//! own leave applies: the M-line met (by sign change) closer than H by 0.1 m with the way
//! to T free beyond the hit distance. VisBug-22, which also follows quasi-Bug2
//! segments, is not implemented: the steps of its procedure are not in the sources we
//! could read.

use super::common::stream_seeds;
use super::primitives::{M_LINE_EPSILON, MLineCrossing, StoredPoint, hit_distance, wall_ahead};
use super::range::{LiveRing, bearing_to, corridor_reaches, driving, free_towards_target, steer};
use super::tangentbug::LEAVE_ROOM;
use crate::controller::{Controller, Events, Observation, Twist};
use crate::geometry::Vec2;
use crate::real::Real;
use crate::rng::Pcg32;
use crate::sensors::{BODY_RADIUS, MAX_RANGE, Side};
use crate::wall_follower::{FollowerConstants, WallFollower};

/// Step of the search along the M-line, m.
pub const M_LINE_STEP: Real = 0.1;
/// How much closer to T than H a shortcut's point must be, m.
pub const CLOSER_BY: Real = 0.1;
/// A shortcut's point is reached within this, m.
pub const ARRIVED: Real = 0.2;
/// A shortcut leads at least this far, m: nearer M-line points are Bug2's own leave.
pub const MIN_SHORTCUT: Real = 0.5;

/// The states.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum State {
    /// Along the M-line (straight at T).
    ToTarget,
    /// Following the obstacle from H.
    WallFollowing,
    /// Straight to a visible M-line point.
    ToPoint {
        /// The point, world frame (estimated).
        p: Vec2,
    },
}

/// VisBug-21.
///
/// ```
/// use bugnav_core::{Controller, Observation, sensors::Range, algorithms::visbug21::VisBug21};
/// let ring = [Range::OutOfRange; 120];
/// let mut b = VisBug21::with_defaults(1);
/// assert!(b.step(&Observation { ring: &ring, ..Observation::empty() }).v > 0.0);
/// ```
#[derive(Clone, Debug)]
pub struct VisBug21 {
    state: State,
    follower: WallFollower,
    ransac: Pcg32,
    m_line: Option<MLineCrossing>,
    hit: StoredPoint,
    hit_range: Real,
    unreachable: bool,
    events: Events,
}

impl VisBug21 {
    /// VisBug-21 with the bugs' follower constants.
    pub fn with_defaults(seed: u64) -> Self {
        Self::new(FollowerConstants::BUGS, seed)
    }

    /// VisBug-21 with the given follower constants; `seed` seeds the RANSAC hit test.
    pub fn new(params: FollowerConstants, seed: u64) -> Self {
        VisBug21 {
            state: State::ToTarget,
            follower: WallFollower::new(params),
            ransac: Pcg32::new(stream_seeds(seed).0),
            m_line: None,
            hit: StoredPoint::new(Vec2::ZERO),
            hit_range: Real::INFINITY,
            unreachable: false,
            events: Events::NONE,
        }
    }

    /// The current state.
    pub fn state(&self) -> State {
        self.state
    }

    /// The visible, reachable M-line point closest to T and closer than H by
    /// [`CLOSER_BY`] (rule 1), if any: the corridor to it must be free to `d_hit` beyond
    /// it, and the M-line seen free from it towards T for `d_hit` + 0.1 m (so that it
    /// lies past the obstacle, not in front of it).
    pub fn shortcut(&self, obs: &Observation, d_hit: Real) -> Option<Vec2> {
        let (s, t) = self.m_line?.endpoints();
        let ring = LiveRing::of(obs);
        let x = obs.position;
        let line = t - s;
        let len = line.norm();
        if len < 1e-9 {
            return None;
        }
        let dir = line * (1.0 / len);
        let reach = BODY_RADIUS + MAX_RANGE;
        let mut along = 0.0;
        while along < len {
            let p = t - dir * along;
            along += M_LINE_STEP;
            if (t - p).norm() >= self.hit_range - CLOSER_BY {
                break;
            }
            if dist_ok(x, p, reach) && corridor_free(&ring, x, p, d_hit) {
                // The segment P-T must not enter the obstacle at P: the M-line is seen
                // free for the hit distance beyond P too.
                let beyond = p + dir * (d_hit + LEAVE_ROOM).min((t - p).norm());
                if corridor_free(&ring, x, beyond, 0.0) {
                    return Some(p);
                }
            }
        }
        None
    }
}

/// A shortcut's point lies within the sensor's reach and at least [`MIN_SHORTCUT`] away.
fn dist_ok(x: Vec2, p: Vec2, reach: Real) -> bool {
    let d = (p - x).norm();
    (MIN_SHORTCUT..=reach).contains(&d)
}

/// The corridor from `x` to `p` is seen free, and for `beyond` metres past `p`.
fn corridor_free(ring: &LiveRing, x: Vec2, p: Vec2, beyond: Real) -> bool {
    let to_p = p - x;
    corridor_reaches(
        ring,
        crate::real::atan2(to_p.y, to_p.x),
        to_p.norm() + beyond,
    )
}

impl Controller for VisBug21 {
    fn step(&mut self, obs: &Observation) -> Twist {
        let p = self.follower.params();
        let d_hit = hit_distance(&p);
        self.events = Events::NONE;
        if self.unreachable {
            return Twist::STOP;
        }
        let x = obs.position;
        // The M-line: from where the run began to the target.
        let on_m_line = self
            .m_line
            .get_or_insert_with(|| MLineCrossing::new(x, x + obs.target.rel, M_LINE_EPSILON))
            .update(x);
        match self.state {
            State::ToTarget | State::ToPoint { .. } => {
                let bearing = match self.state {
                    State::ToPoint { p: point } => bearing_to(obs, point),
                    _ => obs.target.bearing,
                };
                if driving(bearing) && wall_ahead(&obs.scan, &mut self.ransac, d_hit) {
                    self.hit = StoredPoint::new(x);
                    self.hit_range = obs.target.range;
                    self.events.hit = true;
                    self.follower.restart();
                    self.state = State::WallFollowing;
                } else if let State::ToPoint { p: point } = self.state
                    && (point - x).norm() < ARRIVED
                {
                    self.state = State::ToTarget;
                }
            }
            State::WallFollowing => {
                if self.hit.update(x) {
                    self.unreachable = true;
                    return Twist::STOP;
                }
                let free = free_towards_target(obs).unwrap_or(0.0);
                if on_m_line
                    && obs.target.range < self.hit_range - CLOSER_BY
                    && free > d_hit + LEAVE_ROOM
                {
                    // Bug2's own leave: on the M-line, closer than H, the way free.
                    self.events.leave = true;
                    self.state = State::ToTarget;
                } else if let Some(point) = self.shortcut(obs, d_hit) {
                    self.events.leave = true;
                    self.state = State::ToPoint { p: point };
                }
            }
        }
        match self.state {
            State::ToTarget => steer(&p, obs.target.bearing),
            State::ToPoint { p: point } => steer(&p, bearing_to(obs, point)),
            State::WallFollowing => self.follower.follow(Side::Left, obs),
        }
    }

    fn state_label(&self) -> &'static str {
        if self.unreachable {
            return "unreachable";
        }
        match self.state {
            State::ToTarget => "to_target",
            State::ToPoint { .. } => "to_m_line_point",
            State::WallFollowing => self.follower.state().label(),
        }
    }

    fn events(&self) -> Events {
        self.events
    }

    fn unreachable(&self) -> bool {
        self.unreachable
    }
}
