//! Records simulated episodes in the file layout of `bugnav_ffi::episodes`: each tick's
//! observation as the controller got it and the command, events and state label it
//! answered. Shared by tests/c_api.rs (which records at test time) and
//! examples/record.rs (which writes the firmware's fixture).

use bugnav_core::algorithms::common::FalseNegativeModel;
use bugnav_core::real::{from_f64, to_f64};
use bugnav_core::{Controller, Events, Observation, Range, Twist};
use bugnav_ffi::episodes::{MAGIC, VERSION};
use bugnav_ffi::{BUGNAV_FN_PER_SEGMENT, BUGNAV_FN_PER_TICK};
use bugnav_sim::episode::{EpisodeConfig, run_episode};
use bugnav_sim::noise::NoiseModel;
use bugnav_sim::registry::{BoxedController, ControllerParams, find};
use bugnav_sim::sensors::SensorConfig;
use bugnav_sim::{Map, World};

/// One episode to record.
#[derive(Clone, Copy, Debug)]
pub struct Spec {
    /// The registered behaviour.
    pub algorithm: &'static str,
    /// A map of examples/maps.
    pub map: &'static str,
    /// Its robot.
    pub sensor: SensorConfig,
    /// Its controller's parameters.
    pub params: ControllerParams,
    /// The episode's noise.
    pub noise: NoiseModel,
    /// Time limit, s.
    pub time_limit: f64,
}

const fn spec(algorithm: &'static str, map: &'static str, seed: u64) -> Spec {
    Spec {
        algorithm,
        map,
        sensor: SensorConfig::Wedge,
        params: ControllerParams {
            seed,
            recognition: bugnav_core::algorithms::common::RecognitionFailures::NONE,
            tick_rate: 10.0,
        },
        noise: NoiseModel {
            odometry: bugnav_sim::noise::OdometryNoise::AsCoded {
                sigma_per_tick: 0.0,
            },
            distance_sigma: 0.0,
            range_sigma: 0.0,
            range_dropout: 0.0,
        },
        time_limit: 60.0,
    }
}

const fn with_failures(
    mut s: Spec,
    false_positive: f64,
    false_negative: f64,
    model: FalseNegativeModel,
) -> Spec {
    s.params.recognition = bugnav_core::algorithms::common::RecognitionFailures {
        false_positive: from_f64(false_positive),
        false_negative: from_f64(false_negative),
        model,
    };
    s
}

const fn omni(mut s: Spec, rays: u16) -> Spec {
    s.sensor = SensorConfig::Omni { rays };
    s
}

/// The episodes the C test replays: RANSAC and recognition failures (alg2, alg1 at
/// 20 Hz with per-tick false negatives), the ring robot (tangentbug, randombug),
/// IBug's beacon under range and distance noise, Bug1 concluding that the target is
/// unreachable, and a few more bugs.
pub fn c_test_episodes() -> Vec<Spec> {
    let mut ibug = spec("ibug", "room_box.toml", 9);
    ibug.noise.distance_sigma = 0.05;
    ibug.noise.range_sigma = 0.02;
    let mut alg1 = with_failures(
        spec("alg1", "alternation.toml", 5),
        0.002,
        0.3,
        FalseNegativeModel::PerTick,
    );
    alg1.params.tick_rate = 20.0;
    vec![
        with_failures(
            spec("alg2", "reversal.toml", 11),
            0.005,
            0.1,
            FalseNegativeModel::PerSegment,
        ),
        alg1,
        omni(spec("tangentbug", "u_trap.toml", 3), 120),
        ibug,
        omni(spec("randombug", "com_trap.toml", 2), 60),
        spec("bug2", "spiral.toml", 4),
        spec("wedgebug", "one_wall.toml", 6),
        spec("sgba", "mirrored_g.toml", 8),
        {
            let mut bug1 = spec("bug1", "ring.toml", 10);
            bug1.time_limit = 200.0;
            bug1
        },
    ]
}

/// The firmware's fixture: short, so that the checked-in file stays small (RANSAC and
/// recognition failures on the paper's robot, TangentBug on a 36-ray ring).
pub fn firmware_episodes() -> Vec<Spec> {
    let mut alg2 = with_failures(
        spec("alg2", "reversal.toml", 11),
        0.005,
        0.1,
        FalseNegativeModel::PerSegment,
    );
    alg2.time_limit = 15.0;
    let mut tangentbug = omni(spec("tangentbug", "u_trap.toml", 3), 36);
    tangentbug.time_limit = 10.0;
    vec![alg2, tangentbug]
}

/// Wraps the simulator's controller and writes every tick it steps.
struct Recorder {
    inner: BoxedController,
    out: Vec<u8>,
    ticks: u32,
}

fn f64s(out: &mut Vec<u8>, xs: &[f64]) {
    for x in xs {
        out.extend(x.to_le_bytes());
    }
}

fn reading(r: &Range) -> f64 {
    match *r {
        Range::Hit(d) => {
            assert!(
                d.is_finite(),
                "a reading of {d} cannot cross the C interface"
            );
            to_f64(d)
        }
        Range::OutOfRange => f64::INFINITY,
    }
}

impl Controller for Recorder {
    fn step(&mut self, obs: &Observation) -> Twist {
        let o = &mut self.out;
        o.extend(obs.tick.to_le_bytes());
        f64s(
            o,
            &[
                obs.heading,
                obs.position.x,
                obs.position.y,
                obs.target.rel.x,
                obs.target.rel.y,
                obs.target.range,
                obs.target.bearing,
                obs.beacon.intensity,
                obs.beacon.bearing,
            ]
            .map(to_f64),
        );
        let scan: Vec<f64> = obs.scan.rays.iter().map(reading).collect();
        f64s(o, &scan);
        let ring: Vec<f64> = obs.ring.iter().map(reading).collect();
        f64s(o, &ring);
        let cmd = self.inner.step(obs);
        let label = self.inner.state_label();
        let o = &mut self.out;
        f64s(o, &[to_f64(cmd.v), to_f64(cmd.w)]);
        o.extend(
            bugnav_ffi::event_bits(self.inner.events(), self.inner.unreachable()).to_le_bytes(),
        );
        o.extend((label.len() as u32).to_le_bytes());
        o.extend(label.as_bytes());
        self.ticks += 1;
        cmd
    }
    fn state_label(&self) -> &'static str {
        self.inner.state_label()
    }
    fn events(&self) -> Events {
        self.inner.events()
    }
    fn unreachable(&self) -> bool {
        self.inner.unreachable()
    }
}

/// Runs `specs` in the simulator and returns the recorded-episodes file.
pub fn record(specs: &[Spec]) -> Vec<u8> {
    let maps = concat!(env!("CARGO_MANIFEST_DIR"), "/../../examples/maps/");
    let mut file = MAGIC.to_vec();
    file.extend(VERSION.to_le_bytes());
    file.extend((specs.len() as u32).to_le_bytes());
    for s in specs {
        let world = World::new(Map::load(format!("{maps}{}", s.map)).expect("example map"));
        let info = find(s.algorithm).expect("a registered behaviour");
        let mut rec = Recorder {
            inner: info.build(&s.params),
            out: Vec::new(),
            ticks: 0,
        };
        let cfg = EpisodeConfig {
            tick_rate: s.params.tick_rate,
            time_limit: s.time_limit,
            record_trajectory: false,
            noise: s.noise,
            noise_seed: s.params.seed,
            sensor: s.sensor,
            ..EpisodeConfig::default()
        };
        run_episode(&world, &mut rec, &cfg);
        // The parameters as the controller got them: recognition per tick.
        let p = s.params.build_params();
        file.extend((s.algorithm.len() as u32).to_le_bytes());
        file.extend(s.algorithm.as_bytes());
        file.extend(p.seed.to_le_bytes());
        f64s(
            &mut file,
            &[
                to_f64(p.tick_rate),
                to_f64(p.recognition.false_positive),
                to_f64(p.recognition.false_negative),
            ],
        );
        file.extend(
            match p.recognition.model {
                FalseNegativeModel::PerSegment => BUGNAV_FN_PER_SEGMENT,
                FalseNegativeModel::PerTick => BUGNAV_FN_PER_TICK,
            }
            .to_le_bytes(),
        );
        let rays = match s.sensor {
            SensorConfig::Wedge => 0u32,
            SensorConfig::Omni { rays } => u32::from(rays),
        };
        file.extend(rays.to_le_bytes());
        file.extend(rec.ticks.to_le_bytes());
        file.extend(rec.out);
    }
    file
}
