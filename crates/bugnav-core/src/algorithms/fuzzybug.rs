//! FuzzyBug of Lee, Adams and Ryoo (1997): Com with a fuzzy choice of the local
//! direction (docs/survey.md, "FuzzyBug").
//!
//! [R] Only the idea is published in what we could read: an adjusted Com with two
//! single-beam sensors pointing forward on both sides, which tell whether the obstacle
//! is closer on the left or on the right, and a fuzzy membership function that decides
//! which side to follow. Everything below the idea is this survey's reconstruction:
//!
//! - the two sensors are the wedge's outermost rays, `r_L` = ray 23 (+0.52 rad) and
//!   `r_R` = ray 4 (-0.52 rad), clamped to [0, 2] m, out of range read as 2 m;
//! - each is fuzzified with three triangular sets: NEAR (0, 0, 1), MEDIUM
//!   (0.5, 1, 1.5) and FAR (1, 2, 2) m;
//! - the rules give a steering output `u` in [-1, 1], +1 meaning "keep the wall on the
//!   left" (turn right), -1 "keep it on the right" (AND is min):
//!
//! | r_L | r_R | u |
//! |---|---|---|
//! | NEAR | FAR | +1 |
//! | FAR | NEAR | -1 |
//! | NEAR | NEAR | -1 if the target is to the left (bearing > 0), else +1 |
//! | MEDIUM | FAR | +0.5 |
//! | FAR | MEDIUM | -0.5 |
//! | otherwise | | 0, weight 1 - (the largest strength above), at least 0 |
//!
//! - `u` is the weighted mean of the rule outputs ([`steering`]); at the hit the side
//!   is the wall on the left for `u > 0` and on the right for `u < 0`, the default
//!   (left) for exactly 0 ([`choose_side`]).
//!
//! The rest is Com, on the survey's primitives: the hit is the survey bugs' hit test
//! ([`wall_ahead`] at [`hit_distance`]); the robot leaves when the way towards the
//! target is free ([`free_range`] in the target's direction reaches the sensor's range
//! or the target) at least [`LEAVE_DISTANCE`] from the hit point. Like Com it has no
//! memory but the hit point and the side, and no unreachability test: in a trap it
//! circles forever.
//!
//! ```text
//!              bearing ok                  hit (d_hat < d_ref + 0.1): H,
//! RotateToGoal ----------> Forward ----------------------------------------> WallFollowing(side)
//!      ^                                     side := fuzzy(r_L, r_R, bearing)         |
//!      |                                                                              |
//!      +------ leave: free range towards T >= min(2 m, d(x, T)), |x - H| >= 0.5 m -----+
//! ```

use super::BEARING_TOLERANCE;
use super::common::{Phase, stream_seeds, turn_towards};
use super::primitives::{free_range, hit_distance, wall_ahead};
use crate::controller::{Controller, Events, Observation, Twist};
use crate::geometry::Vec2;
use crate::real::Real;
use crate::rng::Pcg32;
use crate::sensors::{FRONT_LEFT, FRONT_RIGHT, MAX_RANGE, Range, Side};
use crate::wall_follower::{FollowerConstants, WallFollower};

pub use super::common::State;

/// A leave needs the robot at least this far from the hit point (Euclidean), m
/// (reconstruction).
pub const LEAVE_DISTANCE: Real = 0.5;

/// A reading as the fuzzy inputs take it: clamped to [0, 2] m, out of range as 2 m.
fn input(r: Range) -> Real {
    match r {
        Range::Hit(d) => d.clamp(0.0, MAX_RANGE),
        Range::OutOfRange => MAX_RANGE,
    }
}

/// The triangular membership (a, b, c): 0 outside [a, c], 1 at b, linear between; a
/// shoulder (a = b or b = c) is 1 on its flat end.
fn triangle(x: Real, a: Real, b: Real, c: Real) -> Real {
    if x < a || x > c {
        0.0
    } else if x <= b {
        if b > a { (x - a) / (b - a) } else { 1.0 }
    } else if c > b {
        (c - x) / (c - b)
    } else {
        1.0
    }
}

/// The memberships of one input: (NEAR, MEDIUM, FAR).
fn fuzzify(x: Real) -> (Real, Real, Real) {
    (
        triangle(x, 0.0, 0.0, 1.0),
        triangle(x, 0.5, 1.0, 1.5),
        triangle(x, 1.0, 2.0, 2.0),
    )
}

/// The steering output `u` in [-1, 1] of the rule table (module docs) for the left
/// (+0.52 rad) and right (-0.52 rad) readings and the target's bearing (rad, + = left):
/// +1 keeps the wall on the left, -1 on the right. Pure.
///
/// ```
/// use bugnav_core::{sensors::Range, algorithms::fuzzybug::steering};
/// // The obstacle near on the left, nothing on the right: keep it on the left.
/// assert_eq!(steering(Range::Hit(0.0), Range::OutOfRange, 0.0), 1.0);
/// // Nothing near either side: the "otherwise" rule alone, 0.
/// assert_eq!(steering(Range::OutOfRange, Range::OutOfRange, 0.0), 0.0);
/// // Near on both sides, the target to the left: go round to the left, wall on the right.
/// assert!(steering(Range::Hit(0.3), Range::Hit(0.3), 0.5) < 0.0);
/// ```
pub fn steering(r_left: Range, r_right: Range, target_bearing: Real) -> Real {
    let (l_near, l_medium, l_far) = fuzzify(input(r_left));
    let (r_near, r_medium, r_far) = fuzzify(input(r_right));
    let both_near = if target_bearing > 0.0 { -1.0 } else { 1.0 };
    let rules = [
        (l_near.min(r_far), 1.0),
        (l_far.min(r_near), -1.0),
        (l_near.min(r_near), both_near),
        (l_medium.min(r_far), 0.5),
        (l_far.min(r_medium), -0.5),
    ];
    let strongest = rules.iter().fold(0.0, |m: Real, &(w, _)| m.max(w));
    let otherwise = (1.0 - strongest).max(0.0);
    let (num, den) = rules
        .iter()
        .fold((0.0, otherwise), |(n, d), &(w, u)| (n + w * u, d + w));
    if den > 0.0 { num / den } else { 0.0 }
}

/// The local direction at a hit from the fuzzy steering output ([`steering`]): wall on
/// the left for `u > 0`, on the right for `u < 0`, the default (left) for `u = 0`. Pure.
///
/// ```
/// use bugnav_core::{Side, sensors::Range, algorithms::fuzzybug::choose_side};
/// // The obstacle closer on the left: keep it on the left; closer on the right: right.
/// assert_eq!(choose_side(Range::Hit(0.2), Range::OutOfRange, 0.0), Side::Left);
/// assert_eq!(choose_side(Range::OutOfRange, Range::Hit(0.2), 0.0), Side::Right);
/// // Both near: go round on the target's side (target to the left: wall on the right).
/// assert_eq!(choose_side(Range::Hit(0.3), Range::Hit(0.3), 0.5), Side::Right);
/// assert_eq!(choose_side(Range::Hit(0.3), Range::Hit(0.3), -0.5), Side::Left);
/// // Nothing near: the default.
/// assert_eq!(choose_side(Range::OutOfRange, Range::OutOfRange, 0.5), Side::Left);
/// ```
pub fn choose_side(r_left: Range, r_right: Range, target_bearing: Real) -> Side {
    if steering(r_left, r_right, target_bearing) < 0.0 {
        Side::Right
    } else {
        Side::Left
    }
}

/// FuzzyBug.
///
/// ```
/// use bugnav_core::{Controller, Observation, algorithms::fuzzybug::FuzzyBug};
/// let mut b = FuzzyBug::with_defaults(1);
/// b.step(&Observation::empty());
/// assert_eq!(b.state_label(), "forward"); // the target is straight ahead
/// assert!(!b.unreachable()); // Com has no such test
/// ```
#[derive(Clone, Debug)]
pub struct FuzzyBug {
    phase: Phase<State>,
    follower: WallFollower,
    ransac: Pcg32,
    side: Side,
    hit: Vec2,
    last_bearing: Real,
    events: Events,
}

impl FuzzyBug {
    /// FuzzyBug with the bugs' follower constants.
    pub fn with_defaults(seed: u64) -> Self {
        Self::new(FollowerConstants::BUGS, seed)
    }

    /// FuzzyBug with the given follower constants; `seed` seeds the RANSAC fit.
    pub fn new(params: FollowerConstants, seed: u64) -> Self {
        FuzzyBug {
            phase: Phase::new(State::RotateToGoal),
            follower: WallFollower::new(params),
            ransac: Pcg32::new(stream_seeds(seed).0),
            side: Side::Left,
            hit: Vec2::ZERO,
            last_bearing: 0.0,
            events: Events::NONE,
        }
    }

    /// The current state.
    pub fn state(&self) -> State {
        self.phase.state
    }

    /// The side of the wall being followed (the fuzzy choice at the last hit).
    pub fn side(&self) -> Side {
        self.side
    }
}

impl Controller for FuzzyBug {
    fn step(&mut self, obs: &Observation) -> Twist {
        let p = self.follower.params();
        self.events = Events::NONE;
        let x = obs.position;
        match self.phase.state {
            State::RotateToGoal => {
                if crate::real::fabs(obs.target.bearing) < BEARING_TOLERANCE {
                    self.phase.enter(State::Forward, obs.tick);
                }
            }
            State::Forward => {
                if wall_ahead(&obs.scan, &mut self.ransac, hit_distance(&p)) {
                    self.hit = x;
                    self.side = choose_side(
                        obs.scan.rays[FRONT_LEFT],
                        obs.scan.rays[FRONT_RIGHT],
                        obs.target.bearing,
                    );
                    self.events.hit = true;
                    self.phase.enter(State::WallFollowing, obs.tick);
                }
            }
            State::WallFollowing => {
                let way_is_free = free_range(&obs.scan, obs.target.bearing)
                    .is_some_and(|f| f >= MAX_RANGE || f >= obs.target.range);
                if way_is_free && (x - self.hit).norm() >= LEAVE_DISTANCE {
                    self.last_bearing = obs.target.bearing;
                    self.follower.restart();
                    self.events.leave = true;
                    self.phase.enter(State::RotateToGoal, obs.tick);
                }
            }
        }
        match self.phase.state {
            State::RotateToGoal => turn_towards(&p, self.last_bearing),
            State::Forward => Twist::new(p.forward_speed, 0.0),
            State::WallFollowing => self.follower.follow(self.side, obs),
        }
    }

    fn state_label(&self) -> &'static str {
        self.phase.state.label(&self.follower)
    }

    fn events(&self) -> Events {
        self.events
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::controller::TargetReading;
    use crate::sensors::Scan;

    const FAR: Range = Range::OutOfRange;

    #[test]
    fn memberships_are_the_triangles() {
        assert_eq!(fuzzify(0.0), (1.0, 0.0, 0.0));
        assert_eq!(fuzzify(0.5), (0.5, 0.0, 0.0));
        assert_eq!(fuzzify(1.0), (0.0, 1.0, 0.0));
        assert_eq!(fuzzify(1.5), (0.0, 0.0, 0.5));
        assert_eq!(fuzzify(2.0), (0.0, 0.0, 1.0));
        assert_eq!(input(Range::Hit(3.0)), 2.0);
        assert_eq!(input(Range::Hit(-1.0)), 0.0);
        assert_eq!(input(FAR), 2.0);
    }

    #[test]
    fn rule_table() {
        for bearing in [-1.0, 0.0, 1.0] {
            // Closer on the left: keep the wall on the left; on the right: right.
            assert_eq!(choose_side(Range::Hit(0.3), FAR, bearing), Side::Left);
            assert_eq!(
                choose_side(Range::Hit(0.3), Range::Hit(1.8), bearing),
                Side::Left
            );
            assert_eq!(choose_side(FAR, Range::Hit(0.3), bearing), Side::Right);
            assert_eq!(
                choose_side(Range::Hit(1.8), Range::Hit(0.3), bearing),
                Side::Right
            );
            // MEDIUM against FAR: the weaker rules, same sense.
            assert_eq!(steering(Range::Hit(1.0), FAR, bearing), 0.5);
            assert_eq!(steering(FAR, Range::Hit(1.0), bearing), -0.5);
            assert_eq!(choose_side(Range::Hit(1.0), FAR, bearing), Side::Left);
            assert_eq!(choose_side(FAR, Range::Hit(1.0), bearing), Side::Right);
            // All far: nothing fires but "otherwise", u = 0, the default side.
            assert_eq!(steering(FAR, FAR, bearing), 0.0);
            assert_eq!(choose_side(FAR, FAR, bearing), Side::Left);
        }
        // Near on both sides: go round on the target's side.
        assert_eq!(steering(Range::Hit(0.0), Range::Hit(0.0), 0.5), -1.0);
        assert_eq!(steering(Range::Hit(0.0), Range::Hit(0.0), -0.5), 1.0);
        assert_eq!(
            choose_side(Range::Hit(0.4), Range::Hit(0.4), 0.5),
            Side::Right
        );
        assert_eq!(
            choose_side(Range::Hit(0.4), Range::Hit(0.4), -0.5),
            Side::Left
        );
        // Target straight ahead counts as "not to the left".
        assert_eq!(
            choose_side(Range::Hit(0.4), Range::Hit(0.4), 0.0),
            Side::Left
        );
    }

    #[test]
    fn steering_stays_within_unit_interval() {
        let reading = |i: u32| {
            if i == 25 {
                Range::OutOfRange
            } else {
                Range::Hit(i as Real * 0.1 - 0.2)
            }
        };
        for i in 0..=25 {
            for j in 0..=25 {
                for bearing in [-2.0, -0.1, 0.0, 0.1, 2.0] {
                    let u = steering(reading(i), reading(j), bearing);
                    assert!((-1.0..=1.0).contains(&u), "{i} {j} {bearing}: {u}");
                }
            }
        }
    }

    #[test]
    fn a_square_wall_is_hit_and_followed_on_the_target_side() {
        let scan = Scan::straight_wall(0.4);
        for (bearing, side) in [(0.0, Side::Left), (0.04, Side::Right)] {
            let mut b = FuzzyBug::with_defaults(3);
            let obs = Observation {
                scan,
                target: TargetReading {
                    rel: Vec2::new(10.0, 0.0),
                    range: 10.0,
                    bearing,
                },
                ..Observation::empty()
            };
            b.step(&obs);
            assert_eq!(b.state(), State::Forward);
            b.step(&Observation { tick: 1, ..obs });
            assert!(b.events().hit);
            assert_eq!(b.state(), State::WallFollowing);
            assert_eq!(b.side(), side);
        }
    }

    #[test]
    fn leaves_only_away_from_the_hit_point_when_the_way_is_free() {
        let wall = Scan::straight_wall(0.4);
        let mut b = FuzzyBug::with_defaults(5);
        let obs = Observation {
            scan: wall,
            ..Observation::empty()
        };
        b.step(&obs);
        b.step(&Observation { tick: 1, ..obs });
        assert_eq!(b.state(), State::WallFollowing);
        // Free ahead, but still at the hit point: no leave.
        let open = Observation {
            tick: 2,
            position: Vec2::new(0.1, 0.0),
            ..Observation::empty()
        };
        b.step(&open);
        assert_eq!(b.state(), State::WallFollowing);
        // Free ahead and away: leave.
        b.step(&Observation {
            tick: 3,
            position: Vec2::new(0.0, 0.6),
            ..open
        });
        assert!(b.events().leave);
        assert_eq!(b.state(), State::RotateToGoal);
    }
}
