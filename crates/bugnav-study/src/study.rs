//! Study files (TOML), their validation, and the episodes they describe.
//!
//! A study is a list of experiments; an experiment runs some algorithms in some
//! environments under a sweep of noise levels (the product of the listed axes, or an
//! explicit list of combinations), a number of trials per cell. Example:
//!
//! ```toml
//! name = "smoke"
//! seed = 1                 # the study seed: every random stream derives from it
//! time_limit = 60.0        # s (the paper: 300)
//! goal_radius = 1.0        # m
//!
//! [[experiment]]
//! name = "drift"
//! algorithms = ["com1", "alg2"]
//! environments = { generated = 10 }          # generator seeds 0..10 (first_seed = 0)
//! noise = { odometry_sigma = [0.0, 0.1] }    # m per tick, as the authors coded it
//! trials = 1
//! ```
//!
//! Noise axes (all lists, default `[0.0]`): `odometry_sigma` (m per tick, as coded),
//! `velocity_sigma` (m/s) and `heading_rate_sigma` (rad/s) (the physically stated
//! odometry model), `false_positive` (per wall-following tick), `false_negative`
//! (per segment, or per tick with `fn_model = "per-tick"`), `distance_sigma` (m),
//! `range_sigma` (m), `range_dropout` (per ray and tick). `combinations = [{ ... }, ...]`
//! lists cells explicitly instead. Environments: `{ generated = N, first_seed = 0,
//! generator = { p_straight = 0.7, ... } }` or `{ folder = "maps/" }` (every native
//! .toml and map_server .yaml in it, by name; a relative folder is relative to the study
//! file; images belong to their YAML files and are not maps of their own). A top-level
//! `map_sets = K` runs every generated list on K disjoint seed sets, 1000 seeds apart
//! (the study seen at the scale of K map samples; the report pools them and shows the
//! spread between sets).
//!
//! `[report]` (optional) says how `bugnav report` draws the study: `env = N` picks the
//! environment of the trajectory figures (an index into each experiment's
//! environments, default 0; it must exist in every experiment). `bugnav report --env`
//! overrides it. It changes no episode, only the pictures.
//!
//! Everything is checked before anything runs; an error names the file and the key. A
//! level that a listed algorithm cannot sense (false positives for Bug2, say) is not an
//! error, but [`Study::ignored_noise`] names it, and the CLI warns before running
//! (docs/as-run.md section 4.2).

use std::path::{Path, PathBuf};

use bugnav_core::algorithms::common::{FalseNegativeModel, RecognitionFailures};
use bugnav_env::generator::GeneratorParams;
use bugnav_sim::map::toml_error_line;
use bugnav_sim::noise::{NoiseModel, OdometryNoise};
use bugnav_sim::registry::{self, AlgorithmInfo};
use bugnav_sim::seeds::fnv1a;
use bugnav_sim::sensors::SensorConfig;
use serde::{Deserialize, Serialize};
use thiserror::Error;

/// An error in a study file: names the file and the key.
#[derive(Debug, Error, PartialEq)]
#[error("{origin}: {message}")]
pub struct StudyError {
    /// The study file.
    pub origin: String,
    /// What is wrong, naming the key.
    pub message: String,
}

fn default_seed() -> u64 {
    1
}
fn default_time_limit() -> f64 {
    300.0
}
fn default_goal_radius() -> f64 {
    1.0
}
fn default_map_sets() -> u32 {
    1
}
fn is_one(n: &u32) -> bool {
    *n == 1
}
fn default_trials() -> u32 {
    1
}
fn zero_axis() -> Vec<f64> {
    vec![0.0]
}

/// The top level of a study file.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StudyFile {
    /// Name of the study (recorded in every row).
    pub name: String,
    /// Free text.
    #[serde(default, skip_serializing_if = "String::is_empty")]
    pub description: String,
    /// The study seed.
    #[serde(default = "default_seed")]
    pub seed: u64,
    /// Time limit of every episode, s.
    #[serde(default = "default_time_limit")]
    pub time_limit: f64,
    /// Goal radius, m.
    #[serde(default = "default_goal_radius")]
    pub goal_radius: f64,
    /// How the A* optimum is computed.
    #[serde(default)]
    pub astar: AStarFile,
    /// Independent map sets: every generated environment list is run on `map_sets`
    /// disjoint sets of generator seeds, set `k` starting [`MAP_SET_STRIDE`] × k seeds
    /// after the list's own first seed (`bugnav study paper --scale K`). One set (the
    /// default) is the study as written.
    #[serde(default = "default_map_sets", skip_serializing_if = "is_one")]
    pub map_sets: u32,
    /// The experiments, run in order.
    #[serde(rename = "experiment")]
    pub experiments: Vec<ExperimentFile>,
    /// How the report draws the study (absent: the defaults).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub report: Option<ReportFile>,
}

/// `[report]`: choices of the report, kept in the study so that a study's figures can
/// be made again the same way; they change no episode.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ReportFile {
    /// The environment of the trajectory figures: an index into every experiment's
    /// environments.
    #[serde(default)]
    pub env: usize,
    /// The survey's noise-free experiment (`baseline = "perfect"`): naming one turns on
    /// the report's survey pages (rankings with significance groups per condition,
    /// robustness profiles from this experiment's level 0, success against memory and
    /// sensor, the family table). It must have one cell, without noise.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub baseline: Option<String>,
    /// The pairwise bootstrap tests of each experiment's cells (default true). A study of
    /// many algorithms may turn them off: they grow with the square of the algorithms,
    /// and the survey pages compare every pair by McNemar's test instead.
    #[serde(default = "default_true", skip_serializing_if = "is_true")]
    pub bootstrap: bool,
}

impl Default for ReportFile {
    fn default() -> Self {
        ReportFile {
            env: 0,
            baseline: None,
            bootstrap: true,
        }
    }
}

fn default_true() -> bool {
    true
}

fn is_true(b: &bool) -> bool {
    *b
}

/// `[astar]`: the optimum that lengths are normalised by.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AStarFile {
    /// Raster resolution, m.
    #[serde(default = "default_astar_resolution")]
    pub resolution: f64,
    /// The paper's padded walls (as run: false).
    #[serde(default)]
    pub padded: bool,
}

fn default_astar_resolution() -> f64 {
    0.1
}

impl Default for AStarFile {
    fn default() -> Self {
        AStarFile {
            resolution: 0.1,
            padded: false,
        }
    }
}

/// One `[[experiment]]`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ExperimentFile {
    /// Name (recorded in every row).
    pub name: String,
    /// Algorithm names (`bugnav algos`).
    pub algorithms: Vec<String>,
    /// Where the environments come from.
    pub environments: EnvironmentsFile,
    /// Episodes per (environment, algorithm, noise cell).
    #[serde(default = "default_trials")]
    pub trials: u32,
    /// Noise axes; the sweep is their product.
    #[serde(default)]
    pub noise: NoiseAxes,
    /// Explicit noise cells instead of the product of `noise`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub combinations: Option<Vec<NoiseLevels>>,
    /// How false negatives are drawn: "per-segment" (default) or "per-tick".
    #[serde(default = "default_fn_model")]
    pub fn_model: String,
    /// The range sensor of every algorithm of the experiment: "wedge", "omni" or
    /// "omni:N" (docs/study-file.md). Without it, each algorithm runs on its own robot
    /// (`bugnav algos`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sensor: Option<String>,
}

fn default_fn_model() -> String {
    "per-segment".into()
}

/// `environments = { ... }`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EnvironmentsFile {
    /// This many generated environments.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub generated: Option<u32>,
    /// Seed of the first generated environment.
    #[serde(default)]
    pub first_seed: u64,
    /// Generator parameters (defaults: the paper's as run).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub generator: Option<GeneratorFile>,
    /// A folder of map files instead.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub folder: Option<PathBuf>,
}

/// `generator = { ... }`: overrides of the generator's parameters.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GeneratorFile {
    /// Probability of going straight.
    pub p_straight: Option<f64>,
    /// Corridor density threshold.
    pub corridor_density: Option<f64>,
    /// Door probability per corridor-wall pixel.
    pub door_probability: Option<f64>,
    /// Room split fraction.
    pub room_split: Option<f64>,
    /// Wall thickness, m.
    pub wall_thickness: Option<f64>,
}

/// `noise = { ... }`: one list of levels per axis.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct NoiseAxes {
    /// As-coded odometry sigma, m per 0.1 s tick (docs/as-run.md section 4.1).
    #[serde(default = "zero_axis")]
    pub odometry_sigma: Vec<f64>,
    /// Velocity-model speed sigma, m/s.
    #[serde(default = "zero_axis")]
    pub velocity_sigma: Vec<f64>,
    /// Velocity-model heading-rate sigma, rad/s.
    #[serde(default = "zero_axis")]
    pub heading_rate_sigma: Vec<f64>,
    /// False-positive probability.
    #[serde(default = "zero_axis")]
    pub false_positive: Vec<f64>,
    /// False-negative probability.
    #[serde(default = "zero_axis")]
    pub false_negative: Vec<f64>,
    /// Distance-to-target sigma, m.
    #[serde(default = "zero_axis")]
    pub distance_sigma: Vec<f64>,
    /// Range-sensor sigma, m.
    #[serde(default = "zero_axis")]
    pub range_sigma: Vec<f64>,
    /// Range-sensor dropout probability.
    #[serde(default = "zero_axis")]
    pub range_dropout: Vec<f64>,
}

impl Default for NoiseAxes {
    fn default() -> Self {
        NoiseAxes {
            odometry_sigma: zero_axis(),
            velocity_sigma: zero_axis(),
            heading_rate_sigma: zero_axis(),
            false_positive: zero_axis(),
            false_negative: zero_axis(),
            distance_sigma: zero_axis(),
            range_sigma: zero_axis(),
            range_dropout: zero_axis(),
        }
    }
}

/// One noise cell: a level on every axis.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct NoiseLevels {
    /// As-coded odometry sigma, m per 0.1 s tick (docs/as-run.md section 4.1).
    #[serde(default)]
    pub odometry_sigma: f64,
    /// Velocity-model speed sigma, m/s.
    #[serde(default)]
    pub velocity_sigma: f64,
    /// Velocity-model heading-rate sigma, rad/s.
    #[serde(default)]
    pub heading_rate_sigma: f64,
    /// False-positive probability.
    #[serde(default)]
    pub false_positive: f64,
    /// False-negative probability.
    #[serde(default)]
    pub false_negative: f64,
    /// Distance-to-target sigma, m.
    #[serde(default)]
    pub distance_sigma: f64,
    /// Range-sensor sigma, m.
    #[serde(default)]
    pub range_sigma: f64,
    /// Range-sensor dropout probability.
    #[serde(default)]
    pub range_dropout: f64,
}

/// The noise axes, in column order.
pub const AXES: [&str; 8] = [
    "odometry_sigma",
    "velocity_sigma",
    "heading_rate_sigma",
    "false_positive",
    "false_negative",
    "distance_sigma",
    "range_sigma",
    "range_dropout",
];

impl NoiseAxes {
    /// The level lists, in the order of [`AXES`].
    pub fn lists(&self) -> [&Vec<f64>; 8] {
        [
            &self.odometry_sigma,
            &self.velocity_sigma,
            &self.heading_rate_sigma,
            &self.false_positive,
            &self.false_negative,
            &self.distance_sigma,
            &self.range_sigma,
            &self.range_dropout,
        ]
    }
}

impl NoiseLevels {
    /// The levels, in the order of [`AXES`].
    pub fn values(&self) -> [f64; 8] {
        [
            self.odometry_sigma,
            self.velocity_sigma,
            self.heading_rate_sigma,
            self.false_positive,
            self.false_negative,
            self.distance_sigma,
            self.range_sigma,
            self.range_dropout,
        ]
    }

    /// Levels from values in the order of [`AXES`].
    pub fn from_values(v: [f64; 8]) -> Self {
        let [
            odometry_sigma,
            velocity_sigma,
            heading_rate_sigma,
            false_positive,
            false_negative,
            distance_sigma,
            range_sigma,
            range_dropout,
        ] = v;
        NoiseLevels {
            odometry_sigma,
            velocity_sigma,
            heading_rate_sigma,
            false_positive,
            false_negative,
            distance_sigma,
            range_sigma,
            range_dropout,
        }
    }

    /// The levels as (key, value) pairs, in the order of [`AXES`] (also the column order).
    pub fn named(&self) -> [(&'static str, f64); 8] {
        let v = self.values();
        core::array::from_fn(|k| (AXES[k], v[k]))
    }

    /// A stable key of the levels, for seed derivation.
    pub fn key(&self) -> u64 {
        let bytes: Vec<u8> = self
            .named()
            .iter()
            .flat_map(|(_, v)| v.to_bits().to_le_bytes())
            .collect();
        fnv1a(&bytes)
    }

    /// The simulator's noise model of these levels.
    pub fn model(&self) -> NoiseModel {
        let odometry = if self.velocity_sigma > 0.0 || self.heading_rate_sigma > 0.0 {
            OdometryNoise::Velocity {
                sigma_speed: self.velocity_sigma,
                sigma_heading_rate: self.heading_rate_sigma,
            }
        } else {
            OdometryNoise::AsCoded {
                sigma_per_tick: self.odometry_sigma,
            }
        };
        NoiseModel {
            odometry,
            distance_sigma: self.distance_sigma,
            range_sigma: self.range_sigma,
            range_dropout: self.range_dropout,
        }
    }

    /// Checks that every level is a finite number >= 0, the probabilities at most 1, and
    /// that the as-coded and the physical odometry models are not both set; errors name
    /// the level as `{key}.{name}`.
    ///
    /// ```
    /// use bugnav_study::study::NoiseLevels;
    /// let drift = NoiseLevels { odometry_sigma: 0.05, ..NoiseLevels::default() };
    /// assert!(drift.check("noise").is_ok());
    /// let both = NoiseLevels { velocity_sigma: 0.1, ..drift };
    /// assert!(both.check("noise").unwrap_err().contains("exclude each other"));
    /// ```
    pub fn check(&self, key: &str) -> Result<(), String> {
        for (name, v) in self.named() {
            if !v.is_finite() || v < 0.0 {
                return Err(format!(
                    "{key}.{name}: must be a finite number >= 0, found {v}"
                ));
            }
            let probability = matches!(name, "false_positive" | "false_negative" | "range_dropout");
            if probability && v > 1.0 {
                return Err(format!(
                    "{key}.{name}: must be a probability in [0, 1], found {v}"
                ));
            }
        }
        if self.odometry_sigma > 0.0 && (self.velocity_sigma > 0.0 || self.heading_rate_sigma > 0.0)
        {
            return Err(format!(
                "{key}: odometry_sigma (as coded) and velocity_sigma/heading_rate_sigma (physical model) exclude each other"
            ));
        }
        Ok(())
    }
}

/// Where an experiment's environments come from, resolved.
#[derive(Clone, Debug, PartialEq)]
pub enum EnvironmentSource {
    /// The generator with these parameters: `sets` map sets of `count` environments,
    /// set `k` with seeds `first + k * MAP_SET_STRIDE ..` (one set: `first..first + count`).
    Generated {
        /// Generator parameters.
        params: GeneratorParams,
        /// First seed.
        first: u64,
        /// Environments per map set.
        count: u32,
        /// Map sets (the study's `map_sets`).
        sets: u32,
    },
    /// Map files, sorted by name.
    Files(Vec<PathBuf>),
}

impl EnvironmentSource {
    /// Number of environments.
    pub fn len(&self) -> usize {
        match self {
            EnvironmentSource::Generated { count, sets, .. } => *count as usize * *sets as usize,
            EnvironmentSource::Files(f) => f.len(),
        }
    }
    /// Environments per map set (all of them for map files, which form one set).
    pub fn per_set(&self) -> usize {
        match self {
            EnvironmentSource::Generated { count, .. } => *count as usize,
            EnvironmentSource::Files(f) => f.len(),
        }
    }
    /// The map set environment `i` belongs to.
    pub fn map_set(&self, i: usize) -> usize {
        i / self.per_set().max(1)
    }
    /// The generator seed of environment `i` (generated environments only).
    pub fn seed(&self, i: usize) -> Option<u64> {
        match self {
            EnvironmentSource::Generated { first, count, .. } => {
                let (set, j) = (i / *count as usize, i % *count as usize);
                Some(first + set as u64 * MAP_SET_STRIDE + j as u64)
            }
            EnvironmentSource::Files(_) => None,
        }
    }
    /// True when there are none.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
    /// The name of environment `i` as recorded in rows: `generated:SEED` or the file name.
    pub fn name(&self, i: usize) -> String {
        match self {
            EnvironmentSource::Generated { .. } => {
                format!("generated:{}", self.seed(i).expect("generated"))
            }
            EnvironmentSource::Files(f) => f[i]
                .file_name()
                .map(|n| n.to_string_lossy().into_owned())
                .unwrap_or_default(),
        }
    }
}

/// An experiment, validated and resolved.
#[derive(Clone, Debug)]
pub struct Experiment {
    /// Name.
    pub name: String,
    /// The algorithms.
    pub algorithms: Vec<&'static AlgorithmInfo>,
    /// The sensor each algorithm runs with, in the order of `algorithms`.
    pub sensors: Vec<SensorConfig>,
    /// The environments.
    pub environments: EnvironmentSource,
    /// The noise cells, in sweep order.
    pub cells: Vec<NoiseLevels>,
    /// Trials per cell.
    pub trials: u32,
    /// How false negatives are drawn.
    pub fn_model: FalseNegativeModel,
    /// The noise axes whose level changes across the cells, as indices into [`AXES`]
    /// (worked out once: [`Experiment::noise_label`] runs for every row).
    pub varying: Vec<usize>,
}

impl Experiment {
    /// The one noise axis this experiment's levels lie on (an index into [`AXES`]), if
    /// its cells set exactly one axis above 0 between them: such an experiment is a
    /// robustness profile, a condition per level, in the survey pages of the report.
    ///
    /// ```
    /// let study = bugnav_study::study::Study::from_toml(
    ///     "name = \"s\"\n[[experiment]]\nname = \"e\"\nalgorithms = [\"alg1\"]\n\
    ///      environments = { generated = 1 }\nnoise = { false_positive = [0.0, 0.01] }\n",
    ///     "s.toml",
    ///     std::path::Path::new("."),
    /// ).unwrap();
    /// assert_eq!(study.experiments[0].survey_axis(), Some(3)); // AXES[3] = "false_positive"
    /// ```
    pub fn survey_axis(&self) -> Option<usize> {
        let noisy: Vec<usize> = (0..AXES.len())
            .filter(|&k| self.cells.iter().any(|c| c.values()[k] > 0.0))
            .collect();
        match noisy[..] {
            [k] => Some(k),
            _ => None,
        }
    }

    /// Which noise level a cell stands for, as the `noise_axis` and `noise_level`
    /// columns of `runs.csv` say it: `("none", 0.0)` for a noise-free cell; the axis the
    /// experiment sweeps and the cell's level on it when it sweeps one; otherwise the
    /// one non-zero axis and its level, or, for a cell with several (a combination), a
    /// readable label such as `odometry_sigma=0.1+false_positive=0.001` and NaN, since no
    /// single number is its level.
    ///
    /// ```
    /// let study = bugnav_study::study::Study::from_toml(
    ///     "name = \"s\"\n[[experiment]]\nname = \"e\"\nalgorithms = [\"alg1\"]\n\
    ///      environments = { generated = 1 }\nnoise = { false_positive = [0.0, 0.01] }\n",
    ///     "s.toml",
    ///     std::path::Path::new("."),
    /// ).unwrap();
    /// let e = &study.experiments[0];
    /// assert_eq!(e.noise_label(&e.cells[0]), ("none".to_string(), 0.0));
    /// assert_eq!(e.noise_label(&e.cells[1]), ("false_positive".to_string(), 0.01));
    /// ```
    pub fn noise_label(&self, cell: &NoiseLevels) -> (String, f64) {
        let values = cell.values();
        let nonzero: Vec<usize> = (0..AXES.len()).filter(|&k| values[k] != 0.0).collect();
        match (nonzero.as_slice(), self.varying.as_slice()) {
            ([], _) => ("none".into(), 0.0),
            (_, &[k]) | (&[k], _) => (AXES[k].into(), values[k]),
            (many, _) => (
                many.iter()
                    .map(|&k| format!("{}={}", AXES[k], values[k]))
                    .collect::<Vec<_>>()
                    .join("+"),
                f64::NAN,
            ),
        }
    }

    /// Episodes of this experiment.
    pub fn episodes(&self) -> u64 {
        (self.environments.len() as u64)
            .saturating_mul(self.cells.len() as u64)
            .saturating_mul(self.algorithms.len() as u64)
            .saturating_mul(self.trials as u64)
    }
}

/// A noise setting that an experiment sets (above 0 in at least one cell) for an
/// algorithm that ignores it: its cells run exactly as the noise-free ones
/// (docs/as-run.md section 4.2). [`std::fmt::Display`] gives the one-line warning.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct IgnoredNoise {
    /// The experiment's name.
    pub experiment: String,
    /// The algorithm.
    pub algorithm: &'static str,
    /// The setting, as the study file names it (`false_positive`).
    pub setting: &'static str,
}

impl std::fmt::Display for IgnoredNoise {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "warning: experiment '{}': {} ignores {} ({})",
            self.experiment,
            self.algorithm,
            self.setting,
            registry::why_ignored(self.setting)
        )
    }
}

/// A validated study.
#[derive(Clone, Debug)]
pub struct Study {
    /// The file as read (copied into results folders for provenance).
    pub file: StudyFile,
    /// The file's text.
    pub text: String,
    /// The experiments.
    pub experiments: Vec<Experiment>,
    /// The folder that relative `folder =` paths were resolved against.
    pub base: PathBuf,
    /// Whether some experiment names its folder by a relative path (the results folder
    /// then records [`Study::base`], so that `report` and `run --from` find the maps).
    pub relative_folders: bool,
}

/// The distance between the first generator seeds of consecutive map sets: set `k` of a
/// list starting at seed `s` starts at `s + 1000 k`, so sets of up to 1000 maps never share one.
pub const MAP_SET_STRIDE: u64 = 1000;
/// At most this many map sets per study.
pub const MAX_MAP_SETS: u32 = 1000;

/// At most this many noise cells per experiment (the product of its axes).
pub const MAX_CELLS: u64 = 100_000;
/// At most this many episodes per study: every row is kept in memory for the summary and
/// the report (a row is about half a kilobyte).
pub const MAX_EPISODES: u64 = 10_000_000;

/// A name that is written into CSV, Parquet and JSON: any Unicode text without control
/// characters (a newline or tab would split a CSV row or a summary line).
pub fn check_name(key: &str, name: &str) -> Result<(), String> {
    if name.trim().is_empty() {
        return Err(format!("{key}: must not be empty"));
    }
    match name.chars().find(|c| c.is_control()) {
        Some(c) => Err(format!(
            "{key}: {:?} contains the control character U+{:04X}; names are data in runs.csv and provenance.json, use printable characters",
            name, c as u32
        )),
        None => Ok(()),
    }
}

/// One episode of a study: indices into it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct EpisodeKey {
    /// Position in the study's canonical order (experiment, environment, noise cell,
    /// algorithm, trial): the episode's id.
    pub index: u64,
    /// Experiment.
    pub experiment: usize,
    /// Environment within the experiment.
    pub environment: usize,
    /// Noise cell within the experiment.
    pub cell: usize,
    /// Algorithm within the experiment.
    pub algorithm: usize,
    /// Trial.
    pub trial: u32,
}

impl Study {
    /// Reads and validates a study file.
    pub fn load(path: &Path) -> Result<Study, StudyError> {
        let origin = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|e| StudyError {
            origin: origin.clone(),
            message: format!("cannot read: {e}"),
        })?;
        Study::from_toml(&text, &origin, path.parent().unwrap_or(Path::new(".")))
    }

    /// Parses and validates a study from TOML text; folders are relative to `base`.
    pub fn from_toml(text: &str, origin: &str, base: &Path) -> Result<Study, StudyError> {
        let err = |message: String| StudyError {
            origin: origin.to_string(),
            message,
        };
        let file: StudyFile = toml::from_str(text).map_err(|e| err(toml_error_line(text, &e)))?;
        if !(file.time_limit.is_finite() && file.time_limit > 0.0) {
            return Err(err(format!(
                "time_limit: must be a positive number of seconds, found {}",
                file.time_limit
            )));
        }
        if !(file.goal_radius.is_finite() && file.goal_radius > 0.0) {
            return Err(err(format!(
                "goal_radius: must be a positive number of metres, found {}",
                file.goal_radius
            )));
        }
        if !(file.astar.resolution.is_finite() && file.astar.resolution > 0.0) {
            return Err(err(format!(
                "astar.resolution: must be positive, found {}",
                file.astar.resolution
            )));
        }
        let ticks = file.time_limit * bugnav_sim::episode::EpisodeConfig::default().tick_rate;
        if ticks > bugnav_sim::episode::MAX_TICKS_PER_EPISODE as f64 {
            return Err(err(format!(
                "time_limit: {} s is {ticks:.0} control ticks, above the limit of {} per episode",
                file.time_limit,
                bugnav_sim::episode::MAX_TICKS_PER_EPISODE
            )));
        }
        if file.map_sets == 0 || file.map_sets > MAX_MAP_SETS {
            return Err(err(format!(
                "map_sets: must be 1 to {MAX_MAP_SETS}, found {}",
                file.map_sets
            )));
        }
        check_name("name", &file.name).map_err(err)?;
        if file.experiments.is_empty() {
            return Err(err("experiment: the study has no [[experiment]]".into()));
        }
        let mut experiments: Vec<Experiment> = Vec::new();
        let mut episodes = 0u64;
        for (k, e) in file.experiments.iter().enumerate() {
            check_name(&format!("experiment[{k}].name"), &e.name).map_err(err)?;
            let key = format!("experiment[{k}] ({})", e.name);
            if experiments.iter().any(|x| x.name == e.name) {
                return Err(err(format!(
                    "{key}.name: two experiments are named '{}'",
                    e.name
                )));
            }
            let x = resolve_experiment(e, &key, base, file.map_sets).map_err(err)?;
            episodes = episodes.saturating_add(x.episodes());
            if episodes > MAX_EPISODES {
                return Err(err(format!(
                    "{key}: the study would have more than {MAX_EPISODES} episodes (the limit per study); split it into several studies"
                )));
            }
            experiments.push(x);
        }
        if let Some(r) = &file.report
            && let Some(e) = experiments.iter().find(|e| r.env >= e.environments.len())
        {
            return Err(err(format!(
                "report.env: {} is out of range: experiment '{}' has {} environments (0 to {})",
                r.env,
                e.name,
                e.environments.len(),
                e.environments.len().saturating_sub(1)
            )));
        }
        if let Some(r) = &file.report
            && let Some(name) = &r.baseline
        {
            match experiments.iter().find(|e| &e.name == name) {
                None => {
                    return Err(err(format!(
                        "report.baseline: no experiment is named '{name}'; experiments: {}",
                        experiments
                            .iter()
                            .map(|e| e.name.as_str())
                            .collect::<Vec<_>>()
                            .join(", ")
                    )));
                }
                Some(e) if e.cells.len() != 1 => {
                    return Err(err(format!(
                        "report.baseline: experiment '{name}' must have one cell without noise (it has {} cells)",
                        e.cells.len()
                    )));
                }
                Some(e) if e.cells[0].values().iter().any(|v| *v != 0.0) => {
                    return Err(err(format!(
                        "report.baseline: experiment '{name}' must have no noise (its one cell has some)"
                    )));
                }
                Some(base) => {
                    // The survey pairs episodes by environment and carries noise-free runs
                    // over: its conditions need the baseline's maps, trials and sensors.
                    for e in experiments.iter().filter(|e| e.survey_axis().is_some()) {
                        let other = if e.environments != base.environments {
                            Some("environments")
                        } else if e.trials != base.trials {
                            Some("trials")
                        } else if e.algorithms.iter().zip(&e.sensors).any(|(a, s)| {
                            base.algorithms
                                .iter()
                                .zip(&base.sensors)
                                .any(|(b, t)| a.name == b.name && s != t)
                        }) {
                            Some("sensors")
                        } else {
                            None
                        };
                        if let Some(what) = other {
                            return Err(err(format!(
                                "report.baseline: experiment '{}' has other {what} than '{name}' (the survey pages compare them environment by environment)",
                                e.name
                            )));
                        }
                    }
                }
            }
        }
        let relative_folders = file.experiments.iter().any(|e| {
            e.environments
                .folder
                .as_ref()
                .is_some_and(|f| !f.is_absolute())
        });
        Ok(Study {
            file,
            text: text.to_string(),
            experiments,
            base: base.to_path_buf(),
            relative_folders,
        })
    }

    /// The environment files the study reads, each once, in the order they are used.
    pub fn input_files(&self) -> Vec<PathBuf> {
        let mut files: Vec<PathBuf> = Vec::new();
        for e in &self.experiments {
            if let EnvironmentSource::Files(f) = &e.environments {
                for p in f {
                    if !files.contains(p) {
                        files.push(p.clone());
                    }
                }
            }
        }
        files
    }

    /// Total number of episodes.
    pub fn episodes(&self) -> u64 {
        self.experiments.iter().map(|e| e.episodes()).sum()
    }

    /// The episode with id `index` (canonical order), if it exists.
    pub fn episode(&self, mut index: u64) -> Option<EpisodeKey> {
        let id = index;
        for (x, e) in self.experiments.iter().enumerate() {
            if index < e.episodes() {
                let t = e.trials as u64;
                let a = e.algorithms.len() as u64;
                let c = e.cells.len() as u64;
                let trial = (index % t) as u32;
                let algorithm = ((index / t) % a) as usize;
                let cell = ((index / (t * a)) % c) as usize;
                let environment = (index / (t * a * c)) as usize;
                return Some(EpisodeKey {
                    index: id,
                    experiment: x,
                    environment,
                    cell,
                    algorithm,
                    trial,
                });
            }
            index -= e.episodes();
        }
        None
    }

    /// The seeds of an episode: (controller, noise). They derive from the study seed, the
    /// environment, the algorithm, the noise levels and the trial, never from the order
    /// of execution.
    pub fn seeds(&self, key: &EpisodeKey) -> (u64, u64) {
        use bugnav_sim::seeds::{Purpose, derive};
        let e = &self.experiments[key.experiment];
        let keys = [
            fnv1a(e.environments.name(key.environment).as_bytes()),
            fnv1a(e.algorithms[key.algorithm].name.as_bytes()),
            e.cells[key.cell].key(),
            key.trial as u64,
        ];
        (
            derive(self.file.seed, Purpose::Controller, &keys),
            derive(self.file.seed, Purpose::Noise, &keys),
        )
    }

    /// Every (experiment, algorithm, setting) where the experiment sets a level the
    /// algorithm ignores ([`registry::ignored_noise`]), once each: in file order of the
    /// experiments and algorithms, then in the order of [`registry::NOISE_SETTINGS`].
    pub fn ignored_noise(&self) -> Vec<IgnoredNoise> {
        let mut out = Vec::new();
        for e in &self.experiments {
            for algo in &e.algorithms {
                let ignored: Vec<&'static str> = e
                    .cells
                    .iter()
                    .flat_map(|cell| registry::ignored_noise(algo, &cell.named()))
                    .collect();
                for s in registry::NOISE_SETTINGS {
                    if ignored.contains(&s.key) {
                        out.push(IgnoredNoise {
                            experiment: e.name.clone(),
                            algorithm: algo.name,
                            setting: s.key,
                        });
                    }
                }
            }
        }
        out
    }

    /// The recognition failures of an episode's noise cell.
    pub fn recognition(&self, key: &EpisodeKey) -> RecognitionFailures {
        let e = &self.experiments[key.experiment];
        let l = e.cells[key.cell];
        RecognitionFailures {
            false_positive: bugnav_core::real::from_f64(l.false_positive),
            false_negative: bugnav_core::real::from_f64(l.false_negative),
            model: e.fn_model,
        }
    }
}

fn resolve_experiment(
    e: &ExperimentFile,
    key: &str,
    base: &Path,
    map_sets: u32,
) -> Result<Experiment, String> {
    if e.algorithms.is_empty() {
        return Err(format!(
            "{key}.algorithms: the list is empty; valid names: {}",
            registry::valid_names().join(", ")
        ));
    }
    let cells = experiment_cells(e, key)?;
    let asked = match &e.sensor {
        None => None,
        Some(s) => Some(SensorConfig::parse(s).map_err(|err| format!("{key}.sensor: {err}"))?),
    };
    let mut algorithms = Vec::new();
    if e.algorithms.iter().any(|n| n == ALL_ALGORITHMS) {
        if e.algorithms.len() != 1 {
            return Err(format!(
                "{key}.algorithms: \"{ALL_ALGORITHMS}\" stands for every behaviour and must be alone in the list"
            ));
        }
        algorithms = reading_any(&cells, asked);
        if algorithms.is_empty() {
            return Err(format!(
                "{key}.algorithms: \"{ALL_ALGORITHMS}\" is empty here: no behaviour reads this noise{}",
                asked.map_or(String::new(), |s| format!(" on the sensor '{s}'"))
            ));
        }
    }
    for name in e.algorithms.iter().filter(|n| *n != ALL_ALGORITHMS) {
        let a = registry::find(name).map_err(|err| format!("{key}.algorithms: {err}"))?;
        if algorithms.iter().any(|b: &&AlgorithmInfo| b.name == a.name) {
            return Err(format!("{key}.algorithms: '{name}' is listed twice"));
        }
        algorithms.push(a);
    }
    let mut sensors = Vec::new();
    for a in &algorithms {
        sensors.push(registry::sensor_for(a, asked).map_err(|err| format!("{key}.sensor: {err}"))?);
    }
    if e.trials == 0 {
        return Err(format!("{key}.trials: must be at least 1"));
    }
    let fn_model = match e.fn_model.as_str() {
        "per-segment" => FalseNegativeModel::PerSegment,
        "per-tick" => FalseNegativeModel::PerTick,
        other => {
            return Err(format!(
                "{key}.fn_model: '{other}' is neither \"per-segment\" nor \"per-tick\""
            ));
        }
    };
    let environments = resolve_environments(
        &e.environments,
        &format!("{key}.environments"),
        base,
        map_sets,
    )?;
    let varying = (0..AXES.len())
        .filter(|&k| {
            cells
                .iter()
                .any(|c| c.values()[k].to_bits() != cells[0].values()[k].to_bits())
        })
        .collect();
    Ok(Experiment {
        name: e.name.clone(),
        algorithms,
        sensors,
        environments,
        cells,
        trials: e.trials,
        fn_model,
        varying,
    })
}

/// `algorithms = ["all"]`: every built-in behaviour that reads the experiment's noise.
pub const ALL_ALGORITHMS: &str = "all";

/// The built-in behaviours, in registry order, that some non-zero level of `cells` can
/// reach (all of them when no cell has noise) and that can run on `sensor` if one is
/// asked for. One that reads none of the levels would run its noise-free episodes again,
/// with other seeds only (docs/as-run.md section 4.2).
fn reading_any(cells: &[NoiseLevels], sensor: Option<SensorConfig>) -> Vec<&'static AlgorithmInfo> {
    let noisy = cells
        .iter()
        .any(|c| c.named().iter().any(|(_, v)| *v > 0.0));
    registry::ALGORITHMS
        .iter()
        .filter(|a| !noisy || cells.iter().any(|c| registry::reads_any(a, &c.named())))
        .filter(|a| registry::sensor_for(a, sensor).is_ok())
        .collect()
}

/// The noise cells of an experiment: `combinations`, or the product of `noise`.
fn experiment_cells(e: &ExperimentFile, key: &str) -> Result<Vec<NoiseLevels>, String> {
    let cells = match &e.combinations {
        Some(list) => {
            if list.is_empty() {
                return Err(format!("{key}.combinations: the list is empty"));
            }
            if list.len() as u64 > MAX_CELLS {
                return Err(format!(
                    "{key}.combinations: {} cells, above the limit of {MAX_CELLS} per experiment",
                    list.len()
                ));
            }
            if e.noise != NoiseAxes::default() {
                return Err(format!(
                    "{key}: give either noise axes or combinations, not both"
                ));
            }
            list.clone()
        }
        None => product(&e.noise, key)?,
    };
    for (k, c) in cells.iter().enumerate() {
        c.check(&format!("{key}.noise (cell {k})"))?;
    }
    Ok(cells)
}

fn product(axes: &NoiseAxes, key: &str) -> Result<Vec<NoiseLevels>, String> {
    let lists = axes.lists();
    for (name, l) in AXES.iter().zip(lists) {
        if l.is_empty() {
            return Err(format!("{key}.noise.{name}: the list is empty"));
        }
        if let Some(v) = l.iter().find(|v| !v.is_finite() || **v < 0.0) {
            return Err(format!(
                "{key}.noise.{name}: must be finite and >= 0, found {v}"
            ));
        }
    }
    let count = lists
        .iter()
        .fold(1u64, |n, l| n.saturating_mul(l.len() as u64));
    if count > MAX_CELLS {
        return Err(format!(
            "{key}.noise: the product of the axes has {count} cells, above the limit of {MAX_CELLS} per experiment"
        ));
    }
    let mut cells = vec![[0.0; 8]];
    for (k, list) in lists.iter().enumerate() {
        cells = cells
            .into_iter()
            .flat_map(|c| {
                list.iter().map(move |&v| {
                    let mut c = c;
                    c[k] = v;
                    c
                })
            })
            .collect();
    }
    Ok(cells.into_iter().map(NoiseLevels::from_values).collect())
}

fn resolve_environments(
    e: &EnvironmentsFile,
    key: &str,
    base: &Path,
    sets: u32,
) -> Result<EnvironmentSource, String> {
    if sets > 1 && e.folder.is_some() {
        return Err(format!(
            "{key}.folder: map_sets = {sets} needs generated environments (a folder is one map set)"
        ));
    }
    if sets > 1 && e.generated.is_some_and(|n| u64::from(n) > MAP_SET_STRIDE) {
        return Err(format!(
            "{key}.generated: with map_sets = {sets}, at most {MAP_SET_STRIDE} environments per set (the sets' seeds are {MAP_SET_STRIDE} apart)"
        ));
    }
    match (e.generated, &e.folder) {
        (Some(_), Some(_)) => Err(format!("{key}: give either generated or folder, not both")),
        (None, None) => Err(format!("{key}: give generated = N or folder = \"...\"")),
        (Some(0), None) => Err(format!("{key}.generated: must be at least 1")),
        (Some(count), None) => {
            let mut params = GeneratorParams::default();
            if let Some(g) = &e.generator {
                params.p_straight = g.p_straight.unwrap_or(params.p_straight);
                params.corridor_density = g.corridor_density.unwrap_or(params.corridor_density);
                params.door_probability = g.door_probability.unwrap_or(params.door_probability);
                params.room_split = g.room_split.unwrap_or(params.room_split);
                params.wall_thickness = g.wall_thickness.unwrap_or(params.wall_thickness);
            }
            params
                .validate()
                .map_err(|err| format!("{key}.generator: {err}"))?;
            Ok(EnvironmentSource::Generated {
                params,
                first: e.first_seed,
                count,
                sets,
            })
        }
        (None, Some(folder)) => {
            let dir = if folder.is_absolute() {
                folder.clone()
            } else {
                base.join(folder)
            };
            let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
                .map_err(|err| format!("{key}.folder: cannot read {}: {err}", dir.display()))?
                .filter_map(|entry| entry.ok().map(|en| en.path()))
                .filter(|p| {
                    matches!(
                        p.extension().and_then(|x| x.to_str()),
                        Some("toml" | "yaml" | "yml")
                    )
                })
                .collect();
            files.sort();
            for f in &files {
                let name = f
                    .file_name()
                    .map(|n| n.to_string_lossy())
                    .unwrap_or_default();
                check_name(&format!("{key}.folder: the map file name"), &name)?;
                if f.file_name().and_then(|n| n.to_str()).is_none() {
                    return Err(format!(
                        "{key}.folder: the map file name {:?} is not UTF-8",
                        f.display()
                    ));
                }
                if !f.is_file() {
                    return Err(format!(
                        "{key}.folder: {} is not a regular file",
                        f.display()
                    ));
                }
            }
            if files.is_empty() {
                return Err(format!(
                    "{key}.folder: no map files (.toml, .yaml) in {}",
                    dir.display()
                ));
            }
            Ok(EnvironmentSource::Files(files))
        }
    }
}
