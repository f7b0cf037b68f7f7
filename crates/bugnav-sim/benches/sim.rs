//! `cargo bench -p bugnav-sim`: prints the simulator's speed figures.
//!
//! - ray casts per second: single 2 m rays from random free poses in the mirrored-G map,
//!   through the grid (`World::cast_ray`) and for full 24-ray scans (`RangeSensors::scan`);
//! - simulated ticks per second: whole episodes (at most 300 s) of each behaviour in the G map
//!   (sensing, controller, collision-checked motion, odometry), trajectory recording off
//!   and on.
//!
//! Plain `std::time::Instant` timing, best of several repetitions, one thread. No
//! assertions: the figures go in the README.

use std::hint::black_box;
use std::time::{Duration, Instant};

use bugnav_core::rng::Pcg32;
use bugnav_sim::episode::{EpisodeConfig, run_episode};
use bugnav_sim::geometry::{Ray, Vec2};
use bugnav_sim::robot::Pose;
use bugnav_sim::sensors::RangeSensors;
use bugnav_sim::world::QueryScratch;
use bugnav_sim::{Map, World, registry};

/// Runs `f` (which does `n` units of work) repeatedly for about `budget`; returns the
/// best rate in units per second.
fn best_rate(n: u64, budget: Duration, mut f: impl FnMut()) -> f64 {
    let start = Instant::now();
    let mut best = f64::INFINITY;
    while start.elapsed() < budget {
        let t = Instant::now();
        f();
        best = best.min(t.elapsed().as_secs_f64());
    }
    n as f64 / best
}

fn main() {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../examples/maps/mirrored_g.toml"
    );
    let world = World::new(Map::load(path).expect("G map"));
    let budget = Duration::from_secs(2);

    // Random free poses.
    let mut rng = Pcg32::new(1);
    let mut poses = Vec::new();
    while poses.len() < 10_000 {
        let p = Vec2::new(-6.8 + 13.6 * rng.next_f64(), -6.8 + 13.6 * rng.next_f64());
        if world.clearance(p) > 0.1 && !world.inside_wall(p) {
            poses.push(Pose {
                position: p,
                heading: -std::f64::consts::PI + std::f64::consts::TAU * rng.next_f64(),
            });
        }
    }
    let mut scratch = QueryScratch::default();
    let rays = best_rate(poses.len() as u64, budget, || {
        for pose in &poses {
            let ray = Ray {
                origin: pose.position,
                dir: Vec2::from_angle(pose.heading),
            };
            black_box(world.cast_ray(&ray, 2.0, &mut scratch));
        }
    });
    let sensors = RangeSensors::footbot(0.085);
    let scans = best_rate(poses.len() as u64, budget, || {
        for pose in &poses {
            black_box(sensors.scan(&world, pose, &mut scratch));
        }
    });
    println!(
        "machine: {} logical CPUs; one thread",
        std::thread::available_parallelism().map_or(0, |n| n.get())
    );
    println!(
        "ray casts (single 2 m rays, grid):      {:>12.0} rays/s",
        rays
    );
    println!(
        "scans (24 rays, one grid query):        {:>12.0} scans/s = {:.0} rays/s",
        scans,
        scans * 24.0
    );

    for algo in registry::ALGORITHMS {
        for record in [false, true] {
            let cfg = EpisodeConfig {
                record_trajectory: record,
                ..EpisodeConfig::default()
            };
            let mut ticks = 0;
            let rate = best_rate(1, budget, || {
                let mut c = algo.build(&registry::ControllerParams {
                    seed: 7,
                    ..Default::default()
                });
                ticks = run_episode(&world, c.as_mut(), &cfg).ticks;
            });
            println!(
                "{:<5} episode in the G map ({:>4} ticks{}): {:>7.3} ms = {:>8.0} simulated ticks/s",
                algo.name,
                ticks,
                if record { ", recorded" } else { "          " },
                1e3 / rate,
                rate * ticks as f64
            );
        }
    }
}
