//! WedgeBug of Laubach and Burdick (1999): TangentBug for a robot that sees only a wedge
//! and must turn to see more (docs/survey.md, "WedgeBug"), and the engine of
//! [`super::tangentbug_look`], TangentBug on the paper's robot with a full look-around
//! at each decision.
//!
//! The paper's robot sees 2 m ahead within +/-0.52 rad. Decisions are taken standing
//! still, on a [`DecisionScan`] built from the wedges seen while turning in place:
//!
//! ```text
//!            face T, take the wedge                best node a field-of-view edge:
//! Decide <------------------------------+   +---- turn 60 deg towards it, merge, re-decide
//!   |  T free in view: ToGoal           |   |     (until a true endpoint, T free, or 360 deg)
//!   |  best node O: GoTo(O + 0.5 m)     +---+
//!   |  h stopped decreasing: ToWall
//!   v
//! ToGoal / GoTo --- something within 2 m towards T, or at the waypoint ---> Decide
//!   |  wall within d_hit ahead
//!   v
//! BoundaryFollowing --- d_reach < d_followed ---> Decide;   back at its start ---> UNREACHABLE
//! ```
//!
//! [R] The algorithm's steps are not published in what we could read (only its idea:
//! sense only the data the decision needs). This is the survey's reconstruction: the
//! scan-extension rule above, with TangentBug's node choice and boundary following
//! ([`super::tangentbug`]). [ADAPT] In boundary following, the leave test reads the free
//! range towards T where the wedge or a side ray sees it (no look-around while
//! following); h is compared between decisions (two in a row without a new minimum
//! means it stopped decreasing); a waypoint is abandoned for a new decision after 15 s.

use super::BEARING_TOLERANCE;
use super::common::stream_seeds;
use super::primitives::{free_range, hit_distance, wall_ahead};
use super::range::{Decision, DecisionScan, Waypoints, bearing_to, decide, steer};
use super::tangentbug::{Boundary, BoundaryStep, HTracker};
use crate::controller::{Controller, Events, Observation, Twist};
use crate::geometry::{Vec2, wrap_angle};
use crate::real::Real;
use crate::rng::Pcg32;
use crate::sensors::{MAX_RANGE, Side};
use crate::wall_follower::{FollowerConstants, WallFollower};

/// How much the robot looks before a decision.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Looking {
    /// WedgeBug: face T, then turn one wedge (60 degrees) at a time towards the best
    /// node while it is a field-of-view edge.
    OnDemand,
    /// TangentBug with look-around (P10): a whole turn before every decision.
    Full,
}

/// One wedge's width, the scan-extension turn, rad.
pub const EXTENSION_TURN: Real = crate::real::consts::FRAC_PI_3;
/// A waypoint is reached within this, m.
pub const ARRIVED: Real = 0.25;
/// Seconds (at the authors' 10 Hz: ticks / 10) after which a waypoint not reached is
/// given up for a new decision.
pub const GOTO_TICKS: u32 = 150;
/// Decisions without a new minimum of h after which it has stopped decreasing.
pub const H_STALL_DECISIONS: Real = 2.0;
/// Clearance of the point steered to beside a node, m.
pub const CLEARANCE: Real = 0.5;

/// A look has turned a whole turn once within this of 2 pi, rad: room for the rounding of
/// the sum of its turns (six of pi/3 need not add up to 2 pi exactly; in `f32`, the
/// feature `f32`, they miss it by some 1e-6).
const TURNED_ROUNDING: Real = if crate::real::IS_F32 { 1e-4 } else { 1e-9 };

/// What a decision has seen so far: the decision scan, and how far the robot has turned
/// since it began. It lives only in the states that look ([`State::FaceTarget`],
/// [`State::Scanning`]), and the boundary being followed only in
/// [`State::BoundaryFollowing`]: neither is kept beside the other (40 bytes fewer).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Look {
    /// The wedges merged so far.
    pub scan: DecisionScan,
    /// Turned since the decision began, rad (absolute).
    turned: Real,
    /// The heading of the last tick, rad.
    last_heading: Real,
}

/// The states.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum State {
    /// Turning in place to face the target (WedgeBug, before its first wedge).
    FaceTarget {
        /// The decision begun here.
        look: Look,
    },
    /// Turning in place by `remaining` rad (sign: direction), merging each wedge.
    Scanning {
        /// The decision being looked for.
        look: Look,
        /// Turn still to make, rad (anticlockwise positive).
        remaining: Real,
    },
    /// Straight at T.
    ToGoal,
    /// At a waypoint beside a node.
    GoTo {
        /// The waypoint, world frame (estimated).
        aim: Vec2,
        /// Tick the leg began.
        since: u32,
    },
    /// Trapped: at T until the wall is close enough to follow.
    ToWall,
    /// Following the blocking obstacle.
    BoundaryFollowing {
        /// `d_followed` and where following began.
        boundary: Boundary,
        /// The wall follower, in this state only: it would be restarted whenever
        /// following begins, and a restarted follower reads nothing it remembered before
        /// (it writes every field before reading it), so a fresh one is the same
        /// follower. It shares the bytes of the look (56 bytes fewer; only its 16 bytes
        /// of constants are kept beside the state).
        follower: WallFollower,
    },
}

/// WedgeBug (or TangentBug with look-around).
///
/// ```
/// use bugnav_core::{Controller, Observation, algorithms::wedgebug::WedgeBug};
/// let mut b = WedgeBug::with_defaults(1);
/// b.step(&Observation::empty()); // facing the target already: takes its wedge
/// let cmd = b.step(&Observation::empty());
/// assert!(cmd.v > 0.0); // nothing in view: straight at the target
/// ```
#[derive(Clone, Debug)]
pub struct WedgeBug {
    state: State,
    looking: Looking,
    /// The follower's constants, for every state (the follower itself lives in
    /// [`State::BoundaryFollowing`]).
    constants: FollowerConstants,
    ransac: Pcg32,
    side: Side,
    h: HTracker,
    unreachable: bool,
    events: Events,
}

impl WedgeBug {
    /// WedgeBug with the bugs' follower constants.
    pub fn with_defaults(seed: u64) -> Self {
        Self::new(FollowerConstants::BUGS, Looking::OnDemand, seed)
    }

    /// The engine with the given follower constants and way of looking; `seed` seeds the
    /// RANSAC hit test.
    pub fn new(params: FollowerConstants, looking: Looking, seed: u64) -> Self {
        WedgeBug {
            state: State::FaceTarget {
                look: Look {
                    scan: DecisionScan::new(Vec2::ZERO),
                    turned: 0.0,
                    last_heading: 0.0,
                },
            },
            looking,
            constants: params,
            ransac: Pcg32::new(stream_seeds(seed).0),
            side: Side::Left,
            h: HTracker::new(),
            unreachable: false,
            events: Events::NONE,
        }
    }

    /// The current state.
    pub fn state(&self) -> State {
        self.state
    }

    /// Begins a decision here. Out of line, as [`WedgeBug::decide`] is: each builds a
    /// look or a state of some 200 bytes, and inlined at their several calls in
    /// [`Controller::step`] they made its stack frame 536 bytes on the Cortex-M4F (the
    /// limit is 512; docs/embedded.md, "Footprint").
    #[inline(never)]
    fn look(&mut self, obs: &Observation) {
        let mut look = Look {
            scan: DecisionScan::new(obs.position),
            turned: 0.0,
            last_heading: obs.heading,
        };
        self.state = match self.looking {
            Looking::OnDemand => State::FaceTarget { look },
            Looking::Full => {
                look.scan.add(obs);
                State::Scanning {
                    look,
                    remaining: crate::real::consts::TAU,
                }
            }
        };
    }

    /// The decision on what the current state's look has seen, or a further turn to see
    /// more (out of line, see [`WedgeBug::look`]). It reads the look where it is, in the
    /// state: a copy handed to it would sit in the caller's frame. Called only in the
    /// looking states.
    #[inline(never)]
    fn decide(&mut self, obs: &Observation) {
        let (State::FaceTarget { look } | State::Scanning { look, .. }) = &self.state else {
            return;
        };
        let target = obs.position + obs.target.rel;
        let decision = decide(
            &look.scan,
            target,
            Waypoints::Tangent {
                clearance: CLEARANCE,
            },
        );
        if let Decision::Node {
            fov_edge: true,
            wall_side,
            ..
        } = decision
            && look.turned < crate::real::consts::TAU - TURNED_ROUNDING
            && !look.scan.complete()
        {
            // The obstacle may go on out of view: look that way (its free side).
            let sense = wall_side.flipped().sign();
            let turn = EXTENSION_TURN.min(crate::real::consts::TAU - look.turned);
            match &mut self.state {
                State::Scanning { remaining, .. } => *remaining = sense * turn,
                State::FaceTarget { look } => {
                    let look = *look;
                    self.state = State::Scanning {
                        look,
                        remaining: sense * turn,
                    };
                }
                _ => {}
            }
            return;
        }
        self.state = match decision {
            Decision::Goal => State::ToGoal,
            Decision::Node {
                aim, h, wall_side, ..
            } => {
                self.side = wall_side;
                if self.h.trapped(h, H_STALL_DECISIONS) {
                    State::ToWall
                } else {
                    State::GoTo {
                        aim,
                        since: obs.tick,
                    }
                }
            }
            Decision::Blocked => State::ToWall,
        };
    }

    /// Begins following the obstacle ahead (out of line, see [`WedgeBug::look`]: the
    /// state it builds holds a wall follower and the boundary).
    #[inline(never)]
    fn follow(&mut self, obs: &Observation) {
        self.events.hit = true;
        self.state = State::BoundaryFollowing {
            boundary: Boundary::start(obs.position),
            follower: WallFollower::new(self.constants),
        };
    }
}

impl Controller for WedgeBug {
    fn step(&mut self, obs: &Observation) -> Twist {
        let p = self.constants.params();
        let d_hit = hit_distance(&p);
        self.events = Events::NONE;
        if self.unreachable {
            return Twist::STOP;
        }
        if obs.tick == 0 {
            self.look(obs);
        }
        match &mut self.state {
            State::FaceTarget { look } => {
                if crate::real::fabs(obs.target.bearing) < BEARING_TOLERANCE {
                    look.scan.add(obs);
                    self.decide(obs);
                }
            }
            State::Scanning { look, remaining } => {
                let step = wrap_angle(obs.heading - look.last_heading);
                look.last_heading = obs.heading;
                look.turned += crate::real::fabs(step);
                let left = if *remaining > 0.0 {
                    (*remaining - step).max(0.0)
                } else {
                    (*remaining - step).min(0.0)
                };
                look.scan.add(obs);
                *remaining = left;
                if left == 0.0 || (look.scan.complete() && self.looking == Looking::Full) {
                    self.decide(obs);
                }
            }
            State::ToGoal => {
                if wall_ahead(&obs.scan, &mut self.ransac, d_hit) {
                    self.follow(obs);
                } else if free_range(&obs.scan, obs.target.bearing)
                    .is_some_and(|f| f < MAX_RANGE.min(obs.target.range))
                {
                    self.look(obs);
                }
            }
            &mut State::GoTo { aim, since } => {
                if wall_ahead(&obs.scan, &mut self.ransac, d_hit) {
                    self.follow(obs);
                } else if (aim - obs.position).norm() < ARRIVED
                    || (obs.tick - since) as Real > p.as_run_ticks(GOTO_TICKS)
                {
                    self.look(obs);
                }
            }
            State::ToWall => {
                if wall_ahead(&obs.scan, &mut self.ransac, d_hit) {
                    self.follow(obs);
                }
            }
            State::BoundaryFollowing { boundary, .. } => match boundary.update(obs, d_hit) {
                BoundaryStep::Follow => {}
                BoundaryStep::Leave => {
                    self.events.leave = true;
                    self.h = HTracker::new();
                    self.look(obs);
                }
                BoundaryStep::Looped => {
                    self.unreachable = true;
                    return Twist::STOP;
                }
            },
        }
        match &mut self.state {
            // Turns in place while the bearing is over 0.035 rad; within it (a decision
            // begun this tick while already facing T) it creeps on towards T.
            State::FaceTarget { .. } => steer(&p, obs.target.bearing * 10.0),
            State::Scanning { remaining, .. } => {
                Twist::new(0.0, p.turn_rate * crate::real::copysign(1.0, *remaining))
            }
            State::ToGoal | State::ToWall => steer(&p, obs.target.bearing),
            State::GoTo { aim, .. } => steer(&p, bearing_to(obs, *aim)),
            State::BoundaryFollowing { follower, .. } => follower.follow(self.side, obs),
        }
    }

    fn state_label(&self) -> &'static str {
        if self.unreachable {
            return "unreachable";
        }
        match &self.state {
            State::FaceTarget { .. } => "face_target",
            State::Scanning { .. } => "scanning",
            State::ToGoal => "to_goal",
            State::GoTo { .. } => "to_node",
            State::ToWall => "to_wall",
            State::BoundaryFollowing { follower, .. } => follower.state().label(),
        }
    }

    fn events(&self) -> Events {
        self.events
    }

    fn unreachable(&self) -> bool {
        self.unreachable
    }
}
