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

/// Number of range readings in one scan.
pub const NUM_RAYS: usize = 24;
/// Index of the first of the 20 wedge rays.
pub const WEDGE_START: usize = 4;
/// Number of rays in the front wedge.
pub const WEDGE_LEN: usize = 20;
/// Half-angle of the front wedge, rad.
pub const WEDGE_HALF_ANGLE: f64 = 0.52;
/// Maximum range of every ray, m: a longer distance reads [`Range::OutOfRange`].
pub const MAX_RANGE: f64 = 2.0;
/// The value the authors' code substitutes for an out-of-range reading. The as-run
/// controllers compute with it (e.g. the two-ray wall distance), so it is kept for them.
pub const AS_RUN_OUT_OF_RANGE: f64 = 1000.0;

/// Index of the side ray.
pub const LEFT: usize = 1;
/// Index of the right side ray.
pub const RIGHT: usize = 3;
/// Index of the +0.52 rad wedge ray (front ray for a wall on the left).
pub const FRONT_LEFT: usize = 23;
/// Index of the -0.52 rad wedge ray (front ray for a wall on the right).
pub const FRONT_RIGHT: usize = 4;

/// Angle of ray `i` relative to the robot's heading, rad, anticlockwise positive.
///
/// ```
/// use bugnav_core::sensors::{ray_angle, LEFT, FRONT_LEFT};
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

/// One range reading: a distance from the robot's surface to the first wall along the
/// ray, or explicitly nothing within [`MAX_RANGE`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Range {
    /// A wall at this distance, m (0 <= d <= 2).
    Hit(f64),
    /// Nothing within the sensor's range.
    OutOfRange,
}

impl Range {
    /// The distance, or `None` when out of range.
    pub fn distance(self) -> Option<f64> {
        match self {
            Range::Hit(d) => Some(d),
            Range::OutOfRange => None,
        }
    }
    /// The reading as the authors' code saw it: out of range becomes 1000.
    pub fn as_run(self) -> f64 {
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
    pub const fn sign(self) -> f64 {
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
    /// The 20 wedge readings, right (-0.52) to left (+0.52).
    pub fn wedge(&self) -> &[Range] {
        &self.rays[WEDGE_START..WEDGE_START + WEDGE_LEN]
    }
    /// `closest_obstacle` of the authors' code: the smallest wedge reading, 1000 if none.
    pub fn closest_in_wedge(&self) -> f64 {
        self.wedge()
            .iter()
            .map(|r| r.as_run())
            .fold(AS_RUN_OUT_OF_RANGE, f64::min)
    }
    /// Side ray reading (as-run value) for the given wall side.
    pub fn side(&self, side: Side) -> f64 {
        self.rays[side.side_ray()].as_run()
    }
    /// Front (+/-30 degree) ray reading (as-run value) for the given wall side.
    pub fn front(&self, side: Side) -> f64 {
        self.rays[side.front_ray()].as_run()
    }
}
