//! `bugnav run`: one episode, written out.

use std::cell::RefCell;
use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};
use clap::Args;
use serde::Serialize;

use bugnav_core::Events;
use bugnav_core::Range;
use bugnav_core::algorithms::common::{FalseNegativeModel, RecognitionFailures};
use bugnav_core::geometry::double::Vec2;
use bugnav_sim::episode::{
    EpisodeConfig, EpisodeResult, MAX_TICKS_PER_EPISODE, Sample, run_episode_seen,
};
use bugnav_sim::registry::{self, AlgorithmInfo, ControllerParams};
use bugnav_sim::robot::RobotParams;
use bugnav_sim::seeds::{Purpose, derive};
use bugnav_sim::sensors::SensorConfig;
use bugnav_sim::{Map, World};
use bugnav_viz::replay::Replay;
use bugnav_viz::{Marker, Picture, Track};

use bugnav_mapio::error::compact;
use bugnav_mapio::fileio::sync_folders;
use bugnav_mapio::write_synced;
use bugnav_study::output::{TrajectoryFormat, stream_trajectory_beside};
use bugnav_study::study::NoiseLevels;

use crate::sweep::TrajectoryFormatArg;

fn parse_algo(name: &str) -> Result<&'static AlgorithmInfo, String> {
    registry::find(name).map_err(|e| e.to_string())
}

fn parse_sensor(name: &str) -> Result<SensorConfig, String> {
    SensorConfig::parse(name).map_err(|e| e.to_string())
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
    /// and parameters; needs --episode. Writes what a run writes (the trajectory with its
    /// ray columns unless --no-rays, replay.html, run.svg, the GIF of --gif) and checks
    /// that its summary equals the folder's row.
    #[arg(long, value_name = "DIR", requires = "episode", conflicts_with_all = ["map", "algo"])]
    from: Option<PathBuf>,
    /// The episode id (the `episode` column of runs.csv), with --from.
    #[arg(long, value_name = "ID", requires = "from")]
    episode: Option<u64>,
    /// The range sensor: wedge (the paper's robot: two side rays and a +/-30 degree wedge
    /// of 20), omni (a ring of 120 rays all round) or omni:N. Default: the robot the
    /// behaviour was written for (`bugnav algos` says which).
    #[arg(long, value_name = "SENSOR", value_parser = parse_sensor)]
    sensor: Option<SensorConfig>,
    /// Seed of the run's random streams: the same seed gives the same run, byte for byte.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Folder for trajectory.csv, summary.json and run.svg (created if missing; a folder
    /// that is not empty is refused unless --force).
    #[arg(long, value_name = "DIR", default_value = "out/run")]
    out: PathBuf,
    /// Write into --out even if it is not empty (its trajectory, summary and picture are replaced).
    #[arg(long)]
    force: bool,
    /// File format of the trajectory: trajectory.csv or trajectory.parquet (columns in docs/results.md).
    #[arg(long, value_name = "FORMAT", value_enum, default_value_t = TrajectoryFormatArg::Csv)]
    trajectory_format: TrajectoryFormatArg,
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
    /// Other noise, with the keys and units of a study's `noise` table: KEY=VALUE pairs
    /// separated by commas, from odometry_sigma (m per 0.1 s tick, as the authors coded
    /// it), velocity_sigma (m/s) and heading_rate_sigma (rad/s) (the physical odometry
    /// model, not with odometry_sigma), distance_sigma (m), range_sigma (m) and
    /// range_dropout (a probability per ray and tick); e.g. `--noise
    /// odometry_sigma=0.05,distance_sigma=1`. The draws come from streams seeded by
    /// --seed (docs/study-file.md).
    #[arg(long, value_name = "KEY=V,...", value_parser = crate::parse::noise)]
    noise: Option<NoiseLevels>,
    /// Leave the range readings out of the trajectory (its ray_0, ray_1, ... columns,
    /// each ray's range as the controller saw it); replay.html still shows them.
    #[arg(long)]
    no_rays: bool,
    /// Also write an animated GIF of the run to FILE (for slides): the robot, its rays, its
    /// estimate, the path and the events, at most 300 frames at the run's own pace.
    #[arg(long, value_name = "FILE")]
    gif: Option<PathBuf>,
}

/// What summary.json holds.
#[derive(Debug, Serialize)]
struct Summary<'a> {
    bugnav_version: &'static str,
    map: String,
    map_name: &'a str,
    algorithm: &'static str,
    sensor: String,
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
    /// The other noise levels (`--noise`, or the Python package's `noise`), where any is
    /// set; none, and no such field, otherwise.
    #[serde(skip_serializing_if = "Option::is_none")]
    noise: Option<&'a serde_json::Map<String, serde_json::Value>>,
}

/// One episode as `bugnav run` runs it: the same seeds, configuration and summary, for
/// the command and for the Python package's `bugnav.run`.
#[derive(Debug)]
pub struct RunSpec<'a> {
    /// The map as the user named it (summary.json's `map`).
    pub map: String,
    /// The world to run in.
    pub world: &'a World,
    /// The behaviour.
    pub algo: &'static AlgorithmInfo,
    /// Its sensor (already checked with [`registry::sensor_for`]).
    pub sensor: SensorConfig,
    /// The run's seed: every stream derives from it.
    pub seed: u64,
    /// Simulated seconds.
    pub time_limit: f64,
    /// Success radius, m.
    pub goal_radius: f64,
    /// Control ticks per second.
    pub tick_rate: f64,
    /// The noise, level by level as a study's cell gives them (checked with
    /// [`NoiseLevels::check`]).
    pub levels: NoiseLevels,
    /// How false negatives are drawn.
    pub fn_model: FalseNegativeModel,
}

impl RunSpec<'_> {
    /// The hit-point recognition failures the controller draws.
    pub fn recognition(&self) -> RecognitionFailures {
        RecognitionFailures {
            false_positive: bugnav_core::real::from_f64(self.levels.false_positive),
            false_negative: bugnav_core::real::from_f64(self.levels.false_negative),
            model: self.fn_model,
        }
    }

    /// The levels beyond the recognition failures, as summary.json's `noise` writes
    /// them: none when all are 0 (as in every run before there were any).
    fn extra_noise(&self) -> Option<serde_json::Map<String, serde_json::Value>> {
        let extra: serde_json::Map<String, serde_json::Value> = self
            .levels
            .named()
            .iter()
            .filter(|(k, _)| !matches!(*k, "false_positive" | "false_negative"))
            .map(|(k, v)| (k.to_string(), serde_json::Value::from(*v)))
            .collect();
        extra
            .values()
            .any(|v| v.as_f64() != Some(0.0))
            .then_some(extra)
    }

    /// The controller's seed, derived from the run's.
    pub fn controller_seed(&self) -> u64 {
        derive(self.seed, Purpose::Controller, &[])
    }

    /// The seed of the run's noise streams, derived from the run's (they draw only where
    /// a noise level is set; the recognition failures are drawn by the controller, from
    /// its own stream).
    pub fn noise_seed(&self) -> u64 {
        derive(self.seed, Purpose::Noise, &[])
    }

    /// The episode's configuration.
    pub fn config(&self, record_trajectory: bool) -> EpisodeConfig {
        EpisodeConfig {
            sensor: self.sensor,
            tick_rate: self.tick_rate,
            time_limit: self.time_limit,
            goal_radius: self.goal_radius,
            noise: self.levels.model(),
            noise_seed: self.noise_seed(),
            record_trajectory,
            ..EpisodeConfig::default()
        }
    }

    /// Runs the episode, handing every sample to `observer` with the range readings the
    /// controller saw in that tick.
    pub fn run(
        &self,
        record_trajectory: bool,
        observer: &mut dyn FnMut(&Sample, &[Range]),
    ) -> EpisodeResult {
        let cfg = self.config(record_trajectory);
        let mut controller = self.algo.build(&ControllerParams {
            seed: self.controller_seed(),
            recognition: self.recognition(),
            tick_rate: cfg.tick_rate,
        });
        run_episode_seen(self.world, controller.as_mut(), &cfg, observer)
    }

    /// The directions of the sensor's rays in the robot's frame, rad, in reading order.
    pub fn ray_angles(&self) -> Vec<f64> {
        self.sensor.ray_angles()
    }

    /// The title of run.svg for the result `res` of this run.
    pub fn title(&self, res: &EpisodeResult) -> String {
        format!(
            "{} in {}: {} ({:.1} s)",
            self.algo.name,
            self.world.map.name,
            res.outcome.as_str(),
            res.time
        )
    }

    /// summary.json's text for the result `res` of this run.
    pub fn summary_json(&self, res: &EpisodeResult) -> String {
        let extra_noise = self.extra_noise();
        let summary = Summary {
            bugnav_version: env!("CARGO_PKG_VERSION"),
            map: self.map.clone(),
            map_name: &self.world.map.name,
            algorithm: self.algo.name,
            sensor: self.sensor.to_string(),
            seed: self.seed,
            controller_seed: self.controller_seed(),
            time_limit_s: self.time_limit,
            goal_radius_m: self.goal_radius,
            tick_rate_hz: self.tick_rate,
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
            false_positive: self.levels.false_positive,
            false_negative: self.levels.false_negative,
            final_distance_m: res.final_distance,
            min_distance_m: res.min_distance,
            noise: extra_noise.as_ref(),
        };
        let mut json = serde_json::to_string_pretty(&summary).expect("a summary serialises");
        json.push('\n');
        json
    }
}

/// Most points a track of `run.svg` holds: longer runs are drawn from every k-th sample
/// (and the last), so that the picture of a 10^7-tick run is a few MB, not a GB. Runs of
/// up to this many samples (10 000 s at 10 Hz) are drawn from every sample.
const MAX_PICTURE_POINTS: u64 = 100_000;

/// Most hit, leave and reversal markers drawn (the first ones; a run has a handful).
const MAX_PICTURE_MARKERS: usize = 10_000;

/// The samples a picture of a run needs, gathered as they come: the tracks (every
/// `stride`-th sample and the last) and the marked events.
pub struct PictureData {
    stride: u64,
    seen: u64,
    estimate: Vec<Vec2>,
    truth: Vec<Vec2>,
    /// The last sample, if it was not kept.
    last: Option<(Vec2, Vec2)>,
    events: Vec<(Vec2, f64, Events)>,
}

impl PictureData {
    /// For a run of at most `samples` samples.
    pub fn new(samples: u64) -> Self {
        let stride = samples.div_ceil(MAX_PICTURE_POINTS).max(1);
        let reserve = samples.min(MAX_PICTURE_POINTS) as usize + 1;
        PictureData {
            stride,
            seen: 0,
            estimate: Vec::with_capacity(reserve),
            truth: Vec::with_capacity(reserve),
            last: None,
            events: Vec::new(),
        }
    }

    /// Adds the next sample.
    pub fn add(&mut self, p: &Sample) {
        if self.seen.is_multiple_of(self.stride) {
            self.estimate.push(p.estimate);
            self.truth.push(p.pose.position);
            self.last = None;
        } else {
            self.last = Some((p.estimate, p.pose.position));
        }
        self.seen += 1;
        if p.events.any() && self.events.len() < MAX_PICTURE_MARKERS {
            self.events.push((p.pose.position, p.time, p.events));
        }
    }

    /// The picture: `map`, the tracks and the markers, titled `title`.
    pub fn render(mut self, map: &Map, title: &str) -> String {
        if let Some((e, t)) = self.last.take() {
            self.estimate.push(e);
            self.truth.push(t);
        }
        let mut pic = Picture::new(map, title);
        pic.track(Track {
            points: self.estimate,
            label: "estimated (odometry)".into(),
            color: "#ff7f0e",
            dashed: true,
        });
        pic.track(Track {
            points: self.truth,
            label: "true trajectory".into(),
            color: "#1f77b4",
            dashed: false,
        });
        for (position, time, events) in self.events {
            let at = format!("at t = {time:.1} s");
            for (on, kind, color) in [
                (events.hit, "hit", "#d62728"),
                (events.leave, "leave", "#2ca02c"),
                (events.reversal, "reversal", "#9467bd"),
            ] {
                if on {
                    pic.marker(Marker {
                        position,
                        label: format!("{kind} point {at}"),
                        color,
                    });
                }
            }
        }
        pic.render()
    }
}

/// Checks the episode's length against [`MAX_TICKS_PER_EPISODE`] before anything runs.
pub fn check_ticks(time_limit: f64, tick_rate: f64) -> Result<u64> {
    let ticks = (time_limit * tick_rate).round();
    if ticks.is_nan() || ticks > MAX_TICKS_PER_EPISODE as f64 {
        bail!(
            "--time-limit {} s at --tick-rate {} Hz is {} ticks, more than the limit of \
             {MAX_TICKS_PER_EPISODE} ticks per episode",
            compact(time_limit),
            compact(tick_rate),
            compact(ticks)
        );
    }
    Ok(ticks as u64)
}

/// Creates the `--out` folder of `run`, refusing one that holds anything unless `force`
/// (as `sweep` refuses a folder of other results): a run never silently mixes its files
/// with someone else's. With `force`, a trajectory of the other format is removed, so the
/// folder holds one run; and the old `summary.json` is removed first, so that until the
/// new one is put in place, last, the folder does not look like a finished run.
fn prepare_out(out: &Path, force: bool, format: TrajectoryFormat) -> Result<()> {
    if out.exists() && !out.is_dir() {
        anyhow::bail!("--out {}: exists and is not a folder", out.display());
    }
    let occupied = std::fs::read_dir(out)
        .map(|mut d| d.next().is_some())
        .unwrap_or(false);
    if occupied && !force {
        anyhow::bail!(
            "--out {}: the folder is not empty; choose another, or pass --force to write over it",
            out.display()
        );
    }
    std::fs::create_dir_all(out)
        .with_context(|| format!("cannot create --out {}", out.display()))?;
    if occupied {
        for other in [TrajectoryFormat::Csv, TrajectoryFormat::Parquet] {
            if other != format {
                let _ = std::fs::remove_file(out.join(trajectory_file(other)));
            }
        }
        let _ = std::fs::remove_file(out.join("summary.json"));
    }
    Ok(())
}

/// The trajectory file of `run` in a format: `trajectory.csv` or `trajectory.parquet`.
pub(crate) fn trajectory_file(format: TrajectoryFormat) -> String {
    format!("trajectory.{}", format.extension())
}

/// The files of one episode in `out`, for `bugnav run` and `run --from`: the trajectory
/// (with the ray columns unless `--no-rays`), `replay.html`, `run.svg` and, if asked, the
/// GIF.
pub(crate) struct RunFiles<'a> {
    pub out: &'a Path,
    pub format: TrajectoryFormat,
    pub rays: bool,
    pub gif: Option<&'a Path>,
}

impl RunFiles<'_> {
    /// Refuses a GIF file name that does not end in `.gif`, before anything runs.
    pub fn check(&self) -> Result<()> {
        if let Some(path) = self.gif
            && !path
                .extension()
                .is_some_and(|e| e.eq_ignore_ascii_case("gif"))
        {
            bail!("--gif {}: the file name must end in .gif", path.display());
        }
        Ok(())
    }

    /// Runs the episode (`run` hands each sample and its readings to its observer) and
    /// writes its files as the samples come: the trajectory to disk, the picture's and
    /// the replay's data in memory; then the replay, the GIF and the picture, titled
    /// `title` of the result, and `summary.json`, `summary` of it. `angles` are the
    /// sensor's ray directions, `max_ticks` the episode's most ticks.
    #[allow(clippy::too_many_arguments)]
    pub fn write<T>(
        &self,
        map: &Map,
        angles: &[f64],
        tick_rate: f64,
        max_ticks: u64,
        run: impl FnOnce(&mut dyn FnMut(&Sample, &[Range])) -> T,
        title: impl FnOnce(&T) -> String,
        summary: impl FnOnce(&T) -> String,
    ) -> Result<T> {
        // The samples go to the picture and the replay as they come (`add`), which are
        // then drawn while the trajectory's last rows are written (`render`): one at a
        // time, so the cells never clash.
        let pic = RefCell::new(PictureData::new(max_ticks + 1));
        let replay = RefCell::new(Replay::new(
            angles,
            RobotParams::default().radius,
            tick_rate,
        ));
        let rays = if self.rays { angles.len() } else { 0 };
        let (res, drawn, written) = stream_trajectory_beside(
            &self.out.join(trajectory_file(self.format)),
            self.format,
            rays,
            run,
            |p, seen| {
                pic.borrow_mut().add(p);
                replay.borrow_mut().add(p, seen);
            },
            |res| -> Result<_> {
                let title = title(res);
                let summary = summary(res).into_bytes();
                let picture = pic.replace(PictureData::new(0));
                let mut replay = replay.borrow_mut();
                // Each file is written, synced and renamed into place as soon as it is
                // drawn, while the rest are drawn (and the trajectory's writer does the
                // same with its file): summary.json and run.svg each on a thread of its
                // own, the replay and the GIF here. summary.json is synced but put in
                // place last, after one sync of the folder has made the others' renames
                // durable: once it is there, so is everything.
                std::thread::scope(|scope| -> Result<_> {
                    let summary =
                        scope.spawn(|| write_synced(&self.out.join("summary.json"), &summary));
                    let svg = scope.spawn(|| -> Result<_> {
                        let svg = picture.render(map, &title);
                        Ok(write_synced(&self.out.join("run.svg"), svg.as_bytes())?.place()?)
                    });
                    let gif = match self.gif {
                        Some(path) => {
                            let bytes = replay.gif(map).with_context(|| {
                                format!("--gif {}: cannot encode the animation", path.display())
                            })?;
                            Some(write_synced(path, &bytes)?.place()?)
                        }
                        None => None,
                    };
                    let page = replay.render(map, &title);
                    let page = write_synced(&self.out.join("replay.html"), page.as_bytes())?;
                    let page = page.place()?;
                    let svg = svg.join().expect("drawing run.svg does not panic")?;
                    let summary = summary.join().expect("a sync does not panic")?;
                    Ok((summary, [Some(page), Some(svg), gif]))
                })
            },
        );
        let trajectory = written?;
        let (summary, placed) = drawn?;
        sync_folders(placed.into_iter().flatten().chain([trajectory]))?;
        summary.commit()?;
        Ok(res)
    }
}

/// Runs `bugnav run`.
pub fn run(args: &RunArgs) -> Result<()> {
    let format = TrajectoryFormat::from(args.trajectory_format);
    let files = RunFiles {
        out: &args.out,
        format,
        rays: !args.no_rays,
        gif: args.gif.as_deref(),
    };
    files.check()?;
    if let (Some(dir), Some(id)) = (&args.from, args.episode) {
        return crate::rerun::rerun(dir, id, &files, || {
            prepare_out(&args.out, args.force, format)
        });
    }
    let (Some(map_path), Some(algo)) = (&args.map, args.algo) else {
        anyhow::bail!("--map and --algo are required (or --from DIR --episode ID)");
    };
    let max_ticks = check_ticks(args.time_limit, args.tick_rate)?;
    // A setting the behaviour cannot sense changes nothing: say so, and carry on
    // (docs/as-run.md section 4.2).
    let levels = NoiseLevels {
        false_positive: args.false_positive,
        false_negative: args.false_negative,
        ..args.noise.unwrap_or_default()
    };
    for key in registry::ignored_noise(algo, &levels.named()) {
        let flag = match key {
            "false_positive" | "false_negative" => format!("--{}", key.replace('_', "-")),
            _ => format!("--noise {key}"),
        };
        eprintln!(
            "warning: {} ignores {flag} ({})",
            algo.name,
            registry::why_ignored(key)
        );
    }
    let sensor =
        registry::sensor_for(algo, args.sensor).map_err(|e| anyhow::anyhow!("--sensor: {e}"))?;
    let map = args.map_args.load(map_path)?;
    let world = World::new(map);
    let fn_model = match args.fn_model {
        FnModel::PerSegment => FalseNegativeModel::PerSegment,
        FnModel::PerTick => FalseNegativeModel::PerTick,
    };
    let spec = RunSpec {
        map: map_path.display().to_string(),
        world: &world,
        algo,
        sensor,
        seed: args.seed,
        time_limit: args.time_limit,
        goal_radius: args.goal_radius,
        tick_rate: args.tick_rate,
        levels,
        fn_model,
    };

    prepare_out(&args.out, args.force, format)?;
    let res = files.write(
        &world.map,
        &spec.ray_angles(),
        args.tick_rate,
        max_ticks,
        |observer| spec.run(false, observer),
        |res| spec.title(res),
        |res| spec.summary_json(res),
    )?;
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

#[cfg(test)]
mod tests {
    use super::*;
    use bugnav_sim::episode::EpisodeResult;
    use bugnav_study::output::{TRAJECTORY_HEADER, trajectory_line};

    /// The picture of a recorded run: the map, the true and estimated trajectories, and the
    /// hit, leave and reversal points (the tests compare it with the streamed one).
    fn picture(map: &Map, res: &EpisodeResult, title: &str) -> String {
        let mut data = PictureData::new(res.trajectory.len() as u64);
        for p in &res.trajectory {
            data.add(p);
        }
        data.render(map, title)
    }
    use bugnav_sim::episode::{run_episode, run_episode_with};
    use bugnav_sim::noise::NoiseModel;

    fn world(name: &str) -> World {
        let path = format!(
            "{}/../../examples/maps/{name}.toml",
            env!("CARGO_MANIFEST_DIR")
        );
        World::new(Map::load(path).unwrap())
    }

    /// The streamed rows and picture equal what the recorded trajectory gives, for every
    /// algorithm, with noise.
    #[test]
    fn streamed_trajectory_and_picture_equal_the_recorded_ones() {
        for map in ["mirrored_g", "reversal", "com_trap"] {
            let world = world(map);
            for a in registry::ALGORITHMS {
                let cfg = EpisodeConfig {
                    time_limit: 120.0,
                    noise: NoiseModel {
                        range_sigma: 0.01,
                        distance_sigma: 0.2,
                        ..NoiseModel::default()
                    },
                    noise_seed: 9,
                    ..EpisodeConfig::default()
                };
                let params = ControllerParams {
                    seed: 4,
                    recognition: RecognitionFailures {
                        false_positive: 0.002,
                        ..RecognitionFailures::default()
                    },
                    ..ControllerParams::default()
                };
                let recorded = run_episode(&world, a.build(&params).as_mut(), &cfg);
                let mut csv = TRAJECTORY_HEADER.as_bytes().to_vec();
                let mut pic = PictureData::new(1201);
                let streamed = run_episode_with(
                    &world,
                    a.build(&params).as_mut(),
                    &EpisodeConfig {
                        record_trajectory: false,
                        ..cfg
                    },
                    &mut |p| {
                        pic.add(p);
                        csv.extend_from_slice(trajectory_line(p).as_bytes());
                    },
                );
                assert_eq!(
                    String::from_utf8(csv).unwrap(),
                    bugnav_study::output::trajectory_csv(&recorded),
                    "{map} {}",
                    a.name
                );
                assert_eq!(
                    pic.render(&world.map, "t"),
                    picture(&world.map, &recorded, "t"),
                    "{map} {}",
                    a.name
                );
                assert_eq!(
                    EpisodeResult {
                        trajectory: recorded.trajectory.clone(),
                        ..streamed
                    },
                    recorded
                );
            }
        }
    }

    #[test]
    fn long_runs_are_drawn_from_at_most_the_point_limit() {
        let world = world("room_box");
        let cfg = EpisodeConfig {
            time_limit: 1.0,
            ..EpisodeConfig::default()
        };
        let wf = registry::find("wf").unwrap();
        let res = run_episode(
            &world,
            wf.build(&ControllerParams::default()).as_mut(),
            &cfg,
        );
        let n = 10 * MAX_PICTURE_POINTS + 7;
        let mut d = PictureData::new(n);
        for k in 0..n {
            let mut p = res.trajectory[0];
            p.pose.position.x = k as f64;
            d.add(&p);
        }
        assert_eq!(d.stride, 11);
        let svg = d.render(&world.map, "t");
        // The first and the last sample are drawn; at most the limit of points per track.
        let track = svg.lines().find(|l| l.contains("true trajectory")).unwrap();
        let points = track.matches(' ').count();
        assert!(points as u64 <= MAX_PICTURE_POINTS + 8, "{points}");
        let last = (n - 1) as f64;
        assert!(
            track.contains(&format!("{:.2},", (last + 0.5 + 5.0) * 40.0)),
            "last point"
        );
    }

    #[test]
    fn episode_length_is_checked_against_the_limit() {
        assert_eq!(check_ticks(300.0, 10.0).unwrap(), 3000);
        assert_eq!(check_ticks(1e6, 10.0).unwrap(), MAX_TICKS_PER_EPISODE);
        for (t, r) in [(1e9, 10.0), (300.0, 1e300), (1e6, 10.00001)] {
            let e = check_ticks(t, r).unwrap_err().to_string();
            assert!(
                e.contains("--time-limit") && e.contains("--tick-rate"),
                "{e}"
            );
            assert!(e.contains(&MAX_TICKS_PER_EPISODE.to_string()), "{e}");
        }
    }

    #[test]
    fn writing_over_a_run_first_takes_its_summary_away() {
        let dir = std::env::temp_dir().join(format!("bugnav-prepare-out-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        for name in [
            "summary.json",
            "trajectory.csv",
            "trajectory.parquet",
            "notes.txt",
        ] {
            std::fs::write(dir.join(name), name).unwrap();
        }
        let e = prepare_out(&dir, false, TrajectoryFormat::Csv).unwrap_err();
        assert!(e.to_string().contains("--force"), "{e}");
        assert!(
            dir.join("summary.json").exists(),
            "refused: nothing touched"
        );
        prepare_out(&dir, true, TrajectoryFormat::Csv).unwrap();
        // Until the new run puts its summary in place, last, the folder is not a finished
        // run; the other format's trajectory is gone, the rest waits to be written over.
        let mut left: Vec<_> = std::fs::read_dir(&dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().into_string().unwrap())
            .collect();
        left.sort();
        assert_eq!(left, ["notes.txt", "trajectory.csv"]);
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
