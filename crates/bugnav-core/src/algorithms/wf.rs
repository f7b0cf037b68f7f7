//! WF: wall following only (paper section 3.3, Fig. 11a; docs/as-run.md section 3.2).
//!
//! Not a bug algorithm: it turns towards the target once, drives until something is
//! within reach, and then follows that wall forever. It shows the wall follower on its
//! own, and is the baseline every bug improves on.
//!
//! ```text
//! RotateToGoal  --|bearing| < 0.05-->  Forward  --r_min < d_ref + 0.1-->  WallFollowing (forever)
//! ```
//!
//! As run in the experiments the start state was ROTATE_TO_GOAL, turning in place in the
//! wall follower's turn-away sense (clockwise for a left-hand wall); the authors switched
//! the start state to FORWARD only after the experiments ([`StartState::Forward`]).
//! WF-only never called the follower's `init()`, so it ran with d_ref 0.5 m and d90
//! 0.875 m ([`FollowerConstants::WF_ONLY`]).

use super::BEARING_TOLERANCE;
pub use super::common::State;
use crate::controller::{Controller, Observation, Twist};
use crate::sensors::Side;
use crate::wall_follower::{FollowerConstants, WallFollower};

/// Which state a run starts in.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum StartState {
    /// Turn towards the target first (as run in the paper's experiments).
    RotateToGoal,
    /// Drive straight ahead first (the authors' code after May 2018).
    Forward,
}

/// The WF-only behaviour.
///
/// ```
/// use bugnav_core::{Controller, Observation, Side, algorithms::wf::WallFollowOnly};
/// let mut c = WallFollowOnly::as_run(0);
/// let obs = Observation::empty(); // target straight ahead, nothing in range
/// let cmd = c.step(&obs);
/// assert_eq!(c.state_label(), "forward");
/// assert_eq!(cmd.v, 1.0);
/// ```
#[derive(Clone, Debug)]
pub struct WallFollowOnly {
    state: State,
    side: Side,
    follower: WallFollower,
}

impl WallFollowOnly {
    /// WF-only as run in the paper: left-hand wall, start by turning to the goal,
    /// d_ref 0.5 m. The seed is unused (WF-only draws no random numbers) and is taken
    /// for a uniform constructor signature.
    pub fn as_run(_seed: u64) -> Self {
        Self::new(
            Side::Left,
            StartState::RotateToGoal,
            FollowerConstants::WF_ONLY,
        )
    }

    /// WF-only with a chosen wall side, start state and follower constants.
    pub fn new(side: Side, start: StartState, params: FollowerConstants) -> Self {
        let state = match start {
            StartState::RotateToGoal => State::RotateToGoal,
            StartState::Forward => State::Forward,
        };
        WallFollowOnly {
            state,
            side,
            follower: WallFollower::new(params),
        }
    }

    /// The current state.
    pub fn state(&self) -> State {
        self.state
    }
}

impl Controller for WallFollowOnly {
    fn step(&mut self, obs: &Observation) -> Twist {
        let p = self.follower.params();
        let s = self.side.sign();
        match self.state {
            State::RotateToGoal => {
                if crate::real::fabs(obs.target.bearing) < BEARING_TOLERANCE {
                    self.state = State::Forward;
                }
            }
            State::Forward => {
                if obs.scan.closest_in_wedge() < p.d_ref + p.obstacle_margin {
                    self.state = State::WallFollowing;
                }
            }
            State::WallFollowing => {}
        }
        match self.state {
            State::RotateToGoal => Twist::new(0.0, -p.turn_rate * s),
            State::Forward => Twist::new(p.forward_speed, 0.0),
            State::WallFollowing => self.follower.follow(self.side, obs),
        }
    }

    fn state_label(&self) -> &'static str {
        self.state.label(&self.follower)
    }
}
