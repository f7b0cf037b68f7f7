//! # bugnav-ffi: the controllers behind a C interface
//!
//! A robot's firmware written in C (or anything that calls C) runs bugnav's behaviours
//! through this crate, built as a static library (`libbugnav_ffi.a`) with the header
//! `include/bugnav.h`. docs/embedded.md describes the interface, how to build it for a
//! host and for a Cortex-M4F, and the tests that keep it honest.
//!
//! **Design decisions, and why.**
//! - **No heap; the caller owns the memory.** A microcontroller has no allocator, and a
//!   controller's state is the memory the algorithm needs on a robot. The caller asks
//!   [`bugnav_controller_size`] and [`bugnav_controller_align`], gives a block, and
//!   [`bugnav_controller_init`] builds the controller in it (the core's one construction
//!   table, [`bugnav_core::algorithms::behaviour::Behaviour`], as the simulator does).
//! - **Errors are return codes, never panics.** Every pointer, size, alignment,
//!   parameter and observation is checked before use; the functions return a
//!   `BUGNAV_*` status. A panic cannot cross the boundary: on a host the standard
//!   library aborts a panic that reaches an `extern "C"` function, and on bare metal
//!   the `panic-handler` feature (on by default) stops in a loop; neither is expected.
//! - **The same bits as the simulator.** Observations carry `double`s converted
//!   losslessly to the core's types, and commands come back as the core's `f64`s, so a
//!   recorded episode replayed through C gives the simulator's commands bit for bit
//!   (tests/c_api.rs).
//! - **One description of the ABI** ([`abi`]): the structs and functions are defined
//!   through macros that also describe them for the header, which a test renders and
//!   compares with the checked-in file.
//!
//! ```
//! use bugnav_ffi::*;
//! use core::ffi::c_void;
//! let params = Params { ring_capacity: 0, ..Params::AS_RUN };
//! let size = unsafe { bugnav_controller_size(params.ring_capacity) };
//! // 8-byte alignment is enough (bugnav_controller_align).
//! let mut mem = vec![0u64; size.div_ceil(8)];
//! let mut ctrl = core::ptr::null_mut();
//! let status = unsafe {
//!     bugnav_controller_init(mem.as_mut_ptr().cast::<c_void>(), size, c"alg2".as_ptr(), &params, &mut ctrl)
//! };
//! assert_eq!(status, BUGNAV_OK);
//! let obs = Observation::open(10.0);
//! let mut cmd = Twist { v: 0.0, w: 0.0 };
//! assert_eq!(unsafe { bugnav_controller_step(ctrl, &obs, &mut cmd) }, BUGNAV_OK);
//! assert!(cmd.v > 0.0); // the target is straight ahead, nothing in the way
//! ```
#![no_std]
#![deny(missing_docs)]

// Hosted targets link the standard library: it provides the panic runtime (which
// aborts a panic at the `extern "C"` boundary) and what the tests use.
#[cfg(not(target_os = "none"))]
extern crate std;

pub mod abi;
pub mod episodes;
pub mod replay;

/// Names the precision the library's controllers compute in, as a symbol of the static
/// library (not part of `bugnav.h`): the C tests link the static library built with their
/// own features (`tests/c_api.rs`), which a target directory holding both builds would
/// otherwise leave to chance.
#[cfg(not(feature = "f32"))]
#[unsafe(no_mangle)]
#[used]
pub static BUGNAV_FFI_BUILT_F64: u8 = 64;
/// See [`BUGNAV_FFI_BUILT_F64`]: the feature `f32`.
#[cfg(feature = "f32")]
#[unsafe(no_mangle)]
#[used]
pub static BUGNAV_FFI_BUILT_F32: u8 = 32;

use core::ffi::{CStr, c_char, c_void};
use core::mem::{MaybeUninit, align_of, size_of};

use bugnav_core::algorithms::behaviour::{Algorithm, Behaviour, BuildError, BuildParams};
use bugnav_core::algorithms::common::{FalseNegativeModel, RecognitionFailures};
use bugnav_core::real::{from_f64, to_f64};
use bugnav_core::sensors::{NUM_RAYS, OMNI_MAX_RAYS, OMNI_MIN_RAYS, Range, Scan};
use bugnav_core::{
    BeaconReading, Controller, Events, Observation as CoreObservation, TargetReading,
};
use bugnav_core::{Vec2, controller::Twist as CoreTwist};

use abi::{CStruct, c_consts, c_functions, c_struct};

c_consts! {
    /// Success.
    pub const BUGNAV_OK: i32 as "int32_t" = 0;
    /// A pointer that must not be NULL was NULL.
    pub const BUGNAV_E_NULL: i32 as "int32_t" = 1;
    /// No built-in behaviour has that name or number.
    pub const BUGNAV_E_UNKNOWN_ALGORITHM: i32 as "int32_t" = 2;
    /// The memory block (or a text buffer) is too small.
    pub const BUGNAV_E_TOO_SMALL: i32 as "int32_t" = 3;
    /// The memory block is not aligned to bugnav_controller_align().
    pub const BUGNAV_E_MISALIGNED: i32 as "int32_t" = 4;
    /// A build parameter is out of its domain (tick rate, probabilities, ring capacity).
    pub const BUGNAV_E_BAD_PARAMETER: i32 as "int32_t" = 5;
    /// The handle is not a controller that bugnav_controller_init built.
    pub const BUGNAV_E_NOT_INITIALISED: i32 as "int32_t" = 6;
    /// An observation is out of its domain (see bugnav_controller_step).
    pub const BUGNAV_E_BAD_OBSERVATION: i32 as "int32_t" = 7;
    /// Event bit: a hit point was recorded and wall following began.
    pub const BUGNAV_EVENT_HIT: u32 as "uint32_t" = 1;
    /// Event bit: the obstacle was left at a leave point.
    pub const BUGNAV_EVENT_LEAVE: u32 as "uint32_t" = 2;
    /// Event bit: the local wall-following direction was reversed.
    pub const BUGNAV_EVENT_REVERSAL: u32 as "uint32_t" = 4;
    /// Event bit: the behaviour concluded that the target cannot be reached.
    pub const BUGNAV_EVENT_UNREACHABLE: u32 as "uint32_t" = 8;
    /// False negatives drawn once per wall-following segment (the default).
    pub const BUGNAV_FN_PER_SEGMENT: u32 as "uint32_t" = 0;
    /// False negatives drawn every wall-following tick.
    pub const BUGNAV_FN_PER_TICK: u32 as "uint32_t" = 1;
    /// Range readings of the paper's layout (bugnav_observation.scan).
    pub const BUGNAV_NUM_RAYS: u32 as "uint32_t" = NUM_RAYS as u32;
    /// Fewest rays of an omnidirectional ring (a ring of 0 rays is the paper's robot).
    pub const BUGNAV_RING_MIN_RAYS: u32 as "uint32_t" = OMNI_MIN_RAYS as u32;
    /// Most rays of an omnidirectional ring.
    pub const BUGNAV_RING_MAX_RAYS: u32 as "uint32_t" = OMNI_MAX_RAYS as u32;
    /// Built-in behaviours: numbers 0 to BUGNAV_ALGORITHM_COUNT - 1 (BUGNAV_ALGO_*).
    pub const BUGNAV_ALGORITHM_COUNT: u32 as "uint32_t" = Algorithm::ALL.len() as u32;
}

/// A tick's events and the unreachable verdict as `BUGNAV_EVENT_*` bits.
///
/// ```
/// use bugnav_core::Events;
/// let e = Events { hit: true, ..Events::NONE };
/// assert_eq!(bugnav_ffi::event_bits(e, true), bugnav_ffi::BUGNAV_EVENT_HIT | bugnav_ffi::BUGNAV_EVENT_UNREACHABLE);
/// ```
pub fn event_bits(e: Events, unreachable: bool) -> u32 {
    let bit = |on: bool, b: u32| if on { b } else { 0 };
    bit(e.hit, BUGNAV_EVENT_HIT)
        | bit(e.leave, BUGNAV_EVENT_LEAVE)
        | bit(e.reversal, BUGNAV_EVENT_REVERSAL)
        | bit(unreachable, BUGNAV_EVENT_UNREACHABLE)
}

/// Every struct of the header, in its order.
pub const STRUCTS: &[CStruct] = &[Params::C, Observation::C, Twist::C];

c_struct! {
    /// What a controller is built from (bugnav_controller_init): the simulator's
    /// controller parameters. Recognition failures are probabilities per control tick,
    /// read by the bugs that match stored hit points (alg1, alg2, bug1, bug2-original,
    /// distbug, rev1, rev2).
    pub struct Params as "bugnav_params" {
        /// Seed of the controller's own random streams (RANSAC, recognition failures).
        pub seed: u64 as "uint64_t",
        /// Control ticks per second (10 as run); the follower's timers are converted.
        pub tick_rate: f64 as "double",
        /// Probability of a false positive per wall-following tick (and at each hit).
        pub false_positive: f64 as "double",
        /// Probability that a true hit-point match is missed.
        pub false_negative: f64 as "double",
        /// How false negatives are drawn: BUGNAV_FN_PER_SEGMENT or BUGNAV_FN_PER_TICK.
        pub false_negative_model: u32 as "uint32_t",
        /// Most rays of the ring the controller will be given: 0 on the paper's robot,
        /// else BUGNAV_RING_MIN_RAYS to BUGNAV_RING_MAX_RAYS. Sizes the block
        /// (bugnav_controller_size).
        pub ring_capacity: u32 as "uint32_t",
    }
}

impl Params {
    /// Seed 0, perfect recognition, 10 Hz, the paper's robot (no ring).
    pub const AS_RUN: Params = Params {
        seed: 0,
        tick_rate: 10.0,
        false_positive: 0.0,
        false_negative: 0.0,
        false_negative_model: BUGNAV_FN_PER_SEGMENT,
        ring_capacity: 0,
    };

    /// The core's build parameters, or why there are none (a `BUGNAV_E_*` status):
    /// the one reading of C's parameters, also the firmware's.
    pub fn build_params(&self) -> Result<BuildParams, i32> {
        let model = match self.false_negative_model {
            BUGNAV_FN_PER_SEGMENT => FalseNegativeModel::PerSegment,
            BUGNAV_FN_PER_TICK => FalseNegativeModel::PerTick,
            _ => return Err(BUGNAV_E_BAD_PARAMETER),
        };
        let ring = self.ring_capacity as usize;
        if ring != 0 && !(OMNI_MIN_RAYS..=OMNI_MAX_RAYS).contains(&ring) {
            return Err(BUGNAV_E_BAD_PARAMETER);
        }
        let p = BuildParams {
            seed: self.seed,
            recognition: RecognitionFailures {
                false_positive: from_f64(self.false_positive),
                false_negative: from_f64(self.false_negative),
                model,
            },
            tick_rate: from_f64(self.tick_rate),
        };
        p.check().map_err(|_| BUGNAV_E_BAD_PARAMETER)?;
        Ok(p)
    }
}

c_struct! {
    /// Everything a controller sees in one control tick: the core's Observation. A
    /// range reading is a distance in metres from the robot's surface (0 to 2 on the
    /// paper's robot); any value that is not finite (INFINITY, NaN) reads as nothing
    /// in range. The integers come first and the ring pointer last, so the layout is
    /// the same with 4- and 8-byte pointers.
    pub struct Observation as "bugnav_observation" {
        /// Control tick counter, 0 for the first tick of a run.
        pub tick: u32 as "uint32_t",
        /// Rays in ring: 0 on the paper's robot, else BUGNAV_RING_MIN_RAYS to the
        /// controller's ring capacity.
        pub ring_len: u32 as "uint32_t",
        /// The 24 readings of the paper's layout (on the ring robot, the ring seen at
        /// the layout's angles: bugnav_controller_scan_from_ring).
        pub scan: [f64; NUM_RAYS] as "double" [24],
        /// Heading, rad, in (-pi, pi].
        pub heading: f64 as "double",
        /// Estimated position (dead reckoning), world frame, m.
        pub position_x: f64 as "double",
        /// Estimated position, world y, m.
        pub position_y: f64 as "double",
        /// Target minus estimated position, world x, m.
        pub target_rel_x: f64 as "double",
        /// Target minus estimated position, world y, m.
        pub target_rel_y: f64 as "double",
        /// Distance to the target as perceived, m.
        pub target_range: f64 as "double",
        /// Bearing of the target relative to the heading, rad, in (-pi, pi].
        pub target_bearing: f64 as "double",
        /// The beacon's intensity at the target, 1 / (1 + d^2) (read by ibug only).
        pub beacon_intensity: f64 as "double",
        /// Bearing of the beacon from the true pose, rad (read by ibug only).
        pub beacon_bearing: f64 as "double",
        /// The omnidirectional ring's ring_len readings, ray 0 straight ahead,
        /// anticlockwise; may be NULL when ring_len is 0.
        pub ring: *const f64 as "const double *",
    }
}

impl Observation {
    /// The core's observation of these values, with `ring` as its ring (the readings
    /// at [`Observation::ring`], converted by [`reading`]; the pointer itself is not
    /// read).
    ///
    /// ```
    /// use bugnav_ffi::Observation;
    /// let core = Observation::open(4.0).to_core(&[]);
    /// assert_eq!(core.target.range, 4.0);
    /// assert_eq!(core.scan, bugnav_core::Scan::open());
    /// ```
    // Out of line: the converted scan it builds (384 bytes on the Cortex-M4F) stays in
    // its own frame rather than adding to its caller's, which holds the observation.
    #[inline(never)]
    pub fn to_core<'a>(&self, ring: &'a [Range]) -> CoreObservation<'a> {
        // The readings go straight into the scan: an array of them built apart and moved
        // in would take a frame of its own size beside it (over 512 bytes on the M4F in
        // single precision).
        let mut scan = Scan::open();
        for (ray, &d) in scan.rays.iter_mut().zip(&self.scan) {
            *ray = reading(d);
        }
        CoreObservation {
            tick: self.tick,
            scan,
            ring,
            heading: from_f64(self.heading),
            position: Vec2::new(from_f64(self.position_x), from_f64(self.position_y)),
            target: TargetReading {
                rel: Vec2::new(from_f64(self.target_rel_x), from_f64(self.target_rel_y)),
                range: from_f64(self.target_range),
                bearing: from_f64(self.target_bearing),
            },
            beacon: BeaconReading {
                intensity: from_f64(self.beacon_intensity),
                bearing: from_f64(self.beacon_bearing),
            },
        }
    }

    /// Open space, heading 0, the target `distance` m straight ahead, the paper's robot.
    ///
    /// ```
    /// let o = bugnav_ffi::Observation::open(10.0);
    /// assert!(o.scan.iter().all(|d| d.is_infinite()) && o.ring_len == 0);
    /// ```
    pub const fn open(distance: f64) -> Observation {
        Observation {
            tick: 0,
            ring_len: 0,
            scan: [f64::INFINITY; NUM_RAYS],
            heading: 0.0,
            position_x: 0.0,
            position_y: 0.0,
            target_rel_x: distance,
            target_rel_y: 0.0,
            target_range: distance,
            target_bearing: 0.0,
            beacon_intensity: 1.0 / (1.0 + distance * distance),
            beacon_bearing: 0.0,
            ring: core::ptr::null(),
        }
    }
}

c_struct! {
    /// A motion command in the authors' twist units (v = 1 full forward speed,
    /// w = 2.5 the turn-in-place rate; one unit is 0.34349 m/s or rad/s on the FootBot).
    pub struct Twist as "bugnav_twist" {
        /// Forward speed, twist units.
        pub v: f64 as "double",
        /// Turn rate, twist units, anticlockwise positive.
        pub w: f64 as "double",
    }
}

/// The opaque controller handle of the C interface (`bugnav_controller`): the block the
/// caller gave [`bugnav_controller_init`].
#[repr(C)]
pub struct BugnavController {
    _opaque: [u8; 0],
}

/// "bugnavCT": marks a block that [`bugnav_controller_init`] filled.
const MAGIC: u64 = u64::from_le_bytes(*b"bugnavCT");

/// What the block holds: the controller, then (right after, at `size_of::<Block>()`)
/// room for `ring_capacity` readings, where each tick's ring is converted to the core's
/// [`Range`]s. The magic goes last so that a block whose start was overwritten is more
/// likely refused than stepped.
#[repr(C)]
struct Block {
    behaviour: Behaviour,
    ring_capacity: u32,
    magic: u64,
}

// The ring storage follows the block directly only if the block's size keeps a
// reading's alignment.
const _: () = assert!(size_of::<Block>().is_multiple_of(align_of::<Range>()));
const _: () = assert!(align_of::<Block>() >= align_of::<Range>());
// A block is only overwritten, never dropped: nothing in it may own a resource.
const _: () = assert!(!core::mem::needs_drop::<Block>());

/// A reading from C: finite is a wall at that distance, anything else nothing in range.
///
/// ```
/// use bugnav_core::Range;
/// assert_eq!(bugnav_ffi::reading(0.5), Range::Hit(0.5));
/// assert_eq!(bugnav_ffi::reading(f64::INFINITY), Range::OutOfRange);
/// assert_eq!(bugnav_ffi::reading(f64::NAN), Range::OutOfRange);
/// ```
pub fn reading(d: f64) -> Range {
    // In the controllers' `Real`: under the feature `f32`, a double beyond `f32`'s range
    // rounds to infinity, nothing within range as well.
    let d = from_f64(d);
    if d.is_finite() {
        Range::Hit(d)
    } else {
        Range::OutOfRange
    }
}

/// One step of `behaviour` on `o` (its ring converted to `ring`), out of line: the
/// core's observation (472 bytes on the Cortex-M4F, its scan 384) is then most of this
/// small function's stack frame, not added to the checks' of `bugnav_controller_step`
/// (docs/embedded.md, "Footprint").
#[inline(never)]
fn step_core(behaviour: &mut Behaviour, o: &Observation, ring: &[Range]) -> CoreTwist {
    behaviour.step(&o.to_core(ring))
}

/// The `n` doubles at `p` (none if `n` is 0, whatever `p`).
///
/// # Safety
/// `n` is 0 or `p` points to `n` readable doubles.
unsafe fn doubles<'a>(p: *const f64, n: usize) -> &'a [f64] {
    if n == 0 {
        &[]
    } else {
        // SAFETY: the caller's contract.
        unsafe { core::slice::from_raw_parts(p, n) }
    }
}

/// Converts the ring's `n` doubles at `ring` into the block's ring storage, as the
/// core's readings.
///
/// # Safety
/// `block` is an initialised block followed by at least `n` reading slots (its
/// capacity); `n` is 0 or `ring` points to `n` readable doubles.
unsafe fn convert_ring<'a>(block: *mut Block, ring: *const f64, n: usize) -> &'a [Range] {
    // SAFETY: the caller's contract: n slots follow the block.
    let storage = unsafe {
        core::slice::from_raw_parts_mut(
            block
                .cast::<u8>()
                .add(size_of::<Block>())
                .cast::<MaybeUninit<Range>>(),
            n,
        )
    };
    // SAFETY: the caller's contract on the ring.
    for (slot, &d) in storage.iter_mut().zip(unsafe { doubles(ring, n) }) {
        slot.write(reading(d));
    }
    // SAFETY: every one of the n slots was written just above.
    unsafe { core::slice::from_raw_parts(storage.as_ptr().cast::<Range>(), n) }
}

/// The block behind `ctrl`, if it is one that init filled.
///
/// # Safety
/// `ctrl` is NULL or points to at least `size_of::<Block>()` readable bytes aligned
/// for a block.
unsafe fn block<'a>(ctrl: *const BugnavController) -> Result<&'a Block, i32> {
    if ctrl.is_null() {
        return Err(BUGNAV_E_NULL);
    }
    if !(ctrl as usize).is_multiple_of(align_of::<Block>()) {
        return Err(BUGNAV_E_MISALIGNED);
    }
    // SAFETY: aligned, non-null and, by the caller's contract, a block's size.
    let b = unsafe { &*ctrl.cast::<Block>() };
    if b.magic != MAGIC {
        return Err(BUGNAV_E_NOT_INITIALISED);
    }
    Ok(b)
}

/// The NUL-terminated name of a built-in behaviour.
fn c_name(a: Algorithm) -> &'static CStr {
    match a {
        Algorithm::Wf => c"wf",
        Algorithm::Com => c"com",
        Algorithm::Com1 => c"com1",
        Algorithm::Bug2 => c"bug2",
        Algorithm::Alg1 => c"alg1",
        Algorithm::Alg2 => c"alg2",
        Algorithm::Bug1 => c"bug1",
        Algorithm::Bug2Original => c"bug2-original",
        Algorithm::DistBug => c"distbug",
        Algorithm::Rev1 => c"rev1",
        Algorithm::Rev2 => c"rev2",
        Algorithm::Pledge => c"pledge",
        Algorithm::RandomWalk => c"random-walk",
        Algorithm::IBug => c"ibug",
        Algorithm::Sgba => c"sgba",
        Algorithm::TangentBug => c"tangentbug",
        Algorithm::TangentBugLook => c"tangentbug-look",
        Algorithm::WedgeBug => c"wedgebug",
        Algorithm::InsertBug => c"insertbug",
        Algorithm::VisBug21 => c"visbug21",
        Algorithm::RandomBug => c"randombug",
        Algorithm::CautiousBug => c"cautiousbug",
        Algorithm::FuzzyBug => c"fuzzybug",
    }
}

/// Builds `algorithm` in `mem` (the body of both init functions).
///
/// # Safety
/// As [`bugnav_controller_init`].
unsafe fn init(
    mem: *mut c_void,
    len: usize,
    algorithm: Result<Algorithm, BuildError>,
    params: *const Params,
    out: *mut *mut BugnavController,
) -> i32 {
    if mem.is_null() || params.is_null() {
        return BUGNAV_E_NULL;
    }
    let Ok(algorithm) = algorithm else {
        return BUGNAV_E_UNKNOWN_ALGORITHM;
    };
    // SAFETY: non-null; the caller's contract makes it a readable bugnav_params.
    let params = unsafe { *params };
    let build = match params.build_params() {
        Ok(b) => b,
        Err(e) => return e,
    };
    if algorithm.needs_ring() && params.ring_capacity == 0 {
        return BUGNAV_E_BAD_PARAMETER;
    }
    // SAFETY: a function of a plain integer.
    let need = unsafe { bugnav_controller_size(params.ring_capacity) };
    if need == 0 || len < need {
        return BUGNAV_E_TOO_SMALL;
    }
    if !(mem as usize).is_multiple_of(align_of::<Block>()) {
        return BUGNAV_E_MISALIGNED;
    }
    let block = Block {
        behaviour: Behaviour::build(algorithm, &build),
        ring_capacity: params.ring_capacity,
        magic: MAGIC,
    };
    // SAFETY: `mem` is aligned and at least `need >= size_of::<Block>()` bytes long.
    unsafe { mem.cast::<Block>().write(block) };
    if !out.is_null() {
        // SAFETY: non-null; the caller's contract makes it writable.
        unsafe { *out = mem.cast::<BugnavController>() };
    }
    BUGNAV_OK
}

c_functions! {
    /// Bytes of memory a controller needs whose ring holds at most ring_capacity rays
    /// (0 on the paper's robot): the same for every behaviour, so one block fits any.
    /// Returns 0 if ring_capacity is above BUGNAV_RING_MAX_RAYS.
    ///
    /// # Safety
    /// None needed: it reads no memory.
    pub unsafe fn bugnav_controller_size(ring_capacity: u32 as "uint32_t") -> usize as "size_t" {
        if ring_capacity as usize > OMNI_MAX_RAYS {
            return 0;
        }
        size_of::<Block>() + ring_capacity as usize * size_of::<Range>()
    }

    /// The alignment the controller's memory needs, bytes (8: a double's).
    ///
    /// # Safety
    /// None needed: it reads no memory.
    pub unsafe fn bugnav_controller_align() -> usize as "size_t" {
        align_of::<Block>()
    }

    /// Builds the behaviour registered as `algorithm` (a NUL-terminated name such as
    /// "alg2"; bugnav_algorithm_name lists them) in the len bytes at mem, from params,
    /// and stores the handle (mem itself) in *out if out is not NULL. Returns BUGNAV_OK,
    /// or BUGNAV_E_NULL, BUGNAV_E_UNKNOWN_ALGORITHM, BUGNAV_E_BAD_PARAMETER (also: a
    /// behaviour that needs the omnidirectional ring with ring_capacity 0),
    /// BUGNAV_E_TOO_SMALL (len below bugnav_controller_size(params->ring_capacity)) or
    /// BUGNAV_E_MISALIGNED; on an error the memory is left as it was. The memory is the
    /// caller's: re-initialise it to restart, reuse or free it when done (no clean-up).
    ///
    /// # Safety
    /// mem is NULL or len writable bytes; algorithm NULL or a NUL-terminated string;
    /// params NULL or a bugnav_params; out NULL or writable.
    pub unsafe fn bugnav_controller_init(
        mem: *mut c_void as "void *",
        len: usize as "size_t",
        algorithm: *const c_char as "const char *",
        params: *const Params as "const bugnav_params *",
        out: *mut *mut BugnavController as "bugnav_controller **",
    ) -> i32 as "int32_t" {
        if algorithm.is_null() {
            return BUGNAV_E_NULL;
        }
        // SAFETY: non-null and NUL-terminated by the caller's contract.
        let name = unsafe { CStr::from_ptr(algorithm) };
        let found = name
            .to_str()
            .ok()
            .and_then(Algorithm::from_name)
            .ok_or(BuildError::UnknownAlgorithm);
        // SAFETY: the caller's contract is init's.
        unsafe { init(mem, len, found, params, out) }
    }

    /// bugnav_controller_init with the behaviour's number (BUGNAV_ALGO_*) for its name.
    ///
    /// # Safety
    /// As bugnav_controller_init.
    pub unsafe fn bugnav_controller_init_id(
        mem: *mut c_void as "void *",
        len: usize as "size_t",
        algorithm: u32 as "uint32_t",
        params: *const Params as "const bugnav_params *",
        out: *mut *mut BugnavController as "bugnav_controller **",
    ) -> i32 as "int32_t" {
        let found = Algorithm::from_id(algorithm).ok_or(BuildError::UnknownAlgorithm);
        // SAFETY: the caller's contract is init's.
        unsafe { init(mem, len, found, params, out) }
    }

    /// One control tick: computes the command for this tick's observation into *out.
    /// Returns BUGNAV_OK, or BUGNAV_E_NULL, BUGNAV_E_NOT_INITIALISED, or
    /// BUGNAV_E_BAD_OBSERVATION (ring_len neither 0 nor within BUGNAV_RING_MIN_RAYS and
    /// the controller's ring capacity, ring NULL with ring_len above 0, a ring
    /// behaviour given no ring, a heading, position, target or beacon value that is not
    /// finite, or a negative range); on an error the controller and *out are unchanged.
    ///
    /// # Safety
    /// ctrl NULL or a handle from bugnav_controller_init whose memory is still the
    /// controller's; obs NULL or a bugnav_observation whose ring points to ring_len
    /// doubles outside the controller's memory; out NULL or writable.
    pub unsafe fn bugnav_controller_step(
        ctrl: *mut BugnavController as "bugnav_controller *",
        obs: *const Observation as "const bugnav_observation *",
        out: *mut Twist as "bugnav_twist *",
    ) -> i32 as "int32_t" {
        if obs.is_null() || out.is_null() {
            return BUGNAV_E_NULL;
        }
        // SAFETY: the caller's contract on ctrl.
        let capacity = match unsafe { block(ctrl) } {
            Ok(b) => b.ring_capacity as usize,
            Err(e) => return e,
        };
        // SAFETY: non-null; a bugnav_observation by the caller's contract.
        let o = unsafe { &*obs };
        let n = o.ring_len as usize;
        let ring_ok = n == 0 || (n >= OMNI_MIN_RAYS && n <= capacity && !o.ring.is_null());
        let scalars = [
            o.heading,
            o.position_x,
            o.position_y,
            o.target_rel_x,
            o.target_rel_y,
            o.target_range,
            o.target_bearing,
            o.beacon_intensity,
            o.beacon_bearing,
        ];
        // Finite as the controllers' `Real` (under the feature `f32`, a double beyond
        // `f32`'s range is refused too; the same test as `is_finite` otherwise).
        let finite = scalars.iter().all(|&x| from_f64(x).is_finite());
        if !ring_ok || !finite || o.scan.iter().any(|&d| d < 0.0) {
            return BUGNAV_E_BAD_OBSERVATION;
        }
        // SAFETY: non-null (or n = 0) and ring_len doubles by the caller's contract.
        let ring_in = unsafe { doubles(o.ring, n) };
        if ring_in.iter().any(|&d| d < 0.0) {
            return BUGNAV_E_BAD_OBSERVATION;
        }
        let block = ctrl.cast::<Block>();
        // SAFETY: `block` checked it; nothing else refers to the block during the call.
        let behaviour = unsafe { &mut (*block).behaviour };
        if n == 0 && behaviour.algorithm().needs_ring() {
            return BUGNAV_E_BAD_OBSERVATION;
        }
        // SAFETY: the caller's block is bugnav_controller_size(capacity) bytes, so
        // `capacity` readings follow the block; n <= capacity; the ring is readable.
        let ring = unsafe { convert_ring(block, o.ring, n) };
        let CoreTwist { v, w } = step_core(behaviour, o, ring);
        // SAFETY: non-null and writable by the caller's contract.
        unsafe {
            *out = Twist {
                v: to_f64(v),
                w: to_f64(w),
            }
        };
        BUGNAV_OK
    }

    /// What happened in the last step, as BUGNAV_EVENT_* bits, into *events (0 before
    /// the first step). Returns BUGNAV_OK, BUGNAV_E_NULL or BUGNAV_E_NOT_INITIALISED.
    ///
    /// # Safety
    /// ctrl as for bugnav_controller_step; events NULL or writable.
    pub unsafe fn bugnav_controller_events(
        ctrl: *const BugnavController as "const bugnav_controller *",
        events: *mut u32 as "uint32_t *",
    ) -> i32 as "int32_t" {
        if events.is_null() {
            return BUGNAV_E_NULL;
        }
        // SAFETY: the caller's contract on ctrl.
        let b = match unsafe { block(ctrl) } {
            Ok(b) => &b.behaviour,
            Err(e) => return e,
        };
        let bits = event_bits(b.events(), b.unreachable());
        // SAFETY: non-null and writable by the caller's contract.
        unsafe { *events = bits };
        BUGNAV_OK
    }

    /// Copies the name of the state the last step ended in (as trajectories record it,
    /// e.g. "wall_following") into buf as a NUL-terminated string of at most len bytes.
    /// Returns BUGNAV_OK, BUGNAV_E_NULL, BUGNAV_E_NOT_INITIALISED, or BUGNAV_E_TOO_SMALL
    /// when the name was cut to fit (32 bytes always suffice).
    ///
    /// # Safety
    /// ctrl as for bugnav_controller_step; buf NULL or len writable bytes.
    pub unsafe fn bugnav_controller_state_label(
        ctrl: *const BugnavController as "const bugnav_controller *",
        buf: *mut c_char as "char *",
        len: usize as "size_t",
    ) -> i32 as "int32_t" {
        if buf.is_null() {
            return BUGNAV_E_NULL;
        }
        // SAFETY: the caller's contract on ctrl.
        let label = match unsafe { block(ctrl) } {
            Ok(b) => b.behaviour.state_label().as_bytes(),
            Err(e) => return e,
        };
        if len == 0 {
            return BUGNAV_E_TOO_SMALL;
        }
        let n = label.len().min(len - 1);
        // SAFETY: n + 1 <= len writable bytes; the label is not in the caller's buffer.
        unsafe {
            core::ptr::copy_nonoverlapping(label.as_ptr().cast::<c_char>(), buf, n);
            *buf.add(n) = 0;
        }
        if n < label.len() { BUGNAV_E_TOO_SMALL } else { BUGNAV_OK }
    }

    /// The number (BUGNAV_ALGO_*) of the behaviour ctrl runs, or -1 if ctrl is not an
    /// initialised controller.
    ///
    /// # Safety
    /// ctrl as for bugnav_controller_step.
    pub unsafe fn bugnav_controller_algorithm(
        ctrl: *const BugnavController as "const bugnav_controller *",
    ) -> i32 as "int32_t" {
        // SAFETY: the caller's contract on ctrl.
        match unsafe { block(ctrl) } {
            Ok(b) => b.behaviour.algorithm() as i32,
            Err(_) => -1,
        }
    }

    /// The NUL-terminated registered name of behaviour number id ("wf", "alg2", ...),
    /// or NULL if there is none. The string is static.
    ///
    /// # Safety
    /// None needed: it reads no memory.
    pub unsafe fn bugnav_algorithm_name(id: u32 as "uint32_t") -> *const c_char as "const char *" {
        match Algorithm::from_id(id) {
            Some(a) => c_name(a).as_ptr(),
            None => core::ptr::null(),
        }
    }

    /// The number of the behaviour registered as name (NUL-terminated), or -1.
    ///
    /// # Safety
    /// name NULL or a NUL-terminated string.
    pub unsafe fn bugnav_algorithm_id(name: *const c_char as "const char *") -> i32 as "int32_t" {
        if name.is_null() {
            return -1;
        }
        // SAFETY: non-null and NUL-terminated by the caller's contract.
        let name = unsafe { CStr::from_ptr(name) };
        match name.to_str().ok().and_then(Algorithm::from_name) {
            Some(a) => a as i32,
            None => -1,
        }
    }

    /// The 24 readings of the paper's layout as the omnidirectional ring of ring_len
    /// rays sees them (what the simulator gives the ring robot as its scan), into the
    /// 24 doubles at out, out of range as INFINITY. It uses ctrl's ring storage as
    /// scratch (no stack of ring size), so ring_len is bounded by its ring capacity. Returns
    /// BUGNAV_OK, BUGNAV_E_NULL, BUGNAV_E_NOT_INITIALISED, or BUGNAV_E_BAD_OBSERVATION
    /// if ring_len is neither 0 nor within BUGNAV_RING_MIN_RAYS and the capacity.
    ///
    /// # Safety
    /// ctrl as for bugnav_controller_step; ring NULL or ring_len readable doubles
    /// outside the controller's memory; out NULL or 24 writable doubles.
    pub unsafe fn bugnav_controller_scan_from_ring(
        ctrl: *mut BugnavController as "bugnav_controller *",
        ring: *const f64 as "const double *",
        ring_len: u32 as "uint32_t",
        out: *mut f64 as "double *",
    ) -> i32 as "int32_t" {
        let n = ring_len as usize;
        if out.is_null() || (n > 0 && ring.is_null()) {
            return BUGNAV_E_NULL;
        }
        // SAFETY: the caller's contract on ctrl.
        let capacity = match unsafe { block(ctrl) } {
            Ok(b) => b.ring_capacity as usize,
            Err(e) => return e,
        };
        if n != 0 && !(OMNI_MIN_RAYS..=capacity).contains(&n) {
            return BUGNAV_E_BAD_OBSERVATION;
        }
        // SAFETY: as in bugnav_controller_step: n <= capacity slots follow the block,
        // and ring_len doubles are readable.
        let readings = unsafe { convert_ring(ctrl.cast::<Block>(), ring, n) };
        let scan = Scan::from_ring(readings);
        for (i, r) in scan.rays.iter().enumerate() {
            // SAFETY: i < 24 writable doubles.
            unsafe { *out.add(i) = r.distance().map_or(f64::INFINITY, to_f64) };
        }
        BUGNAV_OK
    }

    /// A one-line English description of a BUGNAV_* status (static, NUL-terminated).
    ///
    /// # Safety
    /// None needed: it reads no memory.
    pub unsafe fn bugnav_status_message(status: i32 as "int32_t") -> *const c_char as "const char *" {
        status_message(status).as_ptr()
    }
}

/// The text of a status ([`bugnav_status_message`]).
pub fn status_message(status: i32) -> &'static CStr {
    match status {
        BUGNAV_OK => c"success",
        BUGNAV_E_NULL => c"a pointer that must not be NULL was NULL",
        BUGNAV_E_UNKNOWN_ALGORITHM => c"unknown algorithm (bugnav_algorithm_name lists the names)",
        BUGNAV_E_TOO_SMALL => c"the memory block or buffer is too small",
        BUGNAV_E_MISALIGNED => c"the memory block is not aligned to bugnav_controller_align()",
        BUGNAV_E_BAD_PARAMETER => c"a build parameter is out of its domain",
        BUGNAV_E_NOT_INITIALISED => c"not a controller built by bugnav_controller_init",
        BUGNAV_E_BAD_OBSERVATION => c"an observation is out of its domain",
        _ => c"unknown status",
    }
}

/// Stops a bare-metal build on a panic, which the checks above leave no way to reach:
/// a static library for a microcontroller must bring a handler, and looping leaves the
/// robot's watchdog in charge. Rust firmware that depends on this crate uses it too
/// (cargo builds the static library for it as well, so the feature cannot be turned
/// off there); a C firmware links the library with its own code and no Rust handler.
#[cfg(all(target_os = "none", feature = "panic-handler", not(test)))]
#[panic_handler]
fn panic(_: &core::panic::PanicInfo) -> ! {
    loop {
        core::hint::spin_loop();
    }
}
