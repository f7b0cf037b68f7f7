//! bugnav's controllers on a Cortex-M4F: replays the recorded episodes embedded at build
//! time
//! through the C interface (bugnav-ffi, the same calls a C firmware makes) and prints,
//! over semihosting, one line per episode and behaviour: the hash of every command's
//! bits, event and state label, and for the recorded behaviour whether it reproduced
//! the simulator's run. The host prints the same lines (`cargo run -p bugnav-ffi
//! --example replay`); .ci/firmware-test.sh runs this under QEMU's mps2-an386 and
//! requires the two to be equal, byte for byte. It exits QEMU with status 0 only if
//! every recorded behaviour reproduced its recording.
//!
//! It also measures each replay's stack: the stack below `main`'s frame is painted
//! with a pattern before each replay, and the deepest word overwritten afterwards is
//! the high-water mark (`stack` lines, which the comparison leaves out).
//!
//! A panic (none is expected: the interface returns status codes) stops in
//! bugnav-ffi's handler, a loop: the test's time limit then fails the run.
#![no_std]
#![no_main]

use core::fmt::Write;

use bugnav_ffi::episodes::Episodes;
use bugnav_ffi::replay::{algorithms_for, run, write_line};
use cortex_m_rt::entry;
use cortex_m_semihosting::debug;

#[allow(dead_code)] // the footprint program's per-step stack measure is not used here
mod harness;
use harness::{Line, high_water, paint, stack_pointer};

/// The episodes (build.rs: the file named by `BUGNAV_EPISODES` at build time, else
/// bugnav-ffi's checked-in fixture).
static EPISODES: &[u8] = include_bytes!(concat!(env!("OUT_DIR"), "/episodes.bin"));

fn fail(line: &mut Line, why: core::fmt::Arguments) -> ! {
    line.clear();
    let _ = writeln!(line, "error: {why}");
    line.flush();
    debug::exit(debug::EXIT_FAILURE);
    loop {
        core::hint::spin_loop();
    }
}

#[entry]
fn main() -> ! {
    let mut line = Line::new();
    // The controller's memory and the ring's readings: caller-provided, as in C.
    let mut mem = [0u64; 2048];
    let mut ring = [0.0f64; 512];
    let episodes = match Episodes::parse(EPISODES) {
        Ok(e) => e,
        Err(e) => fail(&mut line, format_args!("the embedded episodes: {e}")),
    };
    let top = stack_pointer();
    let mut differ = 0;
    for (i, e) in episodes.iter().enumerate() {
        for a in algorithms_for(&e) {
            paint(top);
            let outcome = match run(&e, a, &mut mem, &mut ring) {
                Ok(o) => o,
                Err(err) => fail(&mut line, format_args!("{}: {err}", a.name())),
            };
            let stack = high_water(top);
            if a.name() == e.algorithm && outcome.first_mismatch.is_some() {
                differ += 1;
            }
            if write_line(&mut line, i, &e, a, &outcome).is_err() {
                fail(&mut line, format_args!("a result line too long"));
            }
            line.flush();
            let _ = writeln!(
                line,
                "stack episode={i} algorithm={} bytes={stack}",
                a.name()
            );
            line.flush();
        }
    }
    let _ = writeln!(
        line,
        "done: {} episodes, {differ} recordings not reproduced",
        episodes.len()
    );
    line.flush();
    debug::exit(if differ == 0 {
        debug::EXIT_SUCCESS
    } else {
        debug::EXIT_FAILURE
    });
    loop {
        core::hint::spin_loop();
    }
}
