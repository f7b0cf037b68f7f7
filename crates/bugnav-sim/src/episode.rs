//! One episode: a robot, a controller, a world, until the goal or the time limit
//! (paper section 4; docs/as-run.md sections 1.3 and 5).
//!
//! Each control tick, in the order ARGoS ran them:
//! 1. the goal test on the **true** distance (below the goal radius ends the run). The
//!    authors' controllers stopped on ARGoS's range-and-bearing reading, which is
//!    occlusion-checked and went stale (never reset between runs); the paper's success
//!    metric used the true distance, and so does bugnav (as-run 1.3, 10.18);
//! 2. odometry integrates the previous command (see [`crate::odometry`]), with its noise;
//! 3. the sensors scan from the true pose (with range noise, if any): the paper's
//!    24 rays, or the omnidirectional ring ([`EpisodeConfig::sensor`]);
//! 4. the controller gets an [`Observation`] whose target range and bearing come from
//!    the *estimated* position (the range with distance-to-target noise, if any), plus
//!    a beacon reading (IBug's intensity and bearing) from the *true* pose, whose range
//!    carries the same distance error, and returns a command;
//! 5. the robot moves for one tick, blocked by walls.

use bugnav_core::geometry::double::wrap_angle;
use bugnav_core::real::{from_f64, to_f64};
use bugnav_core::{BeaconReading, Controller, Events, Observation, Range, TargetReading, Twist};

use crate::geometry::Vec2;
use crate::noise::{NoiseModel, NoiseStreams};
use crate::odometry::DeadReckoning;
use crate::robot::{Pose, RobotParams};
use crate::sensors::{RangeSensors, RingSensors, SensorConfig};
use crate::world::{QueryScratch, World};

/// Most control ticks one episode may run (time limit x tick rate): 10^7, a simulated
/// 11.6 days at 10 Hz and about 13 s of computing, against the paper's 3 000 (300 s at
/// 10 Hz). Front ends refuse longer episodes before running anything; a config beyond
/// it is the mark of a typo (`1e9` for `1e2`), not of an experiment.
pub const MAX_TICKS_PER_EPISODE: u64 = 10_000_000;

/// Ticks recorded trajectories reserve memory for up front; longer ones grow as they go,
/// so that a long time limit costs memory only when the robot really runs that long.
const RESERVED_SAMPLES: usize = 1 << 16;

/// How an episode is run. The defaults are the paper's protocol as run.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EpisodeConfig {
    /// Control ticks per second. Noise levels and the odometry step are stated for the
    /// authors' 10 Hz and converted (docs/as-run.md section 4.1); the controller must be
    /// built for the same rate (`ControllerParams::tick_rate` of [`crate::registry`]).
    pub tick_rate: f64,
    /// Time limit, s.
    pub time_limit: f64,
    /// The run succeeds once the true centre-to-centre distance is below this, m.
    pub goal_radius: f64,
    /// The robot.
    pub robot: RobotParams,
    /// Odometry step per 0.1 s tick per twist unit, m (the as-run 0.035); at other
    /// tick rates the step per tick is scaled with the period ([`crate::noise::step_per_tick`],
    /// docs/as-run.md section 4.1).
    pub odometry_step_per_unit: f64,
    /// Keep the per-tick trajectory (off for benchmarks and large sweeps).
    pub record_trajectory: bool,
    /// Odometry, distance-to-target and range-sensor noise.
    pub noise: NoiseModel,
    /// Seed of the noise streams.
    pub noise_seed: u64,
    /// The range sensor: the paper's wedge layout (default) or an omnidirectional ring.
    /// On the ring robot the controller also gets the ring seen at the layout's angles
    /// ([`bugnav_core::Scan::from_ring`]); range noise and dropouts act on the ring.
    pub sensor: SensorConfig,
}

impl Default for EpisodeConfig {
    fn default() -> Self {
        EpisodeConfig {
            tick_rate: 10.0,
            time_limit: 300.0,
            goal_radius: 1.0,
            robot: RobotParams::default(),
            odometry_step_per_unit: crate::odometry::AS_RUN_STEP_PER_UNIT,
            record_trajectory: true,
            noise: NoiseModel::default(),
            noise_seed: 0,
            sensor: SensorConfig::Wedge,
        }
    }
}

/// How the episode ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Outcome {
    /// The true distance to the target fell below the goal radius.
    ReachedGoal,
    /// The time limit passed first.
    TimeLimit,
    /// The behaviour's own test concluded that the target cannot be reached
    /// ([`bugnav_core::Controller::unreachable`]).
    Unreachable,
}

impl Outcome {
    /// A stable lower-case name.
    pub const fn as_str(self) -> &'static str {
        match self {
            Outcome::ReachedGoal => "reached_goal",
            Outcome::TimeLimit => "time_limit",
            Outcome::Unreachable => "unreachable",
        }
    }
}

/// One recorded control tick.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sample {
    /// Tick number.
    pub tick: u32,
    /// Time, s.
    pub time: f64,
    /// True pose at the start of the tick.
    pub pose: Pose,
    /// Estimated position the controller saw.
    pub estimate: Vec2,
    /// Range to the target the controller saw, m.
    pub range: f64,
    /// What the controller reported for this tick (hit, leave, reversal).
    pub events: Events,
    /// The controller's state after this tick's decision (or the outcome, on the
    /// final row).
    pub state: &'static str,
    /// The command it returned.
    pub cmd: Twist,
    /// Whether this tick's motion was blocked by a wall.
    pub blocked: bool,
}

/// The record of one episode.
#[derive(Clone, Debug, PartialEq)]
pub struct EpisodeResult {
    /// How it ended.
    pub outcome: Outcome,
    /// Why, in words.
    pub reason: String,
    /// Control ticks run.
    pub ticks: u32,
    /// Simulated time, s.
    pub time: f64,
    /// Length of the true path, m.
    pub path_length: f64,
    /// Number of separate contacts (runs of consecutive blocked ticks).
    pub contacts: u32,
    /// Ticks in which a wall blocked the commanded motion.
    pub contact_ticks: u32,
    /// Hit points recorded.
    pub hits: u32,
    /// Leave points.
    pub leaves: u32,
    /// Reversals of the local direction.
    pub reversals: u32,
    /// True distance to the target at the end, m.
    pub final_distance: f64,
    /// Smallest true distance to the target during the run, m.
    pub min_distance: f64,
    /// Per-tick record (empty unless `record_trajectory`).
    pub trajectory: Vec<Sample>,
}

/// Runs one episode of `controller` in `world`.
///
/// ```
/// use bugnav_sim::{Map, World, episode::{run_episode, EpisodeConfig}};
/// use bugnav_core::algorithms::wf::WallFollowOnly;
/// let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../examples/maps/room_box.toml");
/// let world = World::new(Map::load(path).unwrap());
/// let cfg = EpisodeConfig { time_limit: 10.0, ..EpisodeConfig::default() };
/// let res = run_episode(&world, &mut WallFollowOnly::as_run(0), &cfg);
/// assert_eq!(res.ticks, 100);
/// assert_eq!(res.trajectory.len(), 101);
/// ```
pub fn run_episode<C: Controller + ?Sized>(
    world: &World,
    controller: &mut C,
    cfg: &EpisodeConfig,
) -> EpisodeResult {
    episode(world, controller, cfg, None)
}

/// [`run_episode`], handing every sample to `observer` as soon as it is produced (the
/// ticks, then the final row), whether or not `cfg.record_trajectory` also keeps them.
/// With recording off, a long episode can be written to disk as it runs in constant
/// memory; the samples and the result are exactly those of [`run_episode`].
///
/// ```
/// use bugnav_sim::{Map, World, episode::{run_episode, run_episode_with, EpisodeConfig}};
/// use bugnav_core::algorithms::wf::WallFollowOnly;
/// let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../examples/maps/room_box.toml");
/// let world = World::new(Map::load(path).unwrap());
/// let cfg = EpisodeConfig { time_limit: 10.0, record_trajectory: false, ..EpisodeConfig::default() };
/// let mut seen = Vec::new();
/// let res = run_episode_with(&world, &mut WallFollowOnly::as_run(0), &cfg, &mut |s| seen.push(*s));
/// assert!(res.trajectory.is_empty());
/// let all = run_episode(&world, &mut WallFollowOnly::as_run(0),
///                       &EpisodeConfig { record_trajectory: true, ..cfg });
/// assert_eq!(seen, all.trajectory);
/// ```
pub fn run_episode_with<C: Controller + ?Sized>(
    world: &World,
    controller: &mut C,
    cfg: &EpisodeConfig,
    observer: &mut dyn FnMut(&Sample),
) -> EpisodeResult {
    episode(world, controller, cfg, Some(&mut |s, _| observer(s)))
}

/// [`run_episode_with`], handing `observer` each sample with the range readings the
/// controller saw in that tick, noise and dropouts included: the 24 of the paper's robot
/// (the layout of [`bugnav_core::sensors`]) or the ring's N; none with the final row.
/// For replays, which draw the rays.
///
/// ```
/// use bugnav_sim::{Map, World, episode::{run_episode, run_episode_seen, EpisodeConfig}};
/// use bugnav_core::algorithms::wf::WallFollowOnly;
/// let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../examples/maps/room_box.toml");
/// let world = World::new(Map::load(path).unwrap());
/// let cfg = EpisodeConfig { time_limit: 10.0, ..EpisodeConfig::default() };
/// let mut rays = Vec::new();
/// let res = run_episode_seen(&world, &mut WallFollowOnly::as_run(0), &cfg, &mut |_, r| rays.push(r.len()));
/// assert_eq!(rays.len(), res.trajectory.len());
/// assert_eq!((rays[0], *rays.last().unwrap()), (24, 0));
/// ```
pub fn run_episode_seen<C: Controller + ?Sized>(
    world: &World,
    controller: &mut C,
    cfg: &EpisodeConfig,
    observer: &mut dyn FnMut(&Sample, &[Range]),
) -> EpisodeResult {
    episode(world, controller, cfg, Some(observer))
}

/// What an observer of an episode gets: a sample and that tick's readings ([`run_episode_seen`]).
pub type Observer<'a> = &'a mut dyn FnMut(&Sample, &[Range]);

fn episode<C: Controller + ?Sized>(
    world: &World,
    controller: &mut C,
    cfg: &EpisodeConfig,
    mut observer: Option<Observer<'_>>,
) -> EpisodeResult {
    let dt = 1.0 / cfg.tick_rate;
    let max_ticks = (cfg.time_limit * cfg.tick_rate).round() as u32;
    let sensors = RangeSensors::footbot(cfg.robot.radius);
    let mut ring_sensors = match cfg.sensor {
        SensorConfig::Wedge => None,
        SensorConfig::Omni { rays } => Some(RingSensors::new(usize::from(rays), cfg.robot.radius)),
    };
    let mut ring = Vec::new();
    let target = world.map.target_position();
    let mut scratch = QueryScratch::default();
    let mut noise = NoiseStreams::new(cfg.noise, cfg.noise_seed);
    let mut pose = Pose {
        position: world.map.start_position(),
        heading: wrap_angle(world.map.start.heading),
    };
    let mut odo = DeadReckoning {
        position: pose.position,
        step_per_unit: crate::noise::step_per_tick(cfg.odometry_step_per_unit, cfg.tick_rate),
    };
    let mut prev_cmd = Twist::STOP;
    let mut trajectory = Vec::with_capacity(if cfg.record_trajectory {
        (max_ticks as usize).saturating_add(1).min(RESERVED_SAMPLES)
    } else {
        0
    });
    let mut keep = |sample: Sample, readings: &[Range], observer: &mut Option<Observer<'_>>| {
        if let Some(f) = observer {
            f(&sample, readings);
        }
        if cfg.record_trajectory {
            trajectory.push(sample);
        }
    };
    let (mut path_length, mut contacts, mut contact_ticks, mut was_blocked) =
        (0.0, 0u32, 0u32, false);
    let (mut hits, mut leaves, mut reversals) = (0u32, 0u32, 0u32);
    let mut min_distance = f64::INFINITY;
    let mut tick = 0u32;
    let mut gave_up = false;
    let outcome = loop {
        let distance = (pose.position - target).norm();
        min_distance = min_distance.min(distance);
        if distance < cfg.goal_radius {
            break Outcome::ReachedGoal;
        }
        if gave_up {
            break Outcome::Unreachable;
        }
        if tick >= max_ticks {
            break Outcome::TimeLimit;
        }
        odo.update(prev_cmd, pose.heading, &mut noise, dt);
        let rel = target - odo.position;
        // One sine and cosine of the heading for both turns into the robot's frame (the
        // scan's and the motion's, through the memo).
        let (sin_h, cos_h) = scratch.trig.sincos_of_negative(pose.heading);
        let local = rel.rotated_sc(sin_h, cos_h);
        let scan = match ring_sensors.as_mut() {
            None => {
                let mut scan = sensors.scan(world, &pose, &mut scratch);
                noise.apply_to_ranges(&mut scan.rays, sensors.max_range);
                scan
            }
            Some(r) => {
                r.scan(world, &pose, &mut scratch, &mut ring);
                noise.apply_to_ranges(&mut ring, r.max_range);
                bugnav_core::Scan::from_ring(&ring)
            }
        };
        let distance_error = noise.distance_error();
        // The beacon (IBug's signal) is measured from the true pose: odometry never
        // reaches it; the distance error of this tick does, as it does the range.
        let true_local = (target - pose.position).rotated_sc(sin_h, cos_h);
        let target_bearing = libm::atan2(local.y, local.x);
        // The observation in the controllers' `Real`: what the simulator computed in
        // `f64`, rounded to `f32` under the feature `f32` (the same bits otherwise).
        let obs = Observation {
            tick,
            scan,
            ring: &ring,
            heading: from_f64(pose.heading),
            position: odo.position.to_real(),
            target: TargetReading {
                rel: rel.to_real(),
                range: from_f64(rel.norm() + distance_error),
                bearing: from_f64(target_bearing),
            },
            beacon: BeaconReading {
                intensity: BeaconReading::intensity_at(from_f64(distance + distance_error)),
                // Where the estimate is the true position, it is the target's own
                // bearing (the same bits: a signed zero would change atan2's answer).
                bearing: from_f64(
                    if (true_local.x.to_bits(), true_local.y.to_bits())
                        == (local.x.to_bits(), local.y.to_bits())
                    {
                        target_bearing
                    } else {
                        libm::atan2(true_local.y, true_local.x)
                    },
                ),
            },
        };
        let cmd = controller.step(&obs);
        let events = controller.events();
        gave_up = controller.unreachable();
        hits += u32::from(events.hit);
        leaves += u32::from(events.leave);
        reversals += u32::from(events.reversal);
        let motion = cfg.robot.step(world, pose, cmd, dt, &mut scratch);
        if cfg.record_trajectory || observer.is_some() {
            let sample = Sample {
                tick,
                // tick / rate, not tick * dt: 568 / 10 is 56.8, 568 * 0.1 is 56.800000000000004.
                time: f64::from(tick) / cfg.tick_rate,
                pose,
                estimate: odo.position,
                range: to_f64(obs.target.range),
                events,
                state: controller.state_label(),
                cmd,
                blocked: motion.blocked,
            };
            let readings: &[Range] = if ring.is_empty() {
                &obs.scan.rays
            } else {
                &ring
            };
            keep(sample, readings, &mut observer);
        }
        if motion.blocked {
            contact_ticks += 1;
            if !was_blocked {
                contacts += 1;
            }
        }
        was_blocked = motion.blocked;
        path_length += motion.moved;
        pose = motion.pose;
        prev_cmd = cmd;
        tick += 1;
    };
    let time = f64::from(tick) / cfg.tick_rate;
    let final_distance = (pose.position - target).norm();
    if cfg.record_trajectory || observer.is_some() {
        let sample = Sample {
            tick,
            time,
            pose,
            estimate: odo.position,
            range: (target - odo.position).norm(),
            events: Events::NONE,
            state: outcome.as_str(),
            cmd: Twist::STOP,
            blocked: false,
        };
        keep(sample, &[], &mut observer);
    }
    let reason = match outcome {
        Outcome::ReachedGoal => format!(
            "true distance {final_distance:.3} m fell below the goal radius {} m at t = {time:.1} s",
            cfg.goal_radius
        ),
        Outcome::TimeLimit => format!(
            "time limit of {} s reached {final_distance:.3} m from the target (closest approach {min_distance:.3} m)",
            cfg.time_limit
        ),
        Outcome::Unreachable => format!(
            "the algorithm found the target unreachable at t = {time:.1} s, {final_distance:.3} m from it (closest approach {min_distance:.3} m)"
        ),
    };
    EpisodeResult {
        outcome,
        reason,
        ticks: tick,
        time,
        path_length,
        contacts,
        contact_ticks,
        hits,
        leaves,
        reversals,
        final_distance,
        min_distance,
        trajectory,
    }
}
