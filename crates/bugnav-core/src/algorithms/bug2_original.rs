//! Bug2 of Lumelsky and Stepanov with the original semantics (docs/survey.md,
//! "Bug2, original semantics"), beside the as-run [`super::bug2`].
//!
//! Bug2 follows an obstacle from the hit point H until it meets the M-line (start to
//! target) at a point closer to the target than H, **and** the straight way towards the
//! target is free there; then it leaves along the M-line. If it comes back to H without
//! having left, the M-line cannot be continued past this obstacle: the target is
//! unreachable.
//!
//! ```text
//!              bearing ok             hit (d_hat < d_ref + 0.1): H, d(H)
//! RotateToGoal ----------> Forward --------------------------------------> WallFollowing
//!                            ^                                              |  ^     |
//!                            |   aligned, no wall ahead: leave              |  |     | back at H
//!                            +----------------------------- CheckLeave <----+  |     v (latched)
//!                                     M-line met, closer than H  |             |  UNREACHABLE
//!                                                                +-------------+
//!                                                  aligned, wall ahead: blocked (same H)
//! ```
//!
//! Adaptations: contact is the hit test at d_ref + 0.1 m (as the other survey bugs);
//! the M-line is met by sign change ([`MLineCrossing`]), not by the as-run slope test;
//! "the way towards the target is free" is tested by turning in place towards the
//! target and asking the hit test (the blocked-after-rotation check); back at H is a
//! [`StoredPoint`] match. A crossing within the match radius of H is not a candidate
//! (the follower's curve starts 0.1 m nearer the wall than the hit, so it would be
//! "closer than H" at H itself), and after a blocked check the robot must move that far
//! before it tries again at the same crossing. The local direction is fixed: wall on
//! the left, as in the as-run Bug2.
//!
//! Recognition failures (the paper's section 4.3, [`RecognitionFailures`]) act on the
//! one match of a stored point, the return to H: a false positive ends the run as
//! unreachable wherever the robot is; a false negative misses the pass at H, so the
//! robot goes round once more (the latch is spent). The false-negative draw is held from
//! the hit, as Alg1's per-segment model has it.

use super::BEARING_TOLERANCE;
use super::common::{Phase, Recognition, RecognitionFailures, stream_seeds, turn_towards};
use super::primitives::{M_LINE_EPSILON, MATCH_RADIUS, MLineCrossing, StoredPoint};
use super::primitives::{hit_distance, wall_ahead};
use crate::controller::{Controller, Events, Observation, Twist};
use crate::geometry::Vec2;
use crate::real::Real;
use crate::rng::Pcg32;
use crate::sensors::Side;
use crate::wall_follower::{FollowerConstants, WallFollower};

/// The states of Bug2 with the original semantics.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum State {
    /// Turning in place towards the target (at the start, and after a leave).
    RotateToGoal,
    /// Driving straight at the target along the M-line.
    Forward,
    /// Following the obstacle's boundary, wall on the left.
    WallFollowing,
    /// On the M-line closer than H: turning towards the target to see whether the way
    /// there is free (then leave) or enters the obstacle (then keep following).
    CheckLeave,
}

impl State {
    /// The label recorded in trajectories; in wall following, the follower's state.
    pub fn label(self, follower: &WallFollower) -> &'static str {
        match self {
            State::RotateToGoal => "rotate_to_goal",
            State::Forward => "forward",
            State::WallFollowing => follower.state().label(),
            State::CheckLeave => "check_leave",
        }
    }
}

/// Bug2, original semantics.
///
/// ```
/// use bugnav_core::{Controller, Observation, algorithms::bug2_original::Bug2Original};
/// let mut b = Bug2Original::with_defaults(1);
/// b.step(&Observation::empty());
/// assert_eq!(b.state_label(), "forward");
/// assert!(!b.unreachable());
/// ```
#[derive(Clone, Debug)]
pub struct Bug2Original {
    phase: Phase<State>,
    follower: WallFollower,
    ransac: Pcg32,
    recognition: Recognition,
    m_line: MLineCrossing,
    hit: StoredPoint,
    hit_range: Real,
    /// Whether a leave check on this obstacle found the way blocked, and where the last
    /// one did (a flag and a point rather than an `Option`: 8 bytes fewer).
    blocked: bool,
    blocked_at: Vec2,
    last_bearing: Real,
    unreachable: bool,
    events: Events,
}

impl Bug2Original {
    /// Bug2 (original) with the bugs' follower constants and perfect recognition.
    pub fn with_defaults(seed: u64) -> Self {
        Self::new(FollowerConstants::BUGS, RecognitionFailures::NONE, seed)
    }

    /// Bug2 (original) with the given follower constants and recognition failures;
    /// `seed` seeds the RANSAC fit and, in a stream of its own, the failures.
    pub fn new(params: FollowerConstants, failures: RecognitionFailures, seed: u64) -> Self {
        let (ransac, recognition) = stream_seeds(seed);
        Bug2Original {
            phase: Phase::new(State::RotateToGoal),
            follower: WallFollower::new(params),
            ransac: Pcg32::new(ransac),
            recognition: Recognition::new(failures, recognition),
            m_line: MLineCrossing::new(Vec2::ZERO, Vec2::new(1.0, 0.0), M_LINE_EPSILON),
            hit: StoredPoint::new(Vec2::ZERO),
            hit_range: Real::INFINITY,
            blocked: false,
            blocked_at: Vec2::ZERO,
            last_bearing: 0.0,
            unreachable: false,
            events: Events::NONE,
        }
    }

    /// The current state.
    pub fn state(&self) -> State {
        self.phase.state
    }
}

impl Controller for Bug2Original {
    fn step(&mut self, obs: &Observation) -> Twist {
        const SIDE: Side = Side::Left;
        let p = self.follower.params();
        let d_hit = hit_distance(&p);
        self.events = Events::NONE;
        if self.unreachable {
            return Twist::STOP;
        }
        let x = obs.position;
        if obs.tick == 0 {
            self.m_line = MLineCrossing::new(x, x + obs.target.rel, M_LINE_EPSILON);
        }
        match self.phase.state {
            State::RotateToGoal => {
                if crate::real::fabs(obs.target.bearing) < BEARING_TOLERANCE {
                    self.phase.enter(State::Forward, obs.tick);
                }
            }
            State::Forward => {
                if wall_ahead(&obs.scan, &mut self.ransac, d_hit) {
                    self.hit = StoredPoint::new(x);
                    self.hit_range = obs.target.range;
                    self.recognition.start_segment();
                    self.blocked = false;
                    self.m_line.reset();
                    self.events.hit = true;
                    self.phase.enter(State::WallFollowing, obs.tick);
                }
            }
            State::WallFollowing => {
                let on_m_line = self.m_line.update(x);
                if self.recognition.while_following(self.hit.update(x)) {
                    self.unreachable = true;
                    return Twist::STOP;
                }
                let clear_of = |q: Vec2| (x - q).norm() > MATCH_RADIUS;
                if on_m_line
                    && obs.target.range < self.hit_range
                    && clear_of(self.hit.point)
                    && (!self.blocked || clear_of(self.blocked_at))
                {
                    self.last_bearing = obs.target.bearing;
                    self.phase.enter(State::CheckLeave, obs.tick);
                }
            }
            State::CheckLeave => {
                if crate::real::fabs(obs.target.bearing) < BEARING_TOLERANCE {
                    self.follower.restart();
                    if wall_ahead(&obs.scan, &mut self.ransac, d_hit) {
                        // The line towards the target enters the obstacle here: keep
                        // following, with the same H.
                        self.blocked = true;
                        self.blocked_at = x;
                        self.phase.enter(State::WallFollowing, obs.tick);
                    } else {
                        self.events.leave = true;
                        self.phase.enter(State::Forward, obs.tick);
                    }
                }
            }
        }
        match self.phase.state {
            State::RotateToGoal | State::CheckLeave => turn_towards(&p, self.last_bearing),
            State::Forward => Twist::new(p.forward_speed, 0.0),
            State::WallFollowing => self.follower.follow(SIDE, obs),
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
