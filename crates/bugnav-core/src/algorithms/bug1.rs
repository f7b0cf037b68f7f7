//! Bug1 of Lumelsky and Stepanov (1986/1987), original semantics, adapted to this robot
//! (docs/survey.md, "Bug1").
//!
//! Bug1 goes round the whole obstacle before it decides anything: from the hit point H
//! it follows the boundary until it is back at H, remembering the point Q of the loop
//! closest to the target and how far along the loop Q was. Then it goes back to Q the
//! shorter way round, and leaves there towards the target. If the straight way to the
//! target from Q runs straight into the obstacle, no leave point on this obstacle can
//! do better, so the target is unreachable. Because it sees the whole boundary first, it
//! never meets an obstacle twice and its path is at most D + 1.5 times the perimeters.
//!
//! ```text
//!              bearing ok            hit (d_hat < d_ref + 0.1): H, Q := H, s := 0
//! RotateToGoal ----------> Forward -----------------------------------------> Circumnavigate
//!   ^    |                   |                                                    |
//!   |    | aligned at Q,     | hit within 0.5 m of Q                 back at H (latched)
//!   |    | wall ahead        v                               s(Q) <= p/2 |        | s(Q) > p/2
//!   |    +-------------> UNREACHABLE                                     |        v
//!   |                                                                    |    Rotate180
//!   |                                                                    |        | turned 3.04 rad
//!   |                                                                    v        v
//!   +---------- at Q: arclength to Q reached and d(x) = d(Q) ------- Return <- TurnComp
//! ```
//!
//! Adaptations: contact is the hit test at d_ref + 0.1 m, and the "boundary" is the
//! curve the wall follower traces at d_ref; back at H is an [`arming_latch`] match; the
//! way back the other way is the reversal manoeuvre of Alg1/Alg2 (a turn in place away
//! from the wall until the heading has changed by [`REVERSAL_ANGLE`], one more tick,
//! then following with the other side); arrival at Q is decided by the arclength and
//! the distance to the target together (see [`Bug1::step`]); the reachability test is
//! the hit test at the end of the turn towards the target at Q, or within
//! [`BLOCKED_PROBE`] of Q. The local direction is fixed: wall on the left.
//!
//! Recognition failures (the paper's section 4.3, [`RecognitionFailures`]) act on the
//! one match of a stored point, the return to H that closes the loop: a false positive
//! closes it early, wherever the robot is; a false negative misses the pass at H, so the
//! robot goes round once more (the latch is spent) and closes the loop the next time.
//! The false-negative draw is held from the hit, as Alg1's per-segment model has it.

use super::BEARING_TOLERANCE;
use super::common::{Phase, Recognition, RecognitionFailures, stream_seeds, turn_towards};
use super::primitives::{Arclength, Turnaround, arming_latch};
use super::primitives::{hit_distance, wall_ahead};
use crate::controller::{Controller, Events, Observation, Twist};
use crate::geometry::Vec2;
use crate::real::Real;
use crate::rng::Pcg32;
use crate::sensors::Side;
use crate::wall_follower::{FollowerConstants, WallFollower};

/// A hit this close to the leave point Q, on the way out, means the straight line from
/// Q towards the target enters the obstacle: the reachability test fails, m.
pub const BLOCKED_PROBE: Real = 0.5;
/// On the way back to Q, the robot looks for Q from this much before the arclength
/// says it is there, m: the loop was closed up to the match radius before H itself.
pub const RETURN_EARLY: Real = 0.6;
/// ... and gives up looking this much after, leaving where it is, m.
pub const RETURN_LATE: Real = 0.8;
/// "At Q": the distance to the target within this of Q's, m.
pub const AT_Q_TOLERANCE: Real = 0.05;

/// Bug1's states.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum State {
    /// Turning in place towards the target (from the start, or at the leave point Q).
    RotateToGoal,
    /// Driving straight at the target.
    Forward,
    /// Going round the whole obstacle from H, wall on the left, updating the registers.
    Circumnavigate,
    /// Turning about, to go back to Q the other way (the shorter one).
    Rotate180,
    /// One more tick of the turn (as Alg1's TURN_COMP).
    TurnComp,
    /// Following the boundary to Q.
    Return,
}

impl State {
    /// The label recorded in trajectories; while following, the follower's state.
    pub fn label(self, follower: &WallFollower) -> &'static str {
        match self {
            State::RotateToGoal => "rotate_to_goal",
            State::Forward => "forward",
            State::Circumnavigate | State::Return => follower.state().label(),
            State::Rotate180 => "rotate_180",
            State::TurnComp => "turn_comp",
        }
    }
}

/// What Bug1 remembers of the current obstacle: the book's three registers.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Registers {
    /// The hit point H (its latch is [`Bug1`]'s `hit_armed`, kept with the other flags).
    hit: Vec2,
    /// The arclength since H (then, on the way back, since the decision at H).
    arclength: Arclength,
    /// The point Q of the loop closest to the target, and its distance to the target.
    q: Vec2,
    q_range: Real,
    /// The arclength to Q from where `arclength` counts: from H while going round; once
    /// the loop is closed, the length to go back to Q the shorter way. One register for
    /// both, since the first is spent by the decision that sets the second.
    q_arclength: Real,
}

impl Registers {
    fn at_hit(x: Vec2, range: Real) -> Self {
        Registers {
            hit: x,
            arclength: Arclength::starting_at(x),
            q: x,
            q_range: range,
            q_arclength: 0.0,
        }
    }
}

/// Bug1.
///
/// ```
/// use bugnav_core::{Controller, Observation, algorithms::bug1::Bug1};
/// let mut b = Bug1::with_defaults(1);
/// b.step(&Observation::empty());
/// assert_eq!(b.state_label(), "forward");
/// assert!(!b.unreachable());
/// ```
#[derive(Clone, Debug)]
pub struct Bug1 {
    phase: Phase<State>,
    follower: WallFollower,
    ransac: Pcg32,
    recognition: Recognition,
    side: Side,
    /// The heading at which the turnaround in progress started (its side is `side`,
    /// set when it starts: a [`Turnaround`] without its own copy of the side).
    turn_heading: Real,
    registers: Registers,
    /// The latch of the hit point H (see [`arming_latch`]).
    hit_armed: bool,
    /// True while the reachability test is still running, from the leave point Q,
    /// `leave_point` (a flag and a point rather than an `Option`: 8 bytes fewer).
    leaving: bool,
    leave_point: Vec2,
    last_bearing: Real,
    unreachable: bool,
    events: Events,
}

impl Bug1 {
    /// Bug1 with the bugs' follower constants and perfect recognition.
    pub fn with_defaults(seed: u64) -> Self {
        Self::new(FollowerConstants::BUGS, RecognitionFailures::NONE, seed)
    }

    /// Bug1 with the given follower constants and recognition failures; `seed` seeds
    /// the RANSAC fit and, in a stream of its own, the failures.
    pub fn new(params: FollowerConstants, failures: RecognitionFailures, seed: u64) -> Self {
        let (ransac, recognition) = stream_seeds(seed);
        Bug1 {
            phase: Phase::new(State::RotateToGoal),
            follower: WallFollower::new(params),
            ransac: Pcg32::new(ransac),
            recognition: Recognition::new(failures, recognition),
            side: Side::Left,
            turn_heading: 0.0,
            registers: Registers::at_hit(Vec2::ZERO, Real::INFINITY),
            hit_armed: false,
            leaving: false,
            leave_point: Vec2::ZERO,
            last_bearing: 0.0,
            unreachable: false,
            events: Events::NONE,
        }
    }

    /// The current state.
    pub fn state(&self) -> State {
        self.phase.state
    }

    /// The leave point Q of the current obstacle so far, and its distance to the target.
    pub fn closest_point(&self) -> (Vec2, Real) {
        (self.registers.q, self.registers.q_range)
    }

    /// The turnaround in progress: started at `turn_heading` when following the side
    /// opposite to `side`, which it turns to.
    fn turnaround(&self) -> Turnaround {
        Turnaround::start(self.side.flipped(), self.turn_heading)
    }

    /// Concludes that the target cannot be reached.
    fn give_up(&mut self) {
        self.unreachable = true;
    }
}

impl Controller for Bug1 {
    /// One tick. Arrival at Q on the way back: Q is where the distance to the target was
    /// smallest, so from [`RETURN_EARLY`] before the arclength to Q the robot leaves as
    /// soon as its distance to the target is within [`AT_Q_TOLERANCE`] of Q's, and at the
    /// latest [`RETURN_LATE`] after it.
    fn step(&mut self, obs: &Observation) -> Twist {
        let p = self.follower.params();
        let d_hit = hit_distance(&p);
        self.events = Events::NONE;
        if self.unreachable {
            return Twist::STOP;
        }
        let x = obs.position;
        match self.phase.state {
            State::RotateToGoal => {
                if crate::real::fabs(obs.target.bearing) < BEARING_TOLERANCE {
                    // The reachability test, right after turning towards the target at Q.
                    if self.leaving && wall_ahead(&obs.scan, &mut self.ransac, d_hit) {
                        self.give_up();
                        return Twist::STOP;
                    }
                    self.phase.enter(State::Forward, obs.tick);
                }
            }
            State::Forward => {
                if self.leaving && (x - self.leave_point).norm() > BLOCKED_PROBE {
                    self.leaving = false;
                }
                if wall_ahead(&obs.scan, &mut self.ransac, d_hit) {
                    if self.leaving {
                        self.give_up();
                        return Twist::STOP;
                    }
                    self.registers = Registers::at_hit(x, obs.target.range);
                    self.hit_armed = false;
                    self.recognition.start_segment();
                    self.side = Side::Left;
                    self.events.hit = true;
                    self.phase.enter(State::Circumnavigate, obs.tick);
                }
            }
            State::Circumnavigate => {
                let r = &mut self.registers;
                r.arclength.update(x);
                if obs.target.range < r.q_range {
                    r.q = x;
                    r.q_range = obs.target.range;
                    r.q_arclength = r.arclength.length;
                }
                let back_at_h = arming_latch(r.hit, &mut self.hit_armed, x);
                if self.recognition.while_following(back_at_h) {
                    // The loop is closed (or the robot believes so): go to Q the
                    // shorter way.
                    let loop_length = r.arclength.length;
                    r.arclength.anchor();
                    if r.q_arclength <= loop_length / 2.0 {
                        // The same way round: the length back is the arclength to Q.
                        self.phase.enter(State::Return, obs.tick);
                    } else {
                        r.q_arclength = loop_length - r.q_arclength;
                        self.turn_heading = obs.heading;
                        self.side = Turnaround::start(self.side, obs.heading).side();
                        self.follower.restart();
                        self.events.reversal = true;
                        self.phase.enter(State::Rotate180, obs.tick);
                    }
                }
            }
            State::Rotate180 => {
                if self.turnaround().complete(obs.heading) {
                    self.phase.enter(State::TurnComp, obs.tick);
                }
            }
            State::TurnComp => self.phase.enter(State::Return, obs.tick),
            State::Return => {
                let r = &mut self.registers;
                r.arclength.update(x);
                let s = r.arclength.length;
                let at_q = s >= r.q_arclength - RETURN_EARLY
                    && obs.target.range <= r.q_range + AT_Q_TOLERANCE;
                if at_q || s >= r.q_arclength + RETURN_LATE {
                    self.leaving = true;
                    self.leave_point = x;
                    self.last_bearing = obs.target.bearing;
                    self.side = Side::Left;
                    self.follower.restart();
                    self.events.leave = true;
                    self.phase.enter(State::RotateToGoal, obs.tick);
                }
            }
        }
        match self.phase.state {
            State::RotateToGoal => turn_towards(&p, self.last_bearing),
            State::Forward => Twist::new(p.forward_speed, 0.0),
            State::Circumnavigate | State::Return => self.follower.follow(self.side, obs),
            State::Rotate180 | State::TurnComp => self.turnaround().twist(&p),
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
