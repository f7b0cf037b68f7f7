//! The physics does not depend on the tick rate (docs/as-run.md section 4.1): the
//! odometry step, the as-coded odometry noise and the per-tick failure rates are stated
//! for the authors' 10 Hz and converted, so that a run at 5 or 20 Hz drives, drifts and
//! fails as a run at 10 Hz does. (At 10 Hz the conversions are the identity; the pinned
//! hashes of `bugnav-cli/tests/pinned_outputs.rs` hold that.)

use bugnav_core::Twist;
use bugnav_core::algorithms::common::{FalseNegativeModel, Recognition, RecognitionFailures};
use bugnav_core::geometry::double::Vec2;
use bugnav_sim::episode::{EpisodeConfig, EpisodeResult, Outcome, run_episode};
use bugnav_sim::noise::{NoiseModel, NoiseStreams, OdometryNoise};
use bugnav_sim::odometry::{AS_RUN_STEP_PER_UNIT, DeadReckoning};
use bugnav_sim::registry::{ControllerParams, find};
use bugnav_sim::{Map, World};

const RATES: [f64; 3] = [5.0, 10.0, 20.0];

fn room_box() -> World {
    World::new(
        Map::load(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../../examples/maps/room_box.toml"
        ))
        .unwrap(),
    )
}

fn run_at(world: &World, algo: &str, tick_rate: f64) -> EpisodeResult {
    let mut c = find(algo).unwrap().build(&ControllerParams {
        seed: 42,
        tick_rate,
        ..ControllerParams::default()
    });
    run_episode(
        world,
        c.as_mut(),
        &EpisodeConfig {
            tick_rate,
            ..EpisodeConfig::default()
        },
    )
}

#[test]
fn alg2_reaches_the_goal_in_room_box_at_5_10_and_20_hz_in_about_the_same_time() {
    let w = room_box();
    let at10 = run_at(&w, "alg2", 10.0);
    assert_eq!(at10.outcome, Outcome::ReachedGoal, "{}", at10.reason);
    for rate in RATES {
        let res = run_at(&w, "alg2", rate);
        assert_eq!(
            res.outcome,
            Outcome::ReachedGoal,
            "{rate} Hz: {}",
            res.reason
        );
        // The same manoeuvres, sampled more or less finely: within 5 % of the 10 Hz time
        // (before the fix, 20 Hz timed out with 44 leaves).
        assert!(
            (res.time - at10.time).abs() < 0.05 * at10.time,
            "{rate} Hz: {} s against {} s at 10 Hz",
            res.time,
            at10.time
        );
        assert_eq!(
            (res.hits, res.leaves),
            (at10.hits, at10.leaves),
            "{rate} Hz"
        );
    }
}

#[test]
fn every_bug_reaches_the_goal_in_room_box_at_5_10_and_20_hz() {
    let w = room_box();
    for algo in ["com", "com1", "bug2", "alg1", "alg2"] {
        for rate in RATES {
            let res = run_at(&w, algo, rate);
            assert_eq!(
                res.outcome,
                Outcome::ReachedGoal,
                "{algo} at {rate} Hz: {}",
                res.reason
            );
        }
    }
}

/// Mean and (unbiased) variance.
fn mean_var(xs: &[f64]) -> (f64, f64) {
    let n = xs.len() as f64;
    let m = xs.iter().sum::<f64>() / n;
    (
        m,
        xs.iter().map(|x| (x - m) * (x - m)).sum::<f64>() / (n - 1.0),
    )
}

#[test]
fn as_coded_odometry_noise_has_the_same_error_variance_per_metre_at_5_10_and_20_hz() {
    // Drive straight at v = 1 for 10 s: 3.5 m of estimated distance at any rate. The
    // error is a random walk: at 10 Hz, 100 ticks of sigma = 0.1 give a variance of
    // 100 x 0.01 = 1.0 m^2 over the 3.5 m, i.e. 0.2857 m^2 per metre.
    let sigma = 0.1;
    let runs = 4000u64;
    let expected_per_metre = 100.0 * sigma * sigma / 3.5;
    let model = NoiseModel {
        odometry: OdometryNoise::AsCoded {
            sigma_per_tick: sigma,
        },
        ..NoiseModel::default()
    };
    for rate in RATES {
        let dt = 1.0 / rate;
        let ticks = (10.0 * rate) as usize;
        let finals: Vec<f64> = (0..runs)
            .map(|k| {
                let mut noise = NoiseStreams::new(model, 1000 * rate as u64 + k);
                let mut odo = DeadReckoning {
                    position: Vec2::ZERO,
                    step_per_unit: bugnav_sim::noise::step_per_tick(AS_RUN_STEP_PER_UNIT, rate),
                };
                for _ in 0..ticks {
                    odo.update(Twist::new(1.0, 0.0), 0.0, &mut noise, dt);
                }
                odo.position.x
            })
            .collect();
        let (mean, var) = mean_var(&finals);
        // The sample variance of 4000 normal draws has a relative sd of sqrt(2 / 3999) =
        // 2.2 %; 5 sd is 11 %. Without the conversion 20 Hz would show twice the
        // variance (+100 %) and 5 Hz half of it.
        let per_metre = var / 3.5;
        assert!(
            (per_metre / expected_per_metre - 1.0).abs() < 0.11,
            "{rate} Hz: variance per metre {per_metre}, expected {expected_per_metre}"
        );
        // The mean: 3.5 m at any rate (sd of the mean sqrt(1.0 / 4000) = 0.016 m).
        assert!((mean - 3.5).abs() < 0.08, "{rate} Hz: mean {mean}");
    }
}

#[test]
fn false_positives_keep_their_rate_per_second_at_5_10_and_20_hz() {
    // 0.0025 per 0.1 s tick: 7.5 expected events in 300 s of wall following.
    let runs = 400u64;
    let mut per_run = Vec::new();
    for rate in RATES {
        let params = ControllerParams {
            recognition: RecognitionFailures {
                false_positive: 0.0025,
                ..RecognitionFailures::NONE
            },
            tick_rate: rate,
            ..ControllerParams::default()
        };
        let failures = params.recognition_per_tick();
        let ticks = (300.0 * rate) as u32;
        let mut events = 0u32;
        for k in 0..runs {
            let mut r = Recognition::new(failures, 7 * k + rate as u64);
            events += (0..ticks)
                .map(|_| u32::from(r.while_following(false)))
                .sum::<u32>();
        }
        per_run.push(events as f64 / runs as f64);
    }
    // Poisson: the sd of the mean of 400 runs of 7.5 is 0.137; 4 sd is 0.55. Without the
    // conversion 20 Hz would show 15 and 5 Hz 3.75.
    for (rate, m) in RATES.iter().zip(&per_run) {
        assert!((m - 7.5).abs() < 0.55, "{rate} Hz: {m} events per 300 s");
    }
}

#[test]
fn recognition_conversions_are_the_identity_at_10_hz_and_keep_per_segment_false_negatives() {
    for model in [FalseNegativeModel::PerSegment, FalseNegativeModel::PerTick] {
        let p = ControllerParams {
            recognition: RecognitionFailures {
                false_positive: 0.0007,
                false_negative: 0.3,
                model,
            },
            ..ControllerParams::default()
        };
        assert_eq!(p.recognition_per_tick(), p.recognition);
        let at20 = ControllerParams {
            tick_rate: 20.0,
            ..p
        }
        .recognition_per_tick();
        match model {
            FalseNegativeModel::PerSegment => assert_eq!(at20.false_negative, 0.3),
            // Missing for a whole 0.1 s: 0.3 at 10 Hz, p^2 at 20 Hz.
            FalseNegativeModel::PerTick => {
                assert!((at20.false_negative * at20.false_negative - 0.3).abs() < 1e-12)
            }
        }
    }
}
