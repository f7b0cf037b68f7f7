//! RandomBug of Xu (2014), on the omnidirectional robot (docs/survey.md, "RandomBug").
//!
//! Once it sees an obstacle on its way, it draws random points in the region it sees to
//! be free and moves towards the one closest to the target, RRT-like.
//!
//! ```text
//!           way to T free to min(R, d)                 every 0.5 s: 50 random points in the
//! ToGoal <-------------------------------- Sampling    visible free region, reachable in a
//!   |  \---- something on the way ---------> |         straight corridor; steer at the one
//!   |                                        |         closest to T
//!   | wall within d_hit ahead                | no point closer to T than x, or no progress
//!   v                                        v         of 0.1 m in 20 s
//! WallFollowing (Com1's) <-------------- ToWall
//!   | closer to T than at the hit, and the way to T free
//!   v
//! ToGoal
//! ```
//!
//! [R] Only the idea is published in what we could read. The region and budgets are the
//! survey's reconstruction: a point is drawn at a uniform angle and at a uniform distance
//! up to the range seen that way less the body and 0.1 m, and kept only if the corridor
//! to it is free; the choice is by `d(p, T)`; the fall-back when sampling makes no
//! progress is Com1's wall following. Its random stream is seeded (same seed, same path).

use super::common::stream_seeds;
use super::primitives::{hit_distance, wall_ahead};
use super::range::{LiveRing, Reading, Ring, bearing_to, corridor_reaches, ring_free_range, steer};
use crate::controller::{Controller, Events, Observation, Twist};
use crate::geometry::Vec2;
use crate::real::Real;
use crate::rng::Pcg32;
use crate::sensors::{MAX_RANGE, Side};
use crate::wall_follower::{FollowerConstants, WallFollower};

/// Points drawn per decision.
pub const SAMPLES: u32 = 50;
/// Ticks of the authors' 10 Hz loop between decisions: 0.5 s.
pub const DECISION_TICKS: u32 = 5;
/// Clearance of a drawn point beyond the body, m.
pub const CLEARANCE: Real = 0.1;
/// Ticks (at 10 Hz) without 0.1 m of progress after which sampling gives up: 20 s.
pub const STALL_TICKS: u32 = 200;
/// The progress that resets the stall timer, m.
pub const PROGRESS: Real = 0.1;

/// The states.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum State {
    /// Straight at T: nothing on the way.
    ToGoal,
    /// Steering at the best drawn point.
    Sampling {
        /// The point, world frame (estimated).
        aim: Vec2,
        /// Tick of the draw.
        since: u32,
    },
    /// Fall-back: at T until the wall is close enough to follow.
    ToWall,
    /// Fall-back: Com1's wall following from a hit at this range to T.
    WallFollowing {
        /// Range to T at the hit, m.
        hit_range: Real,
    },
}

/// RandomBug.
///
/// ```
/// use bugnav_core::{Controller, Observation, sensors::Range, algorithms::randombug::RandomBug};
/// let ring = [Range::OutOfRange; 120];
/// let mut b = RandomBug::with_defaults(3);
/// assert!(b.step(&Observation { ring: &ring, ..Observation::empty() }).v > 0.0);
/// assert_eq!(b.state_label(), "to_goal");
/// ```
#[derive(Clone, Debug)]
pub struct RandomBug {
    state: State,
    follower: WallFollower,
    ransac: Pcg32,
    draws: Pcg32,
    best: Real,
    best_tick: u32,
    events: Events,
}

impl RandomBug {
    /// RandomBug with the bugs' follower constants.
    pub fn with_defaults(seed: u64) -> Self {
        Self::new(FollowerConstants::BUGS, seed)
    }

    /// RandomBug with the given follower constants; `seed` seeds the RANSAC hit test and,
    /// in a stream of its own, the draws.
    pub fn new(params: FollowerConstants, seed: u64) -> Self {
        let (ransac, draws) = stream_seeds(seed);
        RandomBug {
            state: State::ToGoal,
            follower: WallFollower::new(params),
            ransac: Pcg32::new(ransac),
            draws: Pcg32::new(draws),
            best: Real::INFINITY,
            best_tick: 0,
            events: Events::NONE,
        }
    }

    /// The current state.
    pub fn state(&self) -> State {
        self.state
    }

    /// The best of [`SAMPLES`] points drawn in the visible free region, if one is closer
    /// to T than the robot.
    pub fn draw(&mut self, ring: &impl Ring, target: Vec2) -> Option<Vec2> {
        let n = ring.len();
        if n == 0 {
            return None;
        }
        let x = ring.origin();
        let mut best = (target - x).norm();
        let mut chosen = None;
        for _ in 0..SAMPLES {
            let u = self.draws.next_real();
            let v = self.draws.next_real();
            let j = ((u * n as Real) as usize).min(n - 1);
            let seen = match ring.reading(j) {
                Reading::Hit(r) => r,
                Reading::Open => MAX_RANGE,
                Reading::Unseen => continue,
            };
            // Up to the seen range, less the body and the clearance, from the centre.
            let rho = v * (seen - CLEARANCE).max(0.0);
            let angle = ring.angle(j);
            let p = x + Vec2::from_angle(angle) * rho;
            // Only a point nearer than the best so far needs its corridor searched.
            let d = (target - p).norm();
            if d < best && corridor_reaches(ring, angle, rho + CLEARANCE) {
                best = d;
                chosen = Some(p);
            }
        }
        chosen
    }
}

impl Controller for RandomBug {
    fn step(&mut self, obs: &Observation) -> Twist {
        let p = self.follower.params();
        let d_hit = hit_distance(&p);
        self.events = Events::NONE;
        let target = obs.position + obs.target.rel;
        let d = obs.target.range;
        if d < self.best - PROGRESS {
            self.best = d;
            self.best_tick = obs.tick;
        }
        let ring = LiveRing::of(obs);
        let way_free = ring_free_range(&ring, obs.heading + obs.target.bearing)
            .is_some_and(|f| f >= MAX_RANGE.min(d));
        let stalled = (obs.tick - self.best_tick) as Real > p.as_run_ticks(STALL_TICKS);
        match self.state {
            State::ToGoal | State::Sampling { .. } if stalled => self.state = State::ToWall,
            State::ToGoal => {
                if !way_free {
                    self.state = match self.draw(&ring, target) {
                        Some(aim) => State::Sampling {
                            aim,
                            since: obs.tick,
                        },
                        None => State::ToWall,
                    };
                }
            }
            State::Sampling { since, .. } => {
                if way_free {
                    self.state = State::ToGoal;
                } else if (obs.tick - since) as Real >= p.as_run_ticks(DECISION_TICKS) {
                    self.state = match self.draw(&ring, target) {
                        Some(aim) => State::Sampling {
                            aim,
                            since: obs.tick,
                        },
                        None => State::ToWall,
                    };
                }
            }
            State::ToWall => {}
            State::WallFollowing { hit_range } => {
                if d < hit_range && way_free {
                    self.events.leave = true;
                    self.follower.restart();
                    self.best = d;
                    self.best_tick = obs.tick;
                    self.state = State::ToGoal;
                }
            }
        }
        if matches!(
            self.state,
            State::ToGoal | State::Sampling { .. } | State::ToWall
        ) && wall_ahead(&obs.scan, &mut self.ransac, d_hit)
        {
            self.events.hit = true;
            self.follower.restart();
            self.state = State::WallFollowing { hit_range: d };
        }
        match self.state {
            State::ToGoal | State::ToWall => steer(&p, obs.target.bearing),
            State::Sampling { aim, .. } => steer(&p, bearing_to(obs, aim)),
            State::WallFollowing { .. } => self.follower.follow(Side::Left, obs),
        }
    }

    fn state_label(&self) -> &'static str {
        match self.state {
            State::ToGoal => "to_goal",
            State::Sampling { .. } => "sampling",
            State::ToWall => "to_wall",
            State::WallFollowing { .. } => self.follower.state().label(),
        }
    }

    fn events(&self) -> Events {
        self.events
    }
}
