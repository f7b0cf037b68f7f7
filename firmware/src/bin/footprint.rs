//! What one behaviour costs on a Cortex-M4F (bench/footprint.sh): built with
//! `BUGNAV_ONLY=<name>`, this program links that behaviour alone (chosen by a constant,
//! so the others' code is left out) and steps it through every embedded episode of its
//! robot, calling the core directly; it prints its state's size, the most stack a step
//! took (the stack below the step's call is painted before each step) and the
//! instructions per step. Built with `BUGNAV_ONLY` empty it is the baseline (the same
//! harness, no controller), whose code and timer reads the script subtracts; `BUGNAV_ONLY=all` links every behaviour behind the enum's dispatch, as the C
//! interface does, for the size of the whole table.
//!
//! Instructions are counted with the SysTick timer under QEMU's `-icount shift=6`, where
//! every instruction advances the virtual clock by 64 ns and the timer counts the 25 MHz
//! processor clock: 1.6 timer ticks per instruction, deterministic, whatever the host's
//! load. Without `-icount` the counts are meaningless (the script always passes it).
#![no_std]
#![no_main]

use core::fmt::Write;
use core::sync::atomic::{AtomicU32, Ordering};

use bugnav_core::Controller;
use bugnav_core::algorithms::behaviour::{Algorithm, Behaviour, BuildParams};
use bugnav_core::sensors::Range;
use bugnav_ffi::episodes::{Episode, Episodes};
use cortex_m_rt::{entry, exception};
use cortex_m_semihosting::debug;

#[path = "../harness.rs"]
#[allow(dead_code)] // the replay firmware's whole-run stack measure is not used here
mod harness;
use harness::{Line, paint_below, stack_pointer, written_below};

include!(concat!(env!("OUT_DIR"), "/only.rs"));

static EPISODES: &[u8] = include_bytes!(concat!(env!("OUT_DIR"), "/episodes.bin"));

/// The behaviour named `name`, at compile time.
const fn find(name: &str) -> Option<Algorithm> {
    let mut i = 0;
    while i < Algorithm::ALL.len() {
        let a = Algorithm::ALL[i];
        let (x, y) = (a.name().as_bytes(), name.as_bytes());
        if x.len() == y.len() {
            let mut j = 0;
            while j < x.len() && x[j] == y[j] {
                j += 1;
            }
            if j == x.len() {
                return Some(a);
            }
        }
        i += 1;
    }
    None
}

/// What this build measures.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Build {
    /// The harness alone.
    Baseline,
    /// One behaviour, known at compile time.
    One(Algorithm),
    /// Every behaviour, chosen at run time.
    All,
}

const BUILD: Build = match ONLY.as_bytes() {
    b"" => Build::Baseline,
    b"all" => Build::All,
    _ => match find(ONLY) {
        Some(a) => Build::One(a),
        None => panic!("BUGNAV_ONLY names no behaviour"),
    },
};

const SYST_CSR: *mut u32 = 0xE000_E010 as *mut u32;
const SYST_RVR: *mut u32 = 0xE000_E014 as *mut u32;
const SYST_CVR: *mut u32 = 0xE000_E018 as *mut u32;
/// SysTick periods elapsed (the counter is 24 bits).
static WRAPS: AtomicU32 = AtomicU32::new(0);

#[exception]
fn SysTick() {
    WRAPS.fetch_add(1, Ordering::Relaxed);
}

/// Starts SysTick on the processor clock, counting down from 2^24 - 1, interrupting at
/// each wrap.
fn start_timer() {
    // SAFETY: the SysTick registers of every Cortex-M; nothing else uses the timer.
    unsafe {
        core::ptr::write_volatile(SYST_RVR, 0x00FF_FFFF);
        core::ptr::write_volatile(SYST_CVR, 0);
        core::ptr::write_volatile(SYST_CSR, 0b111);
    }
}

/// Timer ticks since [`start_timer`].
#[inline(always)]
fn now() -> u64 {
    loop {
        let w = WRAPS.load(Ordering::Relaxed);
        // SAFETY: reads the SysTick counter.
        let c = unsafe { core::ptr::read_volatile(SYST_CVR) };
        if WRAPS.load(Ordering::Relaxed) == w {
            return u64::from(w) * 0x0100_0000 + u64::from(0x00FF_FFFF - c);
        }
    }
}

/// The episode's controller parameters, as the C interface reads them (recorded
/// parameters are valid).
fn params(e: &Episode) -> BuildParams {
    match e.params.build_params() {
        Ok(p) => p,
        Err(_) => halt(),
    }
}

/// Timer ticks of each step (or of the empty measurement, with no behaviour), summed
/// and the largest, over the episodes of `ring` robots; and the steps.
#[derive(Default)]
struct Cost {
    steps: u64,
    total: u64,
    worst: u64,
    /// The most stack one step took, bytes, from the stack pointer at its call.
    stack: usize,
}

/// Steps `controller` through the ticks of `e`, timing each step.
#[inline(always)]
fn replay_episode<C: Controller>(mut controller: C, e: &Episode, cost: &mut Cost) {
    let mut ring = [Range::OutOfRange; 512];
    for t in e.ticks() {
        let Some(obs) = t.to_core(&mut ring) else {
            continue;
        };
        let sp = stack_pointer() & !3;
        paint_below(sp);
        let start = now();
        core::hint::black_box(step_of(&mut controller, &obs));
        let ticks = now() - start;
        cost.stack = cost.stack.max(written_below(sp));
        cost.steps += 1;
        cost.total += ticks;
        cost.worst = cost.worst.max(ticks);
    }
}

/// `controller.step(obs)`, out of line, as a firmware's control loop calls it: the step's
/// frame is then its own, below the painted stack's top (an inlined step's locals would
/// sit in `main`'s frame, above it, unmeasured) and in bench/footprint.sh's largest-frame
/// figure (bench/stack_frames.py leaves the harness's `main` out).
#[inline(never)]
fn step_of<C: Controller>(
    controller: &mut C,
    obs: &bugnav_core::Observation,
) -> bugnav_core::Twist {
    controller.step(obs)
}

/// Stands for no controller: the harness alone.
struct Nothing;

impl Controller for Nothing {
    fn step(&mut self, obs: &bugnav_core::Observation) -> bugnav_core::Twist {
        core::hint::black_box(obs);
        bugnav_core::Twist::STOP
    }
    fn state_label(&self) -> &'static str {
        ""
    }
}

/// Hands the concrete controller inside `b` to [`replay_episode`]: stepped through its
/// own type rather than the enum's dispatch, it links only its own code when `b`'s
/// behaviour is a constant (the match folds right after the construction).
macro_rules! concrete {
    ($b:expr, $e:expr, $cost:expr) => {
        match $b {
            Behaviour::Wf(c) => replay_episode(c, $e, $cost),
            Behaviour::Com(c) => replay_episode(c, $e, $cost),
            Behaviour::Com1(c) => replay_episode(c, $e, $cost),
            Behaviour::Bug2(c) => replay_episode(c, $e, $cost),
            Behaviour::Alg1(c) => replay_episode(c, $e, $cost),
            Behaviour::Alg2(c) => replay_episode(c, $e, $cost),
            Behaviour::Bug1(c) => replay_episode(c, $e, $cost),
            Behaviour::Bug2Original(c) => replay_episode(c, $e, $cost),
            Behaviour::DistBug(c) => replay_episode(c, $e, $cost),
            Behaviour::Rev1(c) => replay_episode(c, $e, $cost),
            Behaviour::Rev2(c) => replay_episode(c, $e, $cost),
            Behaviour::Pledge(c) => replay_episode(c, $e, $cost),
            Behaviour::RandomWalk(c) => replay_episode(c, $e, $cost),
            Behaviour::IBug(c) => replay_episode(c, $e, $cost),
            Behaviour::Sgba(c) => replay_episode(c, $e, $cost),
            Behaviour::TangentBug(c) => replay_episode(c, $e, $cost),
            Behaviour::TangentBugLook(c) => replay_episode(c, $e, $cost),
            Behaviour::WedgeBug(c) => replay_episode(c, $e, $cost),
            Behaviour::InsertBug(c) => replay_episode(c, $e, $cost),
            Behaviour::VisBug21(c) => replay_episode(c, $e, $cost),
            Behaviour::RandomBug(c) => replay_episode(c, $e, $cost),
            Behaviour::CautiousBug(c) => replay_episode(c, $e, $cost),
            Behaviour::FuzzyBug(c) => replay_episode(c, $e, $cost),
        }
    };
}

/// Every episode of the ring robot or of the paper's, through `algorithm` (or the
/// harness alone).
#[inline(always)]
fn replay(algorithm: Option<Algorithm>, ring_robot: bool, episodes: &Episodes) -> Cost {
    let mut cost = Cost::default();
    for e in episodes.iter().filter(|e| (e.ring_len > 0) == ring_robot) {
        match (algorithm, BUILD) {
            (None, _) => replay_episode(Nothing, &e, &mut cost),
            // As the C interface steps them: through the enum's dispatch.
            (Some(a), Build::All) => {
                replay_episode(Behaviour::build(a, &params(&e)), &e, &mut cost)
            }
            (Some(a), _) => concrete!(Behaviour::build(a, &params(&e)), &e, &mut cost),
        }
    }
    cost
}

#[entry]
fn main() -> ! {
    let mut line = Line::new();
    let Ok(episodes) = Episodes::parse(EPISODES) else {
        debug::exit(debug::EXIT_FAILURE);
        halt()
    };
    start_timer();
    if BUILD == Build::Baseline {
        calibrate(&mut line);
    }
    match BUILD {
        Build::Baseline => {
            // Opaque, so that the loop is not unrolled into one copy of the harness
            // per robot (the baseline's code must be the harness's once).
            for &ring_robot in core::hint::black_box(&[false, true]) {
                measure(&mut line, None, ring_robot, &episodes);
            }
        }
        Build::One(a) => measure(&mut line, Some(a), a.needs_ring(), &episodes),
        // The run-time choice keeps every behaviour linked; the first is stepped.
        Build::All => measure(
            &mut line,
            Algorithm::from_id(core::hint::black_box(0)),
            false,
            &episodes,
        ),
    }
    debug::exit(debug::EXIT_SUCCESS);
    halt()
}

fn halt() -> ! {
    loop {
        core::hint::spin_loop();
    }
}

/// Instructions of the calibration loop: 2 per turn (`subs`, `bne`).
const CALIBRATION_INSNS: u32 = 20_000;

/// Times a loop of a known number of instructions and prints a `calibration` line, so
/// that the script converts timer ticks to instructions by measurement, not by the
/// assumed 64 ns / 40 ns.
fn calibrate(line: &mut Line) {
    let start = now();
    // SAFETY: a register count-down loop; no memory.
    unsafe {
        core::arch::asm!(
            "2:",
            "subs {n}, #1",
            "bne 2b",
            n = inout(reg) CALIBRATION_INSNS / 2 => _,
            options(nomem, nostack)
        )
    };
    let ticks = now() - start;
    line.clear();
    let _ = writeln!(line, "calibration insns={CALIBRATION_INSNS} ticks={ticks}");
    line.flush();
}

/// Replays `algorithm` on the episodes of its robot and prints a `footprint` line.
#[inline(always)]
fn measure(
    line: &mut Line,
    algorithm: Option<Algorithm>,
    ring_robot: bool,
    episodes: &Episodes,
) {
    let cost = replay(algorithm, ring_robot, episodes);
    let name = match BUILD {
        Build::Baseline => "baseline",
        Build::All => "all",
        Build::One(a) => a.name(),
    };
    let state = algorithm
        .and_then(|a| bugnav_core::algorithms::state_bytes(a.name()))
        .unwrap_or(0);
    line.clear();
    let _ = writeln!(
        line,
        "footprint algorithm={name} ring={} steps={} ticks_total={} ticks_worst={} stack={} state={state}",
        u8::from(ring_robot),
        cost.steps,
        cost.total,
        cost.worst,
        cost.stack
    );
    line.flush();
}
