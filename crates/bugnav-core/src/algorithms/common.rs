//! The pieces the bugs share, each written once: the hit test's wall estimate, hit
//! points and the authors' box tests on them, the M-line, the two ways of turning back
//! to the target, and the recognition failures of Alg1/Alg2 (docs/as-run.md section 3.1).

use crate::controller::Twist;
use crate::geometry::Vec2;
use crate::ransac::fit_wall;
use crate::real::Real;
use crate::rng::{Pcg32, mix64};
use crate::sensors::{AS_RUN_OUT_OF_RANGE, Scan, Side};
use crate::wall_follower::{WallFollower, WallFollowerParams};

/// The states of WF-only and of the bugs that never reverse (Com, Com1, Bug2).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum State {
    /// Turning (or arcing around a corner) towards the target.
    RotateToGoal,
    /// Driving straight at the target.
    Forward,
    /// Following the obstacle's boundary.
    WallFollowing,
}

impl State {
    /// The label recorded in trajectories; in wall following, the follower's state.
    pub fn label(self, follower: &WallFollower) -> &'static str {
        match self {
            State::RotateToGoal => "rotate_to_goal",
            State::Forward => "forward",
            State::WallFollowing => follower.state().label(),
        }
    }
}

/// The states of Alg1 and Alg2: [`State`] plus the turnaround of a reversal.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ReversingState {
    /// Turning (or arcing around a corner) towards the target.
    RotateToGoal,
    /// Driving straight at the target.
    Forward,
    /// Following the obstacle's boundary.
    WallFollowing,
    /// Turning about (the paper's "change_local_direction").
    Rotate180,
    /// One more tick of the turn.
    TurnComp,
}

impl ReversingState {
    /// The label recorded in trajectories; in wall following, the follower's state.
    pub fn label(self, follower: &WallFollower) -> &'static str {
        match self {
            ReversingState::RotateToGoal => "rotate_to_goal",
            ReversingState::Forward => "forward",
            ReversingState::WallFollowing => follower.state().label(),
            ReversingState::Rotate180 => "rotate_180",
            ReversingState::TurnComp => "turn_comp",
        }
    }
}

/// A state together with the tick it was entered (the code's `t0`), for the timers.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Phase<S> {
    /// The current state.
    pub state: S,
    /// Tick at which it was entered.
    pub since: u32,
}

impl<S> Phase<S> {
    /// Starts in `state` at tick 0.
    pub const fn new(state: S) -> Self {
        Phase { state, since: 0 }
    }
    /// Enters `state` at `tick`.
    pub fn enter(&mut self, state: S, tick: u32) {
        self.state = state;
        self.since = tick;
    }
    /// Ticks since the state was entered.
    pub fn elapsed(&self, tick: u32) -> u32 {
        tick - self.since
    }
}

/// The hit test's comparison `d_hat < limit`, with the RANSAC distance to the wall
/// ahead `d_hat` taken as 1000 when there is no estimate, as the authors' code had it.
/// [`WallFit::nearer_than`] answers it without computing `d_hat` unless it is near the
/// limit: the same answer and draws.
///
/// ```
/// use bugnav_core::{Scan, rng::Pcg32, algorithms::common::wall_nearer};
/// assert!(wall_nearer(&Scan::straight_wall(0.4), &mut Pcg32::new(1), 0.5));
/// assert!(!wall_nearer(&Scan::open(), &mut Pcg32::new(1), 0.5));
/// ```
pub fn wall_nearer(scan: &Scan, rng: &mut Pcg32, limit: Real) -> bool {
    fit_wall(scan, rng).map_or(AS_RUN_OUT_OF_RANGE < limit, |fit| fit.nearer_than(limit))
}

/// Seeds of the two streams a bug owns, derived from its one seed: one for the RANSAC
/// fit, one for recognition failures, so that neither shifts the other.
pub fn stream_seeds(seed: u64) -> (u64, u64) {
    (
        mix64(seed ^ 0x5241_4E53_4143),
        mix64(seed ^ 0x5245_434F_474E),
    )
}

/// A hit point: where (estimated position) and how far from the target it was.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HitPoint {
    /// Estimated position at the hit, m.
    pub position: Vec2,
    /// Perceived range to the target at the hit, `r_H`, m.
    pub range: Real,
}

/// "Away from H by m" of the authors' code: outside the axis-aligned square of
/// half-width `m` around `h` (`|dx| >= m` or `|dy| >= m`).
pub fn away_from(h: Vec2, p: Vec2, m: Real) -> bool {
    crate::real::fabs(h.x - p.x) >= m || crate::real::fabs(h.y - p.y) >= m
}

/// Half-width of the square in which a position "matches" a stored hit point, m (the
/// wall follower's `location_precision`).
pub const MATCH_HALF_WIDTH: Real = 0.5;

/// "Matches a stored hit point": inside the 1 m x 1 m square around it.
pub fn matches(h: Vec2, p: Vec2) -> bool {
    crate::real::fabs(h.x - p.x) < MATCH_HALF_WIDTH
        && crate::real::fabs(h.y - p.y) < MATCH_HALF_WIDTH
}

/// A remembered position in single precision: 8 bytes where a [`Vec2`] takes 16, for
/// single points kept beside a list (Rev1's current hit point and leave point; the lists
/// themselves are [`CompactPosition`]s). Only the storing rounds (by at most 2^-24 of a
/// coordinate, under 1e-6 m within 16 m of the origin); every test on a stored point is
/// done in double precision on the point widened back, which is exact. No outcome of the
/// paper's study, of the family sweep or of the pinned runs moved when the hit-point
/// memories went from doubles to these.
///
/// ```
/// use bugnav_core::{Vec2, algorithms::common::StoredPosition};
/// let p = StoredPosition::of(Vec2::new(3.25, -1.0));
/// assert_eq!(p.get(), Vec2::new(3.25, -1.0)); // exact where single precision is
/// assert!((StoredPosition::of(Vec2::new(0.1, 0.0)).get().x - 0.1).abs() < 1e-8);
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StoredPosition {
    x: f32,
    y: f32,
}

impl StoredPosition {
    /// The origin.
    pub const ZERO: StoredPosition = StoredPosition { x: 0.0, y: 0.0 };

    /// `p`, rounded to single precision.
    #[allow(clippy::unnecessary_cast)] // a rounding in the default build, exact under `f32`
    pub fn of(p: Vec2) -> Self {
        StoredPosition {
            x: p.x as f32,
            y: p.y as f32,
        }
    }

    /// The stored point, in the controllers' [`Real`] (exact).
    pub fn get(self) -> Vec2 {
        Vec2::new(Real::from(self.x), Real::from(self.y))
    }
}

/// A remembered position in 16-bit fixed point: 4 bytes where a [`StoredPosition`] takes
/// 8, for the lists of many hit points (Alg1/Alg2's 16, Rev1/Rev2's 8), which would not
/// fit the state budget in single precision.
///
/// Each coordinate is kept in steps of 2^-10 m (just under a millimetre: the stored point
/// is within 0.49 mm of the true one on each axis), modulo [`CompactPosition::PERIOD`]
/// (64 m), so that it works the same anywhere in the world frame: a stored point is read
/// back as the point nearest the robot among it and its copies 64 m apart
/// ([`CompactPosition::near`]), which is the stored point itself whenever the robot is
/// within 32 m of it on each axis (every map of the paper's size), and exact in double
/// precision, where every test on it is done. The price of the period: a robot about 64
/// m (or a multiple) from a stored point on one axis and at it on the other would match
/// it too. Unlike single precision the rounding changes results, rarely: a robot that
/// crosses the edge of a match square can be found inside it one tick earlier or later
/// (README, "Memory", counts the paper study's runs this moved).
///
/// ```
/// use bugnav_core::{Vec2, algorithms::common::CompactPosition};
/// let here = Vec2::new(3.0, -1.0);
/// let p = CompactPosition::of(Vec2::new(3.25, -1.0));
/// assert_eq!(p.near(here), Vec2::new(3.25, -1.0)); // exact on the grid
/// let q = CompactPosition::of(Vec2::new(0.1, 0.0)).near(here);
/// assert!((q.x - 0.1).abs() <= 0.5 / 1024.0);
/// // Far from the origin, the same:
/// let far = Vec2::new(1000.0, 250.0);
/// assert_eq!(CompactPosition::of(far + Vec2::new(0.25, 0.0)).near(far), far + Vec2::new(0.25, 0.0));
/// ```
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct CompactPosition {
    x: i16,
    y: i16,
}

impl CompactPosition {
    /// Steps of a coordinate per metre.
    pub const STEPS_PER_METRE: Real = 1024.0;
    /// The period of the stored coordinates, m: 2^16 steps.
    pub const PERIOD: Real = 65536.0 / Self::STEPS_PER_METRE;

    /// The origin.
    pub const ZERO: CompactPosition = CompactPosition { x: 0, y: 0 };

    /// `p`, rounded to the nearest step, modulo the period.
    pub fn of(p: Vec2) -> Self {
        // The float-to-integer cast saturates (NaN to 0), the integer one wraps.
        let steps = |v: Real| (crate::real::round(v * Self::STEPS_PER_METRE) as i64) as i16;
        CompactPosition {
            x: steps(p.x),
            y: steps(p.y),
        }
    }

    /// The stored point as seen from `p`: of it and its copies a period apart, the one
    /// nearest `p` on each axis, in the controllers' [`Real`] (exact).
    pub fn near(self, p: Vec2) -> Vec2 {
        let nearest = |steps: i16, v: Real| {
            let stored = Real::from(steps) / Self::STEPS_PER_METRE;
            stored + Self::PERIOD * crate::real::round((v - stored) / Self::PERIOD)
        };
        Vec2::new(nearest(self.x, p.x), nearest(self.y, p.y))
    }
}

/// How many hit points Alg1 and Alg2 remember.
pub const HIT_POINT_CAPACITY: usize = 16;

/// A fixed-capacity memory of hit points, without heap.
///
/// When full, a new hit point overwrites the oldest one (a ring buffer): loops are
/// detected against the most recent obstacles, and memory stays bounded on a
/// microcontroller. Repeated points (the same in [`CompactPosition`]) are stored once. 16 distinct points cover all but a
/// few runs of the paper's study: 136 of its 10 025 episodes store 5 or more, 9 fill all
/// 16 (and some of those overwrite), so a smaller capacity would change its results.
///
/// ```
/// use bugnav_core::{Vec2, algorithms::common::HitPointList};
/// let mut list = HitPointList::<2>::new();
/// for x in [0.0, 5.0, 5.0, 10.0] { list.push(Vec2::new(x, 0.0)); } // 5 is stored once
/// assert_eq!(list.len(), 2);
/// assert!(!list.any_matches(Vec2::new(0.1, 0.0))); // the oldest was overwritten
/// assert!(list.any_matches(Vec2::new(10.2, 0.3)));
/// ```
#[derive(Clone, Debug, PartialEq)]
pub struct HitPointList<const N: usize> {
    points: [CompactPosition; N],
    /// The count and the next index are bytes (at most 255 points), not `usize`s: 8
    /// bytes fewer.
    len: u8,
    next: u8,
}

impl<const N: usize> HitPointList<N> {
    /// An empty list.
    pub const fn new() -> Self {
        const { assert!(N <= u8::MAX as usize, "at most 255 hit points") };
        HitPointList {
            points: [CompactPosition::ZERO; N],
            len: 0,
            next: 0,
        }
    }
    /// Remembers `p`, overwriting the oldest point when full. A point already stored is
    /// not stored again: matching asks only whether a point is in the list, so this is the
    /// authors' unbounded list exactly as long as it holds at most `N` distinct points
    /// (Alg2 can store the same hit point at every re-leave of one corner).
    pub fn push(&mut self, p: Vec2) {
        let p = CompactPosition::of(p);
        let len = self.len();
        if self.points[..len].contains(&p) {
            return;
        }
        let next = usize::from(self.next);
        self.points[next] = p;
        self.next = ((next + 1) % N) as u8;
        self.len = (len + 1).min(N) as u8;
    }
    /// Number of remembered points.
    pub const fn len(&self) -> usize {
        self.len as usize
    }
    /// True when nothing is remembered.
    pub const fn is_empty(&self) -> bool {
        self.len == 0
    }
    /// True if `p` matches any remembered hit point.
    pub fn any_matches(&self, p: Vec2) -> bool {
        self.points[..self.len()]
            .iter()
            .any(|h| matches(h.near(p), p))
    }
}

impl<const N: usize> Default for HitPointList<N> {
    fn default() -> Self {
        Self::new()
    }
}

/// The M-line: the straight line from the start to the target (paper section 2.2).
///
/// The authors compared slopes, `(T.y - y)/(T.x - x)` against the start's, within 0.1
/// (Bug2) or 0.02 (Alg1), and required `T.x - x > 0`. Their reference slope mixed a
/// relative and an absolute vector, correct only for the paper's diagonal start and
/// target, and a slope cannot describe a vertical line. bugnav measures the same thing
/// in the line's own frame: the angle, seen from the target, between the robot and the
/// start, within a tolerance of half the slope tolerance (for the paper's slope-1 line
/// a slope difference of 0.1 is 0.05 rad to first order), on the start's side of the
/// target. It agrees with the code on the paper's layout and works for any M-line.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MLine {
    /// Unit direction from the start to the target.
    dir: Vec2,
}

impl MLine {
    /// The M-line from the target's position relative to the start.
    pub fn new(target_from_start: Vec2) -> Self {
        let n = target_from_start.norm();
        MLine {
            dir: if n > 0.0 {
                target_from_start * (1.0 / n)
            } else {
                Vec2::new(1.0, 0.0)
            },
        }
    }
    /// Angle between the line and the direction from the robot to the target, rad
    /// (`rel` = target minus robot). Zero on the line.
    pub fn angle_off(&self, rel: Vec2) -> Real {
        crate::real::atan2(self.dir.cross(rel), self.dir.dot(rel))
    }
    /// True if the robot (target at `rel` from it) is on the line within `tolerance`
    /// rad, on the start's side of the target.
    pub fn contains(&self, rel: Vec2, tolerance: Real) -> bool {
        self.dir.dot(rel) > 0.0 && crate::real::fabs(self.angle_off(rel)) < tolerance
    }
}

/// Com, Com1 and Alg2's way back to the target after a leave (as-run 3.1, "corner
/// logic of ROTATE_TO_GOAL"): turn in place away from the wall if this is the run's
/// first rotation or the target was on the open side when leaving; otherwise the target
/// is behind the corner, so drive straight for a while and arc around the corner
/// towards the wall side.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CornerTurn {
    /// Ticks of straight driving before the arc, counted in the authors' 10 Hz ticks
    /// (converted to the controller's rate by [`WallFollowerParams::as_run_ticks`], so
    /// that the straight run is as long at any tick rate; docs/as-run.md section 4.1).
    pub straight_ticks: u32,
    /// Radius of the arc around the corner, m.
    pub arc_radius: Real,
}

impl CornerTurn {
    /// The command, `elapsed` ticks after entering ROTATE_TO_GOAL.
    pub fn twist(
        &self,
        p: &WallFollowerParams,
        side: Side,
        first_rotation: bool,
        last_bearing: Real,
        elapsed: u32,
    ) -> Twist {
        let s = side.sign();
        let target_on_open_side = last_bearing * s < 0.0;
        if first_rotation || target_on_open_side {
            Twist::new(0.0, -p.turn_rate * s)
        } else if (elapsed as Real) < p.as_run_ticks(self.straight_ticks) {
            Twist::new(p.forward_speed, 0.0)
        } else {
            Twist::new(p.forward_speed, s / self.arc_radius)
        }
    }
}

/// Bug2 and Alg1's way back to the target: turn in place towards the side the target
/// was on when leaving (clockwise if it was straight ahead or behind, as at the start).
pub fn turn_towards(p: &WallFollowerParams, last_bearing: Real) -> Twist {
    Twist::new(
        0.0,
        if last_bearing > 0.0 {
            p.turn_rate
        } else {
            -p.turn_rate
        },
    )
}

/// The sign of the target's bearing when leaving: all that [`turn_towards`] and
/// [`CornerTurn::twist`] read of the bearing (which side it was on, or neither, for zero
/// or NaN), in one byte where the bearing takes eight. The bugs with the largest states
/// keep this; [`LeaveBearing::bearing`] gives those functions a bearing of that sign.
///
/// ```
/// use bugnav_core::algorithms::common::LeaveBearing;
/// assert_eq!(LeaveBearing::of(0.3).bearing(), 1.0);
/// assert_eq!(LeaveBearing::of(-2.0).bearing(), -1.0);
/// assert_eq!(LeaveBearing::of(-0.0).bearing(), 0.0);
/// assert_eq!(LeaveBearing::NONE.bearing(), 0.0);
/// ```
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct LeaveBearing(i8);

impl LeaveBearing {
    /// Neither side: the bearing of 0 that a bug assumes before its first leave.
    pub const NONE: LeaveBearing = LeaveBearing(0);

    /// The sign of `bearing`.
    pub fn of(bearing: Real) -> Self {
        LeaveBearing(if bearing > 0.0 {
            1
        } else if bearing < 0.0 {
            -1
        } else {
            0
        })
    }

    /// A bearing of this sign (1, -1 or 0), rad.
    pub fn bearing(self) -> Real {
        Real::from(self.0)
    }
}

/// How false negatives are drawn (docs/as-run.md section 4): the authors' committed code
/// changed between the experiments, and the paper's FN data cannot tell which ran.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FalseNegativeModel {
    /// Commit `2d7ed26` (default): one draw gates the hit-time check, then one draw holds
    /// for the whole wall-following segment; false positives are also tested at the hit.
    PerSegment,
    /// Commit `676effa`: fresh false-positive and false-negative draws every
    /// wall-following tick, and no test at the hit (a true match there always reverses).
    PerTick,
}

/// Hit-point recognition failures of Alg1/Alg2 (paper section 4.3; docs/as-run.md section 4),
/// also drawn by the survey bugs that match stored points (docs/survey.md).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RecognitionFailures {
    /// Probability of a false positive: per wall-following tick, and at each hit.
    pub false_positive: Real,
    /// Probability that a true match is missed (per segment or per tick, see `model`).
    pub false_negative: Real,
    /// How false negatives are drawn.
    pub model: FalseNegativeModel,
}

impl RecognitionFailures {
    /// Perfect recognition.
    pub const NONE: RecognitionFailures = RecognitionFailures {
        false_positive: 0.0,
        false_negative: 0.0,
        model: FalseNegativeModel::PerSegment,
    };
}

impl Default for RecognitionFailures {
    fn default() -> Self {
        Self::NONE
    }
}

/// Recognition of stored hit points, with failures drawn from the bug's own stream.
///
/// The failure rates are kept as their two probabilities and the model side by side
/// rather than as a [`RecognitionFailures`], whose padding would hold nothing: the model
/// and the segment's flag share one word.
#[derive(Clone, Debug, PartialEq)]
pub struct Recognition {
    /// [`RecognitionFailures::false_positive`].
    false_positive: Real,
    /// [`RecognitionFailures::false_negative`].
    false_negative: Real,
    rng: Pcg32,
    /// [`RecognitionFailures::model`].
    model: FalseNegativeModel,
    /// Whether the false-negative draw held for the current segment lets a true match be
    /// recognised (`u_fn > false_negative`): that comparison is all that is read of the
    /// draw, and the probability is fixed, so a flag holds it (7 bytes fewer).
    segment_recognises: bool,
}

impl Recognition {
    /// Recognition with these failure rates, drawing from a stream seeded by `seed`.
    pub fn new(failures: RecognitionFailures, seed: u64) -> Self {
        Recognition {
            false_positive: failures.false_positive,
            false_negative: failures.false_negative,
            rng: Pcg32::new(seed),
            model: failures.model,
            segment_recognises: 1.0 > failures.false_negative, // no segment yet: a draw of 1
        }
    }

    /// At a hit: does the robot believe it is at a stored hit point? `matches` is the
    /// truth (the hit point matches a stored one).
    pub fn at_hit(&mut self, matches: bool) -> bool {
        match self.model {
            FalseNegativeModel::PerSegment => {
                let u_fp = self.rng.next_real();
                let u_fn = self.rng.next_real();
                let recognised =
                    (matches && u_fn > self.false_negative) || u_fp < self.false_positive;
                self.hold_segment_draw(); // for the segment that starts here
                recognised
            }
            FalseNegativeModel::PerTick => matches,
        }
    }

    /// At a hit where there is nothing to recognise (a bug whose memory is only this
    /// obstacle's hit point, as Bug1, DistBug and Bug2 with the original semantics):
    /// starts a segment, drawing the false-negative draw it holds, as
    /// [`Recognition::at_hit`] does, without a hit-time test.
    ///
    /// ```
    /// use bugnav_core::algorithms::common::{Recognition, RecognitionFailures};
    /// let f = RecognitionFailures { false_negative: 0.999_999, ..RecognitionFailures::NONE };
    /// let mut r = Recognition::new(f, 7);
    /// assert!(r.while_following(true)); // no segment yet: the held draw is 1
    /// r.start_segment();
    /// assert!(!r.while_following(true)); // this segment's draw (below 0.999999) misses
    /// ```
    pub fn start_segment(&mut self) {
        match self.model {
            FalseNegativeModel::PerSegment => self.hold_segment_draw(),
            FalseNegativeModel::PerTick => {}
        }
    }

    /// Draws the false-negative draw the segment holds.
    fn hold_segment_draw(&mut self) {
        self.segment_recognises = self.rng.next_real() > self.false_negative;
    }

    /// During a wall-following tick: the same question, for the current position.
    pub fn while_following(&mut self, matches: bool) -> bool {
        let u_fp = self.rng.next_real();
        let recognises = match self.model {
            FalseNegativeModel::PerSegment => self.segment_recognises,
            FalseNegativeModel::PerTick => self.rng.next_real() > self.false_negative,
        };
        (matches && recognises) || u_fp < self.false_positive
    }
}

/// The hit point a bug assumes before its first real hit: the start, at the start's
/// range (the authors' code left these unset; a leave test before any hit then compares
/// against the start).
pub fn start_as_hit_point(position: Vec2, range: Real) -> HitPoint {
    HitPoint { position, range }
}

/// Alg1/Alg2's reversal turn ends once the heading has changed by more than this, rad
/// (the code's 3.04; the paper's "18 degrees" is a typo for 180).
pub const REVERSAL_ANGLE: Real = 3.04;

/// A reversal while following needs the robot this far from the current hit point
/// (the axis-aligned box test), m.
pub const REVERSAL_MARGIN: Real = 0.5;

/// What Alg1 and Alg2 add to Bug2 and Com1: the local direction, a memory of hit
/// points, and the reversal of the direction at a stored one (docs/as-run.md section 3.2).
///
/// - Hit points enter the memory only when the robot leaves ([`Reversal::remember`]),
///   so the current hit point is never "recognised".
/// - At a hit, a recognised hit point flips the side at once, with no turn
///   ([`Reversal::at_hit`]).
/// - While following, a recognised hit point, once per segment and away from the
///   current hit point, starts a turn about ([`Reversal::while_following`]) in the
///   turn-away sense of the old side, which ends past 3.04 rad plus one tick.
/// - Recognition can fail: [`RecognitionFailures`], drawn from the bug's own stream.
#[derive(Clone, Debug, PartialEq)]
pub struct Reversal {
    side: Side,
    recognition: Recognition,
    hit_points: HitPointList<HIT_POINT_CAPACITY>,
    reversed_in_segment: bool,
    start_heading: Real,
}

impl Reversal {
    /// Left-hand following, nothing remembered, failures drawn from `seed`'s stream.
    pub fn new(failures: RecognitionFailures, seed: u64) -> Self {
        Reversal {
            side: Side::Left,
            recognition: Recognition::new(failures, seed),
            hit_points: HitPointList::new(),
            reversed_in_segment: false,
            start_heading: 0.0,
        }
    }

    /// The side of the wall being followed.
    pub fn side(&self) -> Side {
        self.side
    }

    /// At a hit at `position`: if the robot believes it has been here before, flip the
    /// side (no turn). Returns whether it reversed.
    pub fn at_hit(&mut self, position: Vec2) -> bool {
        let reversed = self
            .recognition
            .at_hit(self.hit_points.any_matches(position));
        if reversed {
            self.reversed_in_segment = true;
            self.side = self.side.flipped();
        }
        reversed
    }

    /// A wall-following tick at `position` (current hit point `hit`, heading `heading`):
    /// starts a turnaround and flips the side if a stored hit point is recognised, once
    /// per segment and away from `hit`. Returns whether it did.
    pub fn while_following(&mut self, position: Vec2, hit: Vec2, heading: Real) -> bool {
        let recognised = self
            .recognition
            .while_following(self.hit_points.any_matches(position));
        let start =
            recognised && !self.reversed_in_segment && away_from(hit, position, REVERSAL_MARGIN);
        if start {
            self.side = self.side.flipped();
            self.start_heading = heading;
        }
        start
    }

    /// True once the turnaround is complete (then no more reversals in this segment).
    pub fn turn_complete(&mut self, heading: Real) -> bool {
        let done = crate::real::fabs(crate::geometry::wrap_angle(heading - self.start_heading))
            > REVERSAL_ANGLE;
        self.reversed_in_segment |= done;
        done
    }

    /// The turnaround's command: in place, in the turn-away sense of the old side.
    pub fn turn(&self, p: &WallFollowerParams) -> Twist {
        Twist::new(0.0, p.turn_rate * self.side.sign())
    }

    /// Stores the hit point `hit` on leaving its obstacle.
    pub fn remember(&mut self, hit: Vec2) {
        self.hit_points.push(hit);
    }

    /// Back to free space towards the target: left-hand following again, and a new
    /// segment may reverse once more.
    pub fn new_segment(&mut self) {
        self.reversed_in_segment = false;
        self.side = Side::Left;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn false_positives_per_3000_ticks_match_the_per_tick_probability() {
        // The paper: at p = 0.0005 per tick, "1-2 times" in a 300 s run (1.5 expected).
        for p in [0.0005, 0.0025] {
            let f = RecognitionFailures {
                false_positive: p,
                ..RecognitionFailures::NONE
            };
            let mut r = Recognition::new(f, 9);
            let runs = 2000;
            let events: u32 = (0..runs * 3000)
                .map(|_| u32::from(r.while_following(false)))
                .sum();
            let per_run = events as Real / runs as Real;
            let expected = 3000.0 * p;
            // Poisson: sd of the mean over 2000 runs is sqrt(expected / 2000).
            assert!(
                (per_run - expected).abs() < 4.0 * (expected / runs as Real).sqrt(),
                "p {p}: {per_run} per 3000 ticks"
            );
        }
    }

    #[test]
    fn false_negatives_are_drawn_once_per_segment() {
        let p_fn = 0.4;
        let f = RecognitionFailures {
            false_negative: p_fn,
            ..RecognitionFailures::NONE
        };
        let mut r = Recognition::new(f, 3);
        let segments = 20_000;
        let mut missed = 0;
        for _ in 0..segments {
            r.at_hit(false); // a new segment starts at every hit
            // Within a segment every tick agrees: all recognise a true match, or none.
            let first = r.while_following(true);
            assert!(
                (0..49).all(|_| r.while_following(true) == first),
                "a segment changed its mind"
            );
            missed += usize::from(!first);
        }
        let share = missed as Real / segments as Real;
        assert!((share - p_fn).abs() < 0.015, "missed {share} of segments");
    }

    #[test]
    fn per_tick_false_negatives_are_fresh_each_tick() {
        let f = RecognitionFailures {
            false_negative: 0.4,
            model: FalseNegativeModel::PerTick,
            ..RecognitionFailures::NONE
        };
        let mut r = Recognition::new(f, 5);
        let n = 100_000;
        let missed = (0..n).filter(|_| !r.while_following(true)).count();
        assert!((missed as Real / n as Real - 0.4).abs() < 0.01);
        // And at a hit a true match is always recognised (no test there in this model).
        assert!((0..1000).all(|_| r.at_hit(true)));
    }
}
