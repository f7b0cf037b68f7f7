//! The host's side of bench/footprint.sh: steps behaviours through a recorded-episodes
//! file exactly as the footprint firmware does on the Cortex-M4F (the same episodes,
//! each behaviour on those of its robot, the same conversion of every tick), so that
//! callgrind can count the instructions of each step on this machine:
//!
//! ```text
//! cargo run --release -p bugnav-ffi --example step_counts -- EPISODES.bin [NAME...]
//! ```
//!
//! Every step goes through one function never inlined, `step_of`, which the script hands
//! to callgrind (`--zero-before` and `--dump-after`, one dump per step). The program
//! prints, for each behaviour, a line `steps algorithm=NAME steps=N`; with no names it
//! steps every behaviour.

use bugnav_core::Controller;
use bugnav_core::algorithms::behaviour::{Algorithm, Behaviour};
use bugnav_core::sensors::Range;
use bugnav_ffi::episodes::{Episode, Episodes};

/// One control step, out of line (the function callgrind is told to count).
#[inline(never)]
fn step_of(controller: &mut Behaviour, obs: &bugnav_core::Observation) -> bugnav_core::Twist {
    controller.step(obs)
}

/// Steps `algorithm` through `e`, as the footprint firmware's `replay_episode`; the steps.
fn replay_episode(algorithm: Algorithm, e: &Episode) -> Result<u64, String> {
    let params = e
        .params
        .build_params()
        .map_err(|s| format!("the episode's parameters are rejected (status {s})"))?;
    let mut controller = Behaviour::build(algorithm, &params);
    let mut ring = [Range::OutOfRange; 512];
    let mut steps = 0;
    for t in e.ticks() {
        let Some(obs) = t.to_core(&mut ring) else {
            continue;
        };
        std::hint::black_box(step_of(&mut controller, &obs));
        steps += 1;
    }
    Ok(steps)
}

fn main() {
    let mut args = std::env::args().skip(1);
    let Some(path) = args.next() else {
        eprintln!("usage: step_counts EPISODES.bin [NAME...]");
        std::process::exit(2);
    };
    let fail = |what: String| -> ! {
        eprintln!("step_counts: {what}");
        std::process::exit(1)
    };
    let bytes = std::fs::read(&path).unwrap_or_else(|e| fail(format!("cannot read {path}: {e}")));
    let episodes = Episodes::parse(&bytes).unwrap_or_else(|e| fail(format!("{path}: {e}")));
    let names: Vec<String> = args.collect();
    let algorithms: Vec<Algorithm> = if names.is_empty() {
        Algorithm::ALL.to_vec()
    } else {
        names
            .iter()
            .map(|n| {
                Algorithm::from_name(n).unwrap_or_else(|| fail(format!("no behaviour named {n:?}")))
            })
            .collect()
    };
    for a in algorithms {
        let mut steps = 0;
        // The footprint firmware's choice: the ring robot's episodes for a behaviour
        // that needs the ring, the paper robot's for the others.
        for e in episodes
            .iter()
            .filter(|e| (e.ring_len > 0) == a.needs_ring())
        {
            steps += replay_episode(a, &e)
                .unwrap_or_else(|err| fail(format!("{path}, {}: {err}", a.name())));
        }
        println!("steps algorithm={} steps={steps}", a.name());
    }
}
