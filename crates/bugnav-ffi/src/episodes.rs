//! Recorded episodes: what a controller saw and answered in each tick of a simulated
//! run, in a plain little-endian file that C reads as easily as Rust (the C test
//! program, tests/c/replay.c, and the firmware replay these files).
//!
//! The simulator records them (tests/record/mod.rs, `cargo run -p bugnav-ffi --example
//! record`); this module reads them without a heap, so the firmware can too.
//!
//! Layout, every number little-endian, no padding:
//!
//! | part | contents |
//! |---|---|
//! | file | `b"BUGNAVEP"`, version `u32` (1), episode count `u32`, the episodes |
//! | episode | name length `u32` and the algorithm's name; seed `u64`; tick rate, false-positive and false-negative probability per tick `f64`; false-negative model `u32` (`BUGNAV_FN_*`); ring rays `u32` (0 on the paper's robot); tick count `u32`; the ticks |
//! | tick | tick `u32`; heading, position x, y, target rel x, y, range, bearing, beacon intensity, bearing (9 `f64`); the 24 scan readings; the ring's readings (`f64`, out of range as +infinity); then the recording: v, w `f64`, events `u32` (`BUGNAV_EVENT_*`), state label length `u32` and bytes |

use crate::{Observation, Params};
use bugnav_core::Observation as CoreObservation;
use bugnav_core::sensors::{NUM_RAYS, Range};

/// The file's first bytes.
pub const MAGIC: &[u8; 8] = b"BUGNAVEP";
/// The layout's version.
pub const VERSION: u32 = 1;

/// Why a file is not a recording.
#[derive(Clone, Copy, Debug, PartialEq, Eq, thiserror::Error)]
pub enum FormatError {
    /// It does not start with [`MAGIC`].
    #[error("not a recorded-episodes file (no BUGNAVEP magic)")]
    BadMagic,
    /// Another version of the layout.
    #[error("recorded-episodes file of version {0}; this reader reads version 1")]
    BadVersion(u32),
    /// It ends in the middle of something.
    #[error("recorded-episodes file cut short")]
    Truncated,
    /// A name or label is not UTF-8.
    #[error("recorded-episodes file with a name that is not UTF-8")]
    BadText,
    /// Bytes after the last episode.
    #[error("recorded-episodes file with bytes after its last episode")]
    TrailingBytes,
}

/// A little-endian reader over a byte slice.
#[derive(Clone, Copy, Debug)]
struct Reader<'a> {
    rest: &'a [u8],
}

impl<'a> Reader<'a> {
    fn take(&mut self, n: usize) -> Result<&'a [u8], FormatError> {
        if self.rest.len() < n {
            return Err(FormatError::Truncated);
        }
        let (a, b) = self.rest.split_at(n);
        self.rest = b;
        Ok(a)
    }
    fn array<const N: usize>(&mut self) -> Result<[u8; N], FormatError> {
        let mut a = [0; N];
        a.copy_from_slice(self.take(N)?);
        Ok(a)
    }
    fn u32(&mut self) -> Result<u32, FormatError> {
        Ok(u32::from_le_bytes(self.array()?))
    }
    fn u64(&mut self) -> Result<u64, FormatError> {
        Ok(u64::from_le_bytes(self.array()?))
    }
    fn f64(&mut self) -> Result<f64, FormatError> {
        Ok(f64::from_le_bytes(self.array()?))
    }
    fn text(&mut self) -> Result<&'a str, FormatError> {
        let n = self.u32()? as usize;
        core::str::from_utf8(self.take(n)?).map_err(|_| FormatError::BadText)
    }
}

/// A recorded-episodes file, checked whole when opened.
///
/// ```
/// use bugnav_ffi::episodes::{Episodes, FormatError};
/// let mut file = b"BUGNAVEP".to_vec();
/// file.extend(1u32.to_le_bytes());
/// file.extend(0u32.to_le_bytes());
/// assert_eq!(Episodes::parse(&file).unwrap().iter().count(), 0);
/// assert_eq!(Episodes::parse(&file[..10]).unwrap_err(), FormatError::Truncated);
/// ```
#[derive(Clone, Copy, Debug)]
pub struct Episodes<'a> {
    count: u32,
    body: &'a [u8],
}

impl<'a> Episodes<'a> {
    /// Opens `bytes`, checking every episode and tick (so that iterating cannot fail).
    pub fn parse(bytes: &'a [u8]) -> Result<Episodes<'a>, FormatError> {
        let mut r = Reader { rest: bytes };
        if r.take(8).map_err(|_| FormatError::BadMagic)? != MAGIC {
            return Err(FormatError::BadMagic);
        }
        let version = r.u32()?;
        if version != VERSION {
            return Err(FormatError::BadVersion(version));
        }
        let count = r.u32()?;
        let body = r.rest;
        for _ in 0..count {
            let e = Episode::read(&mut r)?;
            let mut t = e.ticks();
            for _ in 0..e.tick_count {
                Tick::read(&mut t.r, e.ring_len)?;
            }
            r = t.r;
        }
        if !r.rest.is_empty() {
            return Err(FormatError::TrailingBytes);
        }
        Ok(Episodes { count, body })
    }

    /// Number of episodes.
    pub fn len(&self) -> usize {
        self.count as usize
    }

    /// True if there are none.
    pub fn is_empty(&self) -> bool {
        self.count == 0
    }

    /// The episodes, in the file's order.
    pub fn iter(&self) -> impl Iterator<Item = Episode<'a>> + use<'a> {
        let mut r = Reader { rest: self.body };
        (0..self.count).map_while(move |_| {
            let e = Episode::read(&mut r).ok()?;
            let mut t = e.ticks();
            for _ in 0..e.tick_count {
                Tick::read(&mut t.r, e.ring_len).ok()?;
            }
            r = t.r;
            Some(e)
        })
    }
}

/// One recorded episode.
#[derive(Clone, Copy, Debug)]
pub struct Episode<'a> {
    /// The registered name of the behaviour that was recorded.
    pub algorithm: &'a str,
    /// Its build parameters (`ring_capacity` is the ring's rays).
    pub params: Params,
    /// Rays of the ring (0 on the paper's robot).
    pub ring_len: u32,
    /// Recorded ticks.
    pub tick_count: u32,
    ticks: &'a [u8],
}

impl<'a> Episode<'a> {
    fn read(r: &mut Reader<'a>) -> Result<Episode<'a>, FormatError> {
        let algorithm = r.text()?;
        let seed = r.u64()?;
        let tick_rate = r.f64()?;
        let false_positive = r.f64()?;
        let false_negative = r.f64()?;
        let false_negative_model = r.u32()?;
        let ring_len = r.u32()?;
        let tick_count = r.u32()?;
        Ok(Episode {
            algorithm,
            params: Params {
                seed,
                tick_rate,
                false_positive,
                false_negative,
                false_negative_model,
                ring_capacity: ring_len,
            },
            ring_len,
            tick_count,
            ticks: r.rest,
        })
    }

    /// The ticks, in order.
    pub fn ticks(&self) -> Ticks<'a> {
        Ticks {
            r: Reader { rest: self.ticks },
            left: self.tick_count,
            ring_len: self.ring_len,
        }
    }
}

/// The ticks of an [`Episode`].
#[derive(Clone, Copy, Debug)]
pub struct Ticks<'a> {
    r: Reader<'a>,
    left: u32,
    ring_len: u32,
}

impl<'a> Iterator for Ticks<'a> {
    type Item = Tick<'a>;
    fn next(&mut self) -> Option<Tick<'a>> {
        if self.left == 0 {
            return None;
        }
        self.left -= 1;
        // Checked whole by Episodes::parse: a failure here would be a bug; it ends
        // the ticks rather than panic.
        Tick::read(&mut self.r, self.ring_len).ok()
    }
}

/// One recorded tick: the observation and what the controller answered.
#[derive(Clone, Copy, Debug)]
pub struct Tick<'a> {
    /// The observation, with `ring` NULL: the readings are in [`Tick::ring_into`].
    pub observation: Observation,
    ring: &'a [u8],
    /// The recorded command's forward speed.
    pub v: f64,
    /// The recorded command's turn rate.
    pub w: f64,
    /// The recorded `BUGNAV_EVENT_*` bits.
    pub events: u32,
    /// The recorded state label.
    pub label: &'a str,
}

impl<'a> Tick<'a> {
    fn read(r: &mut Reader<'a>, ring_len: u32) -> Result<Tick<'a>, FormatError> {
        let tick = r.u32()?;
        let mut scalars = [0.0; 9];
        for s in &mut scalars {
            *s = r.f64()?;
        }
        let mut scan = [0.0; NUM_RAYS];
        for s in &mut scan {
            *s = r.f64()?;
        }
        let ring = r.take(8 * ring_len as usize)?;
        let [
            heading,
            position_x,
            position_y,
            target_rel_x,
            target_rel_y,
            target_range,
            target_bearing,
            beacon_intensity,
            beacon_bearing,
        ] = scalars;
        Ok(Tick {
            observation: Observation {
                tick,
                ring_len,
                scan,
                heading,
                position_x,
                position_y,
                target_rel_x,
                target_rel_y,
                target_range,
                target_bearing,
                beacon_intensity,
                beacon_bearing,
                ring: core::ptr::null(),
            },
            ring,
            v: r.f64()?,
            w: r.f64()?,
            events: r.u32()?,
            label: r.text()?,
        })
    }

    /// Copies the ring's readings into `buf` and returns them, or `None` if `buf` is
    /// shorter than the ring.
    pub fn ring_into<'b>(&self, buf: &'b mut [f64]) -> Option<&'b [f64]> {
        let out = buf.get_mut(..self.ring.len() / 8)?;
        for (d, v) in out.iter_mut().zip(self.ring_values()) {
            *d = v;
        }
        Some(out)
    }

    /// The ring's readings, decoded in order.
    fn ring_values(&self) -> impl Iterator<Item = f64> + '_ {
        self.ring.chunks_exact(8).map(|b| {
            let mut a = [0; 8];
            a.copy_from_slice(b);
            f64::from_le_bytes(a)
        })
    }

    /// The core's observation of this tick, its ring's readings converted into `ring` as
    /// the C interface converts them ([`crate::reading`]), or `None` if `ring` is shorter
    /// than the recorded ring: what a harness steps a controller with directly.
    pub fn to_core<'b>(&self, ring: &'b mut [Range]) -> Option<CoreObservation<'b>> {
        let out = ring.get_mut(..self.ring.len() / 8)?;
        for (r, v) in out.iter_mut().zip(self.ring_values()) {
            *r = crate::reading(v);
        }
        Some(self.observation.to_core(out))
    }
}
