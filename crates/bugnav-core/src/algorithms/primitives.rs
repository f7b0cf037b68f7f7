//! Building blocks of the survey's bugs, written once (docs/survey.md, "Shared
//! primitives"): the M-line crossing test, point matching with an arming latch,
//! arclength since an anchor, the free range towards the target, and the 180 degree
//! turnaround.
//!
//! The five paper bugs keep their as-run tests (the slope-like M-line tolerance, the
//! 1 m square for matching, in [`super::common`]): these are for the other bugs, which
//! follow their original papers, adapted to the robot as documented in each file.
//! Heap-free and `no_std`, like the rest of the core.

use super::com::HIT_MARGIN;
use super::common::{REVERSAL_ANGLE, wall_nearer};
use crate::controller::Twist;
use crate::geometry::{Vec2, wrap_angle};
use crate::real::Real;
use crate::rng::Pcg32;
use crate::sensors::Side;
use crate::sensors::{
    MAX_RANGE, RAY_ANGLES, Range, Scan, WEDGE_HALF_ANGLE, WEDGE_LEN, WEDGE_START,
};
use crate::wall_follower::WallFollowerParams;

/// Default tolerance of [`MLineCrossing`] around the line itself, m.
pub const M_LINE_EPSILON: Real = 0.1;

/// The M-line (start to target) and whether the robot meets it, by sign change.
///
/// The signed offset `e = cross(T - S, x - S) / |T - S|` changes sign, or comes within
/// `epsilon`, when the robot meets the line; the projection `t = dot(T - S, x - S) /
/// |T - S|^2` must lie in (0, 1), i.e. between start and target. Unlike a tolerance
/// band alone, a sign change cannot be stepped over at speed.
///
/// ```
/// use bugnav_core::{Vec2, algorithms::primitives::MLineCrossing};
/// let mut m = MLineCrossing::new(Vec2::new(0.0, 0.0), Vec2::new(10.0, 0.0), 0.1);
/// assert!(!m.update(Vec2::new(3.0, 1.0)));
/// assert!(m.update(Vec2::new(3.2, -0.5))); // crossed between the two ticks
/// assert!(!m.update(Vec2::new(12.0, -0.5)));   // beyond the target: not the M-line
/// ```
#[derive(Clone, Copy, Debug)]
pub struct MLineCrossing {
    start: Vec2,
    target: Vec2,
    epsilon: Real,
    /// The last tick's offset, NaN when there is none (before the first tick, after a
    /// reset): a NaN makes the sign-change test `last * e <= 0` false, exactly as no last
    /// offset does, and saves an `Option`'s 8 bytes.
    last_offset: Real,
}

impl PartialEq for MLineCrossing {
    /// Equal lines, and equal last offsets or none on both.
    fn eq(&self, other: &Self) -> bool {
        let same_last = self.last_offset == other.last_offset
            || (self.last_offset.is_nan() && other.last_offset.is_nan());
        self.start == other.start
            && self.target == other.target
            && self.epsilon == other.epsilon
            && same_last
    }
}

impl MLineCrossing {
    /// The M-line from `start` to `target`, met within `epsilon` metres.
    pub fn new(start: Vec2, target: Vec2, epsilon: Real) -> Self {
        MLineCrossing {
            start,
            target,
            epsilon,
            last_offset: Real::NAN,
        }
    }

    /// The signed lateral offset of `x` from the line, m (positive to the left of S -> T).
    pub fn offset(&self, x: Vec2) -> Real {
        let d = self.target - self.start;
        d.cross(x - self.start) / d.norm().max(1e-12)
    }

    /// Where `x` projects onto the line: 0 at the start, 1 at the target.
    pub fn progress(&self, x: Vec2) -> Real {
        let d = self.target - self.start;
        d.dot(x - self.start) / d.norm2().max(1e-24)
    }

    /// Feeds this tick's position; true if the robot meets the M-line now (its offset
    /// changed sign since the last tick, or is within epsilon, between S and T).
    pub fn update(&mut self, x: Vec2) -> bool {
        let e = self.offset(x);
        // False when there is no last offset (NaN), as for a NaN offset.
        let crossed = self.last_offset * e <= 0.0;
        self.last_offset = e;
        let t = self.progress(x);
        (crossed || e.abs() < self.epsilon) && t > 0.0 && t < 1.0
    }

    /// The line's start S and target T.
    pub fn endpoints(&self) -> (Vec2, Vec2) {
        (self.start, self.target)
    }

    /// Forgets the last offset (after a jump, so that no crossing is invented).
    ///
    /// ```
    /// use bugnav_core::{Vec2, algorithms::primitives::MLineCrossing};
    /// let line = || MLineCrossing::new(Vec2::new(0.0, 0.0), Vec2::new(10.0, 0.0), 0.1);
    /// let mut m = line();
    /// assert!(!m.update(Vec2::new(3.0, 1.0)));
    /// m.reset();
    /// assert_eq!(m, line()); // no last offset, as a fresh one
    /// assert!(!m.update(Vec2::new(3.2, -0.5))); // a sign change across the reset: none
    /// assert!(m.update(Vec2::new(3.4, 0.5))); // this one counts
    /// ```
    pub fn reset(&mut self) {
        self.last_offset = Real::NAN;
    }
}

/// Radius within which a position matches a stored point, m.
pub const MATCH_RADIUS: Real = 0.5;
/// How far the robot must have been from a stored point before a match counts, m.
pub const ARM_RADIUS: Real = 1.0;

/// A stored point (a hit point, say) and whether the robot is back at it, with an
/// arming latch: a match counts only once the robot has been farther than
/// [`ARM_RADIUS`] from the point since it was stored or last matched. Without the
/// latch a robot standing at H would "return to H" on the very next tick.
///
/// ```
/// use bugnav_core::{Vec2, algorithms::primitives::StoredPoint};
/// let mut h = StoredPoint::new(Vec2::new(0.0, 0.0));
/// assert!(!h.update(Vec2::new(0.1, 0.0))); // still at H: not armed yet
/// assert!(!h.update(Vec2::new(3.0, 0.0))); // away: armed
/// assert!(h.update(Vec2::new(0.2, 0.1)));  // back: a match
/// assert!(!h.update(Vec2::new(0.1, 0.1))); // and disarmed again
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StoredPoint {
    /// The point.
    pub point: Vec2,
    armed: bool,
}

impl StoredPoint {
    /// A point just stored (not armed).
    pub fn new(point: Vec2) -> Self {
        StoredPoint {
            point,
            armed: false,
        }
    }

    /// Feeds this tick's position; true on a match (which disarms the latch).
    pub fn update(&mut self, x: Vec2) -> bool {
        arming_latch(self.point, &mut self.armed, x)
    }
}

/// [`StoredPoint::update`] for a point and its latch kept apart, so that a state can
/// keep its latches with its other flags (a [`StoredPoint`] pads its one flag to 8
/// bytes): feeds this tick's position `x`; true on a match (which disarms the latch).
///
/// ```
/// use bugnav_core::{Vec2, algorithms::primitives::arming_latch};
/// let (h, mut armed) = (Vec2::new(0.0, 0.0), false);
/// assert!(!arming_latch(h, &mut armed, Vec2::new(3.0, 0.0))); // away: armed
/// assert!(armed);
/// assert!(arming_latch(h, &mut armed, Vec2::new(0.2, 0.1))); // back: a match
/// assert!(!armed);
/// ```
pub fn arming_latch(point: Vec2, armed: &mut bool, x: Vec2) -> bool {
    let d = (x - point).norm();
    if d > ARM_RADIUS {
        *armed = true;
    }
    if *armed && d < MATCH_RADIUS {
        *armed = false;
        return true;
    }
    false
}

/// Distance travelled (by the position estimate) since an anchor, counted from a first
/// position (so that there is always a last position: no `Option`, 8 bytes fewer).
///
/// ```
/// use bugnav_core::{Vec2, algorithms::primitives::Arclength};
/// let mut s = Arclength::starting_at(Vec2::new(0.0, 0.0));
/// for x in [1.0, 3.0] { s.update(Vec2::new(x, 0.0)); }
/// assert_eq!(s.length, 3.0);
/// s.anchor();
/// assert_eq!(s.length, 0.0);
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Arclength {
    /// Metres since the anchor.
    pub length: Real,
    last: Vec2,
}

impl Arclength {
    /// Nothing travelled yet, at `x`.
    pub const fn starting_at(x: Vec2) -> Self {
        Arclength {
            length: 0.0,
            last: x,
        }
    }

    /// Adds the step to `x`.
    pub fn update(&mut self, x: Vec2) {
        self.length += (x - self.last).norm();
        self.last = x;
    }
    /// Starts counting again from the last position.
    pub fn anchor(&mut self) {
        self.length = 0.0;
    }
}

/// Half-width of the corridor [`free_range`] keeps clear: the body's radius plus 5 cm, m.
pub const CORRIDOR_HALF_WIDTH: Real = 0.085 + 0.05;

/// The free distance towards a bearing (relative to the heading), measured from the
/// body's surface, for a corridor as wide as the robot: the smallest reading among the
/// rays that a wall at their range would put inside the corridor. Defined only where
/// the robot can see: within the front wedge, or within 3 degrees of a side ray; `None`
/// elsewhere (callers treat that as "not free"). Out-of-range rays count as the
/// sensor's range.
///
/// ```
/// use bugnav_core::{sensors::{Scan, Range}, algorithms::primitives::free_range};
/// let mut scan = Scan::open();
/// assert_eq!(free_range(&scan, 0.0), Some(2.0));
/// scan.rays[13] = Range::Hit(0.7); // a wall almost straight ahead
/// assert_eq!(free_range(&scan, 0.0), Some(0.7));
/// assert_eq!(free_range(&scan, 2.5), None); // behind: not visible
/// ```
pub fn free_range(scan: &Scan, bearing: Real) -> Option<Real> {
    let reading = |i: usize| match scan.rays[i] {
        Range::Hit(d) => d,
        Range::OutOfRange => MAX_RANGE,
    };
    if bearing.abs() <= WEDGE_HALF_ANGLE {
        let mut free = MAX_RANGE;
        let wedge = RAY_ANGLES
            .iter()
            .enumerate()
            .skip(WEDGE_START)
            .take(WEDGE_LEN);
        for (i, angle) in wedge {
            let r = reading(i);
            let half = crate::real::asin((CORRIDOR_HALF_WIDTH / r.max(1e-9)).min(1.0));
            if (angle - bearing).abs() <= half {
                free = free.min(r);
            }
        }
        return Some(free);
    }
    let side = Real::to_radians(3.0);
    [crate::sensors::LEFT, crate::sensors::RIGHT]
        .into_iter()
        .find(|&i| (RAY_ANGLES[i] - bearing).abs() <= side)
        .map(reading)
}

/// The 180 degree turnaround (P8; Alg1/Alg2's ROTATE_180 and TURN_COMP, which keep
/// their own as-run copy in [`super::common::Reversal`]), shared by Bug1, Rev1 and Rev2:
/// turn in place away from the wall until the heading has changed by more
/// than [`REVERSAL_ANGLE`], one more tick (the caller's TURN_COMP), then follow with the wall on the other side.
///
/// ```
/// use bugnav_core::{Side, algorithms::primitives::Turnaround, wall_follower::WallFollowerParams};
/// let mut t = Turnaround::start(Side::Left, 0.0);
/// assert_eq!(t.side(), Side::Right);
/// assert!(t.twist(&WallFollowerParams::BUGS).w < 0.0); // away from the left-hand wall
/// assert!(!t.complete(1.5));
/// assert!(t.complete(-3.1));
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Turnaround {
    side: Side,
    start_heading: Real,
}

impl Turnaround {
    /// Starts turning about from following `side` at `heading`.
    pub fn start(side: Side, heading: Real) -> Self {
        Turnaround {
            side: side.flipped(),
            start_heading: heading,
        }
    }
    /// The side to follow after the turn.
    pub fn side(&self) -> Side {
        self.side
    }
    /// True once the heading has turned by more than [`REVERSAL_ANGLE`].
    pub fn complete(&self, heading: Real) -> bool {
        crate::real::fabs(wrap_angle(heading - self.start_heading)) > REVERSAL_ANGLE
    }
    /// The command: in place, in the turn-away sense of the old side (as Alg1's).
    pub fn twist(&self, p: &WallFollowerParams) -> Twist {
        Twist::new(0.0, p.turn_rate * self.side.sign())
    }
}

/// The hit threshold of the survey's bugs, m: one for all of them, the paper bugs' d_ref
/// plus their 0.1 m margin (docs/survey.md, "Hit").
pub fn hit_distance(params: &WallFollowerParams) -> Real {
    params.d_ref + HIT_MARGIN
}

/// The hit test (docs/survey.md, "Hit"): the RANSAC distance of the wall ahead is below
/// `d_hit`. Right after turning towards the target at a leave point it is the
/// blocked-after-rotation check ("Blocked after rotation"): the straight way to the
/// target enters the obstacle here.
///
/// ```
/// use bugnav_core::{rng::Pcg32, sensors::Scan, algorithms::primitives::wall_ahead};
/// assert!(!wall_ahead(&Scan::open(), &mut Pcg32::new(1), 0.5));
/// // A straight wall 0.4 m ahead of the body's centre, across the wedge.
/// assert!(wall_ahead(&Scan::straight_wall(0.4), &mut Pcg32::new(1), 0.5));
/// ```
pub fn wall_ahead(scan: &Scan, rng: &mut Pcg32, d_hit: Real) -> bool {
    wall_nearer(scan, rng, d_hit)
}
