//! bugnav in the browser (docs/web.md): the simulator, the noise models and every
//! behaviour, compiled to `wasm32-unknown-unknown`, behind six C functions that pass
//! JSON text through the module's memory. No bindings generator: the page's script
//! (inline in `web/index.html`) writes a request with [`bugnav_alloc`], calls
//! [`bugnav_run`] (or [`bugnav_algorithms`]), reads the answer at [`bugnav_out_ptr`] /
//! [`bugnav_out_len`], and frees the request with [`bugnav_free`].
//!
//! An episode here is `bugnav run`'s episode: the same seeds (the controller's and the
//! noise's derived from the run's seed as the command derives them), the same
//! configuration, the same code, so the same trajectory bit for bit. It runs to its end
//! in one call (a few milliseconds); the page then plays it back.

use std::cell::RefCell;

use bugnav_core::algorithms::common::{FalseNegativeModel, RecognitionFailures};
use bugnav_sim::episode::{EpisodeConfig, run_episode_seen};
use bugnav_sim::map::Wall;
use bugnav_sim::noise::{NoiseModel, OdometryNoise};
use bugnav_sim::registry::{self, ControllerParams};
use bugnav_sim::seeds::{Fnv1a, Purpose, derive};
use bugnav_sim::sensors::SensorConfig;
use bugnav_sim::{Map, World};
use bugnav_viz::replay::Replay;
use serde::Deserialize;

thread_local! {
    static OUT: RefCell<Vec<u8>> = const { RefCell::new(Vec::new()) };
}

/// What the page asks for: a map and one robot's episode.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Request {
    /// A map in bugnav's TOML format, or
    #[serde(default)]
    pub map: Option<String>,
    /// the generated environment of this seed.
    #[serde(default)]
    pub generated: Option<u64>,
    /// Walls drawn on top, as segments `[x1, y1, x2, y2]`, m.
    #[serde(default)]
    pub walls: Vec<[f64; 4]>,
    /// Start `[x, y, heading]`, overriding the map's.
    #[serde(default)]
    pub start: Option<[f64; 3]>,
    /// Target `[x, y]`, overriding the map's.
    #[serde(default)]
    pub target: Option<[f64; 2]>,
    /// The behaviour, by its registry name.
    pub algorithm: String,
    /// The run's seed (`bugnav run --seed`).
    #[serde(default)]
    pub seed: u64,
    /// `wedge`, `omni` or `omni:N`; default: the behaviour's own robot.
    #[serde(default)]
    pub sensor: Option<String>,
    /// Odometry drift, as coded (m per 0.1 s tick).
    #[serde(default)]
    pub odometry_sigma: f64,
    /// Distance-to-target noise, m.
    #[serde(default)]
    pub distance_sigma: f64,
    /// Hit-point recognition: false positives, per wall-following tick.
    #[serde(default)]
    pub false_positive: f64,
    /// Hit-point recognition: false negatives, per segment.
    #[serde(default)]
    pub false_negative: f64,
    /// Simulated seconds.
    #[serde(default = "default_time_limit")]
    pub time_limit: f64,
}

fn default_time_limit() -> f64 {
    300.0
}

/// The map of a request: its file or generated map, with the drawn walls and the moved
/// start and target.
pub fn request_map(r: &Request) -> Result<Map, String> {
    let mut map = match (&r.map, r.generated) {
        (Some(text), _) => Map::from_toml(text, "map").map_err(|e| e.to_string())?,
        (None, Some(seed)) => bugnav_env::generator::generate(
            &bugnav_env::generator::GeneratorParams::default(),
            seed,
        )
        .map_err(|e| e.to_string())?,
        (None, None) => return Err("a map or a generated seed is needed".into()),
    };
    map.walls.extend(r.walls.iter().map(|w| Wall::Segment {
        from: [w[0], w[1]],
        to: [w[2], w[3]],
    }));
    if let Some([x, y, h]) = r.start {
        map.start.position = [x, y];
        map.start.heading = h;
    }
    if let Some(t) = r.target {
        map.target.position = t;
    }
    Ok(map)
}

/// Runs the request's episode; the answer is the replay's JSON object with the run's
/// outcome, ticks and event counts added (`"summary"`), and the map's SVG (`"svg"`).
pub fn run(r: &Request) -> Result<String, String> {
    let algo = registry::find(&r.algorithm).map_err(|e| e.to_string())?;
    let asked = r
        .sensor
        .as_deref()
        .map(SensorConfig::parse)
        .transpose()
        .map_err(|e| e.to_string())?;
    let sensor = registry::sensor_for(algo, asked).map_err(|e| e.to_string())?;
    if !(r.time_limit.is_finite() && r.time_limit > 0.0 && r.time_limit <= 36_000.0) {
        return Err(format!(
            "time_limit: {} is not in (0, 36000] s",
            r.time_limit
        ));
    }
    for (key, v, most) in [
        ("odometry_sigma", r.odometry_sigma, f64::INFINITY),
        ("distance_sigma", r.distance_sigma, f64::INFINITY),
        ("false_positive", r.false_positive, 1.0),
        ("false_negative", r.false_negative, 1.0),
    ] {
        if !(v.is_finite() && (0.0..=most).contains(&v)) {
            return Err(format!("{key}: {v} is not in [0, {most}]"));
        }
    }
    let map = request_map(r)?;
    let world = World::new(map);
    let cfg = EpisodeConfig {
        sensor,
        time_limit: r.time_limit,
        noise: NoiseModel {
            odometry: OdometryNoise::AsCoded {
                sigma_per_tick: r.odometry_sigma,
            },
            distance_sigma: r.distance_sigma,
            ..NoiseModel::default()
        },
        // As `bugnav run` derives them (its RunSpec).
        noise_seed: derive(r.seed, Purpose::Noise, &[]),
        record_trajectory: false,
        ..EpisodeConfig::default()
    };
    let mut controller = algo.build(&ControllerParams {
        seed: derive(r.seed, Purpose::Controller, &[]),
        recognition: RecognitionFailures {
            false_positive: bugnav_core::real::from_f64(r.false_positive),
            false_negative: bugnav_core::real::from_f64(r.false_negative),
            model: FalseNegativeModel::PerSegment,
        },
        tick_rate: cfg.tick_rate,
    });
    let angles = sensor.ray_angles();
    let mut replay = Replay::new(&angles, cfg.robot.radius, cfg.tick_rate);
    // FNV-1a of every sample's true pose, as bits: the page's check that this episode
    // is the command's, tick for tick (docs/web.md).
    let mut hash = Fnv1a::default();
    let res = run_episode_seen(&world, controller.as_mut(), &cfg, &mut |s, seen| {
        for v in [s.pose.position.x, s.pose.position.y, s.pose.heading] {
            hash.add_f64(v);
        }
        replay.add(s, seen)
    });
    let data = replay.data_json(&world.map, &r.algorithm);
    let summary = serde_json::json!({
        "algorithm": algo.name,
        "sensor": sensor.to_string(),
        "outcome": res.outcome.as_str(),
        "ticks": res.ticks,
        "time_s": res.time,
        "path_length_m": res.path_length,
        "hits": res.hits,
        "leaves": res.leaves,
        "reversals": res.reversals,
        "pose_hash": format!("{:016x}", hash.0),
    });
    let svg = bugnav_viz::Picture::new(&world.map, &world.map.name).render();
    Ok(format!(
        "{},\"summary\":{summary},\"svg\":{}}}",
        &data[..data.len() - 1],
        serde_json::Value::String(svg)
    ))
}

/// The registry as JSON: `[{"name", "summary", "sensor"}, ...]`.
pub fn algorithms() -> String {
    let list: Vec<serde_json::Value> = registry::ALGORITHMS
        .iter()
        .map(|a| {
            serde_json::json!({
                "name": a.name,
                "summary": a.summary,
                "sensor": a.robot.default_sensor().to_string(),
            })
        })
        .collect();
    serde_json::Value::Array(list).to_string()
}

fn answer(text: &str) {
    OUT.with(|o| {
        let mut o = o.borrow_mut();
        o.clear();
        o.extend_from_slice(text.as_bytes());
    });
}

/// Room for a request of `len` bytes in the module's memory (free it with
/// [`bugnav_free`]).
#[unsafe(no_mangle)]
pub extern "C" fn bugnav_alloc(len: usize) -> *mut u8 {
    let mut v = Vec::<u8>::with_capacity(len);
    let p = v.as_mut_ptr();
    std::mem::forget(v);
    p
}

/// Frees what [`bugnav_alloc`] gave.
///
/// # Safety
/// `ptr` and `len` must be those of one [`bugnav_alloc`] call, freed once.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn bugnav_free(ptr: *mut u8, len: usize) {
    drop(unsafe { Vec::from_raw_parts(ptr, 0, len) });
}

/// Runs the request (JSON of [`Request`]) at `ptr`, `len`: 0 and the answer of [`run`],
/// or 1 and the error's message, at [`bugnav_out_ptr`].
///
/// # Safety
/// `ptr` must point at `len` readable bytes.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn bugnav_run(ptr: *const u8, len: usize) -> u32 {
    let bytes = unsafe { std::slice::from_raw_parts(ptr, len) };
    let result = std::str::from_utf8(bytes)
        .map_err(|e| e.to_string())
        .and_then(|t| serde_json::from_str::<Request>(t).map_err(|e| format!("request: {e}")))
        .and_then(|r| run(&r));
    match result {
        Ok(text) => {
            answer(&text);
            0
        }
        Err(e) => {
            answer(&e);
            1
        }
    }
}

/// Puts [`algorithms`] at [`bugnav_out_ptr`].
#[unsafe(no_mangle)]
pub extern "C" fn bugnav_algorithms() -> u32 {
    answer(&algorithms());
    0
}

/// Where the last answer starts.
#[unsafe(no_mangle)]
pub extern "C" fn bugnav_out_ptr() -> *const u8 {
    OUT.with(|o| o.borrow().as_ptr())
}

/// How long the last answer is, bytes.
#[unsafe(no_mangle)]
pub extern "C" fn bugnav_out_len() -> usize {
    OUT.with(|o| o.borrow().len())
}
