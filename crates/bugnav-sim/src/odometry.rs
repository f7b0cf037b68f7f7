//! Dead reckoning as the authors coded it (docs/as-run.md section 4, "Odometry").
//!
//! Each tick, before the controller runs, the estimate advances by `0.035 * v` metres
//! along the robot's (true, noise-free) heading, where `v` is the *previous* tick's
//! commanded forward speed in twist units. Two consequences are kept on purpose,
//! because they are part of how the published results came about:
//! - the model assumes 0.035 m per tick per unit while the robot really moves 0.03435 m,
//!   a +1.9 % scale error even without noise;
//! - it integrates the command even while a wall blocks the robot.
//!
//! At tick rates other than the authors' 10 Hz the step per tick is scaled with the tick
//! period (`0.035 (10 Hz / rate) v`, [`crate::noise::step_per_tick`]): the model is a
//! speed, 0.35 m/s per unit, and the estimate must not drift faster per metre because
//! the loop runs faster (docs/as-run.md section 4.1). At 10 Hz the step is 0.035 exactly.
//!
//! One plain bug is fixed: the authors did not reset the last command between runs, so
//! a run's first step used the previous run's last command. Here a run starts at rest.
//! The displacement, with its noise, comes from [`crate::noise::NoiseStreams`].

use bugnav_core::Twist;

use crate::geometry::Vec2;
use crate::noise::NoiseStreams;

/// The as-run odometry step per 10 Hz tick per twist unit of forward speed, m.
pub const AS_RUN_STEP_PER_UNIT: f64 = 0.035;

/// A dead-reckoning position estimate.
///
/// ```
/// use bugnav_sim::{odometry::DeadReckoning, noise::{NoiseModel, NoiseStreams}};
/// use bugnav_core::Twist;
/// use bugnav_sim::geometry::Vec2;
/// let mut odo = DeadReckoning::new(Vec2::ZERO);
/// let mut noise = NoiseStreams::new(NoiseModel::default(), 0);
/// odo.update(Twist::new(1.0, 0.0), 0.0, &mut noise, 0.1);
/// assert_eq!(odo.position, Vec2::new(0.035, 0.0));
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DeadReckoning {
    /// The estimated position, world frame.
    pub position: Vec2,
    /// Metres per tick per unit of commanded forward speed, at the tick rate run.
    pub step_per_unit: f64,
}

impl DeadReckoning {
    /// An estimate starting at `start`, with the as-run step (10 Hz).
    pub fn new(start: Vec2) -> Self {
        DeadReckoning {
            position: start,
            step_per_unit: AS_RUN_STEP_PER_UNIT,
        }
    }

    /// Integrates the previous tick's command along the current heading, with the
    /// run's odometry noise; `dt` is the tick, s.
    pub fn update(&mut self, previous: Twist, heading: f64, noise: &mut NoiseStreams, dt: f64) {
        self.position =
            self.position + noise.odometry_step(previous, heading, self.step_per_unit, dt);
    }
}
