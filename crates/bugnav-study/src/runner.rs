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

use bugnav_env::astar::{AStarOptions, PADDED_INFLATION, shortest_path};
use bugnav_env::generator::generate;
use bugnav_env::load::{ImportOptions, load_map};
use bugnav_sim::episode::{EpisodeConfig, EpisodeResult, Outcome, run_episode};
use bugnav_sim::registry::ControllerParams;
use bugnav_sim::{Map, World};
use thiserror::Error;

use crate::output::{OutputError, ResultsWriter, trajectory_csv};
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
    /// Discard results of a different study in the folder instead of refusing.
    pub force: bool,
    /// Write each episode's trajectory to `trajectories/episode_ID.csv`.
    pub trajectories: bool,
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
const RESULT_FILES: [&str; 5] = [
    "runs.csv",
    "runs.parquet",
    "runs.csv.part",
    "runs.parquet.part",
    "provenance.json",
];

/// `provenance.json` of a results folder: the bugnav version, the study's name and the
/// hash of its file, the shard (if any), and how many of its episodes are written.
pub fn provenance(
    name: &str,
    text: &str,
    shard: Shard,
    study_episodes: u64,
    written: u64,
) -> String {
    let total = shard.len(study_episodes);
    let shard_line = if shard == Shard::WHOLE {
        String::new()
    } else {
        format!("  \"shard\": \"{shard}\",\n")
    };
    format!(
        "{{\n  \"bugnav_version\": \"{}\",\n  \"study\": \"{}\",\n  \"study_file_fnv1a\": \"{:016x}\",\n  \"study_episodes\": {study_episodes},\n{shard_line}  \"episodes\": {total},\n  \"written\": {written},\n  \"complete\": {}\n}}\n",
        env!("CARGO_PKG_VERSION"),
        name.replace('"', "'"),
        bugnav_sim::seeds::fnv1a(text.as_bytes()),
        written == total,
    )
}

/// A value of `provenance.json` (the file is written by [`provenance`], one key a line).
pub fn provenance_value(text: &str, key: &str) -> Option<String> {
    let prefix = format!("\"{key}\": ");
    text.lines()
        .find_map(|l| l.trim().strip_prefix(&prefix))
        .map(|v| v.trim_end_matches(',').trim_matches('"').to_string())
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
        EnvironmentSource::Generated { params, first, .. } => {
            generate(params, first + i as u64).map_err(|e| e.to_string())?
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
    let astar = shortest_path(&map, &opts).unwrap_or(f64::NAN);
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
    let e = &study.experiments[key.experiment];
    let algo = e.algorithms[key.algorithm];
    let (controller_seed, noise_seed) = study.seeds(key);
    let mut controller = (algo.build)(&ControllerParams {
        seed: controller_seed,
        recognition: study.recognition(key),
    });
    let cfg = EpisodeConfig {
        time_limit: study.file.time_limit,
        goal_radius: study.file.goal_radius,
        record_trajectory: record,
        noise: e.cells[key.cell].model(),
        noise_seed,
        ..EpisodeConfig::default()
    };
    let res = run_episode(world, controller.as_mut(), &cfg);
    let length = res.path_length + res.min_distance;
    let row = Row {
        study: study.file.name.clone(),
        experiment: e.name.clone(),
        episode: key.index,
        environment: e.environments.name(key.environment),
        env_index: key.environment as u64,
        algorithm: algo.name.to_string(),
        trial: key.trial as u64,
        noise: e.cells[key.cell],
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
    std::thread::scope(|s| {
        for _ in 0..jobs.max(1) {
            s.spawn(|| {
                loop {
                    let k = next.fetch_add(1, Ordering::Relaxed) as usize;
                    if k >= sources.len() {
                        break;
                    }
                    let (x, i) = sources[k];
                    let r = prepare(study, &study.experiments[x].environments, i);
                    *results[k].lock().expect("no poisoning") = Some(r);
                }
            });
        }
    });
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

/// Checks the folder and recovers the rows of an interrupted run of the same sweep.
fn recover(study: &Study, out: &Path, opts: &RunOptions) -> Result<Vec<Row>, RunError> {
    let folder = |m: String| RunError::Folder(format!("--out {}: {m}", out.display()));
    let study_path = out.join("study.toml");
    if let Ok(old) = std::fs::read_to_string(&study_path) {
        if old != study.text {
            if !opts.force {
                return Err(folder(
                    "holds the results of another study (its study.toml differs); use another folder, or --force to discard them".into(),
                ));
            }
            for name in RESULT_FILES {
                let _ = std::fs::remove_file(out.join(name));
            }
            let _ = std::fs::remove_dir_all(out.join("trajectories"));
        } else if let Ok(p) = std::fs::read_to_string(out.join("provenance.json")) {
            let shard = provenance_value(&p, "shard").unwrap_or_else(|| "1/1".into());
            if shard != opts.shard.to_string() {
                return Err(folder(format!(
                    "holds shard {shard} of this study, not {}; use another folder",
                    opts.shard
                )));
            }
        }
    }
    write_file(out, "study.toml", &study.text)?;
    let source = ["runs.csv.part", "runs.csv"]
        .into_iter()
        .map(|n| out.join(n))
        .find(|p| p.exists());
    let Some(source) = source else {
        return Ok(Vec::new());
    };
    let (rows, _) = crate::output::read_rows(&source)?;
    for (j, r) in rows.iter().enumerate() {
        if r.episode != opts.shard.id(j as u64) {
            return Err(folder(format!(
                "{}: row {} is episode {}, expected {} of shard {}; use --force to start over",
                source.display(),
                j + 1,
                r.episode,
                opts.shard.id(j as u64),
                opts.shard
            )));
        }
    }
    Ok(rows)
}

/// Runs the study (or one shard of it) into `out`, created if missing.
///
/// Restarted with the same study into the same folder after any interruption (Ctrl-C,
/// a kill, a crash), it resumes: the rows already written are kept (read back exactly),
/// the remaining episodes run, and the final files are the same as those of an
/// uninterrupted run. A folder holding another study's results is refused unless
/// `force`.
pub fn run_study(study: &Study, out: &Path, opts: &RunOptions) -> Result<RunSummary, RunError> {
    std::fs::create_dir_all(out)
        .map_err(|e| RunError::Folder(format!("--out {}: {e}", out.display())))?;
    let started = std::time::Instant::now();
    let recovered = recover(study, out, opts)?;
    let mut bookkeeping = started.elapsed().as_secs_f64();
    if opts.trajectories {
        std::fs::create_dir_all(out.join("trajectories"))
            .map_err(|e| RunError::Folder(format!("--out {}: {e}", out.display())))?;
    }
    let (worlds, slots) = prepare_all(study, opts.jobs)?;

    let total = opts.shard.len(study.episodes());
    let resumed = recovered.len() as u64;
    let t = std::time::Instant::now();
    let mut writer = ResultsWriter::create(out)?;
    for row in &recovered {
        writer.write(row.clone())?;
    }
    bookkeeping += t.elapsed().as_secs_f64();
    (opts.progress)(resumed, total);
    let mut rows = recovered;
    let next = AtomicU64::new(resumed);
    let (tx, rx) = mpsc::sync_channel::<(u64, Row, Option<String>, u64)>(1024);
    let mut ticks = 0u64;
    let mut failure: Option<RunError> = None;
    std::thread::scope(|s| {
        for _ in 0..opts.jobs.max(1) {
            let tx = tx.clone();
            let (next, worlds, slots) = (&next, &worlds, &slots);
            s.spawn(move || {
                while !opts.stop.load(Ordering::Relaxed) {
                    let j = next.fetch_add(1, Ordering::Relaxed);
                    if j >= total {
                        break;
                    }
                    let key = study
                        .episode(opts.shard.id(j))
                        .expect("shard ids lie in the study");
                    let env = &worlds[slots[key.experiment][key.environment]];
                    let (row, res) = run_one(study, &key, &env.world, env.astar, opts.trajectories);
                    let traj = opts.trajectories.then(|| trajectory_csv(&res));
                    if tx.send((j, row, traj, res.ticks as u64)).is_err() {
                        break;
                    }
                }
            });
        }
        drop(tx);
        // The writer: put rows back in order.
        let mut waiting: BTreeMap<u64, (Row, Option<String>, u64)> = BTreeMap::new();
        let mut expected = resumed;
        for (j, row, traj, t) in rx.iter() {
            let clock = std::time::Instant::now();
            waiting.insert(j, (row, traj, t));
            while let Some((row, traj, t)) = waiting.remove(&expected) {
                if failure.is_none() {
                    let r = traj
                        .map(|text| {
                            write_file(
                                &out.join("trajectories"),
                                &format!("episode_{:06}.csv", row.episode),
                                &text,
                            )
                        })
                        .transpose()
                        .and_then(|_| writer.write(row.clone()).map_err(RunError::from));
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
    if let Some(e) = failure {
        return Err(e);
    }
    let t = std::time::Instant::now();
    let written = writer.finish()?;
    let p = provenance(
        &study.file.name,
        &study.text,
        opts.shard,
        study.episodes(),
        written,
    );
    write_file(out, "provenance.json", &p)?;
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
