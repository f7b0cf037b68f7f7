//! The behaviours `bugnav` knows by name.
//!
//! To add one: implement [`bugnav_core::Controller`] in a file of its own, give it a
//! variant and a construction in the core's table ([`Behaviour::build`], which the C
//! interface and the firmware use too), and add an [`AlgorithmInfo`] line to
//! [`ALGORITHMS`]. Nothing else needs to change: the CLI's `--algo`, `bugnav algos` and
//! the studies all read this table. Its `senses` field says
//! which noise inputs the behaviour reads (docs/as-run.md section 4.2); a test in
//! `bugnav-study` checks it against runs, so a new behaviour with a wrong line fails.
//!
//! [`ignored_noise`] names the noise settings of a run or study cell that a behaviour
//! ignores, so that front ends can warn instead of silently running a level that
//! changes nothing.

use bugnav_core::Controller;
use bugnav_core::algorithms::behaviour::{Algorithm, Behaviour, BuildParams};
use bugnav_core::algorithms::common::{FalseNegativeModel, RecognitionFailures};
use bugnav_core::real::{from_f64, to_f64};
use thiserror::Error;

use crate::noise::{AS_RUN_TICK_RATE, miss_per_tick, rate_per_tick};
use crate::sensors::SensorConfig;

/// A controller for one run, ready to be stepped by the simulator.
pub type BoxedController = Box<dyn Controller + Send>;

/// What a controller is built from, for one run.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ControllerParams {
    /// Seed of the controller's own random streams (RANSAC, recognition failures).
    pub seed: u64,
    /// Hit-point recognition failures (used by Alg1 and Alg2), at the as-run levels:
    /// per 0.1 s tick where they are per tick (docs/as-run.md section 4.1).
    pub recognition: RecognitionFailures,
    /// Control ticks per second the controller will run at: the episode's
    /// `EpisodeConfig::tick_rate`. The no_std controllers count ticks; this converts
    /// their 10 Hz timers and per-tick failure rates (see [`ControllerParams::recognition_per_tick`]).
    pub tick_rate: f64,
}

impl Default for ControllerParams {
    /// Seed 0, perfect recognition, the as-run 10 Hz.
    fn default() -> Self {
        ControllerParams {
            seed: 0,
            recognition: RecognitionFailures::NONE,
            tick_rate: AS_RUN_TICK_RATE,
        }
    }
}

impl ControllerParams {
    /// The recognition failures per tick of [`ControllerParams::tick_rate`]
    /// (docs/as-run.md section 4.1): false positives are a rate in time (a draw every
    /// tick of a wall-following segment; the draw at a hit is the hit tick's draw, and
    /// no other is made on that tick), so they keep their rate per second
    /// ([`rate_per_tick`]); per-tick false negatives keep the chance of missing a
    /// stored hit point for a whole second ([`miss_per_tick`]); per-segment false
    /// negatives are one draw per segment, an event, and stay. At 10 Hz, unchanged.
    ///
    /// ```
    /// use bugnav_sim::registry::ControllerParams;
    /// use bugnav_core::algorithms::common::RecognitionFailures;
    /// let mut p = ControllerParams::default();
    /// p.recognition = RecognitionFailures { false_positive: 0.0025, ..RecognitionFailures::NONE };
    /// assert_eq!(p.recognition_per_tick(), p.recognition);
    /// p.tick_rate = 20.0;
    /// let fp = p.recognition_per_tick().false_positive; // 1 - sqrt(1 - 0.0025)
    /// assert!(fp > 0.00125 && fp < 0.001251);
    /// ```
    pub fn recognition_per_tick(&self) -> RecognitionFailures {
        let r = self.recognition;
        let dt = 1.0 / self.tick_rate;
        RecognitionFailures {
            // Converted in f64, as the simulator's other rates, then given to the
            // controller in its `Real`.
            false_positive: from_f64(rate_per_tick(to_f64(r.false_positive), dt)),
            false_negative: match r.model {
                FalseNegativeModel::PerSegment => r.false_negative,
                FalseNegativeModel::PerTick => {
                    from_f64(miss_per_tick(to_f64(r.false_negative), dt))
                }
            },
            model: r.model,
        }
    }

    /// What the core's construction table ([`Behaviour::build`]) takes: the seed, the
    /// recognition failures per tick ([`ControllerParams::recognition_per_tick`]) and
    /// the tick rate, to which the follower's 10 Hz timers are converted.
    ///
    /// ```
    /// use bugnav_sim::registry::ControllerParams;
    /// let p = ControllerParams { seed: 5, ..ControllerParams::default() };
    /// assert_eq!(p.build_params().seed, 5);
    /// assert_eq!(p.build_params().tick_rate, 10.0);
    /// ```
    pub fn build_params(&self) -> BuildParams {
        BuildParams {
            seed: self.seed,
            recognition: self.recognition_per_tick(),
            tick_rate: from_f64(self.tick_rate),
        }
    }
}

/// One registered behaviour.
#[derive(Clone, Copy, Debug)]
pub struct AlgorithmInfo {
    /// The name used on the command line and in study files.
    pub name: &'static str,
    /// A one-line description.
    pub summary: &'static str,
    /// Builds a fresh controller for one run ([`AlgorithmInfo::build`]).
    pub builder: Builder,
    /// The noise inputs it reads (docs/as-run.md section 4.2). A setting on any other
    /// input leaves its runs exactly as without it.
    pub senses: &'static [NoiseInput],
    /// The robot it runs on (docs/survey.md, "The two sensors").
    pub robot: Robot,
    /// Its place in the family, in a few words ("M-line", "range sensor, tangent
    /// graph"): the survey report's family table (docs/survey-study.md).
    pub category: &'static str,
    /// When it leaves a wall, in a few words.
    pub leave: &'static str,
}

/// How close a behaviour is to its publication (the survey report's family table): the
/// paper's five and the wall follower are the authors' code as run; the rest follow
/// their papers, some adapted to this robot and some with details the papers leave out
/// reconstructed (docs/survey.md lists each).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Origin {
    /// As published (or, for the paper's five, as its authors ran them).
    AsPublished,
    /// Adapted to the robot or the sensor; the summary's `[adaptation: ...]` says how.
    Adapted,
    /// Some rule the publication leaves open was reconstructed (`[reconstruction: ...]`).
    Reconstructed,
}

impl Origin {
    /// In words, for tables.
    pub const fn describe(self) -> &'static str {
        match self {
            Origin::AsPublished => "as published",
            Origin::Adapted => "adapted",
            Origin::Reconstructed => "reconstructed",
        }
    }
}

/// How an [`AlgorithmInfo`] makes its controllers.
#[derive(Clone, Copy, Debug)]
pub enum Builder {
    /// A built-in behaviour: made by the core's construction table
    /// ([`Behaviour::build`]), the one place every controller is built (the C
    /// interface and the firmware build theirs there too).
    Native(Algorithm),
    /// A behaviour defined outside Rust (a Python class, through the Python package),
    /// found by [`find`] through the [`Resolver`] set with [`set_resolver`].
    External(&'static dyn ExternalBuilder),
}

/// Makes the controllers of a behaviour defined outside this crate.
pub trait ExternalBuilder: Send + Sync + std::fmt::Debug {
    /// A fresh controller for one run, seeded from `params.seed` like the built-in ones.
    fn build(&self, params: &ControllerParams) -> BoxedController;
}

impl AlgorithmInfo {
    /// How close it is to its publication, read from the summary's tags: a
    /// reconstruction anywhere makes it reconstructed, else an adaptation adapted.
    ///
    /// ```
    /// use bugnav_sim::registry::{Origin, find};
    /// assert_eq!(find("alg2").unwrap().origin(), Origin::AsPublished);
    /// assert_eq!(find("pledge").unwrap().origin(), Origin::Adapted);
    /// assert_eq!(find("rev2").unwrap().origin(), Origin::Reconstructed);
    /// ```
    pub fn origin(&self) -> Origin {
        if self.summary.contains("reconstruction") {
            Origin::Reconstructed
        } else if self.summary.contains("[adaptation") {
            Origin::Adapted
        } else {
            Origin::AsPublished
        }
    }

    /// A fresh controller for one run.
    ///
    /// ```
    /// use bugnav_sim::registry::{find, ControllerParams};
    /// let mut wf = find("wf").unwrap().build(&ControllerParams::default());
    /// assert_eq!(wf.state_label(), "rotate_to_goal");
    /// ```
    pub fn build(&self, params: &ControllerParams) -> BoxedController {
        match self.builder {
            Builder::Native(a) => Box::new(Behaviour::build(a, &params.build_params())),
            Builder::External(b) => b.build(params),
        }
    }
}

/// Which range sensors a behaviour runs on.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Robot {
    /// Written for the paper's wedge robot (the default); on the omnidirectional robot it
    /// reads the ring at the wedge layout's angles.
    Wedge,
    /// Written for the wedge robot's limited view: the wedge robot only.
    WedgeOnly,
    /// Needs the omnidirectional ring: that robot only (default 120 rays).
    Omni,
}

impl Robot {
    /// The sensor a run gets when none is asked for.
    pub fn default_sensor(self) -> SensorConfig {
        match self {
            Robot::Wedge | Robot::WedgeOnly => SensorConfig::Wedge,
            Robot::Omni => SensorConfig::OMNI,
        }
    }

    /// True if the behaviour can run with `sensor`.
    pub fn accepts(self, sensor: SensorConfig) -> bool {
        match self {
            Robot::Wedge => true,
            Robot::WedgeOnly => !sensor.is_omni(),
            Robot::Omni => sensor.is_omni(),
        }
    }
}

/// A sensor asked for a behaviour that cannot run with it.
#[derive(Debug, Error, PartialEq, Eq)]
#[error("{algorithm} cannot run with the sensor '{sensor}': {why}")]
pub struct SensorMismatch {
    /// The behaviour.
    pub algorithm: &'static str,
    /// The sensor asked for.
    pub sensor: String,
    /// Which it runs on.
    pub why: &'static str,
}

/// The sensor `algorithm` runs with: `asked` if it can use it, its default if nothing
/// was asked.
///
/// ```
/// use bugnav_sim::{registry::{find, sensor_for}, sensors::SensorConfig};
/// assert_eq!(sensor_for(find("tangentbug").unwrap(), None), Ok(SensorConfig::OMNI));
/// assert_eq!(sensor_for(find("alg2").unwrap(), None), Ok(SensorConfig::Wedge));
/// assert!(sensor_for(find("tangentbug").unwrap(), Some(SensorConfig::Wedge)).is_err());
/// ```
pub fn sensor_for(
    algorithm: &AlgorithmInfo,
    asked: Option<SensorConfig>,
) -> Result<SensorConfig, SensorMismatch> {
    let Some(sensor) = asked else {
        return Ok(algorithm.robot.default_sensor());
    };
    if algorithm.robot.accepts(sensor) {
        Ok(sensor)
    } else {
        Err(SensorMismatch {
            algorithm: algorithm.name,
            sensor: sensor.to_string(),
            why: match algorithm.robot {
                Robot::Omni => "it needs the omnidirectional ring (omni or omni:N)",
                _ => "it is written for the wedge robot's limited view (wedge)",
            },
        })
    }
}

/// A noise input a behaviour may read (docs/as-run.md section 4.2).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum NoiseInput {
    /// The odometry estimate: the position, and from it the target's relative position,
    /// bearing and range (odometry drift of either model).
    Odometry,
    /// The perceived range to the target (distance-to-target noise). It reaches only
    /// the range; the bearing and the relative target come from odometry.
    DistanceToTarget,
    /// The range sensors (range noise and dropouts).
    RangeSensors,
    /// Recognition of stored hit points (false positives and false negatives).
    HitPointRecognition,
}

impl NoiseInput {
    /// Every input.
    pub const ALL: [NoiseInput; 4] = [
        NoiseInput::Odometry,
        NoiseInput::DistanceToTarget,
        NoiseInput::RangeSensors,
        NoiseInput::HitPointRecognition,
    ];

    /// In words, for messages ("only alg1, alg2 use hit-point recognition").
    pub const fn describe(self) -> &'static str {
        match self {
            NoiseInput::Odometry => "odometry",
            NoiseInput::DistanceToTarget => "the distance to the target",
            NoiseInput::RangeSensors => "the range sensors",
            NoiseInput::HitPointRecognition => "hit-point recognition",
        }
    }
}

/// One noise setting as studies name it (the `NoiseLevels` keys of `bugnav-study`; the
/// CLI's flag is the key with dashes) and the input it perturbs.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct NoiseSetting {
    /// The key, e.g. `false_positive`.
    pub key: &'static str,
    /// What it perturbs.
    pub input: NoiseInput,
}

/// Every noise setting, in the order of the study's noise axes.
pub const NOISE_SETTINGS: &[NoiseSetting] = &[
    NoiseSetting {
        key: "odometry_sigma",
        input: NoiseInput::Odometry,
    },
    NoiseSetting {
        key: "velocity_sigma",
        input: NoiseInput::Odometry,
    },
    NoiseSetting {
        key: "heading_rate_sigma",
        input: NoiseInput::Odometry,
    },
    NoiseSetting {
        key: "false_positive",
        input: NoiseInput::HitPointRecognition,
    },
    NoiseSetting {
        key: "false_negative",
        input: NoiseInput::HitPointRecognition,
    },
    NoiseSetting {
        key: "distance_sigma",
        input: NoiseInput::DistanceToTarget,
    },
    NoiseSetting {
        key: "range_sigma",
        input: NoiseInput::RangeSensors,
    },
    NoiseSetting {
        key: "range_dropout",
        input: NoiseInput::RangeSensors,
    },
];

/// The setting named `key`, if there is one.
pub fn noise_setting(key: &str) -> Option<&'static NoiseSetting> {
    NOISE_SETTINGS.iter().find(|s| s.key == key)
}

/// The noise settings among `levels` that `algorithm` ignores: those with a level
/// above 0 whose input is not in its [`AlgorithmInfo::senses`], as their
/// [`NoiseSetting::key`]s, in the order given. `levels` are (key, level) pairs as
/// `bugnav_study::study::NoiseLevels::named` gives them; a key that is no noise setting
/// is never reported. An empty answer means every non-zero setting can change the runs.
///
/// Why: a level a behaviour cannot sense gives exactly the noise-free runs, which a
/// results table would otherwise present as robustness (docs/as-run.md section 4.2).
///
/// ```
/// use bugnav_sim::registry::{find, ignored_noise};
/// let levels = [("false_positive", 0.5), ("distance_sigma", 0.0), ("range_sigma", 0.1)];
/// assert_eq!(ignored_noise(find("bug2").unwrap(), &levels), vec!["false_positive"]);
/// assert!(ignored_noise(find("alg1").unwrap(), &levels).is_empty());
/// ```
pub fn ignored_noise(algorithm: &AlgorithmInfo, levels: &[(&str, f64)]) -> Vec<&'static str> {
    levels
        .iter()
        .filter(|(_, level)| *level > 0.0)
        .filter_map(|(key, _)| noise_setting(key))
        .filter(|s| !algorithm.senses.contains(&s.input))
        .map(|s| s.key)
        .collect()
}

/// Whether some setting of `levels` above 0 can reach `algorithm`: the opposite of every
/// non-zero setting being in [`ignored_noise`] (false when none is above 0).
///
/// ```
/// use bugnav_sim::registry::{find, reads_any};
/// let drift = [("odometry_sigma", 0.1), ("false_positive", 0.0)];
/// assert!(reads_any(find("bug2").unwrap(), &drift));
/// assert!(!reads_any(find("pledge").unwrap(), &drift)); // Pledge keeps no position
/// assert!(!reads_any(find("bug2").unwrap(), &[("odometry_sigma", 0.0)]));
/// ```
pub fn reads_any(algorithm: &AlgorithmInfo, levels: &[(&str, f64)]) -> bool {
    levels
        .iter()
        .filter(|(_, level)| *level > 0.0)
        .filter_map(|(key, _)| noise_setting(key))
        .any(|s| algorithm.senses.contains(&s.input))
}

/// The registered behaviours that read `input`, by name.
pub fn sensing(input: NoiseInput) -> Vec<&'static str> {
    ALGORITHMS
        .iter()
        .filter(|a| a.senses.contains(&input))
        .map(|a| a.name)
        .collect()
}

/// Why a setting is ignored, for a warning: "only alg1, alg2, ... use hit-point
/// recognition" (or "no behaviour uses ..."). `key` is a [`NoiseSetting::key`].
///
/// ```
/// assert_eq!(bugnav_sim::registry::why_ignored("false_positive"),
///            "only alg1, alg2, bug1, bug2-original, distbug, rev1, rev2 use hit-point recognition");
/// ```
pub fn why_ignored(key: &str) -> String {
    let Some(s) = noise_setting(key) else {
        return format!("'{key}' is not a noise setting");
    };
    let users = sensing(s.input);
    if users.is_empty() {
        format!("no behaviour uses {}", s.input.describe())
    } else {
        format!("only {} use {}", users.join(", "), s.input.describe())
    }
}

/// What WF and Com read: odometry (the bearing to the target) and the range sensors;
/// never the range to the target or a hit-point memory.
const ODOMETRY_AND_RANGES: &[NoiseInput] = &[NoiseInput::Odometry, NoiseInput::RangeSensors];
/// What Com1 and Bug2 add: the range to the target (Com1's and Bug2's "closer than at
/// the hit" tests).
const WITH_DISTANCE: &[NoiseInput] = &[
    NoiseInput::Odometry,
    NoiseInput::RangeSensors,
    NoiseInput::DistanceToTarget,
];
/// Alg1 and Alg2 read everything, hit-point recognition too; so do the survey bugs that
/// match stored points (Bug1, Bug2 with the original semantics, DistBug: the return to H;
/// Rev1, Rev2: their list of hit points).
const EVERYTHING: &[NoiseInput] = &NoiseInput::ALL;
/// Pledge and the random walker: the range sensors only (Pledge's preferred heading is
/// the beacon's bearing at the start, measured from the true pose; headings are
/// noise-free).
const RANGES_ONLY: &[NoiseInput] = &[NoiseInput::RangeSensors];
/// IBug: the range sensors and the beacon's intensity, whose range carries the
/// distance-to-target noise; never odometry.
const RANGES_AND_INTENSITY: &[NoiseInput] =
    &[NoiseInput::RangeSensors, NoiseInput::DistanceToTarget];

/// Every registered behaviour, in the order `bugnav algos` lists them.
pub const ALGORITHMS: &[AlgorithmInfo] = &[
    AlgorithmInfo {
        name: "wf",
        summary: "wall following only: turn to the target, drive to the first wall, follow it (left-hand) forever",
        builder: Builder::Native(Algorithm::Wf),
        senses: ODOMETRY_AND_RANGES,
        robot: Robot::Wedge,
        category: "baseline: wall following",
        leave: "never: it follows the first wall for ever",
    },
    AlgorithmInfo {
        name: "com",
        summary: "Com: head for the target; follow a wall until the way towards the target is free; no memory",
        builder: Builder::Native(Algorithm::Com),
        senses: ODOMETRY_AND_RANGES,
        robot: Robot::Wedge,
        category: "greedy, no memory",
        leave: "the way towards the target is free",
    },
    AlgorithmInfo {
        name: "com1",
        summary: "Com1 (Class1): as Com, but leave only closer to the target than at the last hit point",
        builder: Builder::Native(Algorithm::Com1),
        senses: WITH_DISTANCE,
        robot: Robot::Wedge,
        category: "distance-based (Class1)",
        leave: "free towards the target and closer than at the last hit point",
    },
    AlgorithmInfo {
        name: "bug2",
        summary: "Bug2: follow a wall until back on the start-target M-line, closer than at the hit point",
        builder: Builder::Native(Algorithm::Bug2),
        senses: WITH_DISTANCE,
        robot: Robot::Wedge,
        category: "M-line",
        leave: "back on the M-line, closer than at the hit point",
    },
    AlgorithmInfo {
        name: "alg1",
        summary: "Alg1: Bug2 that reverses its wall-following direction at a stored hit point",
        builder: Builder::Native(Algorithm::Alg1),
        senses: EVERYTHING,
        robot: Robot::Wedge,
        category: "M-line, hit-point list",
        leave: "as Bug2; at a stored hit point it reverses the local direction",
    },
    AlgorithmInfo {
        name: "alg2",
        summary: "Alg2: Com1 that reverses its wall-following direction at a stored hit point",
        builder: Builder::Native(Algorithm::Alg2),
        senses: EVERYTHING,
        robot: Robot::Wedge,
        category: "distance-based, hit-point list",
        leave: "as Com1; at a stored hit point it reverses the local direction",
    },
    AlgorithmInfo {
        name: "bug1",
        summary: "Bug1: go round the whole obstacle, return the shorter way to its point closest to the target, leave there; unreachable if blocked there (docs/survey.md) [adaptation: hit at d_ref + 0.1, loop closed by a 0.5 m match (recognition failures act on it), arrival at Q by arclength and range]",
        builder: Builder::Native(Algorithm::Bug1),
        senses: EVERYTHING,
        robot: Robot::Wedge,
        category: "full circumnavigation",
        leave: "at the boundary point closest to the target, after a whole loop",
    },
    AlgorithmInfo {
        name: "bug2-original",
        summary: "Bug2 as Lumelsky defined it: leave on the M-line closer than H only if the way to the target is free; unreachable back at H (docs/survey.md) [adaptation: sign-change M-line, free = no hit after turning to the target]",
        builder: Builder::Native(Algorithm::Bug2Original),
        senses: EVERYTHING,
        robot: Robot::Wedge,
        category: "M-line",
        leave: "on the M-line, closer than at H, with the way to the target free",
    },
    AlgorithmInfo {
        name: "distbug",
        summary: "DistBug (basic): leave when the free range towards the target promises a point STEP closer than any on this boundary; side from the wall's slope; unreachable back at H (docs/survey.md) [adaptation: free range only in the wedge or side rays, counted from the hit distance; reconstruction: STEP = 0.5 m]",
        builder: Builder::Native(Algorithm::DistBug),
        senses: EVERYTHING,
        robot: Robot::Wedge,
        category: "range-based leave",
        leave: "the free range promises a point STEP closer than any on this boundary",
    },
    AlgorithmInfo {
        name: "rev1",
        summary: "Rev1: Alg1 with a local direction alternating at each new hit point, the opposite of the stored one at a revisit [reconstruction: matching, one reversal per segment, the unreachable test, a false-positive revisit keeps the last side]",
        builder: Builder::Native(Algorithm::Rev1),
        senses: EVERYTHING,
        robot: Robot::Wedge,
        category: "M-line, alternating direction",
        leave: "as Alg1; the local direction alternates at each new hit point",
    },
    AlgorithmInfo {
        name: "rev2",
        summary: "Rev2: Alg2 with a local direction alternating at each new hit point, the opposite of the stored one at a revisit [reconstruction: matching, one reversal per segment, the unreachable test, a false-positive revisit keeps the last side; adaptation: free = the free range towards the target, not the wall-side ray]",
        builder: Builder::Native(Algorithm::Rev2),
        senses: EVERYTHING,
        robot: Robot::Wedge,
        category: "distance-based, alternating direction",
        leave: "as Alg2; the local direction alternates at each new hit point",
    },
    AlgorithmInfo {
        name: "pledge",
        summary: "Pledge: keep a preferred heading; follow a wall until the unwrapped turn count is back at 0 [adaptation: heading = bearing to the target at the start and again at each leave (a fixed heading misses a point goal), leave also needs a clear front]",
        builder: Builder::Native(Algorithm::Pledge),
        senses: RANGES_ONLY,
        robot: Robot::Wedge,
        category: "turn counting",
        leave: "the unwrapped turn count is back at zero",
    },
    AlgorithmInfo {
        name: "random-walk",
        summary: "random walker: straight on; at an obstacle turn by a random oblique angle; no target knowledge [reconstruction: turn uniform in [pi/4, 7pi/4], clear-front redraws]",
        builder: Builder::Native(Algorithm::RandomWalk),
        senses: RANGES_ONLY,
        robot: Robot::Wedge,
        category: "random",
        leave: "none: a random turn at each obstacle",
    },
    AlgorithmInfo {
        name: "ibug",
        summary: "IBug: face the beacon and go; follow a wall until the intensity peaks above its value at the hit; no odometry [adaptation: intensity 1/(1+d^2) of the true range]",
        builder: Builder::Native(Algorithm::IBug),
        senses: RANGES_AND_INTENSITY,
        robot: Robot::Wedge,
        category: "intensity gradient",
        leave: "the intensity peaks above its value at the hit point",
    },
    AlgorithmInfo {
        name: "sgba",
        summary: "SGBA (one robot, bearing mode): head for the target; at a wall pick the side by the side rays; leave at an outer corner with the target on the open side; reverse the next side when found behind the hit point [adaptation: front = wedge rays within 5 deg, bugnav's wall follower, no lateral nudges, 1 m gate on the loop test]",
        builder: Builder::Native(Algorithm::Sgba),
        senses: ODOMETRY_AND_RANGES,
        robot: Robot::Wedge,
        category: "bearing, outer corners",
        leave: "at an outer corner with the target on the open side",
    },
    AlgorithmInfo {
        name: "tangentbug",
        summary: "TangentBug (omnidirectional robot): straight at the target when free in view, else at the range discontinuity of least d(x,O)+d(O,T); follow the wall once that stops decreasing, leave when a reachable point is closer than any of the followed wall; unreachable after a loop (docs/survey.md) [adaptation: 0.5 m clearance beside nodes, h hysteresis 0.05 m over 3 ticks or 3 s]",
        builder: Builder::Native(Algorithm::TangentBug),
        senses: WITH_DISTANCE,
        robot: Robot::Omni,
        category: "range sensor, tangent graph",
        leave: "a reachable point closer than any of the followed wall",
    },
    AlgorithmInfo {
        name: "tangentbug-look",
        summary: "TangentBug on the wedge robot: a 360 degree look-around in place before each decision, the wedge alone in between and while following (docs/survey.md) [adaptation]",
        builder: Builder::Native(Algorithm::TangentBugLook),
        senses: WITH_DISTANCE,
        robot: Robot::WedgeOnly,
        category: "range sensor, look-around",
        leave: "as TangentBug, each decision after a look-around",
    },
    AlgorithmInfo {
        name: "wedgebug",
        summary: "WedgeBug: TangentBug on the wedge, turning 60 degrees at a time only while the best node is at the edge of the view (docs/survey.md) [reconstruction: the steps are not published]",
        builder: Builder::Native(Algorithm::WedgeBug),
        senses: WITH_DISTANCE,
        robot: Robot::WedgeOnly,
        category: "range sensor, limited view",
        leave: "as TangentBug, within the wedge's view",
    },
    AlgorithmInfo {
        name: "insertbug",
        summary: "InsertBug (omnidirectional robot): TangentBug steering at waypoints inserted 0.4 m beside the obstacle ends it sees (docs/survey.md) [reconstruction]",
        builder: Builder::Native(Algorithm::InsertBug),
        senses: WITH_DISTANCE,
        robot: Robot::Omni,
        category: "range sensor, waypoints",
        leave: "as TangentBug, steering at inserted waypoints",
    },
    AlgorithmInfo {
        name: "visbug21",
        summary: "VisBug-21 (omnidirectional robot): Bug2 that, while following, takes a straight shortcut to the visible, reachable M-line point closest to the target and closer than H; unreachable back at H (docs/survey.md) [adaptation: Bug2 plus the shortcut rules, no main-semiplane test]",
        builder: Builder::Native(Algorithm::VisBug21),
        senses: WITH_DISTANCE,
        robot: Robot::Omni,
        category: "range sensor, M-line",
        leave: "a visible, reachable M-line point closer than H",
    },
    AlgorithmInfo {
        name: "randombug",
        summary: "RandomBug (omnidirectional robot): with something on the way, steer every 0.5 s at the best of 50 random reachable points in view (closest to the target); Com1's wall following when that makes no progress (docs/survey.md) [reconstruction: region, budgets, fall-back]",
        builder: Builder::Native(Algorithm::RandomBug),
        senses: WITH_DISTANCE,
        robot: Robot::Omni,
        category: "range sensor, randomised",
        leave: "the best of random reachable points in view",
    },
    AlgorithmInfo {
        name: "cautiousbug",
        summary: "CautiousBug: at a hit, search both ways along the wall with budgets 1, 2, 4, ... m, turning about at each; leave by DistBug's range condition; unreachable after a loop (docs/survey.md) [reconstruction: the search's budgets]",
        builder: Builder::Native(Algorithm::CautiousBug),
        senses: WITH_DISTANCE,
        robot: Robot::Wedge,
        category: "search with growing budgets",
        leave: "DistBug's range condition",
    },
    AlgorithmInfo {
        name: "fuzzybug",
        summary: "FuzzyBug: Com whose side at a hit is chosen by fuzzy rules on the two +/-30 degree rays (the nearer wall kept on its side) (docs/survey.md) [reconstruction: the rule base]",
        builder: Builder::Native(Algorithm::FuzzyBug),
        senses: WITH_DISTANCE,
        robot: Robot::Wedge,
        category: "greedy, fuzzy side choice",
        leave: "as Com: the way towards the target is free",
    },
];

/// An `--algo` name that is not registered.
#[derive(Debug, Error)]
pub enum UnknownAlgorithm {
    /// Neither built in nor an external behaviour's name.
    #[error("unknown algorithm '{name}'; valid names: {}{}", valid_names().join(", "), external_hint(name))]
    Unknown {
        /// The name asked for.
        name: String,
    },
    /// An external behaviour's name whose definition could not be loaded.
    #[error("algorithm '{name}': {why}")]
    Unloadable {
        /// The name asked for.
        name: String,
        /// What went wrong (the Python exception, say).
        why: String,
    },
}

/// The prefix of external (Python) behaviours' names: `py:module.path:ClassName`.
pub const EXTERNAL_PREFIX: &str = "py:";

fn external_hint(name: &str) -> &'static str {
    if name.starts_with(EXTERNAL_PREFIX) && RESOLVER.get().is_none() {
        "; a py:module:Class name is a Python controller, which runs from the Python package (its `bugnav` command, `python -m bugnav`, or bugnav.sweep; see docs/python.md)"
    } else {
        ""
    }
}

/// Finds an external behaviour by its full name (`py:...`): `None` if the name is not
/// its kind, else the behaviour or why it could not be loaded. Each name should resolve
/// to one `&'static` entry for the life of the process.
pub type Resolver = fn(&str) -> Option<Result<&'static AlgorithmInfo, String>>;

static RESOLVER: std::sync::OnceLock<Resolver> = std::sync::OnceLock::new();

/// Installs the resolver [`find`] asks about names of the `py:` kind (done once, by the
/// Python package when it is imported). Returns false if one was installed already.
pub fn set_resolver(resolver: Resolver) -> bool {
    RESOLVER.set(resolver).is_ok()
}

/// The registered names.
pub fn valid_names() -> Vec<&'static str> {
    ALGORITHMS.iter().map(|a| a.name).collect()
}

/// Looks a behaviour up by name: the built-in table, then (for `py:` names) the
/// [`Resolver`] if one is installed.
///
/// ```
/// use bugnav_sim::registry::{find, ControllerParams};
/// let wf = find("wf").unwrap();
/// let _controller = wf.build(&ControllerParams::default());
/// let err = find("bug9").unwrap_err();
/// assert!(err.to_string().contains("wf"));
/// let err = find("py:mybugs:Bug0").unwrap_err();
/// assert!(err.to_string().contains("Python package"));
/// ```
pub fn find(name: &str) -> Result<&'static AlgorithmInfo, UnknownAlgorithm> {
    if let Some(a) = ALGORITHMS.iter().find(|a| a.name == name) {
        return Ok(a);
    }
    match RESOLVER.get().and_then(|r| r(name)) {
        Some(Ok(a)) => Ok(a),
        Some(Err(why)) => Err(UnknownAlgorithm::Unloadable {
            name: name.to_string(),
            why,
        }),
        None => Err(UnknownAlgorithm::Unknown {
            name: name.to_string(),
        }),
    }
}

#[cfg(test)]
mod state_size_tests {
    use super::{ALGORITHMS, Builder};
    use bugnav_core::algorithms::STATE_BYTES;
    use bugnav_core::algorithms::behaviour::Algorithm;

    /// Each registered name builds the core's behaviour of that name, and every built-in
    /// behaviour is registered, in the core's order (the C interface's numbers).
    #[test]
    fn every_built_in_behaviour_is_registered_under_its_own_name() {
        let natives: Vec<Algorithm> = ALGORITHMS
            .iter()
            .map(|a| match a.builder {
                Builder::Native(n) => {
                    assert_eq!(n.name(), a.name);
                    n
                }
                Builder::External(_) => panic!("{} is external", a.name),
            })
            .collect();
        assert_eq!(natives, Algorithm::ALL);
    }

    /// Every registered behaviour has its state size listed (for `bugnav algos` and the
    /// README), and every listed size belongs to a registered behaviour; names are unique.
    #[test]
    fn every_behaviour_has_its_state_size_and_a_unique_name() {
        for a in ALGORITHMS {
            assert!(
                STATE_BYTES.iter().any(|(n, _)| *n == a.name),
                "{} has no entry in STATE_BYTES",
                a.name
            );
            assert_eq!(ALGORITHMS.iter().filter(|b| b.name == a.name).count(), 1);
        }
        for (n, _) in STATE_BYTES {
            assert!(
                ALGORITHMS.iter().any(|a| a.name == *n),
                "{n} is not registered"
            );
        }
    }
}
