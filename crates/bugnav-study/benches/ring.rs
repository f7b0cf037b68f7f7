//! `cargo bench -p bugnav-study --bench ring`: the omnidirectional sensor's speed.
//!
//! - one 120-ray scan (`RingSensors::scan`: grid query, angular culling, exact casts) from
//!   random free poses in the paper's generated environments (seeds 0-19), and the
//!   brute-force reference for scale;
//! - simulated ticks per second of whole episodes (300 s at most) of the omnidirectional
//!   bugs in generated environment 3, trajectory recording off.
//!
//! Plain `std::time::Instant` timing, best of several repetitions, one thread. No
//! assertions: the figures go in the README.
//!
//! With `--scans-once` it casts the scans once each and stops, untimed: the run that
//! `bench/ring_instructions.sh` counts instructions of under callgrind.

mod common;

use std::time::Duration;

use common::best_time;

use bugnav_core::rng::Pcg32;
use bugnav_env::generator::{GeneratorParams, generate};
use bugnav_sim::World;
use bugnav_sim::episode::{EpisodeConfig, run_episode};
use bugnav_sim::geometry::Vec2;
use bugnav_sim::registry::{self, ControllerParams};
use bugnav_sim::robot::Pose;
use bugnav_sim::sensors::{RingSensors, SensorConfig};
use bugnav_sim::world::QueryScratch;

fn main() {
    let budget = Duration::from_secs(2);
    let mut worlds = Vec::new();
    let mut poses = Vec::new();
    let mut rng = Pcg32::new(7);
    for seed in 0..20u64 {
        let world = World::new(generate(&GeneratorParams::default(), seed).expect("map"));
        let (lo, hi) = (world.map.arena.min, world.map.arena.max);
        let mut n = 0;
        while n < 500 {
            let p = Vec2::new(
                lo[0] + (hi[0] - lo[0]) * rng.next_f64(),
                lo[1] + (hi[1] - lo[1]) * rng.next_f64(),
            );
            if world.clearance(p) > 0.1 && !world.inside_wall(p) {
                poses.push((
                    worlds.len(),
                    Pose {
                        position: p,
                        heading: -std::f64::consts::PI + std::f64::consts::TAU * rng.next_f64(),
                    },
                ));
                n += 1;
            }
        }
        worlds.push(world);
    }
    let mut ring = RingSensors::new(120, 0.085);
    let mut scratch = QueryScratch::default();
    let mut out = Vec::new();
    if std::env::args().any(|a| a == "--scans-once") {
        for (w, pose) in &poses {
            ring.scan(&worlds[*w], pose, &mut scratch, &mut out);
        }
        println!("{} scans", poses.len());
        return;
    }
    let t = best_time(budget, || {
        for (w, pose) in &poses {
            ring.scan(&worlds[*w], pose, &mut scratch, &mut out);
        }
    });
    println!(
        "120-ray scan, generated maps 0-19: {:.2} us per scan ({} poses)",
        t / poses.len() as f64 * 1e6,
        poses.len()
    );
    if let Some(avx) = bugnav_sim::batch::Kernel::avx() {
        let mut ring = RingSensors::new(120, 0.085).with_kernel(avx);
        let t = best_time(budget, || {
            for (w, pose) in &poses {
                ring.scan(&worlds[*w], pose, &mut scratch, &mut out);
            }
        });
        println!(
            "120-ray scan with the AVX kernel (not the ring's default): {:.2} us per scan",
            t / poses.len() as f64 * 1e6
        );
    }
    let t = best_time(budget, || {
        for (w, pose) in poses.iter().take(1000) {
            ring.scan_brute(&worlds[*w], pose, &mut out);
        }
    });
    println!(
        "120-ray scan, brute force (every ray x every wall): {:.2} us per scan",
        t / 1000.0 * 1e6
    );

    let world = &worlds[3];
    for name in ["tangentbug", "insertbug", "visbug21", "randombug"] {
        let a = registry::find(name).unwrap();
        let cfg = EpisodeConfig {
            sensor: SensorConfig::OMNI,
            record_trajectory: false,
            ..EpisodeConfig::default()
        };
        let mut ticks = 0;
        let t = best_time(budget, || {
            let mut c = a.build(&ControllerParams::default());
            ticks = run_episode(world, c.as_mut(), &cfg).ticks;
        });
        println!(
            "{name} (omni:120), generated map 3: {ticks} ticks, {:.0} simulated ticks/s",
            ticks as f64 / t
        );
    }
}
