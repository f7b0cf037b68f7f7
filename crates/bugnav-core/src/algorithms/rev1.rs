//! Rev1 of Horiuchi and Noborio (ICRA 2001, "...with the alternative following"; paper
//! sections 2.2 and 2.5; docs/survey.md, "Rev1 and Rev2").
//!
//! Rev1 extends Alg1: it keeps a list of its hit points together with the local
//! direction (side) it chose at each, and *alternates*: a new hit point gets the
//! opposite of the last side used, a revisited one the opposite of the side stored
//! there. While following it reverses (Alg1's 180 degree turn) when it meets a stored
//! hit point other than the current one. It leaves as Bug2 and Alg1 do: on the M-line,
//! closer to the target than at the hit point.
//!
//! ```text
//!                 bearing ok       hit: side by the alternation rule ([`RevMemory::at_hit`])
//! RotateToGoal -------------> Forward ---------------------------------------> WallFollowing
//!      ^                         | near the leave point: blocked, same side and H -----^ |  ^
//!      +-- leave: meets the M-line, d(x) < d(H), 0.5 m away from H ----------------------+  |
//!                        TurnComp <-- |heading change| > 3.04 -- Rotate180 <-- stored point, |
//!                        (one tick) ------------------------------------------> once a segment
//! back at H after a reversal: unreachable
//! ```
//!
//! Reconstruction (the paper gives only the alternation; docs/survey.md): points match
//! within 0.5 m with an arming latch ([`arming_latch`]); one reversal per obstacle
//! segment, whose new side is stored at the current hit point and becomes the last side;
//! back at the current hit point without a reversal, it reverses there (to try the
//! other way round); back at it after one, it concludes the target is unreachable. The
//! first side is a parameter (left by default). Adaptation: a wall ahead within 0.5 m of
//! the leave point right after leaving is no new hit (the way to the target enters the
//! same obstacle there): following resumes with the same side and hit point.
//!
//! Recognition failures (the paper's section 4.3, [`RecognitionFailures`], as in Alg1)
//! act on every match of a stored hit point ([`RevCore`]): at a hit, whether it is a
//! revisit (a false negative stores it as new, with the alternated side; a false
//! positive away from any stored point keeps the last side, as a revisit would flip it
//! back — a reconstruction); while following, the meeting of another stored point (a
//! reversal) and the return to the current one (a reversal, or the unreachable verdict).

use super::BEARING_TOLERANCE;
use super::alg1::LEAVE_MARGIN;
pub use super::common::ReversingState as State;
use super::common::{
    CompactPosition, LeaveBearing, Recognition, RecognitionFailures, StoredPosition, away_from,
    stream_seeds, turn_towards,
};
use super::primitives::{M_LINE_EPSILON, MATCH_RADIUS, MLineCrossing, Turnaround, arming_latch};
use super::primitives::{hit_distance, wall_ahead};
use crate::controller::{Controller, Events, Observation, Twist};
use crate::geometry::Vec2;
use crate::real::Real;
use crate::rng::Pcg32;
use crate::sensors::Side;
use crate::wall_follower::{FollowerConstants, WallFollower};

/// How many (hit point, side) pairs Rev1 and Rev2 remember; the oldest is overwritten.
pub const REV_CAPACITY: usize = 8;

/// Rev1/Rev2's memory: the hit points with the side chosen at each, the last side
/// used, and the index of the current hit point.
///
/// Each stored point is a [`StoredPoint`](super::primitives::StoredPoint) (a point and its
/// arming latch) with a side, kept as an array of points in 16-bit fixed point
/// ([`CompactPosition`]) and two bytes of flags (bit `k` for point `k`) rather than as
/// triples: padded, the triples would take 96 bytes for what these hold in 38.
///
/// ```
/// use bugnav_core::{Side, Vec2, algorithms::rev1::RevMemory};
/// let mut m = RevMemory::new(Side::Left);
/// assert_eq!(m.at_hit(Vec2::new(0.0, 0.0)), Side::Right); // new: opposite of the last side
/// assert_eq!(m.at_hit(Vec2::new(5.0, 0.0)), Side::Left);  // new: alternates again
/// assert_eq!(m.at_hit(Vec2::new(0.2, 0.1)), Side::Left);  // revisit: opposite of the stored Right
/// assert_eq!(m.len(), 2);
/// ```
#[derive(Clone, Debug, PartialEq)]
pub struct RevMemory {
    points: [CompactPosition; REV_CAPACITY],
    /// The arming latch of each point ([`arming_latch`]), bit `k` for point `k`.
    armed: u8,
    /// The side chosen at each point, bit `k` for point `k`: set for the right.
    right: u8,
    len: u8,
    next: u8,
    current: u8,
    last_side: Side,
}

// The flags of the points are the bits of a byte.
const _: () = assert!(REV_CAPACITY <= u8::BITS as usize);

impl RevMemory {
    /// Nothing stored; the first hit point gets the opposite of `last_side`.
    pub fn new(last_side: Side) -> Self {
        RevMemory {
            points: [CompactPosition::ZERO; REV_CAPACITY],
            armed: 0,
            right: 0,
            len: 0,
            next: 0,
            current: 0,
            last_side,
        }
    }

    /// Number of stored hit points.
    pub const fn len(&self) -> usize {
        self.len as usize
    }

    /// True when nothing is stored.
    pub const fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// The side used last (the current one while following).
    pub const fn side(&self) -> Side {
        self.last_side
    }

    /// The side stored at point `k`.
    fn side_at(&self, k: usize) -> Side {
        if self.right & (1 << k) != 0 {
            Side::Right
        } else {
            Side::Left
        }
    }

    /// Stores `side` at point `k`.
    fn set_side(&mut self, k: usize, side: Side) {
        match side {
            Side::Right => self.right |= 1 << k,
            Side::Left => self.right &= !(1 << k),
        }
    }

    /// Sets or clears the arming latch of point `k`.
    fn set_armed(&mut self, k: usize, armed: bool) {
        if armed {
            self.armed |= 1 << k;
        } else {
            self.armed &= !(1 << k);
        }
    }

    /// A hit at `x`: a revisit of a stored hit point (within the match radius) takes
    /// the opposite of its stored side and stores that; a new one takes the opposite of
    /// the last side and is appended. Returns the side to follow.
    pub fn at_hit(&mut self, x: Vec2) -> Side {
        self.at_hit_recognising(x, |revisit| revisit)
    }

    /// [`RevMemory::at_hit`] where `recognise` says, from the truth (is `x` within the
    /// match radius of a stored point?), whether the robot believes it is a revisit. A
    /// missed revisit is stored as a new hit point; a believed revisit with no stored
    /// point near keeps the last side (the alternation undone, as a revisit of the last
    /// hit point would have it) and is stored as new.
    pub fn at_hit_recognising(&mut self, x: Vec2, recognise: impl FnOnce(bool) -> bool) -> Side {
        let stored = (0..self.len()).find(|&k| (x - self.points[k].near(x)).norm() < MATCH_RADIUS);
        let believed = recognise(stored.is_some());
        let side = match (stored, believed) {
            (Some(k), true) => {
                let side = self.side_at(k).flipped();
                self.set_armed(k, false);
                self.set_side(k, side);
                self.current = k as u8;
                side
            }
            (_, believed) => {
                let side = if believed {
                    self.last_side
                } else {
                    self.last_side.flipped()
                };
                let next = usize::from(self.next);
                self.points[next] = CompactPosition::of(x);
                self.set_armed(next, false);
                self.set_side(next, side);
                self.current = self.next;
                self.next = ((next + 1) % REV_CAPACITY) as u8;
                self.len = (self.len() + 1).min(REV_CAPACITY) as u8;
                side
            }
        };
        self.last_side = side;
        side
    }

    /// A following tick at `x`: feeds every stored point's latch. Returns (met a stored
    /// point other than the current one, back at the current one).
    pub fn while_following(&mut self, x: Vec2) -> (bool, bool) {
        let (mut other, mut current) = (false, false);
        for k in 0..self.len() {
            let mut armed = self.armed & (1 << k) != 0;
            let met = arming_latch(self.points[k].near(x), &mut armed, x);
            self.set_armed(k, armed);
            if met {
                if k == usize::from(self.current) {
                    current = true;
                } else {
                    other = true;
                }
            }
        }
        (other, current)
    }

    /// A reversal: the side flips, is stored at the current hit point and becomes the
    /// last side. Returns the new side.
    pub fn reverse(&mut self) -> Side {
        let side = self.last_side.flipped();
        if self.len > 0 {
            self.set_side(usize::from(self.current), side);
        }
        self.last_side = side;
        side
    }
}

/// What Rev1 and Rev2 share: the memory, the reversal bookkeeping of a segment, the
/// unreachable verdict, and the recognition of stored hit points (with failures).
#[derive(Clone, Debug, PartialEq)]
pub struct RevCore {
    /// The (hit point, side) list.
    pub memory: RevMemory,
    /// The heading at which the turn in progress began (its side is the memory's, which
    /// the reversal has just flipped: kept once, see [`RevCore::turn`]).
    turn_heading: Real,
    /// The target was concluded unreachable.
    pub unreachable: bool,
    recognition: Recognition,
    /// Returns to the current hit point, after this obstacle segment's reversal, that
    /// mean it has been all the way round: 1 if it reversed at the hit point, 2 if at
    /// another stored point (it passes the hit point once on the way back);
    /// [`NOT_REVERSED`] before the segment's reversal. One byte for what a flag and a
    /// count held: with the flag, the state of Rev1 would not fit in 256 bytes.
    returns_left: u8,
}

/// [`RevCore`]'s count of returns while the segment has not reversed.
const NOT_REVERSED: u8 = u8::MAX;

impl RevCore {
    /// Nothing stored; `first_side` is the side of the first hit point; recognition
    /// failures drawn from a stream seeded by `recognition_seed`.
    pub fn new(first_side: Side, failures: RecognitionFailures, recognition_seed: u64) -> Self {
        RevCore {
            memory: RevMemory::new(first_side.flipped()),
            turn_heading: 0.0,
            unreachable: false,
            recognition: Recognition::new(failures, recognition_seed),
            returns_left: NOT_REVERSED,
        }
    }

    /// A hit at `x` starting a new segment. Returns the side to follow.
    pub fn at_hit(&mut self, x: Vec2) -> Side {
        self.returns_left = NOT_REVERSED;
        let recognition = &mut self.recognition;
        self.memory
            .at_hit_recognising(x, |revisit| recognition.at_hit(revisit))
    }

    /// A following tick at `x` with heading `heading`, current hit point `hit`: true if
    /// a reversal starts (sets [`RevCore::unreachable`] instead when back at the hit
    /// point after a reversal).
    pub fn while_following(&mut self, x: Vec2, hit: Vec2, heading: Real) -> bool {
        let (other, current) = self.memory.while_following(x);
        let other = self.recognition.while_following(other);
        let current = self.recognition.while_following(current);
        let reversed = self.returns_left != NOT_REVERSED;
        if current && reversed {
            self.returns_left = self.returns_left.saturating_sub(1);
            self.unreachable |= self.returns_left == 0;
            return false;
        }
        let start = !reversed && (current || (other && away_from(hit, x, LEAVE_MARGIN)));
        if start {
            self.returns_left = if current { 1 } else { 2 };
            self.turn_heading = heading;
            self.memory.reverse();
        }
        start
    }

    /// The turn in progress: from the side followed before the reversal, at the heading
    /// where it began.
    pub fn turn(&self) -> Turnaround {
        Turnaround::start(self.memory.side().flipped(), self.turn_heading)
    }
}

/// Rev1.
///
/// ```
/// use bugnav_core::{Controller, Observation, algorithms::rev1::Rev1};
/// use bugnav_core::wall_follower::FollowerConstants;
/// use bugnav_core::Side;
/// use bugnav_core::algorithms::common::RecognitionFailures;
/// let mut r = Rev1::new(FollowerConstants::BUGS, Side::Left, RecognitionFailures::NONE, 1);
/// r.step(&Observation::empty());
/// assert_eq!(r.state_label(), "forward");
/// ```
#[derive(Clone, Debug)]
pub struct Rev1 {
    /// The state: no timer beside it (the code's `t0`), which Rev1 never reads.
    state: State,
    follower: WallFollower,
    ransac: Pcg32,
    core: RevCore,
    m_line: MLineCrossing,
    /// The current hit point H, in single precision (8 bytes fewer than a [`Vec2`]; the
    /// box test on it is done on the point widened back, in double precision).
    hit: StoredPosition,
    /// The range to the target at H, `r_H`, m.
    hit_range: Real,
    /// Where it last left an obstacle, in single precision, NaN before its first leave: a
    /// NaN point is within no distance of the robot, exactly as no leave point is, and
    /// saves an `Option`'s 8 bytes and a flag's 8.
    leave_point: StoredPosition,
    last_bearing: LeaveBearing,
    events: Events,
}

impl Rev1 {
    /// Rev1 with the given follower constants, first side and recognition failures;
    /// `seed` seeds its RANSAC stream and, separately, the failures.
    pub fn new(
        params: FollowerConstants,
        first_side: Side,
        failures: RecognitionFailures,
        seed: u64,
    ) -> Self {
        let (ransac, recognition) = stream_seeds(seed);
        Rev1 {
            state: State::RotateToGoal,
            follower: WallFollower::new(params),
            ransac: Pcg32::new(ransac),
            core: RevCore::new(first_side, failures, recognition),
            m_line: MLineCrossing::new(Vec2::ZERO, Vec2::new(1.0, 0.0), M_LINE_EPSILON),
            hit: StoredPosition::ZERO,
            hit_range: Real::INFINITY,
            leave_point: StoredPosition::of(Vec2::new(Real::NAN, Real::NAN)),
            last_bearing: LeaveBearing::NONE,
            events: Events::NONE,
        }
    }

    /// The current state.
    pub fn state(&self) -> State {
        self.state
    }

    /// The side followed (or last followed).
    pub fn side(&self) -> Side {
        self.core.memory.side()
    }
}

impl Controller for Rev1 {
    fn step(&mut self, obs: &Observation) -> Twist {
        let p = self.follower.params();
        self.events = Events::NONE;
        if obs.tick == 0 {
            let target = obs.position + obs.target.rel;
            self.m_line = MLineCrossing::new(obs.position, target, M_LINE_EPSILON);
            // The start as the hit point before the first hit, as `start_as_hit_point`.
            self.hit = StoredPosition::of(obs.position);
            self.hit_range = obs.target.range;
        }
        let d_hit = hit_distance(&p);
        match self.state {
            State::RotateToGoal => {
                if crate::real::fabs(obs.target.bearing) < BEARING_TOLERANCE {
                    self.state = State::Forward;
                }
            }
            State::Forward => {
                if wall_ahead(&obs.scan, &mut self.ransac, d_hit) {
                    // False before the first leave (a NaN distance).
                    let blocked = (obs.position - self.leave_point.get()).norm() < MATCH_RADIUS;
                    if !blocked {
                        self.hit = StoredPosition::of(obs.position);
                        self.hit_range = obs.target.range;
                        self.core.at_hit(obs.position);
                        self.events.hit = true;
                    }
                    self.m_line.reset();
                    self.state = State::WallFollowing;
                }
            }
            State::WallFollowing => {
                let on_m_line = self.m_line.update(obs.position);
                if on_m_line
                    && obs.target.range < self.hit_range
                    && away_from(self.hit.get(), obs.position, LEAVE_MARGIN)
                {
                    self.last_bearing = LeaveBearing::of(obs.target.bearing);
                    self.leave_point = StoredPosition::of(obs.position);
                    self.follower.restart();
                    self.events.leave = true;
                    self.state = State::RotateToGoal;
                } else if self
                    .core
                    .while_following(obs.position, self.hit.get(), obs.heading)
                {
                    self.follower.restart();
                    self.events.reversal = true;
                    self.state = State::Rotate180;
                }
            }
            State::Rotate180 => {
                if self.core.turn().complete(obs.heading) {
                    self.state = State::TurnComp;
                }
            }
            State::TurnComp => {
                self.m_line.reset();
                self.state = State::WallFollowing;
            }
        }
        let side = self.core.memory.side();
        match self.state {
            State::RotateToGoal => turn_towards(&p, self.last_bearing.bearing()),
            State::Forward => Twist::new(p.forward_speed, 0.0),
            State::WallFollowing => self.follower.follow(side, obs),
            State::Rotate180 | State::TurnComp => self.core.turn().twist(&p),
        }
    }

    fn state_label(&self) -> &'static str {
        self.state.label(&self.follower)
    }

    fn events(&self) -> Events {
        self.events
    }

    fn unreachable(&self) -> bool {
        self.core.unreachable
    }
}
