//! The one interface every behaviour implements and the simulator drives.

use crate::geometry::Vec2;
use crate::real::Real;
use crate::sensors::{Range, Scan};

/// A motion command in the authors' "twist units" (docs/as-run.md section 1.1).
///
/// The controllers were tuned in these units: `v = 1` is full forward speed and
/// `w = 2.5` the turn-in-place rate. On the FootBot one unit is 0.34349 m/s (or rad/s);
/// the simulator applies that scale, so a controller never needs to know it.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Twist {
    /// Forward speed, twist units (1.0 = the authors' MAX_FORWARD_SPEED).
    pub v: Real,
    /// Turn rate, twist units, anticlockwise positive.
    pub w: Real,
}

impl Twist {
    /// Standing still.
    pub const STOP: Twist = Twist { v: 0.0, w: 0.0 };
    /// A command of forward speed `v` and turn rate `w`.
    pub const fn new(v: Real, w: Real) -> Self {
        Self { v, w }
    }
}

/// What the controller knows of the target: where it is relative to the robot's
/// *estimated* position (docs/as-run.md section 1.3). It is never computed from the true pose.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TargetReading {
    /// Target minus estimated position, world axes, m.
    pub rel: Vec2,
    /// Distance to the target as the controller perceives it, m (may carry
    /// distance-to-target noise).
    pub range: Real,
    /// Bearing of the target relative to the heading, rad, in (-pi, pi].
    pub bearing: Real,
}

/// A beacon at the target, as IBug senses it (docs/survey.md, "IBug"): a signal
/// strength and the direction it comes from, both measured from the robot's **true**
/// pose, never from the position estimate, so odometry drift cannot reach them. Only
/// the range behind the intensity may carry distance-to-target noise (the same draw as
/// [`TargetReading::range`] gets in that tick).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BeaconReading {
    /// Signal strength, [`BeaconReading::intensity_at`] of the (possibly noisy) true
    /// range: strictly decreasing in the range, 1 at the beacon.
    pub intensity: Real,
    /// Bearing of the beacon relative to the heading, rad, in (-pi, pi], from the true
    /// position (a tower-orientation sensor).
    pub bearing: Real,
}

impl BeaconReading {
    /// The intensity at `range` metres: `1 / (1 + d^2)` with `d = max(range, 0)`.
    ///
    /// ```
    /// use bugnav_core::controller::BeaconReading;
    /// assert_eq!(BeaconReading::intensity_at(0.0), 1.0);
    /// assert!(BeaconReading::intensity_at(2.0) < BeaconReading::intensity_at(1.0));
    /// ```
    pub fn intensity_at(range: Real) -> Real {
        let d = range.max(0.0);
        1.0 / (1.0 + d * d)
    }
}

/// Everything a controller sees in one control tick.
///
/// Two robots exist (docs/survey.md, "The two sensors"): the paper's, whose 24 rays are
/// [`Observation::scan`] and whose `ring` is empty; and the omnidirectional one, whose N
/// rays evenly over 360 degrees are `ring` (ray `j` at
/// [`crate::sensors::ring_angle`]`(j, N)`) and whose `scan` is that ring seen at the
/// layout's angles ([`Scan::from_ring`]), so that the wall follower runs on both.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Observation<'a> {
    /// Control tick counter, starting at 0 for the first tick of a run.
    pub tick: u32,
    /// The 24 range readings of the paper's layout.
    pub scan: Scan,
    /// The omnidirectional ring's readings, ray 0 straight ahead, anticlockwise; empty
    /// on the paper's robot.
    pub ring: &'a [Range],
    /// Heading, rad, in (-pi, pi]. The authors read it from ARGoS's positioning
    /// sensor, i.e. noise-free.
    pub heading: Real,
    /// Estimated position (dead reckoning), world frame, m.
    pub position: Vec2,
    /// The target, relative to the estimated position.
    pub target: TargetReading,
    /// The beacon at the target, from the true pose (read by IBug only).
    pub beacon: BeaconReading,
}

impl Observation<'static> {
    /// An observation in open space, heading 0, target 10 m straight ahead, on the
    /// paper's robot: handy for examples and tests.
    pub const fn empty() -> Self {
        Self {
            tick: 0,
            scan: Scan::open(),
            ring: &[],
            heading: 0.0,
            position: Vec2::ZERO,
            target: TargetReading {
                rel: Vec2::new(10.0, 0.0),
                range: 10.0,
                bearing: 0.0,
            },
            beacon: BeaconReading {
                intensity: 1.0 / 101.0,
                bearing: 0.0,
            },
        }
    }
}

/// What happened in one tick, for trajectories, pictures and run summaries.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Events {
    /// An obstacle was hit: a hit point was recorded and wall following began.
    pub hit: bool,
    /// The obstacle was left: wall following ended towards the target.
    pub leave: bool,
    /// The local wall-following direction was reversed.
    pub reversal: bool,
}

impl Events {
    /// Nothing happened.
    pub const NONE: Events = Events {
        hit: false,
        leave: false,
        reversal: false,
    };
    /// True if anything happened.
    pub const fn any(self) -> bool {
        self.hit || self.leave || self.reversal
    }
}

/// A navigation behaviour: one call per control tick.
///
/// Implementations are plain state machines. They own everything they remember (so that
/// the state's size is the memory the algorithm needs on a robot) and any random stream
/// they draw from, seeded at construction.
///
/// ```
/// use bugnav_core::{Controller, Observation, Twist};
/// /// Drives straight ahead forever.
/// struct Straight;
/// impl Controller for Straight {
///     fn step(&mut self, _obs: &Observation) -> Twist { Twist::new(1.0, 0.0) }
///     fn state_label(&self) -> &'static str { "forward" }
/// }
/// let mut c = Straight;
/// assert_eq!(c.step(&Observation::empty()), Twist::new(1.0, 0.0));
/// ```
pub trait Controller {
    /// Computes this tick's command from this tick's observation.
    fn step(&mut self, obs: &Observation) -> Twist;
    /// A short name of the current state (recorded per tick in trajectories), e.g.
    /// `"wall_following"`. Should name the state the last `step` ended in.
    fn state_label(&self) -> &'static str;
    /// What happened in the last `step` (hit, leave, reversal). Behaviours without hit
    /// points keep the default: nothing.
    fn events(&self) -> Events {
        Events::NONE
    }
    /// True once the behaviour's own test has concluded that the target cannot be
    /// reached (Bug1 back at its hit point with the way to the target blocked, say). The
    /// simulator then ends the run with the outcome `unreachable`, distinct from a time
    /// limit. Behaviours without such a test keep the default: never.
    fn unreachable(&self) -> bool {
        false
    }
}
