//! `bugnav run`: one episode, written out.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result};
use clap::Args;
use serde::Serialize;

use bugnav_core::algorithms::common::{FalseNegativeModel, RecognitionFailures};
use bugnav_sim::episode::{EpisodeConfig, EpisodeResult, run_episode};
use bugnav_sim::registry::{self, AlgorithmInfo, ControllerParams};
use bugnav_sim::seeds::{Purpose, derive};
use bugnav_sim::{Map, World};
use bugnav_study::output::trajectory_csv;
use bugnav_viz::{Marker, Picture, Track};

use bugnav_mapio::write_atomic;

fn parse_algo(name: &str) -> Result<&'static AlgorithmInfo, String> {
    registry::find(name).map_err(|e| e.to_string())
}

/// How false negatives are drawn (see the Alg1/Alg2 docs).
#[derive(Clone, Copy, Debug, clap::ValueEnum)]
enum FnModel {
    /// One draw per wall-following segment, as in the authors' code from 30 Mar 2018 (default).
    PerSegment,
    /// A fresh draw every wall-following tick, as in the authors' code of 12 Mar 2018.
    PerTick,
}

/// Flags of `bugnav run`.
#[derive(Debug, Args)]
pub struct RunArgs {
    /// Map file: bugnav TOML (see examples/maps/), map_server YAML, PNG or PGM.
    #[arg(long, value_name = "FILE", required_unless_present = "from")]
    map: Option<PathBuf>,
    #[command(flatten)]
    map_args: crate::maps::MapArgs,
    /// Behaviour to run (`bugnav algos` lists them).
    #[arg(long, value_name = "NAME", value_parser = parse_algo, required_unless_present = "from")]
    algo: Option<&'static AlgorithmInfo>,
    /// Re-run one episode of a results folder (from `bugnav sweep`) with its exact seeds
    /// and parameters; needs --episode. Writes its trajectory and picture, and checks that
    /// its summary equals the folder's row.
    #[arg(long, value_name = "DIR", requires = "episode", conflicts_with_all = ["map", "algo"])]
    from: Option<PathBuf>,
    /// The episode id (the `episode` column of runs.csv), with --from.
    #[arg(long, value_name = "ID", requires = "from")]
    episode: Option<u64>,
    /// Seed of the run's random streams: the same seed gives the same run, byte for byte.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Folder for trajectory.csv, summary.json and run.svg (created if missing).
    #[arg(long, value_name = "DIR", default_value = "out/run")]
    out: PathBuf,
    /// Time limit, simulated seconds (the paper's protocol: 300).
    #[arg(long, value_name = "S", default_value_t = 300.0, value_parser = crate::parse::positive, allow_negative_numbers = true)]
    time_limit: f64,
    /// The run succeeds when the true distance to the target is below this, m.
    #[arg(long, value_name = "M", default_value_t = 1.0, value_parser = crate::parse::positive, allow_negative_numbers = true)]
    goal_radius: f64,
    /// Control ticks per second (the authors ran 10).
    #[arg(long, value_name = "HZ", default_value_t = 10.0, value_parser = crate::parse::positive, allow_negative_numbers = true)]
    tick_rate: f64,
    /// Alg1/Alg2: probability of a false hit-point recognition, per wall-following tick
    /// and at each hit (the paper's levels, as run: 0 to 0.0025).
    #[arg(long, value_name = "P", default_value_t = 0.0, value_parser = crate::parse::probability, allow_negative_numbers = true)]
    false_positive: f64,
    /// Alg1/Alg2: probability that a true hit-point match is missed (paper: 0 to 1).
    #[arg(long, value_name = "P", default_value_t = 0.0, value_parser = crate::parse::probability, allow_negative_numbers = true)]
    false_negative: f64,
    /// Alg1/Alg2: how false negatives are drawn.
    #[arg(long, value_enum, default_value_t = FnModel::PerSegment)]
    fn_model: FnModel,
}

/// What summary.json holds.
#[derive(Debug, Serialize)]
struct Summary<'a> {
    bugnav_version: &'static str,
    map: String,
    map_name: &'a str,
    algorithm: &'static str,
    seed: u64,
    controller_seed: u64,
    time_limit_s: f64,
    goal_radius_m: f64,
    tick_rate_hz: f64,
    outcome: &'static str,
    reason: &'a str,
    ticks: u32,
    time_s: f64,
    path_length_m: f64,
    contacts: u32,
    contact_ticks: u32,
    hits: u32,
    leaves: u32,
    reversals: u32,
    false_positive: f64,
    false_negative: f64,
    final_distance_m: f64,
    min_distance_m: f64,
}

/// The picture of a run: the map, the true and estimated trajectories, and the hit,
/// leave and reversal points.
pub fn picture(map: &Map, res: &EpisodeResult, title: &str) -> String {
    let mut pic = Picture::new(map, title);
    pic.track(Track {
        points: res.trajectory.iter().map(|p| p.estimate).collect(),
        label: "estimated (odometry)".into(),
        color: "#ff7f0e",
        dashed: true,
    });
    pic.track(Track {
        points: res.trajectory.iter().map(|p| p.pose.position).collect(),
        label: "true trajectory".into(),
        color: "#1f77b4",
        dashed: false,
    });
    for p in res.trajectory.iter().filter(|p| p.events.any()) {
        let at = format!("at t = {:.1} s", p.time);
        for (on, kind, color) in [
            (p.events.hit, "hit", "#d62728"),
            (p.events.leave, "leave", "#2ca02c"),
            (p.events.reversal, "reversal", "#9467bd"),
        ] {
            if on {
                pic.marker(Marker {
                    position: p.pose.position,
                    label: format!("{kind} point {at}"),
                    color,
                });
            }
        }
    }
    pic.render()
}

/// Runs `bugnav run`.
pub fn run(args: &RunArgs) -> Result<()> {
    if let (Some(dir), Some(id)) = (&args.from, args.episode) {
        return crate::rerun::rerun(dir, id, &args.out);
    }
    let (Some(map_path), Some(algo)) = (&args.map, args.algo) else {
        anyhow::bail!("--map and --algo are required (or --from DIR --episode ID)");
    };
    let map = args.map_args.load(map_path)?;
    let world = World::new(map);
    let cfg = EpisodeConfig {
        tick_rate: args.tick_rate,
        time_limit: args.time_limit,
        goal_radius: args.goal_radius,
        ..EpisodeConfig::default()
    };
    let controller_seed = derive(args.seed, Purpose::Controller, &[]);
    let model = match args.fn_model {
        FnModel::PerSegment => FalseNegativeModel::PerSegment,
        FnModel::PerTick => FalseNegativeModel::PerTick,
    };
    let recognition = RecognitionFailures {
        false_positive: args.false_positive,
        false_negative: args.false_negative,
        model,
    };
    let mut controller = (algo.build)(&ControllerParams {
        seed: controller_seed,
        recognition,
    });
    let res = run_episode(&world, controller.as_mut(), &cfg);

    std::fs::create_dir_all(&args.out)
        .with_context(|| format!("cannot create --out {}", args.out.display()))?;
    let out = |name: &str| -> PathBuf { Path::new(&args.out).join(name) };
    write_atomic(&out("trajectory.csv"), trajectory_csv(&res).as_bytes())?;
    let title = format!(
        "{} in {}: {} ({:.1} s)",
        algo.name,
        world.map.name,
        res.outcome.as_str(),
        res.time
    );
    write_atomic(
        &out("run.svg"),
        picture(&world.map, &res, &title).as_bytes(),
    )?;
    let summary = Summary {
        bugnav_version: env!("CARGO_PKG_VERSION"),
        map: map_path.display().to_string(),
        map_name: &world.map.name,
        algorithm: algo.name,
        seed: args.seed,
        controller_seed,
        time_limit_s: cfg.time_limit,
        goal_radius_m: cfg.goal_radius,
        tick_rate_hz: cfg.tick_rate,
        outcome: res.outcome.as_str(),
        reason: &res.reason,
        ticks: res.ticks,
        time_s: res.time,
        path_length_m: res.path_length,
        contacts: res.contacts,
        contact_ticks: res.contact_ticks,
        hits: res.hits,
        leaves: res.leaves,
        reversals: res.reversals,
        false_positive: args.false_positive,
        false_negative: args.false_negative,
        final_distance_m: res.final_distance,
        min_distance_m: res.min_distance,
    };
    let mut json = serde_json::to_string_pretty(&summary)?;
    json.push('\n');
    write_atomic(&out("summary.json"), json.as_bytes())?;
    println!(
        "{} in {}: {} after {:.1} s, path {:.2} m, {} hits, {} leaves, {} reversals, {} contacts ({}); wrote {}",
        algo.name,
        map_path.display(),
        res.outcome.as_str(),
        res.time,
        res.path_length,
        res.hits,
        res.leaves,
        res.reversals,
        res.contacts,
        res.reason,
        args.out.display()
    );
    Ok(())
}
