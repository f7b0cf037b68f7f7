//! The registry's table of which noise inputs each behaviour reads
//! (`AlgorithmInfo::senses`, docs/as-run.md section 4.2) is checked against runs: for
//! every behaviour and every noise setting, the same episodes are run with and without
//! that setting. A setting of an input marked ignored must leave every trajectory
//! exactly as it is; for an input marked read, at least one episode of one of its
//! settings must change. A wrong line in the table, either way, fails here.
//!
//! Per input, not per setting: WF reads odometry only while it first turns towards the
//! target, and the velocity model's noise during that turn is too small to change it.

use bugnav_core::algorithms::common::{FalseNegativeModel, RecognitionFailures};
use bugnav_env::generator::{GeneratorParams, generate};
use bugnav_sim::episode::{EpisodeConfig, run_episode};
use bugnav_sim::registry::{
    ALGORITHMS, AlgorithmInfo, ControllerParams, NOISE_SETTINGS, NoiseInput,
};
use bugnav_sim::{Map, World};
use bugnav_study::study::{AXES, NoiseLevels};

/// A strong level of each setting (so that a read setting shows within a few episodes).
fn strong(key: &str) -> f64 {
    match key {
        "odometry_sigma" => 0.1,
        "velocity_sigma" => 0.2,
        "heading_rate_sigma" => 0.2,
        "false_positive" => 0.01,
        "false_negative" => 1.0,
        "distance_sigma" => 5.0,
        "range_sigma" => 0.05,
        "range_dropout" => 0.2,
        other => panic!("no test level for noise setting '{other}'"),
    }
}

/// A few generated environments, and the example map whose loop makes Alg1/Alg2 meet a
/// stored hit point (so that false negatives have something to miss).
fn worlds() -> Vec<World> {
    let mut w: Vec<World> = (1..=4)
        .map(|seed| World::new(generate(&GeneratorParams::default(), seed).unwrap()))
        .collect();
    for name in ["reversal", "com_trap", "one_wall", "mirrored_g"] {
        w.push(World::new(
            Map::load(format!(
                "{}/../../examples/maps/{name}.toml",
                env!("CARGO_MANIFEST_DIR")
            ))
            .unwrap(),
        ));
    }
    w
}

/// What the robot did, tick by tick: poses, commands, states, events. (Not what it
/// sensed: the recorded range is the noisy reading even for a behaviour that ignores it.)
type Behaviour = Vec<(f64, f64, f64, f64, f64, &'static str, bool, bool, bool)>;

fn behaviour(world: &World, algo: &AlgorithmInfo, levels: &NoiseLevels) -> Behaviour {
    let mut c = algo.build(&ControllerParams {
        seed: 42,
        recognition: RecognitionFailures {
            false_positive: levels.false_positive,
            false_negative: levels.false_negative,
            model: FalseNegativeModel::PerSegment,
        },
        ..ControllerParams::default()
    });
    let cfg = EpisodeConfig {
        time_limit: 200.0,
        noise: levels.model(),
        noise_seed: 5,
        // Each behaviour on its own robot (the ring's bugs see nothing on the wedge's).
        sensor: algo.robot.default_sensor(),
        ..EpisodeConfig::default()
    };
    run_episode(world, c.as_mut(), &cfg)
        .trajectory
        .iter()
        .map(|s| {
            (
                s.pose.position.x,
                s.pose.position.y,
                s.pose.heading,
                s.cmd.v,
                s.cmd.w,
                s.state,
                s.events.hit,
                s.events.leave,
                s.events.reversal,
            )
        })
        .collect()
}

#[test]
fn every_setting_of_the_studies_is_in_the_registry_s_table() {
    let keys: Vec<&str> = NOISE_SETTINGS.iter().map(|s| s.key).collect();
    assert_eq!(
        keys, AXES,
        "the registry's NOISE_SETTINGS and the study's AXES"
    );
}

#[test]
fn the_registry_s_senses_table_matches_what_the_runs_show() {
    let worlds = worlds();
    let mut wrong = Vec::new();
    for algo in ALGORITHMS {
        let clean: Vec<Behaviour> = worlds
            .iter()
            .map(|w| behaviour(w, algo, &NoiseLevels::default()))
            .collect();
        for input in NoiseInput::ALL {
            let mut differing = 0;
            for setting in NOISE_SETTINGS.iter().filter(|s| s.input == input) {
                let mut values = [0.0; 8];
                values[AXES.iter().position(|k| *k == setting.key).unwrap()] = strong(setting.key);
                let levels = NoiseLevels::from_values(values);
                let d = worlds
                    .iter()
                    .zip(&clean)
                    .filter(|(w, c)| behaviour(w, algo, &levels) != **c)
                    .count();
                println!(
                    "{:<5} {:<19} = {:<5}: {d} of {} episodes differ",
                    algo.name,
                    setting.key,
                    strong(setting.key),
                    worlds.len()
                );
                differing += d;
            }
            let read = algo.senses.contains(&input);
            if read && differing == 0 {
                wrong.push(format!(
                    "{} is marked as reading {input:?}, but none of its settings changed any of {} episodes",
                    algo.name,
                    worlds.len()
                ));
            }
            if !read && differing > 0 {
                wrong.push(format!(
                    "{} is marked as ignoring {input:?}, but its settings changed {differing} episodes",
                    algo.name
                ));
            }
        }
    }
    assert!(wrong.is_empty(), "{}", wrong.join("\n"));
}
