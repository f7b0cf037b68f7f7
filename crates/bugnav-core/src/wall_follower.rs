//! The wall follower that every bug algorithm shares (paper section 3.3, Fig. 10,
//! appendix B, Algs. 6 and 7), as the authors' code ran it (docs/as-run.md section 2).
//!
//! The paper's pseudo-code gives the intent: turn away from a wall until aligned, follow
//! it at `d_ref` using the two-ray perpendicular distance of the paper's equation (1),
//! and make a wide turn when the front ray loses the wall at an outer corner. The code
//! that produced the published results differs in detail, and bugnav follows the code:
//!
//! - "too close" is `r_min < d_ref + 0.1`, not `< d_ref` (as-run 10.3);
//! - "aligned" is `|r_s - r_f cos 60deg| < 0.1`;
//! - the alignment turn rate is 0.15, not the turn-in-place rate 2.5 (10.3);
//! - around an outer corner the robot first drives straight for `d90` (0.805 m, with a
//!   one-tick stop after it) and then arcs with radius `r_s,lost + 0.3`, and it only
//!   accepts re-alignment within 1.5 rad of the heading it had when it lost the wall
//!   (10.4). The "rotate phase" of that manoeuvre compares `psi - (psi + 1.5)` with `-1.5`
//!   in IEEE doubles, literally, as the code did: its outcome depends on rounding.
//!
//! Headings are the raw (-pi, pi] sensor values; like the code, the follower never wraps
//! heading differences.
//!
//! The one deliberate change: the authors held one follower object per controller class
//! for a whole batch, so its constants changed after the first leave of the process
//! (docs/as-run.md section 2, "Which d_ref is in effect"). Here a
//! follower belongs to one controller of one run, and its constants are parameters:
//! [`WallFollowerParams::BUGS`] (d_ref 0.4, d90 0.805) is what the bugs ran with after
//! that first leave, [`WallFollowerParams::WF_ONLY`] (0.5 / 0.875) what WF-only ran with.
//! A follower does not copy them: it carries [`FollowerConstants`], a reference to the
//! (static) set and its own tick rate, so that every controller's state stays small.

use crate::controller::{Observation, Twist};
use crate::real::Real;
use crate::sensors::{Scan, Side};

/// The follower's constants. Speeds and rates are twist units (see [`Twist`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WallFollowerParams {
    /// Preferred distance from the wall, `d_ref`, m.
    pub d_ref: Real,
    /// Straight run before arcing around an outer corner, `d90`, m.
    pub d90: Real,
    /// Band around `d_ref` inside which the follower only fine-tunes alignment (`t_d`), m.
    pub band: Real,
    /// Tolerance of the alignment test `r_s ~ r_f cos(beta)`, m.
    pub align_tolerance: Real,
    /// "Too close" margin: a wall ahead within `d_ref + margin` starts a turn, m.
    pub obstacle_margin: Real,
    /// Forward speed `c_v`.
    pub forward_speed: Real,
    /// Turn-in-place rate `c_omega`.
    pub turn_rate: Real,
    /// Alignment and distance-keeping turn rate.
    pub correction_rate: Real,
    /// The speed the manoeuvre timers assume, m/s (the code's 0.35).
    pub assumed_speed: Real,
    /// Control ticks per second the controller runs at. The authors' timers counted
    /// ticks of their 10 Hz loop ([`AS_RUN_TICKS_PER_SECOND`]); bugnav states them in
    /// time and converts with this, so that a manoeuvre lasts as long at any tick rate
    /// (docs/as-run.md section 4.1). Set it to the simulator's tick rate.
    pub ticks_per_second: Real,
}

/// The control rate the authors ran, and counted their timers in, Hz (docs/as-run.md
/// section 1.1).
pub const AS_RUN_TICKS_PER_SECOND: Real = 10.0;

impl WallFollowerParams {
    /// The bugs' constants as they ran (after `init()`): d_ref 0.4 m, d90 0.805 m.
    pub const BUGS: WallFollowerParams = WallFollowerParams {
        d_ref: 0.4,
        d90: 2.3 * 0.35,
        band: 0.1,
        align_tolerance: 0.1,
        obstacle_margin: 0.1,
        forward_speed: 1.0,
        turn_rate: 2.5,
        correction_rate: 0.15,
        assumed_speed: 0.35,
        ticks_per_second: 10.0,
    };
    /// WF-only's constants as they ran (class defaults, `init()` never called):
    /// d_ref 0.5 m, d90 0.875 m.
    pub const WF_ONLY: WallFollowerParams = WallFollowerParams {
        d_ref: 0.5,
        d90: 2.5 * 0.35,
        ..Self::BUGS
    };

    /// These constants for a controller running at `ticks_per_second` Hz.
    pub const fn at_tick_rate(self, ticks_per_second: Real) -> Self {
        WallFollowerParams {
            ticks_per_second,
            ..self
        }
    }

    /// A timer of `n` ticks of the authors' 10 Hz loop, in ticks of this controller's
    /// rate: the same duration (docs/as-run.md section 4.1). Exactly `n` at 10 Hz, so
    /// that the as-run results stay bit-identical.
    ///
    /// ```
    /// use bugnav_core::wall_follower::WallFollowerParams;
    /// assert_eq!(WallFollowerParams::BUGS.as_run_ticks(23), 23.0);
    /// assert_eq!(WallFollowerParams::BUGS.at_tick_rate(20.0).as_run_ticks(23), 46.0);
    /// ```
    pub fn as_run_ticks(&self, n: u32) -> Real {
        if self.ticks_per_second == AS_RUN_TICKS_PER_SECOND {
            n as Real
        } else {
            n as Real * (self.ticks_per_second / AS_RUN_TICKS_PER_SECOND)
        }
    }
}

/// The constants a follower carries: a shared parameter set and the tick rate it runs
/// at. The set lives once, in a `static` (for the as-run sets, the constants
/// [`WallFollowerParams::BUGS`] and [`WallFollowerParams::WF_ONLY`]), rather than in every
/// controller: 16 bytes per follower instead of 80. The tick rate, which the simulator
/// chooses at run time, overrides the set's `ticks_per_second`; [`FollowerConstants::params`]
/// gives back exactly the values [`WallFollowerParams::at_tick_rate`] would.
///
/// Custom constants are a `static` (or, with a heap, a leaked box):
///
/// ```
/// use bugnav_core::wall_follower::{FollowerConstants, WallFollowerParams};
/// static CLOSER: WallFollowerParams = WallFollowerParams { d_ref: 0.3, ..WallFollowerParams::BUGS };
/// let c = FollowerConstants::new(&CLOSER, 20.0);
/// assert_eq!(c.params(), CLOSER.at_tick_rate(20.0));
/// assert_eq!(FollowerConstants::from(&CLOSER).params(), CLOSER);
/// assert_eq!(FollowerConstants::BUGS.params(), WallFollowerParams::BUGS);
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FollowerConstants {
    set: &'static WallFollowerParams,
    ticks_per_second: Real,
}

impl FollowerConstants {
    /// The bugs' constants ([`WallFollowerParams::BUGS`]) at the authors' 10 Hz.
    pub const BUGS: FollowerConstants =
        FollowerConstants::new(&WallFollowerParams::BUGS, AS_RUN_TICKS_PER_SECOND);
    /// WF-only's constants ([`WallFollowerParams::WF_ONLY`]) at the authors' 10 Hz.
    pub const WF_ONLY: FollowerConstants =
        FollowerConstants::new(&WallFollowerParams::WF_ONLY, AS_RUN_TICKS_PER_SECOND);

    /// The set `set` at `ticks_per_second` Hz (the set's own `ticks_per_second` is
    /// ignored).
    pub const fn new(set: &'static WallFollowerParams, ticks_per_second: Real) -> Self {
        FollowerConstants {
            set,
            ticks_per_second,
        }
    }

    /// The same set at `ticks_per_second` Hz.
    pub const fn at_tick_rate(self, ticks_per_second: Real) -> Self {
        FollowerConstants::new(self.set, ticks_per_second)
    }

    /// The constants in full: the set at this tick rate.
    pub const fn params(&self) -> WallFollowerParams {
        self.set.at_tick_rate(self.ticks_per_second)
    }
}

impl From<&'static WallFollowerParams> for FollowerConstants {
    /// The set at its own tick rate.
    fn from(set: &'static WallFollowerParams) -> Self {
        FollowerConstants::new(set, set.ticks_per_second)
    }
}

/// `close(a, b, m)` of the authors' code: `b - m < a < b + m`, strict.
fn close(a: Real, b: Real, m: Real) -> bool {
    b - m < a && a < b + m
}

/// The angle between the side ray and the front ray, as the code used it (60 degrees;
/// the geometric angle of the layout is 60.2 degrees).
#[cfg_attr(any(not(test), feature = "f32"), allow(dead_code))] // kept as the source of the two below
const BETA: Real = crate::real::consts::FRAC_PI_3;
/// `libm::cos(BETA)`, folded: the step needs it every tick (a test checks the bits).
// The folded `f64` value; under the feature `f32`, rounded to the nearest `f32`.
#[cfg_attr(feature = "f32", allow(clippy::excessive_precision))]
const COS_BETA: Real = 0.4999999999999999;
/// `libm::sin(BETA)`, folded likewise.
// The folded `f64` value; under the feature `f32`, rounded to the nearest `f32`.
#[cfg_attr(feature = "f32", allow(clippy::excessive_precision))]
const SIN_BETA: Real = 0.8660254037844387;
/// "Front lost": the front ray reads more than this (i.e. out of range), m.
const FRONT_LOST: Real = 2.0;
/// In distance mode, a front ray beyond this means "no wall ahead on that side", m.
const FRONT_FAR: Real = 1.8;
/// Heading offset of the corner manoeuvre, rad.
const CORNER_TURN: Real = 1.5;
/// The angle of the front ray used in the corner distance `D`, rad.
const FRONT_RAY_ANGLE: Real = 0.52;
/// Extra arc radius around an outer corner, m.
const ARC_EXTRA: Real = 0.3;
/// Subtracted from the side range when the front is lost while aligning, m.
const LOST_SIDE_SHRINK: Real = 0.2;
/// A stored side range above this was "out of range" (1000 in the code).
const SIDE_WAS_OUT: Real = 999.0;

/// The follower's states (paper Fig. 10g), named as in the code.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum WfState {
    /// Just (re)started: becomes `RotateToAlignWall` on the next call.
    StartWallFollowing,
    /// Turning in place, away from the wall, until aligned with it.
    RotateToAlignWall,
    /// Driving along the wall at `d_ref`, keeping aligned.
    WallFollowing,
    /// Going around an outer corner: straight for `D`, then an arc towards the wall.
    RotateAroundCorner,
}

impl WfState {
    /// Label for trajectories.
    pub const fn label(self) -> &'static str {
        match self {
            WfState::StartWallFollowing => "start_wall_following",
            WfState::RotateToAlignWall => "rotate_to_align_wall",
            WfState::WallFollowing => "wall_following",
            WfState::RotateAroundCorner => "rotate_around_corner",
        }
    }
}

/// The signals the follower reads each tick (docs/as-run.md section 2, "Inputs each tick").
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WfInputs {
    /// Side ray on the wall's side, `r_s` (as-run value: 1000 when out of range).
    pub side: Real,
    /// Front (+/-30 degree) ray on the wall's side, `r_f`.
    pub front: Real,
    /// Closest wedge reading, `r_min`.
    pub closest: Real,
    /// Raw heading, rad.
    pub heading: Real,
    /// Tick counter.
    pub tick: u32,
}

impl WfInputs {
    /// The inputs for `side` from a scan.
    pub fn from_scan(scan: &Scan, side: Side, heading: Real, tick: u32) -> Self {
        WfInputs {
            side: scan.side(side),
            front: scan.front(side),
            closest: scan.closest_in_wedge(),
            heading,
            tick,
        }
    }
}

/// The wall follower: a state machine of 72 bytes (its constants shared, see
/// [`FollowerConstants`]).
///
/// ```
/// use bugnav_core::{Observation, Side};
/// use bugnav_core::wall_follower::{FollowerConstants, WallFollower, WfInputs, WfState};
/// let mut wf = WallFollower::new(FollowerConstants::BUGS);
/// let obs = Observation::empty();
/// let inputs = WfInputs::from_scan(&obs.scan, Side::Left, 0.0, 0);
/// let first = wf.step(Side::Left, inputs);
/// assert_eq!(wf.state(), WfState::RotateToAlignWall);
/// assert_eq!(first.v, 0.0); // turning in place, away from the (left) wall
/// // Nothing in range: the front ray is "lost", so the follower starts a corner manoeuvre.
/// let cmd = wf.step(Side::Left, WfInputs { tick: 1, ..inputs });
/// assert_eq!(wf.state(), WfState::RotateAroundCorner);
/// assert!(cmd.v >= 0.0);
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WallFollower {
    constants: FollowerConstants,
    state: WfState,
    /// Tick at which the current state was entered (`t0`).
    state_start: u32,
    /// Whether `prev_side` and `prev_heading` hold a previous call's values: false until
    /// the first call (one flag for both, which are always written together).
    has_previous: bool,
    /// Side range and heading of the previous call (0 before the first).
    prev_side: Real,
    prev_heading: Real,
    /// Corner manoeuvre memory: side range and heading when the wall was lost, the
    /// turn reference heading, the straight distance `D`, and whether the rotate phase
    /// is over.
    side_lost: Real,
    heading_lost: Real,
    heading_turn: Real,
    corner_distance: Real,
    aligned: bool,
}

impl WallFollower {
    /// A follower in its start state.
    pub const fn new(constants: FollowerConstants) -> Self {
        WallFollower {
            constants,
            state: WfState::StartWallFollowing,
            state_start: 0,
            has_previous: false,
            prev_side: 0.0,
            prev_heading: 0.0,
            side_lost: 0.0,
            heading_lost: 0.0,
            heading_turn: 0.0,
            corner_distance: 0.0,
            aligned: false,
        }
    }

    /// The code's `init()`: back to the start state (called by the bugs on every leave
    /// and on Alg1/Alg2's reversal). The previous-tick memory is kept, as in the code.
    pub fn restart(&mut self) {
        self.state = WfState::StartWallFollowing;
    }

    /// The current state.
    pub const fn state(&self) -> WfState {
        self.state
    }

    /// The constants, in full (the shared set at this follower's tick rate).
    pub const fn params(&self) -> WallFollowerParams {
        self.constants.params()
    }

    /// The constants as the follower carries them.
    pub const fn constants(&self) -> FollowerConstants {
        self.constants
    }

    fn enter(&mut self, s: WfState, tick: u32) {
        self.state = s;
        self.state_start = tick;
    }

    /// Ticks the corner manoeuvre drives straight for distance `d`.
    fn straight_ticks(&self, d: Real) -> Real {
        let p = self.params();
        d / p.assumed_speed * p.ticks_per_second
    }

    fn turn_in_corner(&self, s: Real) -> Twist {
        Twist::new(0.0, -self.params().turn_rate * s)
    }

    /// One tick of following the wall on `side`, reading the inputs from `obs`.
    pub fn follow(&mut self, side: Side, obs: &Observation) -> Twist {
        self.step(
            side,
            WfInputs::from_scan(&obs.scan, side, obs.heading, obs.tick),
        )
    }

    /// One tick: transitions first (in the code's order, later rules overriding earlier
    /// ones), then the action of the resulting state.
    pub fn step(&mut self, side: Side, inp: WfInputs) -> Twist {
        let p = self.params();
        let s = side.sign();
        let (prev_side, prev_heading) = if self.has_previous {
            (self.prev_side, self.prev_heading)
        } else {
            (inp.side, inp.heading)
        };
        let aligned_with_wall = close(inp.side, inp.front * COS_BETA, p.align_tolerance);
        let too_close = inp.closest < p.d_ref + p.obstacle_margin;
        let front_lost = inp.front > FRONT_LOST;

        match self.state {
            WfState::StartWallFollowing => self.enter(WfState::RotateToAlignWall, inp.tick),
            WfState::RotateToAlignWall => {
                if aligned_with_wall {
                    self.enter(WfState::WallFollowing, inp.tick);
                }
                if front_lost {
                    self.side_lost = prev_side - LOST_SIDE_SHRINK;
                    self.heading_lost = prev_heading;
                    self.heading_turn = inp.heading + CORNER_TURN;
                    self.aligned = false;
                    self.corner_distance = self.side_lost
                        * crate::real::sin(self.heading_turn - self.heading_lost - FRONT_RAY_ANGLE);
                    self.enter(WfState::RotateAroundCorner, inp.tick);
                }
            }
            WfState::WallFollowing => {
                let mut heading_for_lost = prev_heading;
                if too_close {
                    heading_for_lost = inp.heading;
                    self.enter(WfState::RotateToAlignWall, inp.tick);
                }
                if front_lost {
                    self.side_lost = prev_side;
                    self.heading_lost = heading_for_lost;
                    self.heading_turn = inp.heading + CORNER_TURN;
                    self.corner_distance = p.d90;
                    self.aligned = true;
                    self.enter(WfState::RotateAroundCorner, inp.tick);
                }
            }
            WfState::RotateAroundCorner => {
                if aligned_with_wall && close(self.heading_lost, inp.heading, CORNER_TURN) {
                    self.enter(WfState::WallFollowing, inp.tick);
                }
                if too_close {
                    // The code also stores lost-side values here, but every path back into
                    // RotateAroundCorner overwrites them first: they have no effect.
                    self.enter(WfState::RotateToAlignWall, inp.tick);
                }
            }
        }

        let cmd = match self.state {
            WfState::StartWallFollowing => Twist::STOP,
            WfState::RotateToAlignWall => self.turn_in_corner(s),
            WfState::WallFollowing => self.along_wall(s, inp),
            WfState::RotateAroundCorner => self.around_corner(s, inp),
        };
        self.has_previous = true;
        self.prev_side = inp.side;
        self.prev_heading = inp.heading;
        cmd
    }

    /// `twistWallFollowing`: full speed, bang-bang turn to hold `d_ref` and alignment.
    fn along_wall(&self, s: Real, inp: WfInputs) -> Twist {
        let p = self.params();
        let (rs, rf) = (inp.side, inp.front);
        // Paper eq. (1): perpendicular distance from the two rays.
        let h =
            rs * rf * SIN_BETA / crate::real::sqrt(rs * rs + rf * rf - 2.0 * rs * rf * COS_BETA);
        let r_eq = rf * COS_BETA;
        let c = p.correction_rate;
        let w = if crate::real::fabs(h - p.d_ref) < p.band {
            // Alignment mode: turned towards the wall means r_s > r_eq; turn away.
            if rs > r_eq - 0.05 { -c * s } else { c * s }
        } else if h > p.d_ref {
            c * s
        } else if h < p.d_ref && rf < FRONT_FAR {
            -c * s
        } else if h < p.d_ref && rf > FRONT_FAR {
            c * s
        } else {
            0.0
        };
        Twist::new(p.forward_speed, w)
    }

    /// The ROTATE_AROUND_CORNER action (docs/as-run.md section 2, steps 1-5).
    fn around_corner(&mut self, s: Real, inp: WfInputs) -> Twist {
        let p = self.params();
        let mut cmd = Twist::STOP;
        // Literal IEEE comparison of the code; see the module docs.
        if !self.aligned && inp.heading - self.heading_turn > -CORNER_TURN {
            return self.turn_in_corner(s);
        }
        if !self.aligned {
            self.aligned = true;
            self.state_start = inp.tick;
        }
        let d = self.corner_distance.min(p.d90);
        let elapsed = (inp.tick - self.state_start) as Real;
        let bound = self.straight_ticks(d);
        if elapsed < bound {
            cmd = Twist::new(p.forward_speed, 0.0);
        } else if elapsed > bound {
            let radius = self.side_lost + ARC_EXTRA;
            if self.side_lost > SIDE_WAS_OUT {
                self.side_lost = p.d_ref;
            }
            cmd = Twist::new(p.forward_speed, s / radius);
        }
        cmd
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    // The folded constants are `f64` literals, pinned to `libm`'s double bits; under the
    // feature `f32` they are those doubles rounded, and this check does not apply.
    #[cfg(not(feature = "f32"))]
    #[test]
    #[allow(clippy::disallowed_methods)] // libm's bits are what is checked
    fn the_folded_constants_are_libm_s_bits() {
        assert_eq!(COS_BETA.to_bits(), libm::cos(BETA).to_bits());
        assert_eq!(SIN_BETA.to_bits(), libm::sin(BETA).to_bits());
    }

    fn inputs(side: Real, front: Real, closest: Real, heading: Real, tick: u32) -> WfInputs {
        WfInputs {
            side,
            front,
            closest,
            heading,
            tick,
        }
    }

    /// Drives a fresh follower into WallFollowing: aligned readings (r_s = r_f cos 60).
    fn following(params: FollowerConstants) -> WallFollower {
        let mut wf = WallFollower::new(params);
        wf.step(Side::Left, inputs(0.5, 1.0, 0.9, 0.0, 0));
        wf.step(Side::Left, inputs(0.5, 1.0, 0.9, 0.0, 1));
        assert_eq!(wf.state(), WfState::WallFollowing);
        wf
    }

    #[test]
    fn outer_corner_drives_d90_straight_stops_one_tick_then_arcs() {
        let mut wf = following(FollowerConstants::BUGS);
        // Front ray lost: outer corner. D = d90 = 0.805 m = exactly 23 ticks at 0.35 m/s.
        let mut cmds = [Twist::STOP; 30];
        for (k, c) in cmds.iter_mut().enumerate() {
            *c = wf.step(Side::Left, inputs(0.45, 1000.0, 1000.0, 0.0, 2 + k as u32));
            assert_eq!(wf.state(), WfState::RotateAroundCorner);
        }
        for c in &cmds[..23] {
            assert_eq!(*c, Twist::new(1.0, 0.0));
        }
        assert_eq!(
            cmds[23],
            Twist::STOP,
            "the code's one-tick stop at t - t0 = 23"
        );
        // Arc towards the wall (left, +w) of radius r_s,lost + 0.3, r_s,lost being the
        // previous tick's side range (0.5).
        assert_eq!(cmds[24], Twist::new(1.0, 1.0 / (0.5 + 0.3)));
    }

    #[test]
    fn right_side_is_the_mirror_image() {
        let mut l = WallFollower::new(FollowerConstants::BUGS);
        let mut r = WallFollower::new(FollowerConstants::BUGS);
        for k in 0..40 {
            let (side, front) = (0.3 + 0.01 * k as Real, if k < 20 { 0.9 } else { 1000.0 });
            let a = l.step(Side::Left, inputs(side, front, 0.8, 0.1, k));
            let b = r.step(Side::Right, inputs(side, front, 0.8, -0.1, k));
            assert_eq!(a.v, b.v);
            assert_eq!(a.w, -b.w, "tick {k}");
            assert_eq!(l.state(), r.state());
        }
    }

    #[test]
    fn too_close_ahead_turns_away_from_the_wall() {
        let mut wf = following(FollowerConstants::BUGS);
        let c = wf.step(Side::Left, inputs(0.5, 1.0, 0.45, 0.0, 2));
        assert_eq!(wf.state(), WfState::RotateToAlignWall);
        assert_eq!(
            c,
            Twist::new(0.0, -2.5),
            "clockwise: away from a wall on the left"
        );
    }

    #[test]
    fn distance_keeping_turns_towards_a_far_wall_and_away_from_a_near_one() {
        let p = FollowerConstants::BUGS;
        // h from eq. (1) with r_s = r_f cos 60 (aligned): h = r_s.
        let mut far = following(p);
        assert_eq!(far.step(Side::Left, inputs(0.8, 1.6, 1.5, 0.0, 2)).w, 0.15);
        let mut near = following(p);
        assert_eq!(
            near.step(Side::Left, inputs(0.2, 0.4, 1.5, 0.0, 2)).w,
            -0.15
        );
    }

    /// The rotate phase of the corner manoeuvre compares `psi - (psi + 1.5)` with -1.5 in
    /// IEEE doubles (docs/as-run.md section 2): it never turns for psi < 0.5, and turns for
    /// some headings above, depending on rounding.
    #[test]
    fn rotate_phase_keeps_the_literal_double_comparison() {
        let enter_from_align = |psi: Real| {
            let mut wf = WallFollower::new(FollowerConstants::BUGS);
            wf.step(Side::Left, inputs(0.5, 0.5, 0.45, psi, 0)); // -> RotateToAlignWall
            // Front lost while aligning -> RotateAroundCorner, not yet aligned.
            let c = wf.step(Side::Left, inputs(0.5, 1000.0, 1000.0, psi, 1));
            assert_eq!(wf.state(), WfState::RotateAroundCorner);
            c
        };
        let quirk = |psi: Real| psi - (psi + 1.5) > -1.5;
        for k in 0..500 {
            let psi = k as Real * 0.001;
            assert!(!quirk(psi));
            assert_ne!(enter_from_align(psi), Twist::new(0.0, -2.5), "psi {psi}");
        }
        let turning = || {
            (0..1000)
                .map(|k| 1.5 + k as Real * 0.0005)
                .filter(|p| quirk(*p))
        };
        // Evaluated directly, about a fifth of the headings in [1.5, 2) make the test true
        // (208 of these 1 000). The reference's per-band percentages (12/25/82/50 %) do not
        // match a direct evaluation; the literal expression is what matters.
        assert!(
            turning().count() > 100,
            "only {} turning headings",
            turning().count()
        );
        for psi in turning().take(20) {
            assert_eq!(enter_from_align(psi), Twist::new(0.0, -2.5), "psi {psi}");
        }
    }
}
