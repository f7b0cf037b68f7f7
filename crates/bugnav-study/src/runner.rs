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

/// How to run a sweep.
pub struct RunOptions<'a> {
    /// Worker threads.
    pub jobs: usize,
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
    /// Episodes in the study.
    pub total: u64,
    /// Episodes written.
    pub written: u64,
    /// Simulated control ticks over all episodes.
    pub ticks: u64,
    /// The rows, in episode order.
    pub rows: Vec<Row>,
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

/// Runs the whole study into `out` (created if missing; refused if it already holds
/// results).
pub fn run_study(study: &Study, out: &Path, opts: &RunOptions) -> Result<RunSummary, RunError> {
    let folder = |e: std::io::Error| RunError::Folder(format!("--out {}: {e}", out.display()));
    std::fs::create_dir_all(out).map_err(folder)?;
    for name in ["runs.csv", "runs.parquet", "runs.csv.part"] {
        if out.join(name).exists() {
            return Err(RunError::Folder(format!(
                "--out {}: already holds results ({name}); choose another folder or remove it",
                out.display()
            )));
        }
    }
    if opts.trajectories {
        std::fs::create_dir_all(out.join("trajectories")).map_err(folder)?;
    }
    write_file(out, "study.toml", &study.text)?;

    // Environments: one table over all experiments, each prepared once, in parallel.
    let mut identities: Vec<String> = Vec::new();
    let mut slots: Vec<Vec<usize>> = Vec::new(); // experiment -> environment -> table index
    let mut sources: Vec<(usize, usize)> = Vec::new(); // table index -> (experiment, environment)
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
    let prepared: Vec<Result<Prepared, String>> = {
        let results: Vec<std::sync::Mutex<Option<Result<Prepared, String>>>> = (0..sources.len())
            .map(|_| std::sync::Mutex::new(None))
            .collect();
        std::thread::scope(|s| {
            for _ in 0..opts.jobs.max(1) {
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
        results
            .into_iter()
            .map(|m| {
                m.into_inner()
                    .expect("no poisoning")
                    .expect("every slot filled")
            })
            .collect()
    };
    let mut worlds = Vec::with_capacity(prepared.len());
    for (k, p) in prepared.into_iter().enumerate() {
        let (x, i) = sources[k];
        worlds.push(p.map_err(|message| RunError::Environment {
            experiment: study.experiments[x].name.clone(),
            name: study.experiments[x].environments.name(i),
            message,
        })?);
    }

    // Episodes.
    let total = study.episodes();
    let mut writer = ResultsWriter::create(out)?;
    let next = AtomicU64::new(0);
    let (tx, rx) = mpsc::sync_channel::<(u64, Row, Option<String>, u64)>(1024);
    let mut rows = Vec::new();
    let mut ticks = 0u64;
    let mut failure: Option<RunError> = None;
    std::thread::scope(|s| {
        for _ in 0..opts.jobs.max(1) {
            let tx = tx.clone();
            let (next, worlds, slots) = (&next, &worlds, &slots);
            s.spawn(move || {
                while !opts.stop.load(Ordering::Relaxed) {
                    let id = next.fetch_add(1, Ordering::Relaxed);
                    let Some(key) = study.episode(id) else { break };
                    let env = &worlds[slots[key.experiment][key.environment]];
                    let (row, res) = run_one(study, &key, &env.world, env.astar, opts.trajectories);
                    let traj = opts.trajectories.then(|| trajectory_csv(&res));
                    if tx.send((id, row, traj, res.ticks as u64)).is_err() {
                        break;
                    }
                }
            });
        }
        drop(tx);
        // The writer: put rows back in id order.
        let mut waiting: BTreeMap<u64, (Row, Option<String>, u64)> = BTreeMap::new();
        let mut expected = 0u64;
        for (id, row, traj, t) in rx.iter() {
            waiting.insert(id, (row, traj, t));
            while let Some((row, traj, t)) = waiting.remove(&expected) {
                if failure.is_none() {
                    let r = traj
                        .map(|text| {
                            write_file(
                                &out.join("trajectories"),
                                &format!("episode_{expected:06}.csv"),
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
        }
    });
    if let Some(e) = failure {
        return Err(e);
    }
    let written = writer.finish()?;
    let complete = written == total;
    let provenance = format!(
        "{{\n  \"bugnav_version\": \"{}\",\n  \"study\": \"{}\",\n  \"study_file_fnv1a\": \"{:016x}\",\n  \"episodes\": {total},\n  \"written\": {written},\n  \"complete\": {complete}\n}}\n",
        env!("CARGO_PKG_VERSION"),
        study.file.name.replace('"', "'"),
        bugnav_sim::seeds::fnv1a(study.text.as_bytes()),
    );
    write_file(out, "provenance.json", &provenance)?;
    Ok(RunSummary {
        total,
        written,
        ticks,
        rows,
    })
}
