//! What both firmware programs share: lines sent to the host over semihosting, and the
//! stack's high-water mark by painting.

use core::fmt::Write;

use cortex_m_semihosting::hio;

/// The pattern painted on the unused stack.
pub const PAINT: u32 = 0xC0FF_EE42;
/// How far below the top frame the stack is painted, bytes: well above what a replay
/// takes (a few KiB), well below the 4 MiB of RAM.
pub const PAINT_DEPTH: usize = 64 * 1024;
/// Bytes left unpainted just below the stack pointer, for the painting's own frame.
pub const PAINT_GAP: usize = 256;

/// A line of text gathered before one semihosting write (each write is a trap to the
/// host, so one per line keeps the run fast).
pub struct Line {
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
    /// An empty line.
    pub const fn new() -> Line {
        Line {
            buf: [0; 256],
            len: 0,
        }
    }

    /// Empties the line, for a new one.
    pub fn clear(&mut self) {
        self.len = 0;
    }

    /// Sends the line to the host's standard output and empties it.
    pub fn flush(&mut self) {
        if let Ok(mut out) = hio::hstdout() {
            // Nothing else can be done on this target when the host stops listening.
            let _ = out.write_all(&self.buf[..self.len]);
        }
        self.len = 0;
    }
}

/// The stack pointer.
#[inline(always)]
pub fn stack_pointer() -> usize {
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
pub fn paint(top: usize) {
    paint_range(top - PAINT_DEPTH, stack_pointer() - PAINT_GAP);
}

/// Bytes of stack below `top` that were written since [`paint`]: from the lowest word
/// that no longer holds the pattern.
pub fn high_water(top: usize) -> usize {
    top - lowest_written(top - PAINT_DEPTH, top)
}

/// How deep below the caller's stack pointer [`paint_below`] paints, bytes: well beyond
/// the deepest control step (about 1 KiB).
pub const STEP_PAINT_DEPTH: usize = 8 * 1024;

/// Paints the [`STEP_PAINT_DEPTH`] bytes below `sp`, the caller's stack pointer, for
/// [`written_below`] to measure the stack of what the caller calls next. Inlined, so that
/// no frame of its own sits in them (nothing is kept below the stack pointer on a
/// Cortex-M; an interrupt's frame there is stack that a call may meet as well).
#[inline(always)]
pub fn paint_below(sp: usize) {
    paint_range(sp - STEP_PAINT_DEPTH, sp);
}

/// The bytes below `sp` written since [`paint_below`]`(sp)`.
#[inline(always)]
pub fn written_below(sp: usize) -> usize {
    sp - lowest_written(sp - STEP_PAINT_DEPTH, sp)
}

/// Writes the pattern on the words from `low` up to `high` (word-aligned, unused stack).
#[inline(always)]
fn paint_range(low: usize, high: usize) {
    let mut a = low;
    while a < high {
        // SAFETY: unused stack (below every live frame), word-aligned, in RAM.
        unsafe { core::ptr::write_volatile(a as *mut u32, PAINT) };
        a += 4;
    }
}

/// The lowest address from `low` up to `high` whose word no longer holds the pattern
/// (`high` if none).
#[inline(always)]
fn lowest_written(low: usize, high: usize) -> usize {
    let mut a = low;
    // SAFETY: painted words, word-aligned, in RAM.
    while a < high && unsafe { core::ptr::read_volatile(a as *const u32) } == PAINT {
        a += 4;
    }
    a
}
