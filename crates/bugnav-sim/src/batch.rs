//! Rays cast in batches: SIMD over rays, chosen at run time from what the CPU has.
//!
//! A scan casts runs of rays that share a wall: the ring's consecutive rays across a
//! wall's angle, the wedge's groups of four. [`Kernel`] casts such a run as
//! [`ray_segment_lanes`] does, with one of two pieces of code:
//!
//! - **portable**: plain Rust, which the compiler vectorises as the target allows (SSE2
//!   lanes of two on any x86-64);
//! - **AVX**: four rays at a time in 256-bit registers, on x86-64 CPUs that have AVX,
//!   detected once at run time (`is_x86_feature_detected!`).
//!
//! Both do the same IEEE operations in the same order for each ray (a multiply and a
//! subtract never fuse into one rounding: Rust does not contract them, and the AVX code
//! calls no FMA), and keep a hit only where it is strictly nearer than the best so far,
//! so they give the same bits; `crates/bugnav-study/tests/wedge_scan.rs` and the tests
//! below compare them on random rays and walls and along real trajectories.
//! `BUGNAV_SIMD=portable` in the environment makes [`Kernel::detect`] choose the
//! portable code, to compare the two on one machine.
//!
//! The wedge scan casts with [`Kernel::detect`]'s choice (AVX there halves the scan's
//! instructions and is a third faster per tick). The ring scan defaults to the portable
//! code: on the development machine the AVX one, though fewer instructions, is no faster
//! per scan (see `RingSensors::new`).
//!
//! Code compiled for AVX must not hold SSE2 instructions: `libm`'s square root is SSE2
//! assembly, and one such instruction among AVX ones stalls the CPU here (it made the
//! AVX ring scan take 4.3 against 1.9 us); the scans take their square roots from
//! [`crate::geometry::norm`], the standard library's, which compiles to AVX's form.

use crate::geometry::{RayLanes, Segment, ray_segment_lanes};

/// Which code casts a batch of rays; see the [module documentation](self).
///
/// ```
/// use bugnav_sim::batch::Kernel;
/// use bugnav_sim::geometry::{RayLanes, Segment, Vec2};
/// let seg = Segment::new(Vec2::new(1.0, -1.0), Vec2::new(1.0, 1.0));
/// let (ox, oy, dx, dy) = ([0.0; 5], [0.0; 5], [1.0, 0.0, 1.0, 1.0, -1.0], [0.0, 1.0, 0.5, -0.5, 0.0]);
/// let rays = RayLanes { ox: &ox, oy: &oy, dx: &dx, dy: &dy };
/// let mut want = [f64::INFINITY; 5];
/// Kernel::portable().segment(rays, &seg, &mut want);
/// assert_eq!(want, [1.0, f64::INFINITY, 1.0, 1.0, f64::INFINITY]);
/// for kernel in Kernel::available() {
///     let mut got = [f64::INFINITY; 5];
///     kernel.segment(rays, &seg, &mut got);
///     assert_eq!(got.map(f64::to_bits), want.map(f64::to_bits), "{kernel:?}");
/// }
/// ```
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Kernel(Code);

/// The kernels; private, so that the AVX one is only ever made where the CPU has AVX.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
enum Code {
    Portable,
    #[cfg(target_arch = "x86_64")]
    Avx,
}

impl Kernel {
    /// The portable code, on every target.
    pub const fn portable() -> Kernel {
        Kernel(Code::Portable)
    }

    /// The AVX code, if this CPU has AVX.
    pub fn avx() -> Option<Kernel> {
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx") {
            return Some(Kernel(Code::Avx));
        }
        None
    }

    /// The fastest kernel this CPU runs, unless `BUGNAV_SIMD=portable` asks for the
    /// portable one (decided once per process).
    pub fn detect() -> Kernel {
        static CHOSEN: std::sync::OnceLock<Kernel> = std::sync::OnceLock::new();
        *CHOSEN.get_or_init(|| {
            let forced = std::env::var_os("BUGNAV_SIMD").is_some_and(|v| v == "portable");
            if forced {
                Kernel::portable()
            } else {
                Kernel::avx().unwrap_or(Kernel::portable())
            }
        })
    }

    /// Every kernel this CPU runs, the portable one first.
    pub fn available() -> impl Iterator<Item = Kernel> {
        std::iter::once(Kernel::portable()).chain(Kernel::avx())
    }

    /// True for the portable code.
    pub fn is_portable(self) -> bool {
        self.0 == Code::Portable
    }

    /// Casts every ray of `rays` against `seg`, lowering `best[j]` to ray `j`'s hit
    /// where it is nearer: [`ray_segment_lanes`], with this kernel's code.
    #[inline]
    pub fn segment(self, rays: RayLanes<'_>, seg: &Segment, best: &mut [f64]) {
        match self.0 {
            Code::Portable => ray_segment_lanes(rays, seg, best),
            #[cfg(target_arch = "x86_64")]
            // SAFETY: `Code::Avx` is only made by `Kernel::avx`, where the CPU has AVX.
            Code::Avx => unsafe { avx::segment(rays, seg, best) },
        }
    }
}

/// A kernel's casts, for code compiled once per kernel: a scan's loop, generic over
/// this, is inlined into a function that enables the kernel's CPU features, so that the
/// casts inline into it (see `RangeSensors::scan`).
///
/// # Safety
/// The casts may use CPU features the kernel needs ([`AvxCasts`]: AVX): they must be
/// called only where the CPU has them, that is from code reached through a
/// non-portable [`Kernel`].
pub(crate) trait Casts {
    /// True if [`Casts::set`] casts whole groups of four: then choosing single rays
    /// within a group saves nothing.
    const GROUPS: bool;
    /// [`Kernel::segment`].
    ///
    /// # Safety
    /// As the trait's.
    unsafe fn segment(rays: RayLanes<'_>, seg: &Segment, best: &mut [f64]);
    /// The rays of `set` (bit `j` for ray `j` of 24) against `seg`, and perhaps others
    /// of the 24 too (casting a ray that cannot meet the wall changes nothing).
    ///
    /// # Safety
    /// As the trait's.
    unsafe fn set(rays: RayLanes<'_>, seg: &Segment, set: u32, best: &mut [f64; 24]);
}

/// The portable casts: the rays of a set one by one.
pub(crate) struct PortableCasts;

impl Casts for PortableCasts {
    const GROUPS: bool = false;

    #[inline(always)]
    unsafe fn segment(rays: RayLanes<'_>, seg: &Segment, best: &mut [f64]) {
        ray_segment_lanes(rays, seg, best);
    }

    #[inline(always)]
    unsafe fn set(rays: RayLanes<'_>, seg: &Segment, mut set: u32, best: &mut [f64; 24]) {
        while set != 0 {
            let j = set.trailing_zeros() as usize;
            set &= set - 1;
            if let Some(t) = crate::geometry::ray_segment(&rays.ray(j), seg)
                && t < best[j]
            {
                best[j] = t;
            }
        }
    }
}

/// The AVX casts: a set's rays by the groups of four they fall in.
#[cfg(target_arch = "x86_64")]
pub(crate) struct AvxCasts;

#[cfg(target_arch = "x86_64")]
impl Casts for AvxCasts {
    const GROUPS: bool = true;

    #[inline(always)]
    unsafe fn segment(rays: RayLanes<'_>, seg: &Segment, best: &mut [f64]) {
        // SAFETY: the caller's (the trait's): the CPU has AVX.
        unsafe { avx::segment(rays, seg, best) }
    }

    #[inline(always)]
    unsafe fn set(rays: RayLanes<'_>, seg: &Segment, set: u32, best: &mut [f64; 24]) {
        use std::arch::x86_64::*;
        let (ox, oy, dx, dy) = (
            &rays.ox[..24],
            &rays.oy[..24],
            &rays.dx[..24],
            &rays.dy[..24],
        );
        for g in (0..24).step_by(4) {
            if set >> g & 0xf == 0 {
                continue;
            }
            // SAFETY: the CPU has AVX (the caller's promise); `g + 4 <= 24`, the
            // slices' length.
            unsafe {
                let four = |s: &[f64]| _mm256_loadu_pd(s.as_ptr().add(g));
                let b = avx::segment4([four(ox), four(oy), four(dx), four(dy)], seg, four(best));
                _mm256_storeu_pd(best.as_mut_ptr().add(g), b);
            }
        }
    }
}

/// The AVX code. Every function needs a CPU with AVX: callers check [`Kernel`]'s code.
#[cfg(target_arch = "x86_64")]
pub(crate) mod avx {
    use std::arch::x86_64::*;

    use crate::geometry::{RayLanes, Segment, ray_segment_lanes};

    /// [`ray_segment_lanes`] four rays at a time, the rest by it.
    ///
    /// # Safety
    /// The CPU must have AVX.
    #[inline]
    #[target_feature(enable = "avx")]
    pub(crate) unsafe fn segment(rays: RayLanes<'_>, seg: &Segment, best: &mut [f64]) {
        let n = best.len();
        let (ox, oy, dx, dy) = (&rays.ox[..n], &rays.oy[..n], &rays.dx[..n], &rays.dy[..n]);
        let mut j = 0;
        while j + 4 <= n {
            // SAFETY: `j + 4 <= n`, the length of all five slices.
            unsafe {
                let four = |s: &[f64]| _mm256_loadu_pd(s.as_ptr().add(j));
                let b = segment4([four(ox), four(oy), four(dx), four(dy)], seg, four(best));
                _mm256_storeu_pd(best.as_mut_ptr().add(j), b);
            }
            j += 4;
        }
        if j < n {
            let rest = RayLanes {
                ox: &ox[j..],
                oy: &oy[j..],
                dx: &dx[j..],
                dy: &dy[j..],
            };
            ray_segment_lanes(rest, seg, &mut best[j..]);
        }
    }

    /// Four rays (origins' x and y, directions' x and y) against `seg`: `best` lowered
    /// where a ray hits nearer, with [`ray_segment_lanes`]'s operations lane by lane.
    ///
    /// # Safety
    /// The CPU must have AVX.
    #[inline]
    #[target_feature(enable = "avx")]
    pub(crate) unsafe fn segment4(
        [ox, oy, dx, dy]: [__m256d; 4],
        seg: &Segment,
        best: __m256d,
    ) -> __m256d {
        let e = seg.b - seg.a;
        let (ex, ey) = (_mm256_set1_pd(e.x), _mm256_set1_pd(e.y));
        let (ax, ay) = (_mm256_set1_pd(seg.a.x), _mm256_set1_pd(seg.a.y));
        let (zero, one) = (_mm256_setzero_pd(), _mm256_set1_pd(1.0));
        let denom = _mm256_sub_pd(_mm256_mul_pd(dx, ey), _mm256_mul_pd(dy, ex));
        let (aox, aoy) = (_mm256_sub_pd(ax, ox), _mm256_sub_pd(ay, oy));
        let t = _mm256_div_pd(
            _mm256_sub_pd(_mm256_mul_pd(aox, ey), _mm256_mul_pd(aoy, ex)),
            denom,
        );
        let u = _mm256_div_pd(
            _mm256_sub_pd(_mm256_mul_pd(aox, dy), _mm256_mul_pd(aoy, dx)),
            denom,
        );
        // `denom != 0.0` is true for a NaN (unordered), the other tests false.
        let hit = _mm256_and_pd(
            _mm256_and_pd(
                _mm256_cmp_pd::<_CMP_NEQ_UQ>(denom, zero),
                _mm256_cmp_pd::<_CMP_GE_OQ>(t, zero),
            ),
            _mm256_and_pd(
                _mm256_cmp_pd::<_CMP_GE_OQ>(u, zero),
                _mm256_cmp_pd::<_CMP_LE_OQ>(u, one),
            ),
        );
        let nearer = _mm256_and_pd(hit, _mm256_cmp_pd::<_CMP_LT_OQ>(t, best));
        _mm256_blendv_pd(best, t, nearer)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::Vec2;

    /// A xorshift stream, for inputs only.
    struct Inputs(u64);
    impl Inputs {
        fn next(&mut self) -> f64 {
            self.0 ^= self.0 << 13;
            self.0 ^= self.0 >> 7;
            self.0 ^= self.0 << 17;
            (self.0 >> 11) as f64 / (1u64 << 53) as f64
        }
        /// Mostly coordinates in [-8, 8), now and then a round number, a zero of either
        /// sign, or a value shared with another lane: where ties and exact zeros are.
        fn coordinate(&mut self, shared: f64) -> f64 {
            match (self.next() * 10.0) as u32 {
                0 => (self.next() * 16.0).round() - 8.0,
                1 => 0.0,
                2 => -0.0,
                3 => shared,
                _ => self.next() * 16.0 - 8.0,
            }
        }
    }

    #[test]
    fn every_kernel_gives_the_portable_bits_on_random_rays_and_walls() {
        let mut r = Inputs(0x2545_f491_4f6c_dd1d);
        let kernels: Vec<Kernel> = Kernel::available().collect();
        if !kernels.iter().any(|k| !k.is_portable()) {
            eprintln!("this CPU has no AVX: only the portable code is checked");
        }
        for case in 0..20_000 {
            let n = 1 + case % 13;
            let shared = r.coordinate(1.0);
            let mut lanes: [Vec<f64>; 4] = Default::default();
            for lane in lanes.iter_mut() {
                for _ in 0..n {
                    lane.push(r.coordinate(shared));
                }
            }
            let seg = Segment::new(
                Vec2::new(r.coordinate(shared), r.coordinate(shared)),
                Vec2::new(r.coordinate(shared), r.coordinate(shared)),
            );
            let rays = RayLanes {
                ox: &lanes[0],
                oy: &lanes[1],
                dx: &lanes[2],
                dy: &lanes[3],
            };
            let start: Vec<f64> = (0..n)
                .map(|_| match (r.next() * 4.0) as u32 {
                    0 => f64::INFINITY,
                    1 => 0.0,
                    _ => r.next() * 4.0,
                })
                .collect();
            let mut want = start.clone();
            Kernel::portable().segment(rays, &seg, &mut want);
            for k in &kernels {
                let mut got = start.clone();
                k.segment(rays, &seg, &mut got);
                let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
                assert_eq!(
                    bits(&got),
                    bits(&want),
                    "{k:?}, case {case}: {rays:?} {seg:?}"
                );
            }
        }
    }

    #[test]
    fn a_hit_is_kept_only_where_strictly_nearer() {
        // Rays from a point on the wall, pointing away through it, hit it at -0.0 (a +0
        // over a negative denominator), which is not nearer than a best of +0.0.
        let seg = Segment::new(Vec2::new(0.0, -1.0), Vec2::new(0.0, 1.0));
        let (ox, oy, dx, dy) = ([0.0; 4], [0.0; 4], [-1.0; 4], [0.0; 4]);
        let rays = RayLanes {
            ox: &ox,
            oy: &oy,
            dx: &dx,
            dy: &dy,
        };
        let bits = |v: [f64; 4]| v.map(f64::to_bits);
        for k in Kernel::available() {
            let mut best = [0.0, f64::INFINITY, -0.0, 0.5];
            k.segment(rays, &seg, &mut best);
            assert_eq!(bits(best), bits([0.0, -0.0, -0.0, -0.0]), "{k:?}");
        }
    }
}
