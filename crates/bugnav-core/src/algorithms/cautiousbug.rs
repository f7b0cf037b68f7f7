//! CautiousBug of Magid and Rivlin (2004): the local direction found by a spiral
//! search along the border, centred on the hit point (docs/survey.md, "CautiousBug").
//!
//! [R] Only the idea is published in what we could read: instead of choosing the local
//! direction at a hit from the angle of approach, the robot searches for it, going
//! along the border one way and then the other, farther each time, centred on the hit
//! point H. Everything below the idea is this survey's reconstruction:
//!
//! - excursion k follows the border on one side for an arclength budget
//!   `b_k = 2^k b_0` ([`excursion_budget`], `b_0` = [`B0`] = 1 m), starting with the
//!   wall on the left; then the robot turns about (the 180 degree turnaround, P8), goes
//!   back to H (`b_k` of arclength) and on along the other side for `b_{k+1}`;
//! - throughout, it leaves by DistBug's range condition ([`super::distbug`]): F the
//!   free range towards the target beyond the hit threshold, `d_min` the least range
//!   to the target since H, leave if `d(x) - F <= 0` or `d(x) - F <= d_min - STEP`;
//! - an outgoing part that comes back to H (a [`StoredPoint`] match, armed 1 m away)
//!   has gone all the way round the obstacle without a leave: the target is
//!   unreachable;
//! - budgets stop doubling past [`BUDGET_CAP`].
//!
//! ```text
//!              bearing ok           hit (d_hat < d_ref + 0.1): H, k := 0, side := left,
//! RotateToGoal ----------> Forward ------------------------------------------------+
//!      ^                                                                            v
//!      +----- d(x) - F <= 0  or  d(x) - F <= d_min - STEP ------------------- Excursion(side)
//!                                                                    |   ^      |
//!                       arclength > b_{k-1} + b_k (b_{-1} := 0):     |   |      | outgoing part
//!                       side := other side, k := k + 1               v   |      v back at H
//!                                                            Turnaround -> TurnComp   UNREACHABLE
//! ```
//!
//! Adaptations: contact is the survey bugs' hit test ([`wall_ahead`] at
//! [`hit_distance`]); the border is the curve the wall follower traces at d_ref, and
//! its arclength is that of the position estimate; "back at H" after a turnaround is
//! decided by arclength alone (the way back is as long as the way out), and the loop
//! test by the position. As in DistBug, F is [`free_range`] towards the target, only
//! where the wedge or a side ray sees that direction (0 elsewhere), counted from the
//! hit threshold.

use super::BEARING_TOLERANCE;
use super::common::{Phase, stream_seeds, turn_towards};
use super::distbug::range_leave;
use super::primitives::{Arclength, StoredPoint, Turnaround, hit_distance, wall_ahead};
use crate::controller::{Controller, Events, Observation, Twist};
use crate::geometry::Vec2;
use crate::real::Real;
use crate::rng::Pcg32;
use crate::sensors::Side;
use crate::wall_follower::{FollowerConstants, WallFollower};

/// The first excursion's arclength budget, m (reconstruction).
pub const B0: Real = 1.0;
/// Budgets stop doubling once they exceed this, m (so a budget stays below twice the
/// cap; with [`B0`] = 1 m, at most 1024 m).
pub const BUDGET_CAP: Real = 1000.0;

/// The arclength budget of excursion `k`, m: `b_0 = `[`B0`], doubled each excursion
/// until it exceeds [`BUDGET_CAP`].
///
/// ```
/// use bugnav_core::algorithms::cautiousbug::excursion_budget;
/// assert_eq!(excursion_budget(0), 1.0);
/// assert_eq!(excursion_budget(3), 8.0);
/// assert_eq!(excursion_budget(10), 1024.0);
/// assert_eq!(excursion_budget(u32::MAX), 1024.0); // capped
/// ```
pub fn excursion_budget(k: u32) -> Real {
    let mut b = B0;
    for _ in 0..k {
        if b > BUDGET_CAP {
            break;
        }
        b *= 2.0;
    }
    b
}

/// CautiousBug's states.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum State {
    /// Turning in place towards the target.
    RotateToGoal,
    /// Driving straight at the target.
    Forward,
    /// Following the border on the current side: back to H after a turnaround, then
    /// out for the excursion's budget.
    Excursion,
    /// Turning about at the end of an excursion (P8).
    Turnaround,
    /// One more tick of the turn (as Alg1's TURN_COMP).
    TurnComp,
}

impl State {
    /// The label recorded in trajectories; while following, the follower's state.
    pub fn label(self, follower: &WallFollower) -> &'static str {
        match self {
            State::RotateToGoal => "rotate_to_goal",
            State::Forward => "forward",
            State::Excursion => follower.state().label(),
            State::Turnaround => "rotate_180",
            State::TurnComp => "turn_comp",
        }
    }
}

/// What the spiral search remembers of the current obstacle.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Search {
    /// The hit point H.
    hit: Vec2,
    /// The excursion's number.
    k: u32,
    /// Its outgoing budget, `b_k`, m.
    budget: Real,
    /// The way back to H before it, `b_{k-1}` (0 for the first), m.
    back: Real,
    /// Arclength since H or the last turnaround.
    arclength: Arclength,
    /// H with its latch, during the outgoing part only: the loop test.
    closure: Option<StoredPoint>,
    /// The least range to the target since H, m.
    d_min: Real,
}

impl Search {
    fn at_hit(x: Vec2, range: Real) -> Self {
        let arclength = Arclength::starting_at(x);
        Search {
            hit: x,
            k: 0,
            budget: excursion_budget(0),
            back: 0.0,
            arclength,
            closure: None,
            d_min: range,
        }
    }
}

/// CautiousBug.
///
/// ```
/// use bugnav_core::{Controller, Observation, algorithms::cautiousbug::CautiousBug};
/// let mut b = CautiousBug::with_defaults(1);
/// b.step(&Observation::empty());
/// assert_eq!(b.state_label(), "forward");
/// assert!(!b.unreachable());
/// ```
#[derive(Clone, Debug)]
pub struct CautiousBug {
    phase: Phase<State>,
    follower: WallFollower,
    ransac: Pcg32,
    side: Side,
    turnaround: Turnaround,
    search: Search,
    last_bearing: Real,
    unreachable: bool,
    events: Events,
}

impl CautiousBug {
    /// CautiousBug with the bugs' follower constants.
    pub fn with_defaults(seed: u64) -> Self {
        Self::new(FollowerConstants::BUGS, seed)
    }

    /// CautiousBug with the given follower constants; `seed` seeds the RANSAC fit.
    pub fn new(params: FollowerConstants, seed: u64) -> Self {
        CautiousBug {
            phase: Phase::new(State::RotateToGoal),
            follower: WallFollower::new(params),
            ransac: Pcg32::new(stream_seeds(seed).0),
            side: Side::Left,
            turnaround: Turnaround::start(Side::Right, 0.0),
            search: Search::at_hit(Vec2::ZERO, Real::INFINITY),
            last_bearing: 0.0,
            unreachable: false,
            events: Events::NONE,
        }
    }

    /// The current state.
    pub fn state(&self) -> State {
        self.phase.state
    }

    /// The side of the wall being followed (or to be followed after a turnaround).
    pub fn side(&self) -> Side {
        self.side
    }

    /// The number `k` of the current excursion on this obstacle (0 at the hit).
    pub fn excursion(&self) -> u32 {
        self.search.k
    }

    /// The current excursion's outgoing budget `b_k`, m.
    pub fn budget(&self) -> Real {
        self.search.budget
    }
}

impl Controller for CautiousBug {
    fn step(&mut self, obs: &Observation) -> Twist {
        let p = self.follower.params();
        let d_hit = hit_distance(&p);
        self.events = Events::NONE;
        if self.unreachable {
            return Twist::STOP;
        }
        let x = obs.position;
        let d = obs.target.range;
        match self.phase.state {
            State::RotateToGoal => {
                if crate::real::fabs(obs.target.bearing) < BEARING_TOLERANCE {
                    self.phase.enter(State::Forward, obs.tick);
                }
            }
            State::Forward => {
                if wall_ahead(&obs.scan, &mut self.ransac, d_hit) {
                    self.search = Search::at_hit(x, d);
                    self.side = Side::Left;
                    self.events.hit = true;
                    self.phase.enter(State::Excursion, obs.tick);
                }
            }
            State::Excursion => {
                let s = &mut self.search;
                s.arclength.update(x);
                let length = s.arclength.length;
                // Past H on the way out: watch for the loop's closure.
                if length >= s.back && s.closure.is_none() {
                    s.closure = Some(StoredPoint::new(s.hit));
                }
                if let Some(c) = &mut s.closure
                    && c.update(x)
                {
                    self.unreachable = true;
                    return Twist::STOP;
                }
                let leave = range_leave(obs, d_hit, s.d_min);
                s.d_min = s.d_min.min(d);
                if leave {
                    self.last_bearing = obs.target.bearing;
                    self.follower.restart();
                    self.events.leave = true;
                    self.phase.enter(State::RotateToGoal, obs.tick);
                } else if length > s.back + s.budget {
                    // The excursion's budget is spent: turn about, back to H, and on
                    // along the other side for twice as far.
                    s.k = s.k.saturating_add(1);
                    s.back = s.budget;
                    s.budget = excursion_budget(s.k);
                    s.arclength.anchor();
                    s.closure = None;
                    self.turnaround = Turnaround::start(self.side, obs.heading);
                    self.side = self.turnaround.side();
                    self.follower.restart();
                    self.events.reversal = true;
                    self.phase.enter(State::Turnaround, obs.tick);
                }
            }
            State::Turnaround => {
                if self.turnaround.complete(obs.heading) {
                    self.phase.enter(State::TurnComp, obs.tick);
                }
            }
            State::TurnComp => self.phase.enter(State::Excursion, obs.tick),
        }
        match self.phase.state {
            State::RotateToGoal => turn_towards(&p, self.last_bearing),
            State::Forward => Twist::new(p.forward_speed, 0.0),
            State::Excursion => self.follower.follow(self.side, obs),
            State::Turnaround | State::TurnComp => self.turnaround.twist(&p),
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::controller::TargetReading;
    use crate::sensors::Scan;

    /// A straight wall 0.4 m ahead across the wedge.
    fn wall() -> Scan {
        Scan::straight_wall(0.4)
    }

    /// The wall ahead, the target 10 m away behind it (never closer: no leave).
    fn obs(tick: u32, x: Real, y: Real, heading: Real) -> Observation<'static> {
        Observation {
            tick,
            position: Vec2::new(x, y),
            heading,
            scan: wall(),
            target: TargetReading {
                rel: Vec2::new(10.0, 0.0),
                range: 10.0,
                bearing: 0.0,
            },
            ..Observation::empty()
        }
    }

    /// Feeds positions along x from `from` to `to` in 5 cm steps; the number of
    /// reversals seen.
    fn drive(b: &mut CautiousBug, tick: &mut u32, from: Real, to: Real) -> u32 {
        let n = crate::real::round(crate::real::fabs(to - from) / 0.05) as u32;
        let mut reversals = 0;
        for i in 1..=n {
            *tick += 1;
            let x = from + (to - from) * i as Real / n as Real;
            b.step(&obs(*tick, x, 0.0, 0.0));
            reversals += u32::from(b.events().reversal);
            if b.state() != State::Excursion {
                break;
            }
        }
        reversals
    }

    /// Starts `b`, hits the wall at the origin; returns the tick.
    fn hit(b: &mut CautiousBug) -> u32 {
        b.step(&obs(0, 0.0, 0.0, 0.0));
        assert_eq!(b.state(), State::Forward);
        b.step(&obs(1, 0.0, 0.0, 0.0));
        assert!(b.events().hit);
        assert_eq!(b.state(), State::Excursion);
        assert_eq!(b.side(), Side::Left);
        1
    }

    /// Completes a turnaround: the heading turned by pi.
    fn turn_about(b: &mut CautiousBug, tick: &mut u32, at: Real) {
        assert_eq!(b.state(), State::Turnaround);
        *tick += 1;
        b.step(&obs(*tick, at, 0.0, 3.1));
        assert_eq!(b.state(), State::TurnComp);
        *tick += 1;
        b.step(&obs(*tick, at, 0.0, 3.1));
        assert_eq!(b.state(), State::Excursion);
    }

    #[test]
    fn budgets_double() {
        assert_eq!(excursion_budget(0), 1.0);
        assert_eq!(excursion_budget(1), 2.0);
        assert_eq!(excursion_budget(2), 4.0);
        assert_eq!(excursion_budget(3), 8.0);
        assert!(excursion_budget(1000) <= 2.0 * BUDGET_CAP);
    }

    #[test]
    fn excursions_flip_the_side_and_double_the_budget() {
        let mut b = CautiousBug::with_defaults(7);
        let mut tick = hit(&mut b);
        assert_eq!(b.budget(), 1.0);
        // Out 1 m on the left: still within b_0.
        assert_eq!(drive(&mut b, &mut tick, 0.0, 0.95), 0);
        assert_eq!(b.state(), State::Excursion);
        // Past b_0: turn about to the right, budget b_1 = 2 m.
        assert_eq!(drive(&mut b, &mut tick, 0.95, 1.5), 1);
        assert_eq!(b.state(), State::Turnaround);
        assert_eq!(b.side(), Side::Right);
        assert_eq!((b.excursion(), b.budget()), (1, 2.0));
        let at = 1.05;
        turn_about(&mut b, &mut tick, at);
        // Back b_0 and out b_1: 3 m before the next turnaround (a line, so the position
        // moves on; only the arclength counts).
        assert_eq!(drive(&mut b, &mut tick, at, at + 2.9), 0);
        assert_eq!(b.state(), State::Excursion);
        assert_eq!(drive(&mut b, &mut tick, at + 2.9, at + 3.5), 1);
        assert_eq!(b.side(), Side::Left);
        assert_eq!((b.excursion(), b.budget()), (2, 4.0));
        assert!(!b.unreachable());
    }

    #[test]
    fn back_at_the_hit_point_on_the_way_out_is_unreachable() {
        let mut b = CautiousBug::with_defaults(9);
        let mut tick = hit(&mut b);
        assert_eq!(drive(&mut b, &mut tick, 0.0, 1.5), 1);
        turn_about(&mut b, &mut tick, 1.05);
        // The way back passes H without a verdict ...
        drive(&mut b, &mut tick, 1.05, 0.0);
        assert!(!b.unreachable());
        // ... but out on the other side, round and back to H, it is.
        drive(&mut b, &mut tick, 0.0, -1.1);
        assert!(!b.unreachable());
        drive(&mut b, &mut tick, -1.1, -0.4);
        assert!(b.unreachable());
        assert_eq!(b.state_label(), "unreachable");
        assert_eq!(b.step(&obs(tick + 1, -0.4, 0.0, 0.0)), Twist::STOP);
    }

    #[test]
    fn leaves_by_the_range_condition() {
        let mut b = CautiousBug::with_defaults(11);
        let tick = hit(&mut b);
        // The way ahead is free and the target within it.
        let open = Observation {
            tick: tick + 1,
            position: Vec2::new(0.05, 0.0),
            target: TargetReading {
                rel: Vec2::new(1.0, 0.0),
                range: 1.0,
                bearing: 0.0,
            },
            ..Observation::empty()
        };
        b.step(&open);
        assert!(b.events().leave);
        assert_eq!(b.state(), State::RotateToGoal);
    }
}
