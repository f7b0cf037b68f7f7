//! SGBA, the Swarm Gradient Bug Algorithm of McGuire, De Wagter, Tuyls, Kappen and de
//! Croon (Science Robotics, 2019), run on one robot in its *bearing mode*: the preferred
//! heading is the bearing to the target from odometry, recomputed every tick
//! (docs/survey.md, "SGBA").
//!
//! SGBA was written for Crazyflie drones exploring outward and coming home by a gradient
//! search towards a radio beacon. Stripped of the swarm (no avoidance manoeuvre) and of
//! the beacon, it is a bug with two memories: where it hit the obstacle, with the
//! heading it wanted then, and a sticky flag that reverses the next local direction when
//! the robot finds itself *behind* that hit point.
//!
//! ```text
//!                |b| < 0.1                  front < d_ref + 0.2: choose the side, store H
//! RotateToGoal ----------> Forward ---------------------------------------> WallFollowing
//!   |   \____ front < d_ref + 0.2: cannot_go_to_goal _______________________^    |
//!   ^                                                                            |
//!   +--- leave: at an outer corner, b on the open side within 1.5 rad, ----------+
//!        front > d_ref + 0.4, and not cannot_go_to_goal
//! ```
//!
//! (b is the bearing of the wanted heading from the robot's heading.)
//!
//! - **Side at a hit:** if the loop flag is set, the opposite of the last side (and the
//!   flag is cleared); else the side whose side ray reads the nearer wall, within the
//!   2 m range; the right if neither sees a wall; the last side on a tie.
//! - **Loop flag:** set while following when the robot is more than 1 m from the hit
//!   point and lies within 1 rad of straight *behind* it, seen along the heading it
//!   wanted at the hit.
//!
//! Adaptations to this robot (docs/survey.md, "SGBA"), marked [ADAPT]:
//! - "front" is the nearest of the wedge rays within 5 degrees of straight ahead (the
//!   Crazyflie has one front beam); left and right are the side rays;
//! - the wall follower is bugnav's; SGBA's "forward along the wall" is its
//!   `WallFollowing` state, SGBA's "rotate around the wall" and "find corner" its
//!   `RotateAroundCorner` state;
//! - the Crazyflie is holonomic and nudges itself sideways off walls in FORWARD; this
//!   robot is not, and drives straight;
//! - the loop test has the 1 m distance gate of the authors' Python prototype (the
//!   firmware has none, and then fires right at the hit point).
//!
//! It reads odometry (position, bearing) and the range sensors, never the range to the
//! target, and has no test of unreachability.

use crate::controller::{Controller, Events, Observation, Twist};
use crate::geometry::{Vec2, wrap_angle};
use crate::real::Real;
use crate::sensors::{RAY_ANGLES, Scan, Side, WEDGE_LEN, WEDGE_START};
use crate::wall_follower::{FollowerConstants, WallFollower, WfState};

/// A wall ahead nearer than `d_ref` plus this starts wall following, m.
pub const HIT_MARGIN: Real = 0.2;
/// Leaving needs the front clear beyond `d_ref` plus this, m.
pub const LEAVE_CLEARANCE: Real = 0.4;
/// The goal-side check: the wanted heading within this of the heading, on the open side, rad.
pub const GOAL_SIDE_WINDOW: Real = 1.5;
/// The rotation to the wanted heading ends within this, rad (SGBA's 0.1).
pub const ROTATE_TOLERANCE: Real = 0.1;
/// The loop test: within this of straight behind the hit point, rad.
pub const BEHIND_WINDOW: Real = 1.0;
/// The loop test's distance gate from the hit point, m [ADAPT: from the Python prototype].
pub const LOOP_GATE: Real = 1.0;
/// Wedge rays within this of straight ahead make up "front", rad [ADAPT] (5 degrees).
pub const FRONT_HALF_ANGLE: Real = 5.0 * crate::real::consts::PI / 180.0;
/// A side ray sees a wall if it reads less than this, m (SGBA's 2 m, the range).
pub const SIDE_SEES: Real = 2.0;

/// SGBA's states (its MOVE_OUT_OF_WAY, for other drones, is dropped).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum State {
    /// Turning in place to the wanted heading.
    RotateToGoal,
    /// Driving straight along the wanted heading.
    Forward,
    /// Following the obstacle's boundary.
    WallFollowing,
}

/// "Front": the nearest reading of the wedge rays within [`FRONT_HALF_ANGLE`] of
/// straight ahead, the sensor's range if none reads a wall [ADAPT].
///
/// ```
/// use bugnav_core::sensors::{Scan, Range};
/// use bugnav_core::algorithms::sgba::front;
/// let mut scan = Scan::open();
/// assert_eq!(front(&scan), 2.0);
/// scan.rays[13] = Range::Hit(0.5); // 1.6 degrees left of ahead
/// scan.rays[4] = Range::Hit(0.1);  // the wedge's right edge: not "front"
/// assert_eq!(front(&scan), 0.5);
/// ```
pub fn front(scan: &Scan) -> Real {
    (WEDGE_START..WEDGE_START + WEDGE_LEN)
        .filter(|&i| RAY_ANGLES[i].abs() <= FRONT_HALF_ANGLE)
        .filter_map(|i| scan.rays[i].distance())
        .fold(crate::sensors::MAX_RANGE, Real::min)
}

/// SGBA's choice of the wall side at a hit, from the side rays (`None` when out of
/// range), the previous side and the loop flag. A pure function, so that its table can
/// be tested.
///
/// ```
/// use bugnav_core::Side;
/// use bugnav_core::algorithms::sgba::choose_side;
/// assert_eq!(choose_side(Some(0.5), Some(1.0), Side::Right, false), Side::Left);
/// assert_eq!(choose_side(None, None, Side::Left, false), Side::Right);
/// assert_eq!(choose_side(Some(0.5), None, Side::Right, true), Side::Left); // flag: flip
/// assert_eq!(choose_side(Some(0.5), Some(0.5), Side::Left, false), Side::Left); // tie
/// ```
pub fn choose_side(left: Option<Real>, right: Option<Real>, previous: Side, flag: bool) -> Side {
    if flag {
        return previous.flipped();
    }
    let l = left.unwrap_or(Real::INFINITY);
    let r = right.unwrap_or(Real::INFINITY);
    if l < r && l < SIDE_SEES {
        Side::Left
    } else if (r < l && r < SIDE_SEES) || (l >= SIDE_SEES && r >= SIDE_SEES) {
        // The nearer wall is on the right, or neither side sees one (the default).
        Side::Right
    } else {
        previous
    }
}

/// SGBA's goal-side check: the wanted heading, `bearing` from the heading, is on the
/// side away from the wall and within [`GOAL_SIDE_WINDOW`].
///
/// ```
/// use bugnav_core::Side;
/// use bugnav_core::algorithms::sgba::goal_on_open_side;
/// assert!(goal_on_open_side(Side::Left, -0.3));  // wall left, target ahead-right
/// assert!(!goal_on_open_side(Side::Left, 0.3));
/// assert!(goal_on_open_side(Side::Right, 1.2));
/// assert!(!goal_on_open_side(Side::Right, 1.6));
/// ```
pub fn goal_on_open_side(side: Side, bearing: Real) -> bool {
    match side {
        Side::Left => bearing > -GOAL_SIDE_WINDOW && bearing < 0.0,
        Side::Right => bearing > 0.0 && bearing < GOAL_SIDE_WINDOW,
    }
}

/// SGBA's loop test: `position` is more than [`LOOP_GATE`] from the hit point and within
/// [`BEHIND_WINDOW`] of straight behind it, seen along `wanted_at_hit`.
///
/// ```
/// use bugnav_core::Vec2;
/// use bugnav_core::algorithms::sgba::behind_hit_point;
/// let h = Vec2::new(0.0, 0.0);
/// assert!(behind_hit_point(h, 0.0, Vec2::new(-2.0, 0.5))); // wanted east, robot west
/// assert!(!behind_hit_point(h, 0.0, Vec2::new(-0.5, 0.0))); // too near H
/// assert!(!behind_hit_point(h, 0.0, Vec2::new(0.0, 2.0)));  // beside, not behind
/// ```
pub fn behind_hit_point(hit: Vec2, wanted_at_hit: Real, position: Vec2) -> bool {
    let d = position - hit;
    if d.norm() <= LOOP_GATE {
        return false;
    }
    let lambda = crate::real::atan2(d.y, d.x);
    crate::real::fabs(wrap_angle(wanted_at_hit + crate::real::consts::PI - lambda)) < BEHIND_WINDOW
}

/// SGBA in bearing mode, on one robot.
///
/// ```
/// use bugnav_core::{Controller, Observation, algorithms::sgba::Sgba};
/// use bugnav_core::wall_follower::FollowerConstants;
/// let mut c = Sgba::new(FollowerConstants::BUGS);
/// c.step(&Observation::empty());
/// assert_eq!(c.state_label(), "forward"); // the target is straight ahead
/// ```
#[derive(Clone, Debug)]
pub struct Sgba {
    state: State,
    follower: WallFollower,
    side: Side,
    hit: Vec2,
    wanted_at_hit: Real,
    overwrite_and_reverse: bool,
    cannot_go_to_goal: bool,
    events: Events,
}

impl Sgba {
    /// SGBA with these follower constants (SGBA's own d_ref is 0.4 m, the bugs').
    pub fn new(params: FollowerConstants) -> Self {
        Sgba {
            state: State::RotateToGoal,
            follower: WallFollower::new(params),
            side: Side::Right,
            hit: Vec2::ZERO,
            wanted_at_hit: 0.0,
            overwrite_and_reverse: false,
            cannot_go_to_goal: false,
            events: Events::NONE,
        }
    }

    /// The current state.
    pub fn state(&self) -> State {
        self.state
    }

    /// The side of the wall being (or last) followed.
    pub fn side(&self) -> Side {
        self.side
    }

    /// Whether the next hit will reverse the side (the loop flag).
    pub fn will_reverse(&self) -> bool {
        self.overwrite_and_reverse
    }

    fn start_following(&mut self) {
        self.follower.restart();
        self.state = State::WallFollowing;
    }
}

impl Controller for Sgba {
    fn step(&mut self, obs: &Observation) -> Twist {
        let p = self.follower.params();
        self.events = Events::NONE;
        let rel = obs.target.rel;
        let wanted = crate::real::atan2(rel.y, rel.x);
        let b = wrap_angle(wanted - obs.heading);
        let front = front(&obs.scan);
        match self.state {
            State::RotateToGoal => {
                if front < p.d_ref + HIT_MARGIN {
                    self.cannot_go_to_goal = true;
                    self.start_following();
                }
                // Second, so that it wins, as in SGBA.
                if crate::real::fabs(b) < ROTATE_TOLERANCE {
                    self.state = State::Forward;
                }
            }
            State::Forward => {
                if front < p.d_ref + HIT_MARGIN {
                    let flag = self.overwrite_and_reverse;
                    let side = choose_side(
                        obs.scan.rays[Side::Left.side_ray()].distance(),
                        obs.scan.rays[Side::Right.side_ray()].distance(),
                        self.side,
                        flag,
                    );
                    self.events.reversal = flag;
                    self.overwrite_and_reverse = false;
                    self.side = side;
                    self.hit = obs.position;
                    self.wanted_at_hit = wanted;
                    self.events.hit = true;
                    self.start_following();
                }
            }
            State::WallFollowing => {
                if self.follower.state() == WfState::WallFollowing {
                    self.cannot_go_to_goal = false;
                }
                if behind_hit_point(self.hit, self.wanted_at_hit, obs.position) {
                    self.overwrite_and_reverse = true;
                }
                let at_corner = self.follower.state() == WfState::RotateAroundCorner;
                if at_corner
                    && goal_on_open_side(self.side, b)
                    && front > p.d_ref + LEAVE_CLEARANCE
                    && !self.cannot_go_to_goal
                {
                    self.events.leave = true;
                    self.follower.restart();
                    self.state = State::RotateToGoal;
                }
            }
        }
        match self.state {
            State::RotateToGoal => {
                // Turn the short way to the wanted heading.
                let w = if b > 0.0 { p.turn_rate } else { -p.turn_rate };
                Twist::new(0.0, w)
            }
            State::Forward => Twist::new(p.forward_speed, 0.0),
            State::WallFollowing => self.follower.follow(self.side, obs),
        }
    }

    fn state_label(&self) -> &'static str {
        match self.state {
            State::RotateToGoal => "rotate_to_goal",
            State::Forward => "forward",
            State::WallFollowing => self.follower.state().label(),
        }
    }

    fn events(&self) -> Events {
        self.events
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sensors::Range;

    #[test]
    fn side_choice_table() {
        use Side::{Left, Right};
        let cases = [
            // left, right, previous, flag -> side
            (Some(0.5), Some(1.5), Right, false, Left),
            (Some(1.5), Some(0.5), Left, false, Right),
            (None, Some(1.9), Left, false, Right),
            (Some(1.9), None, Right, false, Left),
            (None, None, Left, false, Right),
            (Some(1.0), Some(1.0), Left, false, Left),
            (Some(1.0), Some(1.0), Right, false, Right),
            (Some(0.2), None, Left, true, Right),
            (None, None, Right, true, Left),
        ];
        for (l, r, prev, flag, want) in cases {
            assert_eq!(
                choose_side(l, r, prev, flag),
                want,
                "{l:?} {r:?} {prev:?} {flag}"
            );
        }
    }

    #[test]
    fn the_loop_flag_reverses_the_next_hit_once() {
        let mut c = Sgba::new(FollowerConstants::BUGS);
        let mut obs = Observation::empty();
        // Forward with a wall ahead, none beside: right-hand following, H at the origin.
        c.state = State::Forward;
        obs.scan.rays[13] = Range::Hit(0.3);
        c.step(&obs);
        assert!(c.events().hit && c.side() == Side::Right && !c.will_reverse());
        // Following, 3 m behind H as seen along the wanted heading (east): the flag sets.
        obs.tick = 1;
        obs.position = Vec2::new(-3.0, 0.2);
        c.step(&obs);
        assert!(c.will_reverse());
        // The next hit flips to the left despite open sides, and clears the flag.
        c.state = State::Forward;
        obs.tick = 2;
        c.step(&obs);
        assert!(c.events().hit && c.events().reversal);
        assert_eq!(c.side(), Side::Left);
        assert!(!c.will_reverse());
    }

    #[test]
    fn in_open_space_it_turns_then_drives_straight() {
        let mut c = Sgba::new(FollowerConstants::BUGS);
        let mut obs = Observation::empty();
        obs.target.rel = Vec2::new(0.0, 10.0); // target to the left
        obs.target.bearing = crate::real::consts::FRAC_PI_2;
        let t = c.step(&obs);
        assert_eq!(c.state(), State::RotateToGoal);
        assert!(t.v == 0.0 && t.w > 0.0);
        obs.heading = crate::real::consts::FRAC_PI_2 - 0.05;
        let t = c.step(&obs);
        assert_eq!(c.state(), State::Forward);
        assert!(t.w == 0.0 && t.v > 0.0);
    }
}
