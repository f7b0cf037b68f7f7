//! The sweep runner: every episode of a study, on all cores, written in order.
//!
//! Design: the environments are prepared first (generated or loaded, A* optimum
//! computed), each once even when several experiments share it. Then `jobs` worker
//! threads take episode ids from one shared counter, in increasing order, and send their
//! rows to the writer, which puts them back in id order before writing. Two
//! consequences the next features rely on:
//! - the files are the same, byte for byte, whatever the number of threads;
//! - when the sweep is stopped (Ctrl-C: the `stop` flag), workers finish the episode in
//!   hand and take no new one, so the finished episodes are exactly a prefix of the
//!   study's order, and all of them are written.
//!
//! Every random stream of an episode derives from (study seed, environment, algorithm,
//! noise levels, trial), see [`Study::seeds`], never from which thread ran it or when.

use std::collections::BTreeMap;
use std::path::Path;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::mpsc;

use bugnav_env::astar::{AStarError, AStarOptions, PADDED_INFLATION, shortest_path};
use bugnav_env::generator::generate;
use bugnav_env::load::{ImportOptions, load_map};
use bugnav_sim::episode::{
    EpisodeConfig, EpisodeResult, Observer, Outcome, run_episode, run_episode_seen,
};
use bugnav_sim::registry::ControllerParams;
use bugnav_sim::{Map, World};
use thiserror::Error;

use crate::folder::{FolderLock, InputFile, Provenance, input_hash, remove_stale_temporaries};
use crate::output::{OutputError, ResultsWriter, TrajectoryFormat, stream_trajectory};
use crate::row::Row;
use crate::study::{EnvironmentSource, EpisodeKey, Study};

/// Why a sweep could not run.
#[derive(Debug, Error)]
pub enum RunError {
    /// An environment could not be made.
    #[error("environment {name} of experiment '{experiment}': {message}")]
    Environment {
        /// Experiment name.
        experiment: String,
        /// Environment name.
        name: String,
        /// The problem.
        message: String,
    },
    /// A results file could not be written.
    #[error(transparent)]
    Output(#[from] OutputError),
    /// The output folder is unusable.
    #[error("{0}")]
    Folder(String),
}

/// A deterministic, balanced part of a sweep: shard `index` of `count` (1-based) runs
/// the episodes whose id is `index - 1` modulo `count`, so every shard gets a share of
/// every experiment, algorithm and noise level.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Shard {
    /// Which shard, from 1.
    pub index: u64,
    /// How many shards.
    pub count: u64,
}

impl Shard {
    /// The whole sweep.
    pub const WHOLE: Shard = Shard { index: 1, count: 1 };

    /// Parses "K/N".
    ///
    /// ```
    /// use bugnav_study::runner::Shard;
    /// assert_eq!(Shard::parse("2/3").unwrap(), Shard { index: 2, count: 3 });
    /// assert!(Shard::parse("4/3").is_err() && Shard::parse("0/3").is_err());
    /// ```
    pub fn parse(s: &str) -> Result<Shard, String> {
        let bad = || format!("expected K/N with 1 <= K <= N, found '{s}'");
        let (k, n) = s.split_once('/').ok_or_else(bad)?;
        let (index, count) = (
            k.trim().parse::<u64>().map_err(|_| bad())?,
            n.trim().parse::<u64>().map_err(|_| bad())?,
        );
        if index < 1 || index > count {
            return Err(bad());
        }
        Ok(Shard { index, count })
    }

    /// Number of episodes of this shard in a study of `total`.
    pub fn len(&self, total: u64) -> u64 {
        let first = self.index - 1;
        if first >= total {
            0
        } else {
            (total - first).div_ceil(self.count)
        }
    }

    /// True when the shard has no episode in a study of `total`.
    pub fn is_empty(&self, total: u64) -> bool {
        self.len(total) == 0
    }

    /// The id of the shard's `j`-th episode.
    pub fn id(&self, j: u64) -> u64 {
        self.index - 1 + j * self.count
    }
}

impl std::fmt::Display for Shard {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

/// How to run a sweep.
pub struct RunOptions<'a> {
    /// Worker threads.
    pub jobs: usize,
    /// Which part of the sweep to run.
    pub shard: Shard,
    /// Discard the results in the folder (another study's, results of changed map files,
    /// complete ones) instead of refusing.
    pub force: bool,
    /// When the folder already holds the complete results of this same study, return
    /// them without running or writing anything, instead of refusing (for job arrays
    /// whose tasks may run again).
    pub if_incomplete: bool,
    /// Write each episode's trajectory to `trajectories/episode_ID.csv` (or `.parquet`).
    pub trajectories: Option<TrajectoryFormat>,
    /// Set to stop the sweep cleanly.
    pub stop: &'a AtomicBool,
    /// Called after each written episode with (written, total).
    pub progress: &'a (dyn Fn(u64, u64) + Sync),
}

/// What a sweep did.
#[derive(Clone, Debug, PartialEq)]
pub struct RunSummary {
    /// Episodes of the study in this shard.
    pub total: u64,
    /// Episodes written (recovered ones included).
    pub written: u64,
    /// Episodes recovered from an interrupted earlier run of the same sweep.
    pub resumed: u64,
    /// Simulated control ticks of the episodes run now.
    pub ticks: u64,
    /// Wall time spent on bookkeeping: recovering, reordering and writing rows, s.
    pub bookkeeping_s: f64,
    /// The rows, in episode order.
    pub rows: Vec<Row>,
}

/// The files a results folder may hold.
const RESULT_FILES: [&str; 6] = [
    "runs.csv",
    "runs.parquet",
    "runs.csv.part",
    "runs.parquet.part",
    "runs.csv.part.new",
    "provenance.json",
];

/// The most worker threads a sweep takes: this many per core. More gain nothing (the
/// episodes are CPU-bound) and cost a stack each.
pub const MAX_JOBS_PER_CORE: usize = 4;

/// The most worker threads allowed on this machine.
pub fn max_jobs() -> usize {
    MAX_JOBS_PER_CORE * std::thread::available_parallelism().map_or(1, |n| n.get())
}

/// The inputs of a study with the hashes of their content now.
pub fn hash_inputs(study: &Study) -> Result<Vec<InputFile>, RunError> {
    study
        .input_files()
        .iter()
        .map(|p| {
            let abs = std::path::absolute(p).unwrap_or_else(|_| p.clone());
            input_hash(p)
                .map(|h| InputFile {
                    path: abs.display().to_string(),
                    fnv1a: format!("{h:016x}"),
                })
                .map_err(RunError::Folder)
        })
        .collect()
}

/// The `provenance.json` of a results folder of `study`: the bugnav version, the study's
/// name and the hash of its file, the folder its relative paths are relative to, its
/// input files with their hashes, the shard (if any), and how many of its episodes are
/// written.
pub fn provenance(study: &Study, inputs: &[InputFile], shard: Shard, written: u64) -> Provenance {
    let study_episodes = study.episodes();
    let total = shard.len(study_episodes);
    Provenance {
        bugnav_version: env!("CARGO_PKG_VERSION").to_string(),
        study: study.file.name.clone(),
        study_file_fnv1a: format!("{:016x}", bugnav_sim::seeds::fnv1a(study.text.as_bytes())),
        study_dir: study.relative_folders.then(|| {
            std::path::absolute(&study.base)
                .unwrap_or_else(|_| study.base.clone())
                .display()
                .to_string()
        }),
        inputs: inputs.to_vec(),
        study_episodes,
        shard: (shard != Shard::WHOLE).then(|| shard.to_string()),
        episodes: total,
        written,
        complete: written == total,
    }
}

/// The study of a results folder (`DIR/study.toml`), with relative `folder =` paths
/// resolved as when the sweep ran (against the study file's folder recorded in
/// `provenance.json`), and the folder's provenance.
pub fn results_study(dir: &Path) -> Result<(Study, Option<Provenance>), String> {
    let study_path = dir.join("study.toml");
    let text = std::fs::read_to_string(&study_path).map_err(|e| {
        format!(
            "{}: not a bugnav results folder (no readable study.toml: {e}); make one with bugnav sweep or bugnav study",
            dir.display()
        )
    })?;
    let p = Provenance::read(dir)?;
    let base = p
        .as_ref()
        .and_then(|p| p.study_dir.as_ref())
        .map_or_else(|| dir.to_path_buf(), std::path::PathBuf::from);
    let study = Study::from_toml(&text, &study_path.display().to_string(), &base)
        .map_err(|e| e.to_string())?;
    Ok((study, p))
}

/// A prepared environment.
struct Prepared {
    world: World,
    astar: f64,
}

/// The environment identity shared across experiments: its name and, for generated
/// ones, the generator parameters.
fn env_identity(source: &EnvironmentSource, i: usize) -> String {
    match source {
        EnvironmentSource::Generated { params, .. } => format!("{}|{params:?}", source.name(i)),
        EnvironmentSource::Files(f) => f[i].display().to_string(),
    }
}

/// The world and A* optimum of one episode's environment (to re-run it alone).
pub fn episode_environment(study: &Study, key: &EpisodeKey) -> Result<(World, f64), RunError> {
    let e = &study.experiments[key.experiment];
    prepare(study, &e.environments, key.environment)
        .map(|p| (p.world, p.astar))
        .map_err(|message| RunError::Environment {
            experiment: e.name.clone(),
            name: e.environments.name(key.environment),
            message,
        })
}

fn prepare(study: &Study, source: &EnvironmentSource, i: usize) -> Result<Prepared, String> {
    let map: Map = match source {
        EnvironmentSource::Generated { params, .. } => {
            generate(params, source.seed(i).expect("generated")).map_err(|e| e.to_string())?
        }
        EnvironmentSource::Files(files) => {
            load_map(&files[i], &ImportOptions::default()).map_err(|e| e.to_string())?
        }
    };
    let a = &study.file.astar;
    let opts = AStarOptions {
        resolution: a.resolution,
        inflation: if a.padded { PADDED_INFLATION } else { 0.0 },
        ..AStarOptions::AS_RUN
    };
    // No path (an endpoint walled in, or start and target apart) is a result of the
    // environment: the normalised length is NaN, and the summary and the report count
    // such episodes. A raster refused as too large is an error of the study.
    let astar = match shortest_path(&map, &opts) {
        Ok(length) => length,
        Err(AStarError::Blocked(..) | AStarError::NoPath(..)) => f64::NAN,
        #[allow(unreachable_patterns)]
        Err(e) => return Err(format!("astar: {e}")),
    };
    Ok(Prepared {
        world: World::new(map),
        astar,
    })
}

/// Runs one episode of the study (used by the sweep, and to re-run an episode alone).
pub fn run_one(
    study: &Study,
    key: &EpisodeKey,
    world: &World,
    astar: f64,
    record: bool,
) -> (Row, EpisodeResult) {
    run_one_observed(study, key, world, astar, record, None)
}

/// [`run_one`], handing every trajectory sample to `observer` as it is produced, with
/// the range readings the controller saw in that tick (so that a sweep's trajectories
/// stream to disk instead of filling memory, and a re-run can draw its rays). The row
/// and the result are those of [`run_one`].
pub fn run_one_observed(
    study: &Study,
    key: &EpisodeKey,
    world: &World,
    astar: f64,
    record: bool,
    observer: Option<Observer<'_>>,
) -> (Row, EpisodeResult) {
    let e = &study.experiments[key.experiment];
    let algo = e.algorithms[key.algorithm];
    let (controller_seed, noise_seed) = study.seeds(key);
    let cfg = EpisodeConfig {
        time_limit: study.file.time_limit,
        goal_radius: study.file.goal_radius,
        record_trajectory: record,
        noise: e.cells[key.cell].model(),
        noise_seed,
        sensor: e.sensors[key.algorithm],
        ..EpisodeConfig::default()
    };
    let mut controller = algo.build(&ControllerParams {
        seed: controller_seed,
        recognition: study.recognition(key),
        tick_rate: cfg.tick_rate,
    });
    let res = match observer {
        Some(o) => run_episode_seen(world, controller.as_mut(), &cfg, o),
        None => run_episode(world, controller.as_mut(), &cfg),
    };
    let length = res.path_length + res.min_distance;
    let (noise_axis, noise_level) = e.noise_label(&e.cells[key.cell]);
    let row = Row {
        study: study.file.name.clone(),
        experiment: e.name.clone(),
        episode: key.index,
        environment: e.environments.name(key.environment),
        env_index: key.environment as u64,
        algorithm: algo.name.to_string(),
        trial: key.trial as u64,
        noise: e.cells[key.cell],
        noise_axis,
        noise_level,
        controller_seed,
        noise_seed,
        outcome: res.outcome.as_str().to_string(),
        success: res.outcome == Outcome::ReachedGoal,
        reason: res.reason.clone(),
        time_s: res.time,
        ticks: res.ticks as u64,
        path_length_m: res.path_length,
        length_m: length,
        astar_m: astar,
        normalized_length: length / astar,
        hits: res.hits as u64,
        leaves: res.leaves as u64,
        reversals: res.reversals as u64,
        contacts: res.contacts as u64,
        contact_ticks: res.contact_ticks as u64,
        final_distance_m: res.final_distance,
        min_distance_m: res.min_distance,
    };
    (row, res)
}

/// Writes `text` to `dir/name` atomically.
fn write_file(dir: &Path, name: &str, text: &str) -> Result<(), RunError> {
    bugnav_mapio::write_atomic(&dir.join(name), text.as_bytes())
        .map_err(|e| RunError::Folder(e.to_string()))
}

/// Prepares every environment the study uses, each once, on `jobs` threads. Returns
/// the table and, per experiment and environment, the index into it.
fn prepare_all(study: &Study, jobs: usize) -> Result<(Vec<Prepared>, Vec<Vec<usize>>), RunError> {
    let mut identities: Vec<String> = Vec::new();
    let mut slots: Vec<Vec<usize>> = Vec::new();
    let mut sources: Vec<(usize, usize)> = Vec::new();
    for (x, e) in study.experiments.iter().enumerate() {
        let mut v = Vec::new();
        for i in 0..e.environments.len() {
            let id = env_identity(&e.environments, i);
            let k = identities.iter().position(|s| *s == id).unwrap_or_else(|| {
                identities.push(id);
                sources.push((x, i));
                identities.len() - 1
            });
            v.push(k);
        }
        slots.push(v);
    }
    let next = AtomicU64::new(0);
    let results: Vec<std::sync::Mutex<Option<Result<Prepared, String>>>> = (0..sources.len())
        .map(|_| std::sync::Mutex::new(None))
        .collect();
    let work = || {
        loop {
            let k = next.fetch_add(1, Ordering::Relaxed) as usize;
            if k >= sources.len() {
                break;
            }
            let (x, i) = sources[k];
            let r = prepare(study, &study.experiments[x].environments, i);
            *results[k].lock().expect("no poisoning") = Some(r);
        }
    };
    std::thread::scope(|s| {
        for _ in 0..jobs.clamp(1, sources.len().max(1)) {
            // The threads spawned so far take all the work; the failure is reported after.
            std::thread::Builder::new()
                .spawn_scoped(s, work)
                .map_err(spawn_error)?;
        }
        Ok::<(), RunError>(())
    })?;
    let mut worlds = Vec::with_capacity(sources.len());
    for (k, m) in results.into_iter().enumerate() {
        let (x, i) = sources[k];
        let r = m
            .into_inner()
            .expect("no poisoning")
            .expect("every slot filled");
        worlds.push(r.map_err(|message| RunError::Environment {
            experiment: study.experiments[x].name.clone(),
            name: study.experiments[x].environments.name(i),
            message,
        })?);
    }
    Ok((worlds, slots))
}

/// A worker thread that could not be started (a process or memory limit).
fn spawn_error(e: std::io::Error) -> RunError {
    RunError::Folder(format!(
        "--jobs: cannot start a worker thread ({e}); use fewer jobs"
    ))
}

/// The results files of the folder, removed by `--force`.
fn discard(out: &Path) {
    for name in RESULT_FILES {
        let _ = std::fs::remove_file(out.join(name));
    }
    let _ = std::fs::remove_dir_all(out.join("trajectories"));
}

/// Reads the valid rows of `path` (none if it does not exist), checking that they are the
/// first episodes of the shard in order.
fn recover_from(
    path: &Path,
    shard: Shard,
    folder: &dyn Fn(String) -> RunError,
) -> Result<Vec<Row>, RunError> {
    if !path.exists() {
        return Ok(Vec::new());
    }
    let (rows, _) = crate::output::read_rows(path)
        .map_err(|e| folder(format!("{e}; use --force to discard it")))?;
    for (j, r) in rows.iter().enumerate() {
        if r.episode != shard.id(j as u64) {
            return Err(folder(format!(
                "{}: row {} is episode {}, expected {} of shard {shard}; use --force to start over",
                path.display(),
                j + 1,
                r.episode,
                shard.id(j as u64),
            )));
        }
    }
    Ok(rows)
}

/// Checks the (locked) folder and recovers the rows of an interrupted run of the same
/// sweep: the longer of the valid prefixes of `runs.csv.part` and `runs.csv` (both are
/// prefixes of the same canonical order, so the longer holds the other).
fn recover(
    study: &Study,
    inputs: &[InputFile],
    out: &Path,
    opts: &RunOptions,
) -> Result<Vec<Row>, RunError> {
    let folder = |m: String| RunError::Folder(format!("--out {}: {m}", out.display()));
    let old_study = std::fs::read_to_string(out.join("study.toml")).ok();
    let stale = match &old_study {
        Some(old) if *old != study.text => {
            Some("holds the results of another study (its study.toml differs)".to_string())
        }
        Some(_) => match Provenance::read(out) {
            Err(e) => Some(e),
            Ok(None) => None,
            Ok(Some(p)) => {
                let shard = p.shard.clone().unwrap_or_else(|| "1/1".into());
                if shard != opts.shard.to_string() {
                    return Err(folder(format!(
                        "holds shard {shard} of this study, not {}; use another folder",
                        opts.shard
                    )));
                }
                let changed = p.inputs.iter().find(|old| {
                    !inputs
                        .iter()
                        .any(|new| new.path == old.path && new.fnv1a == old.fnv1a)
                });
                if let Some(f) = changed {
                    Some(format!(
                        "{} changed since this sweep started (or is no longer read by the study)",
                        f.path
                    ))
                } else if p.complete
                    && out.join("runs.csv").exists()
                    && !out.join("runs.csv.part").exists()
                    && !out.join("runs.parquet.part").exists()
                {
                    Some("already holds the complete results of this study".to_string())
                } else {
                    None
                }
            }
        },
        None => None,
    };
    if let Some(why) = stale {
        if !opts.force {
            return Err(folder(format!(
                "{why}; use another folder, or --force to discard them"
            )));
        }
        discard(out);
    } else if old_study.is_none() {
        // No study.toml: a folder we did not write, or a start killed before it. Rows
        // cannot exist without it (it is written first).
        for name in RESULT_FILES {
            if out.join(name).exists() && !opts.force {
                return Err(folder(format!(
                    "holds {name} but no study.toml; use another folder, or --force to discard it"
                )));
            }
        }
        discard(out);
    }
    let part = recover_from(&out.join("runs.csv.part"), opts.shard, &folder)?;
    let done = recover_from(&out.join("runs.csv"), opts.shard, &folder)?;
    Ok(if done.len() > part.len() { done } else { part })
}

/// The rows of `out` when it holds the complete results of this study and shard, made
/// from the same inputs (and nothing unfinished).
fn complete_rows(
    study: &Study,
    inputs: &[InputFile],
    out: &Path,
    opts: &RunOptions,
) -> Option<Vec<Row>> {
    let text = std::fs::read_to_string(out.join("study.toml")).ok()?;
    let p = Provenance::read(out).ok()??;
    let same = text == study.text
        && p.complete
        && p.shard.clone().unwrap_or_else(|| "1/1".into()) == opts.shard.to_string()
        && p.inputs == inputs
        && !out.join("runs.csv.part").exists()
        && !out.join("runs.parquet.part").exists();
    if !same {
        return None;
    }
    let (rows, dropped) = crate::output::read_rows(&out.join("runs.csv")).ok()?;
    (!dropped && rows.len() as u64 == p.written && p.written == opts.shard.len(study.episodes()))
        .then_some(rows)
}

/// Runs the study (or one shard of it) into `out`, created if missing.
///
/// Everything is checked before the first byte goes to `out`: the study, every
/// environment (generated or loaded) and its A* raster. The folder is then locked
/// against a second writer. Restarted with the same study into the same folder after any
/// interruption (Ctrl-C, a kill, a crash, a power loss), it resumes: the rows already
/// written are kept (read back exactly), the remaining episodes run, and the final files
/// are the same as those of an uninterrupted run. A folder holding another study's
/// results, results made from map files that changed since, or the complete results of
/// this study is refused unless `force`.
///
/// ```no_run
/// use std::sync::atomic::AtomicBool;
/// use bugnav_study::runner::{RunOptions, Shard, run_study};
/// let study = bugnav_study::presets::preset("smoke").unwrap();
/// let stop = AtomicBool::new(false);
/// let opts = RunOptions {
///     jobs: 2, shard: Shard::WHOLE, force: false, if_incomplete: false, trajectories: None,
///     stop: &stop, progress: &|_, _| {},
/// };
/// let summary = run_study(&study, std::path::Path::new("out/smoke"), &opts).unwrap();
/// assert_eq!(summary.written, 300);
/// ```
pub fn run_study(study: &Study, out: &Path, opts: &RunOptions) -> Result<RunSummary, RunError> {
    if opts.jobs > max_jobs() {
        return Err(RunError::Folder(format!(
            "--jobs {}: at most {} ({MAX_JOBS_PER_CORE} per core on this machine)",
            opts.jobs,
            max_jobs()
        )));
    }
    let (worlds, slots) = prepare_all(study, opts.jobs)?;
    let inputs = hash_inputs(study)?;
    let mut bookkeeping = 0.0;
    let t = std::time::Instant::now();
    std::fs::create_dir_all(out)
        .map_err(|e| RunError::Folder(format!("--out {}: {e}", out.display())))?;
    let _lock = FolderLock::acquire(out, "--out").map_err(RunError::Folder)?;
    remove_stale_temporaries(out);
    if opts.if_incomplete
        && let Some(rows) = complete_rows(study, &inputs, out, opts)
    {
        let total = rows.len() as u64;
        return Ok(RunSummary {
            total,
            written: total,
            resumed: total,
            ticks: 0,
            bookkeeping_s: t.elapsed().as_secs_f64(),
            rows,
        });
    }
    let recovered = recover(study, &inputs, out, opts)?;
    if std::fs::read_to_string(out.join("study.toml"))
        .ok()
        .as_deref()
        != Some(&study.text)
    {
        write_file(out, "study.toml", &study.text)?;
    }
    let resumed = recovered.len() as u64;
    // Never "complete" before the final files are in place, even when every row is
    // recovered: a kill before then must leave a folder that resumes.
    Provenance {
        complete: false,
        ..provenance(study, &inputs, opts.shard, resumed)
    }
    .write(out)
    .map_err(RunError::Folder)?;
    if opts.trajectories.is_some() {
        std::fs::create_dir_all(out.join("trajectories"))
            .map_err(|e| RunError::Folder(format!("--out {}: {e}", out.display())))?;
    }
    let total = opts.shard.len(study.episodes());
    let mut writer = ResultsWriter::create(out, &recovered)?;
    bookkeeping += t.elapsed().as_secs_f64();
    (opts.progress)(resumed, total);
    let mut rows = recovered;
    let next = AtomicU64::new(resumed);
    let (tx, rx) = mpsc::sync_channel::<(u64, Row, Result<(), RunError>, u64)>(1024);
    let mut ticks = 0u64;
    let mut failure: Option<RunError> = None;
    // A worker's panic (a Python controller's exception comes as one) stops the sweep as
    // Ctrl-C does, and is raised again here once the rows so far are written.
    let panicked: std::sync::Mutex<Option<Box<dyn std::any::Any + Send>>> =
        std::sync::Mutex::new(None);
    std::thread::scope(|s| {
        for _ in 0..opts.jobs.max(1) {
            let tx = tx.clone();
            let (next, worlds, slots, panicked) = (&next, &worlds, &slots, &panicked);
            let worker = move || {
                while !opts.stop.load(Ordering::Relaxed) {
                    let j = next.fetch_add(1, Ordering::Relaxed);
                    if j >= total {
                        break;
                    }
                    let key = study
                        .episode(opts.shard.id(j))
                        .expect("shard ids lie in the study");
                    let env = &worlds[slots[key.experiment][key.environment]];
                    let episode = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
                        if let Some(format) = opts.trajectories {
                            // Streamed to its file as it runs, in place before its row.
                            let path = out.join("trajectories").join(format!(
                                "episode_{:06}.{}",
                                key.index,
                                format.extension()
                            ));
                            {
                                let ((row, res), written) = stream_trajectory(
                                    &path,
                                    format,
                                    |observer| {
                                        run_one_observed(
                                            study,
                                            &key,
                                            &env.world,
                                            env.astar,
                                            false,
                                            Some(&mut |s, _| observer(s)),
                                        )
                                    },
                                    |_| {},
                                );
                                (row, res, written.map_err(RunError::from))
                            }
                        } else {
                            let (row, res) = run_one(study, &key, &env.world, env.astar, false);
                            (row, res, Ok(()))
                        }
                    }));
                    let (row, res, traj) = match episode {
                        Ok(done) => done,
                        Err(payload) => {
                            opts.stop.store(true, Ordering::SeqCst);
                            let mut first = panicked.lock().unwrap_or_else(|p| p.into_inner());
                            first.get_or_insert(payload);
                            break;
                        }
                    };
                    if tx.send((j, row, traj, res.ticks as u64)).is_err() {
                        break;
                    }
                }
            };
            if let Err(e) = std::thread::Builder::new().spawn_scoped(s, worker) {
                failure = Some(spawn_error(e));
                opts.stop.store(true, Ordering::Relaxed);
                break;
            }
        }
        drop(tx);
        // The writer: put rows back in order.
        let mut waiting: BTreeMap<u64, (Row, Result<(), RunError>, u64)> = BTreeMap::new();
        let mut expected = resumed;
        for (j, row, traj, t) in rx.iter() {
            let clock = std::time::Instant::now();
            waiting.insert(j, (row, traj, t));
            while let Some((row, traj, t)) = waiting.remove(&expected) {
                if failure.is_none() {
                    let r = traj.and_then(|()| writer.write(row.clone()).map_err(RunError::from));
                    if let Err(e) = r {
                        failure = Some(e);
                        opts.stop.store(true, Ordering::Relaxed);
                    }
                }
                ticks += t;
                rows.push(row);
                expected += 1;
                (opts.progress)(expected, total);
            }
            bookkeeping += clock.elapsed().as_secs_f64();
        }
    });
    if let Some(payload) = panicked.into_inner().unwrap_or_else(|p| p.into_inner()) {
        std::panic::resume_unwind(payload);
    }
    if let Some(e) = failure {
        return Err(e);
    }
    let t = std::time::Instant::now();
    let written = writer.finish()?;
    provenance(study, &inputs, opts.shard, written)
        .write(out)
        .map_err(RunError::Folder)?;
    bookkeeping += t.elapsed().as_secs_f64();
    Ok(RunSummary {
        total,
        written,
        resumed,
        ticks,
        bookkeeping_s: bookkeeping,
        rows,
    })
}
