//! The range-sensor layout the controllers are written for, and what one reading is.
//!
//! The authors modified the ARGoS FootBot's 24-reading proximity ring into single-beam
//! range sensors of 2 m (paper section 3.2, Fig. 10b; docs/as-run.md section 1.2). The indices
//! below are the ones the authors' Python code assumes:
//!
//! | index | ray | angle (rad, 0 = ahead, + = left) |
//! |---|---|---|
//! | 0 | front (unused by the paper's controllers) | 0 |
//! | 1 | left side, `range_left` | +pi/2 |
//! | 2 | back (unused) | pi |
//! | 3 | right side, `range_right` | -pi/2 |
//! | 4..=23 | front wedge, k = index - 4 | -0.52 + k * 1.04 / 19 |
//!
//! Index 23 (+0.52) is `range_front_left` and index 4 (-0.52) `range_front_right`: the
//! "front" ray of the wall follower is the wedge ray on the wall's side, at about 30 degrees.

use crate::real::{Real, from_f64};

/// Number of range readings in one scan.
pub const NUM_RAYS: usize = 24;
/// Index of the first of the 20 wedge rays.
pub const WEDGE_START: usize = 4;
/// Number of rays in the front wedge.
pub const WEDGE_LEN: usize = 20;
/// Half-angle of the front wedge, rad.
pub const WEDGE_HALF_ANGLE: Real = from_f64(double::WEDGE_HALF_ANGLE);
/// Maximum range of every ray, m: a longer distance reads [`Range::OutOfRange`].
pub const MAX_RANGE: Real = from_f64(double::MAX_RANGE);
/// The value the authors' code substitutes for an out-of-range reading. The as-run
/// controllers compute with it (e.g. the two-ray wall distance), so it is kept for them.
pub const AS_RUN_OUT_OF_RANGE: Real = 1000.0;

/// Index of the side ray.
pub const LEFT: usize = 1;
/// Index of the right side ray.
pub const RIGHT: usize = 3;
/// Index of the +0.52 rad wedge ray (front ray for a wall on the left).
pub const FRONT_LEFT: usize = 23;
/// Index of the -0.52 rad wedge ray (front ray for a wall on the right).
pub const FRONT_RIGHT: usize = 4;

/// Angle of ray `i` relative to the robot's heading, rad, anticlockwise positive: the
/// layout's [`double::ray_angle`] as a [`Real`].
///
/// ```
/// use bugnav_core::sensors::{ray_angle, LEFT, FRONT_LEFT};
/// assert_eq!(ray_angle(LEFT), bugnav_core::real::consts::FRAC_PI_2);
/// assert!((ray_angle(FRONT_LEFT) - 0.52).abs() < 1e-6);
/// ```
pub const fn ray_angle(i: usize) -> Real {
    from_f64(double::ray_angle(i))
}

/// All 24 ray angles, in index order.
pub const RAY_ANGLES: [Real; NUM_RAYS] = {
    let mut a = [0.0; NUM_RAYS];
    let mut i = 0;
    while i < NUM_RAYS {
        a[i] = ray_angle(i);
        i += 1;
    }
    a
};

/// Body radius of the FootBot the layouts are written for, m: every ray starts on the
/// body's surface, so a point seen at range `r` along a ray of world angle `a` lies at
/// `position + (BODY_RADIUS + r) * (cos a, sin a)`.
pub const BODY_RADIUS: Real = from_f64(double::BODY_RADIUS);

/// Rays of the omnidirectional ring unless the run says otherwise: 120, a 3 degree step,
/// about the wedge's 3.14 (docs/survey.md, "The two sensors").
pub const OMNI_DEFAULT_RAYS: usize = 120;
/// Fewest rays an omnidirectional ring may have: six, one every 60 degrees.
pub const OMNI_MIN_RAYS: usize = 6;
/// Most rays an omnidirectional ring may have: 3600, a tenth of a degree.
pub const OMNI_MAX_RAYS: usize = 3600;

/// Angle of ray `j` of an omnidirectional ring of `n` rays relative to the heading, rad
/// in (-pi, pi]: ray 0 straight ahead, the others evenly anticlockwise.
///
/// ```
/// use bugnav_core::sensors::ring_angle;
/// assert_eq!(ring_angle(0, 120), 0.0);
/// assert!((ring_angle(30, 120) - bugnav_core::real::consts::FRAC_PI_2).abs() < 1e-6);
/// assert!((ring_angle(90, 120) + bugnav_core::real::consts::FRAC_PI_2).abs() < 1e-6);
/// ```
pub fn ring_angle(j: usize, n: usize) -> Real {
    crate::geometry::wrap_angle(crate::real::consts::TAU * j as Real / n as Real)
}

/// The layout in `f64`, for the simulator, whose world stays double precision whatever
/// the controllers compute in ([`crate::real`]): the rays are cast at these angles from a
/// body of this radius. The [`Real`] constants above are these, converted.
pub mod double {
    use super::{NUM_RAYS, WEDGE_LEN, WEDGE_START};

    /// Half-angle of the front wedge, rad.
    pub const WEDGE_HALF_ANGLE: f64 = 0.52;
    /// Maximum range of every ray, m.
    pub const MAX_RANGE: f64 = 2.0;
    /// Body radius of the FootBot, m ([`super::BODY_RADIUS`]).
    pub const BODY_RADIUS: f64 = 0.085;

    /// Angle of ray `i` relative to the robot's heading, rad, anticlockwise positive.
    ///
    /// ```
    /// use bugnav_core::sensors::{double::ray_angle, LEFT, FRONT_LEFT};
    /// assert_eq!(ray_angle(LEFT), core::f64::consts::FRAC_PI_2);
    /// assert!((ray_angle(FRONT_LEFT) - 0.52).abs() < 1e-12);
    /// ```
    pub const fn ray_angle(i: usize) -> f64 {
        use core::f64::consts::{FRAC_PI_2, PI};
        match i {
            0 => 0.0,
            1 => FRAC_PI_2,
            2 => PI,
            3 => -FRAC_PI_2,
            _ => {
                let k = (i - WEDGE_START) as f64;
                -WEDGE_HALF_ANGLE + k * (2.0 * WEDGE_HALF_ANGLE / (WEDGE_LEN as f64 - 1.0))
            }
        }
    }

    /// All 24 ray angles, in index order.
    pub const RAY_ANGLES: [f64; NUM_RAYS] = {
        let mut a = [0.0; NUM_RAYS];
        let mut i = 0;
        while i < NUM_RAYS {
            a[i] = ray_angle(i);
            i += 1;
        }
        a
    };

    /// Angle of ray `j` of an omnidirectional ring of `n` rays ([`super::ring_angle`]).
    ///
    /// ```
    /// use bugnav_core::sensors::double::ring_angle;
    /// assert!((ring_angle(30, 120) - core::f64::consts::FRAC_PI_2).abs() < 1e-12);
    /// ```
    pub fn ring_angle(j: usize, n: usize) -> f64 {
        crate::geometry::double::wrap_angle(core::f64::consts::TAU * j as f64 / n as f64)
    }
}

/// One range reading: a distance from the robot's surface to the first wall along the
/// ray, or explicitly nothing within [`MAX_RANGE`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Range {
    /// A wall at this distance, m (0 <= d <= 2).
    Hit(Real),
    /// Nothing within the sensor's range.
    OutOfRange,
}

impl Range {
    /// The distance, or `None` when out of range.
    pub fn distance(self) -> Option<Real> {
        match self {
            Range::Hit(d) => Some(d),
            Range::OutOfRange => None,
        }
    }
    /// The reading as the authors' code saw it: out of range becomes 1000.
    pub fn as_run(self) -> Real {
        match self {
            Range::Hit(d) => d,
            Range::OutOfRange => AS_RUN_OUT_OF_RANGE,
        }
    }
}

/// Which side the followed wall is on: the paper's local direction `s_WF`.
///
/// In the authors' code `direction = +1` keeps the wall on the robot's **left** (so the
/// robot goes anticlockwise around obstacles). The paper's text calls `s_WF = 1`
/// right-sided; bugnav follows the code (docs/as-run.md section 10, item 1).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Side {
    /// Wall on the left (`s = +1`), the default of every bug.
    Left,
    /// Wall on the right (`s = -1`).
    Right,
}

impl Side {
    /// The code's `direction`: +1 for left, -1 for right.
    pub const fn sign(self) -> Real {
        match self {
            Side::Left => 1.0,
            Side::Right => -1.0,
        }
    }
    /// The other side.
    pub const fn flipped(self) -> Side {
        match self {
            Side::Left => Side::Right,
            Side::Right => Side::Left,
        }
    }
    /// Index of the side ray for this side.
    pub const fn side_ray(self) -> usize {
        match self {
            Side::Left => LEFT,
            Side::Right => RIGHT,
        }
    }
    /// Index of the +/-0.52 rad front ray on this side.
    pub const fn front_ray(self) -> usize {
        match self {
            Side::Left => FRONT_LEFT,
            Side::Right => FRONT_RIGHT,
        }
    }
}

/// One scan: the 24 readings of a tick, in the index order of the module table.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Scan {
    /// The readings, index as in the module table.
    pub rays: [Range; NUM_RAYS],
}

impl Scan {
    /// A scan with every ray out of range (open space).
    pub const fn open() -> Self {
        Self {
            rays: [Range::OutOfRange; NUM_RAYS],
        }
    }
    /// A straight wall square to the heading, `d` metres ahead of the body's centre, as
    /// the 20 wedge rays see it (every other ray out of range): handy for examples and
    /// tests of the hit test.
    ///
    /// ```
    /// use bugnav_core::real::cos;
    /// use bugnav_core::sensors::{BODY_RADIUS, RAY_ANGLES, Range, Scan, WEDGE_START};
    /// let scan = Scan::straight_wall(0.4);
    /// let angle = RAY_ANGLES[WEDGE_START + 10]; // 0.52 / 19
    /// assert_eq!(scan.rays[WEDGE_START + 10], Range::Hit(0.4 / cos(angle) - BODY_RADIUS));
    /// assert_eq!(scan.rays[0], Range::OutOfRange);
    /// ```
    pub fn straight_wall(d: Real) -> Scan {
        let mut scan = Scan::open();
        let wedge = WEDGE_START..WEDGE_START + WEDGE_LEN;
        for (r, angle) in scan.rays[wedge.clone()].iter_mut().zip(&RAY_ANGLES[wedge]) {
            *r = Range::Hit(d / crate::real::cos(*angle) - BODY_RADIUS);
        }
        scan
    }

    /// The 20 wedge readings, right (-0.52) to left (+0.52).
    pub fn wedge(&self) -> &[Range] {
        &self.rays[WEDGE_START..WEDGE_START + WEDGE_LEN]
    }
    /// `closest_obstacle` of the authors' code: the smallest wedge reading, 1000 if none.
    pub fn closest_in_wedge(&self) -> Real {
        // `fold(1000, Real::min)` written out: a reading replaces the least so far only
        // where strictly less (readings are never NaN; a tie keeps the same value), which
        // compiles to a branch-free loop.
        let mut least = AS_RUN_OUT_OF_RANGE;
        for r in self.wedge() {
            let d = r.as_run();
            least = if d < least { d } else { least };
        }
        least
    }
    /// Side ray reading (as-run value) for the given wall side.
    pub fn side(&self, side: Side) -> Real {
        self.rays[side.side_ray()].as_run()
    }
    /// Front (+/-30 degree) ray reading (as-run value) for the given wall side.
    pub fn front(&self, side: Side) -> Real {
        self.rays[side.front_ray()].as_run()
    }

    /// The layout's 24 readings as an omnidirectional ring (rays at [`ring_angle`]) sees
    /// them, so that the wall follower and the hit test, written for the layout, run on
    /// the ring robot too (docs/survey.md, "The two sensors"). Each layout ray between
    /// ring rays `j` and `j + 1` reads the two interpolated by angle when both see a wall
    /// (within a few centimetres of the true range for a wall at the ring's 3 degree
    /// step), else the nearer ray's reading; a layout angle on a ring ray reads that ray.
    /// An empty ring gives the open scan.
    ///
    /// ```
    /// use bugnav_core::sensors::{Scan, Range, LEFT};
    /// let mut ring = [Range::OutOfRange; 120];
    /// ring[30] = Range::Hit(0.3); // straight to the left
    /// let scan = Scan::from_ring(&ring);
    /// assert_eq!(scan.rays[LEFT], Range::Hit(0.3));
    /// assert_eq!(scan.rays[0], Range::OutOfRange);
    /// ```
    pub fn from_ring(ring: &[Range]) -> Scan {
        let mut scan = Scan::open();
        let n = ring.len();
        if n == 0 {
            return scan;
        }
        // The ring rays each layout ray falls between depend on `n` alone: worked out
        // once, at compile time, for the survey's ring of 120.
        let computed;
        let taps = if n == 120 {
            &RING_120_TAPS
        } else {
            computed = ring_taps(n);
            &computed
        };
        for (r, &(j0, j1, f)) in scan.rays.iter_mut().zip(taps) {
            *r = match (ring[j0], ring[j1]) {
                _ if f < 1e-9 => ring[j0],
                (Range::Hit(a), Range::Hit(b)) => Range::Hit(a + f * (b - a)),
                _ if f < 0.5 => ring[j0],
                _ => ring[j1],
            };
        }
        scan
    }
}

/// For each layout ray, on a ring of `n > 0` rays: the ring rays `j0` and `j1 = j0 + 1`
/// (mod `n`) either side of it and the fraction `f` of the step from `j0` to it, which
/// [`Scan::from_ring`] interpolates between.
const fn ring_taps(n: usize) -> [(usize, usize, Real); NUM_RAYS] {
    let step = crate::real::consts::TAU / n as Real;
    let mut taps = [(0, 0, 0.0); NUM_RAYS];
    let mut i = 0;
    while i < NUM_RAYS {
        let angle = RAY_ANGLES[i];
        let a = if angle < 0.0 {
            angle + crate::real::consts::TAU
        } else {
            angle
        };
        // `u` is in [0, n): truncation is its floor, exactly, without `floor`'s call.
        let u = a / step;
        let k = u as usize;
        let j0 = k % n;
        taps[i] = (j0, (j0 + 1) % n, u - k as Real);
        i += 1;
    }
    taps
}

/// [`ring_taps`] of the survey's ring of 120 rays.
const RING_120_TAPS: [(usize, usize, Real); NUM_RAYS] = ring_taps(120);

#[cfg(test)]
mod ring_taps_tests {
    use super::*;

    #[test]
    fn the_folded_taps_of_the_ring_of_120_are_those_worked_out_at_run_time() {
        let at_run_time = ring_taps(core::hint::black_box(120));
        for (folded, run) in RING_120_TAPS.iter().zip(&at_run_time) {
            assert_eq!((folded.0, folded.1), (run.0, run.1));
            assert_eq!(folded.2.to_bits(), run.2.to_bits());
        }
        // And they stay in the ring, and in the step, on rings of every size.
        for n in 1..400 {
            for (j0, j1, f) in ring_taps(n) {
                assert!(
                    j0 < n && j1 == (j0 + 1) % n && (0.0..1.0).contains(&f),
                    "{n}"
                );
            }
        }
    }
}

#[cfg(test)]
mod closest_tests {
    use super::*;

    #[test]
    fn closest_in_wedge_is_the_fold_of_min() {
        let mut rng = crate::rng::Pcg32::new(5);
        for _ in 0..50_000 {
            let mut scan = Scan::open();
            for r in scan.rays.iter_mut() {
                *r = match rng.below(4) {
                    0 => Range::OutOfRange,
                    1 => Range::Hit((rng.below(3) as Real) * 0.5),
                    _ => Range::Hit(rng.next_real() * MAX_RANGE),
                };
            }
            let want = scan
                .wedge()
                .iter()
                .map(|r| r.as_run())
                .fold(AS_RUN_OUT_OF_RANGE, Real::min);
            assert_eq!(scan.closest_in_wedge().to_bits(), want.to_bits());
        }
    }
}
