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
use cortex_m_semihosting::{debug, hio};

/// The episodes (build.rs: the file named by `BUGNAV_EPISODES` at build time, else
/// bugnav-ffi's checked-in fixture).
static EPISODES: &[u8] = include_bytes!(concat!(env!("OUT_DIR"), "/episodes.bin"));

/// The pattern painted on the unused stack.
const PAINT: u32 = 0xC0FF_EE42;
/// How far below `main`'s frame the stack is painted, bytes: well above what a replay
/// takes (a few KiB), well below the 4 MiB of RAM.
const PAINT_DEPTH: usize = 64 * 1024;
/// Bytes left unpainted just below the stack pointer, for the painting's own frame.
const PAINT_GAP: usize = 256;

/// A line of text gathered before one semihosting write (each write is a trap to the
/// host, so one per line keeps the run fast).
struct Line {
    buf: [u8; 256],
    len: usize,
}

impl Write for Line {
    fn write_str(&mut self, s: &str) -> core::fmt::Result {
        let end = self.len + s.len();
        let slot = self.buf.get_mut(self.len..end).ok_or(core::fmt::Error)?;
        slot.copy_from_slice(s.as_bytes());
        self.len = end;
        Ok(())
    }
}

impl Line {
    const fn new() -> Line {
        Line {
            buf: [0; 256],
            len: 0,
        }
    }
    /// Sends the line to the host's standard output and empties it.
    fn flush(&mut self) {
        if let Ok(mut out) = hio::hstdout() {
            // Nothing else can be done on this target when the host stops listening.
            let _ = out.write_all(&self.buf[..self.len]);
        }
        self.len = 0;
    }
}

/// The stack pointer.
#[inline(always)]
fn stack_pointer() -> usize {
    let sp: usize;
    // SAFETY: reads a register; no memory, no flags.
    unsafe {
        core::arch::asm!("mov {}, sp", out(reg) sp, options(nomem, nostack, preserves_flags))
    };
    sp
}

/// Paints the `PAINT_DEPTH` bytes below `top` (but not the `PAINT_GAP` just below this
/// function's own stack pointer).
#[inline(never)]
fn paint(top: usize) {
    let low = top - PAINT_DEPTH;
    let high = stack_pointer() - PAINT_GAP;
    let mut a = low;
    while a < high {
        // SAFETY: unused stack (below every live frame), word-aligned, in RAM.
        unsafe { core::ptr::write_volatile(a as *mut u32, PAINT) };
        a += 4;
    }
}

/// Bytes of stack below `top` that were written since [`paint`]: from the lowest word
/// that no longer holds the pattern.
fn high_water(top: usize) -> usize {
    let low = top - PAINT_DEPTH;
    let mut a = low;
    // SAFETY: the painted words, word-aligned, in RAM.
    while a < top && unsafe { core::ptr::read_volatile(a as *const u32) } == PAINT {
        a += 4;
    }
    top - a
}

fn fail(line: &mut Line, why: core::fmt::Arguments) -> ! {
    line.len = 0;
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
