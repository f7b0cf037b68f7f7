//! `cargo bench -p bugnav-study --bench ticks`: simulated ticks per second of whole
//! episodes, and the fixed runs that `bench/instructions.sh` counts instructions of.
//!
//! - the wall follower (`wf`) alone, 300 s episodes, trajectory recording off: in the
//!   mirrored G, and in the paper's generated environments 0-19; then every behaviour, each
//!   on its own robot, in generated environments 0-4. Plain `std::time::Instant` timing,
//!   best of several repetitions, one thread; no assertions: the figures go in the README.
//! - `--sim-once G|generated` runs those wf episodes once each, untimed, inside
//!   `sim_g` / `sim_generated` (never inlined), and prints the ticks: callgrind counts the
//!   instructions of that function, and of the controller's `step` inside it, so the
//!   simulation's share per tick is the difference.
//! - `--run-once NAME` runs one behaviour's episodes of `--steps`, untimed and uncounted
//!   (for profiling it under callgrind).
//! - `--steps [NAME...]` runs every behaviour (or those named) in the G and in generated
//!   environments 0-4, and
//!   around each controller step asks callgrind (by its client requests, which are no-ops
//!   outside valgrind) to zero its counters before and to dump them after, named after the
//!   behaviour: one count per step, so the script can give each behaviour's mean, p99 and
//!   worst step.

mod common;

use std::hint::black_box;
use std::time::Duration;

use common::best_time;

use bugnav_core::{Controller, Events, Observation, Twist};
use bugnav_env::generator::{GeneratorParams, generate};
use bugnav_sim::episode::{EpisodeConfig, run_episode};
use bugnav_sim::registry::{self, AlgorithmInfo, ControllerParams};
use bugnav_sim::{Map, World};

fn mirrored_g() -> World {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../examples/maps/mirrored_g.toml"
    );
    World::new(Map::load(path).expect("the G map"))
}

fn generated(seeds: std::ops::Range<u64>) -> Vec<World> {
    seeds
        .map(|s| World::new(generate(&GeneratorParams::default(), s).expect("a generated map")))
        .collect()
}

/// The configuration of every episode here: 300 s, the behaviour's own robot, no noise,
/// no recording.
fn config(algo: &AlgorithmInfo) -> EpisodeConfig {
    EpisodeConfig {
        time_limit: 300.0,
        record_trajectory: false,
        sensor: algo.robot.default_sensor(),
        ..EpisodeConfig::default()
    }
}

/// Runs `algo` once in each world; returns the ticks simulated.
fn episodes(worlds: &[World], algo: &AlgorithmInfo, wrap: bool) -> u64 {
    let cfg = config(algo);
    let mut ticks = 0;
    for w in worlds {
        let mut c = algo.build(&ControllerParams::default());
        let res = if wrap {
            let mut counted = Counted {
                inner: c.as_mut(),
                name: format!("step:{}\0", algo.name),
            };
            run_episode(w, &mut counted, &cfg)
        } else {
            run_episode(w, c.as_mut(), &cfg)
        };
        ticks += u64::from(res.ticks);
    }
    black_box(ticks)
}

// Two functions with different bodies (the tag), so that the optimiser cannot merge
// them into one name that callgrind would report for both.
#[inline(never)]
fn sim_g(worlds: &[World]) -> u64 {
    black_box(1) * episodes(worlds, wf(), false)
}

#[inline(never)]
fn sim_generated(worlds: &[World]) -> u64 {
    black_box(1) * episodes(worlds, wf(), false) + black_box(0)
}

fn wf() -> &'static AlgorithmInfo {
    registry::find("wf").expect("wf is registered")
}

/// A controller whose every step is counted by callgrind on its own.
struct Counted<'a> {
    inner: &'a mut dyn Controller,
    /// The dump's name, NUL-terminated.
    name: String,
}

impl Controller for Counted<'_> {
    fn step(&mut self, obs: &Observation) -> Twist {
        callgrind::zero_stats();
        let twist = self.inner.step(obs);
        callgrind::dump_stats_at(&self.name);
        twist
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

/// Callgrind's client requests (valgrind.h's `CALLGRIND_ZERO_STATS` and
/// `CALLGRIND_DUMP_STATS_AT`): a special no-op instruction sequence that valgrind
/// recognises, and that does nothing on a real CPU.
mod callgrind {
    const BASE: u64 = ((b'C' as u64) << 24) | ((b'T' as u64) << 16);
    const DUMP_STATS_AT: u64 = BASE + 3;
    const ZERO_STATS: u64 = BASE + 1;

    #[cfg(target_arch = "x86_64")]
    fn request(args: [u64; 6]) {
        let mut result: u64 = 0;
        // SAFETY: the rotations of rdi add up to 128 bits (rdi is unchanged) and
        // `xchg rbx, rbx` changes nothing: natively the sequence is a no-op; valgrind
        // reads the six words at rax and writes its answer to rdx.
        unsafe {
            core::arch::asm!(
                "rol rdi, 3",
                "rol rdi, 13",
                "rol rdi, 61",
                "rol rdi, 51",
                "xchg rbx, rbx",
                inout("rdx") result,
                in("rax") args.as_ptr(),
                options(nostack),
            );
        }
        std::hint::black_box(result);
    }

    #[cfg(not(target_arch = "x86_64"))]
    fn request(_: [u64; 6]) {}

    pub fn zero_stats() {
        request([ZERO_STATS, 0, 0, 0, 0, 0]);
    }

    /// `name` must end in a NUL.
    pub fn dump_stats_at(name: &str) {
        debug_assert!(name.ends_with('\0'));
        request([DUMP_STATS_AT, name.as_ptr() as u64, 0, 0, 0, 0]);
    }
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let g = [mirrored_g()];
    match args.iter().map(String::as_str).collect::<Vec<_>>()[..] {
        ["--sim-once", "G"] => println!("{}", sim_g(&g)),
        ["--sim-once", "generated"] => println!("{}", sim_generated(&generated(0..20))),
        ["--run-once", name] => {
            let mut worlds = g.to_vec();
            worlds.extend(generated(0..5));
            let algo = registry::find(name).expect("a registered behaviour");
            println!("{}", episodes(&worlds, algo, false));
        }
        ["--steps", ref only @ ..] => {
            let mut worlds = g.to_vec();
            worlds.extend(generated(0..5));
            let chosen = registry::ALGORITHMS
                .iter()
                .filter(|a| only.is_empty() || only.contains(&a.name));
            for algo in chosen {
                println!("{} {}", algo.name, episodes(&worlds, algo, true));
            }
        }
        _ => {
            let budget = Duration::from_secs(2);
            let gen20 = generated(0..20);
            println!(
                "machine: {} logical CPUs; one thread",
                std::thread::available_parallelism().map_or(0, |n| n.get())
            );
            for (what, worlds) in [("the G", &g[..]), ("generated 0-19", &gen20[..])] {
                let ticks = episodes(worlds, wf(), false);
                let t = best_time(budget, || {
                    episodes(worlds, wf(), false);
                });
                println!(
                    "wf, {what:<15} {ticks:>7} ticks: {:>10.0} ticks/s",
                    ticks as f64 / t
                );
            }
            let gen5 = &gen20[..5];
            for algo in registry::ALGORITHMS {
                let ticks = episodes(gen5, algo, false);
                let t = best_time(Duration::from_millis(500), || {
                    episodes(gen5, algo, false);
                });
                println!(
                    "{:<16} generated 0-4 {ticks:>7} ticks: {:>10.0} ticks/s",
                    algo.name,
                    ticks as f64 / t
                );
            }
        }
    }
}
