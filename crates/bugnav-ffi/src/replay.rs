//! Replays recorded episodes through the C interface, the same code on a host and on
//! the microcontroller, so that their printed results can be compared line by line.
//!
//! Each episode's observations are fed, open loop, to every behaviour that runs on its
//! robot (the paper's robot: those that need no ring; the ring robot: all of them),
//! and what each answers (the commands' bits, events and state labels) is hashed. For
//! the behaviour that was recorded, the answers must also equal the recording: that is
//! the simulator's run, reproduced bit for bit.

use core::ffi::c_void;
use core::fmt::{self, Write};

use bugnav_core::algorithms::behaviour::Algorithm;

use crate::episodes::Episode;
use crate::{
    BUGNAV_OK, Twist, bugnav_controller_events, bugnav_controller_init_id, bugnav_controller_size,
    bugnav_controller_state_label, bugnav_controller_step,
};

pub use bugnav_core::rng::Fnv1a;

/// What one behaviour answered to one episode's observations.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Outcome {
    /// Ticks stepped.
    pub ticks: u32,
    /// FNV-1a of every tick's v and w bits and events (little-endian) and state label
    /// with a NUL.
    pub hash: u64,
    /// The first tick whose answer differs from the recording, if any (meaningful when
    /// the behaviour is the recorded one).
    pub first_mismatch: Option<u32>,
}

/// Why a replay stopped.
#[derive(Clone, Copy, Debug, PartialEq, Eq, thiserror::Error)]
pub enum ReplayError {
    /// A C-interface call returned this status.
    #[error("a bugnav call failed with status {0}")]
    Status(i32),
    /// The memory or ring buffer given is too small.
    #[error("the replay's memory block or ring buffer is too small")]
    TooSmall,
}

/// The behaviours replayed on `episode`: those that run on its robot.
pub fn algorithms_for(episode: &Episode) -> impl Iterator<Item = Algorithm> + use<> {
    let ring = episode.ring_len > 0;
    Algorithm::ALL
        .into_iter()
        .filter(move |a| ring || !a.needs_ring())
}

/// Replays `episode` through `algorithm`, built in `mem` (8-byte aligned words), the
/// ring copied through `ring_buf`.
///
/// ```
/// use bugnav_ffi::{episodes::Episodes, replay};
/// let file = include_bytes!(concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/episodes.bin"));
/// let e = Episodes::parse(file).unwrap().iter().next().unwrap();
/// let mut mem = vec![0u64; 1024];
/// let mut ring = vec![0.0; e.ring_len as usize];
/// let a = bugnav_core::algorithms::behaviour::Algorithm::from_name(e.algorithm).unwrap();
/// let out = replay::run(&e, a, &mut mem, &mut ring).unwrap();
/// assert_eq!((out.ticks, out.first_mismatch), (e.tick_count, None));
/// ```
pub fn run(
    episode: &Episode,
    algorithm: Algorithm,
    mem: &mut [u64],
    ring_buf: &mut [f64],
) -> Result<Outcome, ReplayError> {
    let status = |s: i32| {
        if s == BUGNAV_OK {
            Ok(())
        } else {
            Err(ReplayError::Status(s))
        }
    };
    // SAFETY: reads no memory.
    let need = unsafe { bugnav_controller_size(episode.ring_len) };
    let len = core::mem::size_of_val(mem);
    if need == 0 || len < need {
        return Err(ReplayError::TooSmall);
    }
    let mut ctrl = core::ptr::null_mut();
    // SAFETY: `mem` is `len` writable bytes, 8-byte aligned; the params are a value.
    status(unsafe {
        bugnav_controller_init_id(
            mem.as_mut_ptr().cast::<c_void>(),
            len,
            algorithm as u32,
            &episode.params,
            &mut ctrl,
        )
    })?;
    let mut hash = Fnv1a::default();
    let mut first_mismatch = None;
    let mut ticks = 0;
    for t in episode.ticks() {
        let ring = t.ring_into(ring_buf).ok_or(ReplayError::TooSmall)?;
        let obs = crate::Observation {
            ring: ring.as_ptr(),
            ..t.observation
        };
        let mut cmd = Twist { v: 0.0, w: 0.0 };
        let mut events = 0;
        let mut label = [0u8; 64];
        // SAFETY: `ctrl` was initialised above in `mem`, which stays borrowed; the
        // observation's ring points to its `ring_len` readings; the outputs are locals.
        unsafe {
            status(bugnav_controller_step(ctrl, &obs, &mut cmd))?;
            status(bugnav_controller_events(ctrl, &mut events))?;
            status(bugnav_controller_state_label(
                ctrl,
                label.as_mut_ptr().cast(),
                label.len(),
            ))?;
        }
        let label = label.split(|&b| b == 0).next().unwrap_or(&[]);
        hash.write(&cmd.v.to_bits().to_le_bytes());
        hash.write(&cmd.w.to_bits().to_le_bytes());
        hash.write(&events.to_le_bytes());
        hash.write(label);
        hash.write(&[0]);
        let same = cmd.v.to_bits() == t.v.to_bits()
            && cmd.w.to_bits() == t.w.to_bits()
            && events == t.events
            && label == t.label.as_bytes();
        if !same && first_mismatch.is_none() {
            first_mismatch = Some(ticks);
        }
        ticks += 1;
    }
    Ok(Outcome {
        ticks,
        hash: hash.0,
        first_mismatch,
    })
}

/// Writes one result line: `episode 0 (alg2, 24 rays): alg2 ticks=600
/// hash=0123456789abcdef recording=equal`, the last field only for the recorded
/// behaviour (`equal`, or `differs-at=TICK`).
pub fn write_line(
    w: &mut dyn Write,
    index: usize,
    episode: &Episode,
    algorithm: Algorithm,
    outcome: &Outcome,
) -> fmt::Result {
    write!(
        w,
        "episode {index} ({}, {} ring rays): {} ticks={} hash={:016x}",
        episode.algorithm,
        episode.ring_len,
        algorithm.name(),
        outcome.ticks,
        outcome.hash
    )?;
    if algorithm.name() == episode.algorithm {
        match outcome.first_mismatch {
            None => write!(w, " recording=equal")?,
            Some(t) => write!(w, " recording=differs-at={t}")?,
        }
    }
    writeln!(w)
}
