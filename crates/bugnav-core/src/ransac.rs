//! The RANSAC wall estimate used by the bugs' hit test (docs/as-run.md section 1.2, item 3).
//!
//! The paper (section 3.3) says a RANSAC line fit through the front wedge estimates the
//! wall's angle and so the true distance to it. The authors' code did this with
//! scikit-learn's `RANSACRegressor` on unusual inputs, and bugnav reproduces that
//! procedure step by step, with a seeded stream instead of numpy's unseeded global one:
//!
//! 1. Only rays under 2 m count; with fewer than [`MIN_RAYS`] there is no estimate.
//! 2. Each in-range wedge ray i gives the point (x_i, y_i) = (r_i sin(theta_i), r_i):
//!    y is the raw range, not r cos(theta) (docs/as-run.md section 10, item 2).
//! 3. RANSAC fits y = a x + b: trials of 2 distinct points, inliers are points whose
//!    absolute residual is strictly below the median absolute deviation of y; the best
//!    trial has the most inliers (ties broken by R^2 on its inliers); at most 100 trials,
//!    stopping early as soon as the trial count reaches scikit-learn's dynamic bound for
//!    a 0.99 probability of an outlier-free sample.
//! 4. The slope is a least-squares refit on the best trial's inliers; the wall angle is
//!    alpha = atan(slope).
//! 5. The distance is d = mean over all in-range wedge rays of r_i cos(alpha + theta_i).
//!
//! The authors' unused second RANSAC pass (on the first pass's outliers) only consumed
//! random numbers; it is left out.

#![allow(clippy::needless_range_loop)] // index loops over parallel fixed-size arrays read clearer here

use crate::real::Real;
use crate::rng::Pcg32;
use crate::sensors::{MAX_RANGE, RAY_ANGLES, Scan, WEDGE_LEN, WEDGE_START};

/// The fit needs at least this many wedge rays under 2 m.
pub const MIN_RAYS: usize = 6;
/// scikit-learn's default `max_trials`.
pub const MAX_TRIALS: u32 = 100;
/// scikit-learn's default `stop_probability`.
pub const STOP_PROBABILITY: Real = 0.99;

/// The wall in front, as estimated from the wedge.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WallEstimate {
    /// The estimated perpendicular distance `d_hat` to the wall, m.
    pub distance: Real,
    /// The fitted wall angle `alpha = atan(slope)`, rad.
    pub angle: Real,
}

/// Least-squares line through points, as scikit-learn's `LinearRegression` (with an
/// intercept) computes it: returns (slope, intercept). With no spread in x the
/// minimum-norm solution is slope 0 through the mean of y.
fn least_squares(xs: &[Real], ys: &[Real], mask: impl Fn(usize) -> bool) -> (Real, Real) {
    let (mut n, mut sx, mut sy) = (0.0, 0.0, 0.0);
    for i in 0..xs.len() {
        if mask(i) {
            n += 1.0;
            sx += xs[i];
            sy += ys[i];
        }
    }
    let (mx, my) = (sx / n, sy / n);
    let (mut sxx, mut sxy) = (0.0, 0.0);
    for i in 0..xs.len() {
        if mask(i) {
            let dx = xs[i] - mx;
            sxx += dx * dx;
            sxy += dx * (ys[i] - my);
        }
    }
    let slope = if sxx > 0.0 { sxy / sxx } else { 0.0 };
    (slope, my - slope * mx)
}

/// R^2 of the line on the masked points, with scikit-learn's conventions for zero
/// variance (1 for a perfect fit, else 0).
fn r2(xs: &[Real], ys: &[Real], line: (Real, Real), mask: impl Fn(usize) -> bool) -> Real {
    let (mut n, mut sy) = (0.0, 0.0);
    for i in 0..xs.len() {
        if mask(i) {
            n += 1.0;
            sy += ys[i];
        }
    }
    let my = sy / n;
    let (mut ss_res, mut ss_tot) = (0.0, 0.0);
    for i in 0..xs.len() {
        if mask(i) {
            let e = ys[i] - (line.0 * xs[i] + line.1);
            ss_res += e * e;
            ss_tot += (ys[i] - my) * (ys[i] - my);
        }
    }
    match (ss_res == 0.0, ss_tot == 0.0) {
        (true, _) => 1.0,
        (false, true) => 0.0,
        (false, false) => 1.0 - ss_res / ss_tot,
    }
}

/// Median of a small slice (sorted in place, [`sort_small`]).
fn median(v: &mut [Real]) -> Real {
    sort_small(v);
    let n = v.len();
    if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    }
}

/// Sorts at most [`WEDGE_LEN`] values, none NaN. A wall's ranges across the wedge fall
/// to the ray nearest square to it and rise after it (a valley): those are the two runs
/// merged, a step a value; anything else is sorted by insertion (each value held while
/// the larger ones before it shift up one place). Sorted, the values are in the one
/// order, whichever way it was reached.
fn sort_small(v: &mut [Real]) {
    let n = v.len();
    debug_assert!(n <= WEDGE_LEN);
    // The valley's bottom: where the values stop falling; from there they must rise.
    let mut bottom = 0;
    while bottom + 1 < n && v[bottom + 1] <= v[bottom] {
        bottom += 1;
    }
    if (bottom + 1..n).all(|i| v[i - 1] <= v[i]) {
        // v[..bottom] falls (read backwards it rises) and v[bottom..] rises: merged.
        let mut merged = [0.0; WEDGE_LEN];
        let (mut down, mut up) = (bottom, bottom);
        for slot in merged[..n].iter_mut() {
            let take_down = down > 0 && (up == n || v[down - 1] <= v[up]);
            *slot = if take_down {
                down -= 1;
                v[down]
            } else {
                up += 1;
                v[up - 1]
            };
        }
        v.copy_from_slice(&merged[..n]);
        return;
    }
    for i in 1..n {
        let key = v[i];
        let mut j = i;
        while j > 0 && v[j - 1] > key {
            v[j] = v[j - 1];
            j -= 1;
        }
        v[j] = key;
    }
}

/// The median of `|y - med|` over `sorted` (ascending, with median `med`), as
/// [`median`] of those deviations gives it, without sorting them: below `med` they fall
/// as `y` rises and above it they rise (rounding is monotone), so the sorted deviations
/// are the two runs merged, and only the merge's first half is needed.
fn median_deviation(sorted: &[Real], med: Real) -> Real {
    let n = sorted.len();
    // The runs: down from the last element under `med`, and up from the first at or
    // above it; `lo` counts the elements left in the first.
    let mut lo = sorted.partition_point(|&y| y < med);
    let mut hi = lo;
    let mut next = || {
        let below = (lo > 0).then(|| crate::real::fabs(sorted[lo - 1] - med));
        let above = (hi < n).then(|| crate::real::fabs(sorted[hi] - med));
        match (below, above) {
            // On a tie either is the same value.
            (Some(b), Some(a)) if b < a => {
                lo -= 1;
                b
            }
            (_, Some(a)) => {
                hi += 1;
                a
            }
            (Some(b), None) => {
                lo -= 1;
                b
            }
            (None, None) => unreachable!("at most n deviations are taken"),
        }
    };
    let mut prev = next();
    for _ in 0..(n - 1) / 2 {
        prev = next();
    }
    if n % 2 == 1 {
        prev
    } else {
        0.5 * (prev + next())
    }
}

/// `real::log(1 - STOP_PROBABILITY)`, folded (a test checks the bits).
// The folded `f64` value; under the feature `f32`, rounded to the nearest `f32`.
#[cfg_attr(feature = "f32", allow(clippy::excessive_precision))]
#[cfg(test)]
const LOG_NOM: Real = -4.60517018598809;

/// `libm::sin` of each wedge ray's angle (`RAY_ANGLES[WEDGE_START + k]`), folded: the
/// points' x of step 2 without 20 sines a call (a test checks the bits).
// The folded `f64` value; under the feature `f32`, rounded to the nearest `f32`.
#[cfg_attr(feature = "f32", allow(clippy::excessive_precision))]
const SIN_WEDGE: [Real; WEDGE_LEN] = [
    -0.49688013784373675,
    -0.44865800211728984,
    -0.39909196792299434,
    -0.3483305040658125,
    -0.29652566010951326,
    -0.24383261093137834,
    -0.19040919191542535,
    -0.13641542617641864,
    -0.08201304523080863,
    -0.027365004550369117,
    0.027365004550369117,
    0.08201304523080868,
    0.13641542617641864,
    0.19040919191542535,
    0.2438326109313784,
    0.29652566010951326,
    0.3483305040658125,
    0.3990919679229944,
    0.4486580021172898,
    0.49688013784373675,
];

/// scikit-learn's `_dynamic_max_trials` for 2-point samples. The fit reads it from
/// [`TRIAL_BOUNDS`] (a test checks every entry against this).
#[cfg(test)]
fn dynamic_max_trials(n_inliers: usize, n_samples: usize) -> Real {
    let inlier_ratio = n_inliers as Real / n_samples as Real;
    let denom = 1.0 - inlier_ratio * inlier_ratio;
    if denom == 1.0 {
        Real::INFINITY
    } else if denom == 0.0 {
        1.0
    } else {
        crate::real::ceil(LOG_NOM / crate::real::log(denom)).abs()
    }
}

/// [`dynamic_max_trials`] of `count` inliers among `n` points, `TRIAL_BOUNDS[n][count]`
/// for `1 <= count <= n <= 20` (`n >= 2`; the rest 0, never read): the same numbers, in
/// either precision (all finite integers here), without a logarithm a new best trial.
/// A test checks every entry.
const TRIAL_BOUNDS: [[u16; WEDGE_LEN + 1]; WEDGE_LEN + 1] = [
    [
        0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0,
    ],
    [
        0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0,
    ],
    [
        0, 17, 1, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0,
    ],
    [
        0, 40, 8, 1, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0,
    ],
    [
        0, 72, 17, 6, 1, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0,
    ],
    [
        0, 113, 27, 11, 5, 1, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0,
    ],
    [
        0, 164, 40, 17, 8, 4, 1, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0,
    ],
    [
        0, 224, 55, 23, 12, 7, 4, 1, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0,
    ],
    [
        0, 293, 72, 31, 17, 10, 6, 4, 1, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0,
    ],
    [
        0, 371, 91, 40, 21, 13, 8, 5, 3, 1, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0,
    ],
    [
        0, 459, 113, 49, 27, 17, 11, 7, 5, 3, 1, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0,
    ],
    [
        0, 555, 137, 60, 33, 20, 14, 9, 7, 5, 3, 1, 0, 0, 0, 0, 0, 0, 0, 0, 0,
    ],
    [
        0, 661, 164, 72, 40, 25, 17, 12, 8, 6, 4, 3, 1, 0, 0, 0, 0, 0, 0, 0, 0,
    ],
    [
        0, 776, 193, 85, 47, 29, 20, 14, 10, 8, 6, 4, 3, 1, 0, 0, 0, 0, 0, 0, 0,
    ],
    [
        0, 901, 224, 98, 55, 34, 23, 17, 12, 9, 7, 5, 4, 3, 1, 0, 0, 0, 0, 0, 0,
    ],
    [
        0, 1034, 257, 113, 63, 40, 27, 19, 14, 11, 8, 6, 5, 4, 3, 1, 0, 0, 0, 0, 0,
    ],
    [
        0, 1177, 293, 129, 72, 45, 31, 22, 17, 13, 10, 8, 6, 5, 4, 3, 1, 0, 0, 0, 0,
    ],
    [
        0, 1329, 331, 146, 81, 51, 35, 25, 19, 15, 11, 9, 7, 6, 5, 4, 3, 1, 0, 0, 0,
    ],
    [
        0, 1490, 371, 164, 91, 58, 40, 29, 21, 17, 13, 10, 8, 7, 5, 4, 3, 3, 1, 0, 0,
    ],
    [
        0, 1661, 414, 183, 102, 65, 44, 32, 24, 19, 15, 12, 10, 8, 6, 5, 4, 3, 3, 1, 0,
    ],
    [
        0, 1840, 459, 203, 113, 72, 49, 36, 27, 21, 17, 13, 11, 9, 7, 6, 5, 4, 3, 2, 1,
    ],
];

/// [`least_squares`] through the two points `i` and `j`, operation for operation (the
/// sums start from 0 and run in index order), without the passes over every point: a
/// RANSAC trial's line.
fn line_through(xs: &[Real], ys: &[Real], i: usize, j: usize) -> (Real, Real) {
    let (lo, hi) = (i.min(j), i.max(j));
    let (xa, ya, xb, yb) = (xs[lo], ys[lo], xs[hi], ys[hi]);
    let n = (0.0 + 1.0) + 1.0;
    let (mx, my) = (((0.0 + xa) + xb) / n, ((0.0 + ya) + yb) / n);
    let (dxa, dxb) = (xa - mx, xb - mx);
    let sxx = (0.0 + dxa * dxa) + dxb * dxb;
    let sxy = (0.0 + dxa * (ya - my)) + dxb * (yb - my);
    let slope = if sxx > 0.0 { sxy / sxx } else { 0.0 };
    (slope, my - slope * mx)
}

/// Estimates the wall ahead from the wedge rays of `scan`, drawing from `rng`.
///
/// Returns `None` when fewer than [`MIN_RAYS`] wedge rays are in range, or when no
/// trial finds a consensus set (scikit-learn raises an error there).
///
/// ```
/// use bugnav_core::{Scan, Range, rng::Pcg32, ransac::estimate_wall, sensors::*};
/// // A flat wall 0.5 m ahead of every wedge ray's origin, perpendicular to the heading.
/// let mut scan = Scan::open();
/// for i in WEDGE_START..WEDGE_START + WEDGE_LEN {
///     scan.rays[i] = Range::Hit(0.5 / RAY_ANGLES[i].cos());
/// }
/// let est = estimate_wall(&scan, &mut Pcg32::new(1)).unwrap();
/// assert!((est.distance - 0.5).abs() < 0.05, "{est:?}");
/// ```
pub fn estimate_wall(scan: &Scan, rng: &mut Pcg32) -> Option<WallEstimate> {
    let fit = fit_wall(scan, rng)?;
    Some(WallEstimate {
        distance: fit.distance(),
        angle: fit.angle,
    })
}

/// A wall fitted by RANSAC (steps 1-4 of the module's procedure, [`fit_wall`]): its
/// angle and the in-range wedge rays its distance (step 5) is taken over. The hit test
/// needs only whether that distance is under a limit: [`WallFit::nearer_than`] answers
/// it, bit for bit as the distance would, mostly without the distance's 20 cosines.
///
/// ```
/// use bugnav_core::{Scan, rng::Pcg32, ransac::{estimate_wall, fit_wall}};
/// let scan = Scan::straight_wall(0.4);
/// let est = estimate_wall(&scan, &mut Pcg32::new(2)).unwrap();
/// let fit = fit_wall(&scan, &mut Pcg32::new(2)).unwrap(); // the same draws
/// assert_eq!((fit.angle, fit.distance()), (est.angle, est.distance));
/// assert!(fit.nearer_than(est.distance + 1e-3));
/// assert!(!fit.nearer_than(est.distance)); // not under itself
/// ```
#[derive(Clone, Copy, Debug)]
pub struct WallFit {
    /// `alpha = atan(slope)`, rad.
    pub angle: Real,
    /// How many wedge rays are in range.
    n: usize,
    /// Their ranges, in wedge order; NaN after the `n` of them.
    ys: [Real; WEDGE_LEN],
    /// Their indices in the wedge.
    ks: [u8; WEDGE_LEN],
}

impl WallFit {
    /// Step 5: the mean of `r_i cos(alpha + theta_i)`, [`WallEstimate::distance`].
    pub fn distance(&self) -> Real {
        let n = self.n;
        let sum: Real = (0..n)
            .map(|i| {
                let theta = RAY_ANGLES[WEDGE_START + usize::from(self.ks[i])];
                self.ys[i] * crate::real::cos(self.angle + theta)
            })
            .sum();
        sum / n as Real
    }

    /// `self.distance() < limit`, mostly without its cosines: the sum is first taken
    /// with `cos(alpha + theta) = cos alpha cos theta - sin alpha sin theta` (one
    /// `sincos`, and the wedge's folded cosines and sines). That differs from the exact
    /// sum by well under 1e-12 m (a few roundings of terms under 2 m, 20 of them), so a
    /// mean more than [`NEAR_LIMIT`] from `limit` decides; nearer, the exact distance does.
    pub fn nearer_than(&self, limit: Real) -> bool {
        let (s, c) = crate::real::sincos(self.angle);
        let mut sum = 0.0;
        for i in 0..self.n {
            let k = usize::from(self.ks[i]);
            sum += self.ys[i] * (c * COS_WEDGE[k] - s * SIN_WEDGE[k]);
        }
        let near = sum / self.n as Real;
        if near + NEAR_LIMIT < limit {
            true
        } else if near - NEAR_LIMIT >= limit {
            false
        } else {
            self.distance() < limit
        }
    }
}

/// How near [`WallFit::nearer_than`]'s quick mean must come to the limit before the
/// exact distance is taken, m: in `f64` a thousand times its error bound. In `f32` (the
/// feature `f32`) the quick sum and the distance each round to about 1e-5 m at the
/// sensors' 2 m (20 terms, `f32`'s 6e-8), so the margin is ten times that.
const NEAR_LIMIT: Real = if crate::real::IS_F32 { 1e-4 } else { 1e-9 };

/// `libm::cos` of each wedge ray's angle, for the quick sum only (a test checks them to
/// within 2e-16; the exact distance never reads them).
// The folded `f64` value; under the feature `f32`, rounded to the nearest `f32`.
#[cfg_attr(feature = "f32", allow(clippy::excessive_precision))]
const COS_WEDGE: [Real; WEDGE_LEN] = [
    0.8678191796776499,
    0.8937035286582021,
    0.9169109014180994,
    0.937371783198778,
    0.9550248860090597,
    0.9698173322056,
    0.9817048128812015,
    0.9906517205865571,
    0.996631255987875,
    0.9996255081409029,
    0.9996255081409029,
    0.996631255987875,
    0.9906517205865571,
    0.9817048128812015,
    0.9698173322056,
    0.9550248860090597,
    0.937371783198778,
    0.9169109014180994,
    0.8937035286582021,
    0.8678191796776499,
];

/// Steps 1-4: the points, the threshold, the trials and the refit; `None` where
/// [`estimate_wall`] gives none. It draws what [`estimate_wall`] draws.
///
/// Its work is split in two functions kept out of line (`residual_threshold` and
/// `ransac_slope`) that borrow the ranges: each holds only its own scratch array, so
/// that no stack frame on the M4F reaches 512 bytes (one function doing it all took
/// over 1 KB at opt-level z). The operations and the draws are the same.
pub fn fit_wall(scan: &Scan, rng: &mut Pcg32) -> Option<WallFit> {
    // Step 1: the in-range wedge rays, their ranges kept in the fit itself; the slots
    // after them NaN, so that a trial may test all 20 ([`TEST_EVERY_SLOT`]) and never
    // count one of them (a NaN's residual is NaN, never under the threshold).
    let mut fit = WallFit {
        angle: 0.0,
        n: 0,
        ys: [Real::NAN; WEDGE_LEN],
        ks: [0; WEDGE_LEN],
    };
    for (k, r) in scan.wedge().iter().enumerate() {
        if let Some(d) = r.distance().filter(|d| *d < MAX_RANGE) {
            fit.ys[fit.n] = d;
            fit.ks[fit.n] = k as u8;
            fit.n += 1;
        }
    }
    if fit.n < MIN_RAYS {
        return None;
    }
    let threshold = residual_threshold(&fit.ys, fit.n);
    fit.angle = crate::real::atan(ransac_slope(&fit.ys, &fit.ks, fit.n, threshold, rng)?);
    Some(fit)
}

/// Step 3's residual threshold: the median absolute deviation of the first `n` of `ys`.
/// (The arrays are passed whole, with their count, so that the optimiser knows that
/// there are at most 20 points.)
#[inline(never)]
fn residual_threshold(ys: &[Real; WEDGE_LEN], n: usize) -> Real {
    let mut sorted = [0.0; WEDGE_LEN];
    sorted[..n].copy_from_slice(&ys[..n]);
    let med = median(&mut sorted[..n]);
    median_deviation(&sorted[..n], med)
}

/// Whether a trial tests every one of the wedge's 20 slots, the `n` points in range and
/// the NaN padding after them, rather than the `n` points alone: the same mask either
/// way (a NaN slot is never an inlier). On a CPU with vectors of doubles the loop of
/// fixed length is unrolled into vector compares, a third of the scalar loop's
/// instructions; without them (the Cortex-M4F, where each double operation is a library
/// call) the padding would only cost.
const TEST_EVERY_SLOT: bool = cfg!(any(target_arch = "x86_64", target_arch = "aarch64"));

/// The inliers of `line` among the first `len` points (`xs`, `ys`): bit k set for point k
/// when its absolute residual is under `threshold` (step 3's test).
#[inline(always)]
fn inlier_mask(
    xs: &[Real; WEDGE_LEN],
    ys: &[Real; WEDGE_LEN],
    len: usize,
    line: (Real, Real),
    threshold: Real,
) -> u32 {
    let mut mask = 0u32;
    for k in 0..len {
        let inlier = crate::real::fabs(ys[k] - (line.0 * xs[k] + line.1)) < threshold;
        mask |= u32::from(inlier) << k;
    }
    mask
}

/// Steps 2-4 for the first `n` in-range rays, of ranges `ys` and wedge indices `ks`: the
/// points, the trials and the least-squares refit on the best trial's inliers; its
/// slope, or `None` when no trial finds a consensus set.
#[inline(never)]
fn ransac_slope(
    ys: &[Real; WEDGE_LEN],
    ks: &[u8; WEDGE_LEN],
    n: usize,
    threshold: Real,
    rng: &mut Pcg32,
) -> Option<Real> {
    // Step 2: x_i = r_i sin(theta_i). (The slots of `ys` past the `n` in range are NaN,
    // [`fit_wall`]'s padding; their x is 0.)
    let mut x = [0.0; WEDGE_LEN];
    for i in 0..n {
        x[i] = ys[i] * SIN_WEDGE[usize::from(ks[i])];
    }
    let y_pad = ys;
    let (xs, ys) = (&x[..n], &ys[..n]);

    // The best trial so far: its inlier count, line, inliers (bit k for point k) and,
    // once a tie needs it, its R^2 (computed only then: the same comparisons, fewer
    // passes).
    let mut best_inliers = 0usize;
    let mut best_line = (0.0, 0.0);
    let mut best_mask = 0u32;
    let mut best_score: Option<Real> = None;
    let mut max_trials = MAX_TRIALS as Real;
    let mut trial = 0u32;
    while (trial as Real) < max_trials {
        trial += 1;
        let i = rng.below(n as u32) as usize;
        let mut j = rng.below(n as u32 - 1) as usize;
        if j >= i {
            j += 1;
        }
        let line = line_through(xs, ys, i, j);
        let slots = if TEST_EVERY_SLOT { WEDGE_LEN } else { n };
        let mask = inlier_mask(&x, y_pad, slots, line, threshold);
        let count = mask.count_ones() as usize;
        if count == 0 || count < best_inliers {
            continue;
        }
        let score = if count == best_inliers {
            let score = r2(xs, ys, line, |k| mask >> k & 1 == 1);
            let best = *best_score
                .get_or_insert_with(|| r2(xs, ys, best_line, |k| best_mask >> k & 1 == 1));
            if score < best {
                continue;
            }
            Some(score)
        } else {
            None
        };
        if count > best_inliers {
            max_trials = max_trials.min(Real::from(TRIAL_BOUNDS[n][count]));
        }
        best_inliers = count;
        best_line = line;
        best_mask = mask;
        best_score = score;
    }
    if best_inliers == 0 {
        return None;
    }
    Some(least_squares(xs, ys, |k| best_mask >> k & 1 == 1).0)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sensors::{Range, WEDGE_LEN};

    /// A scan of an infinite straight wall at perpendicular distance `d` from the ring
    /// origin, turned by `phi` (0 = square ahead), seen from the wedge rays' origin.
    fn wall_scan(d: Real, phi: Real) -> Scan {
        let mut scan = Scan::open();
        for i in WEDGE_START..WEDGE_START + WEDGE_LEN {
            let c = crate::real::cos(RAY_ANGLES[i] - phi);
            if c > 0.0 && d / c <= MAX_RANGE {
                scan.rays[i] = Range::Hit(d / c);
            }
        }
        scan
    }

    // The folded constants are `f64` literals, pinned to `libm`'s double bits; under the
    // feature `f32` they are those doubles rounded, and this check does not apply.
    #[cfg(not(feature = "f32"))]
    #[test]
    #[allow(clippy::disallowed_methods)] // libm's bits are what is checked
    fn the_folded_constants_are_libm_s_bits() {
        assert_eq!(
            LOG_NOM.to_bits(),
            crate::real::log(1.0 - STOP_PROBABILITY).to_bits()
        );
        for k in 0..WEDGE_LEN {
            assert_eq!(
                SIN_WEDGE[k].to_bits(),
                libm::sin(RAY_ANGLES[WEDGE_START + k]).to_bits(),
                "ray {k}"
            );
        }
    }

    // The folded constants are `f64` literals, pinned to `libm`'s double bits; under the
    // feature `f32` they are those doubles rounded, and this check does not apply.
    #[cfg(not(feature = "f32"))]
    #[test]
    #[allow(clippy::disallowed_methods)] // libm's values are what is checked
    fn the_quick_cosines_are_libm_s_to_within_2e_16() {
        for k in 0..WEDGE_LEN {
            let want = libm::cos(RAY_ANGLES[WEDGE_START + k]);
            assert!((COS_WEDGE[k] - want).abs() <= 2e-16, "ray {k}");
        }
    }

    #[test]
    fn the_quick_hit_test_is_the_distance_s_comparison() {
        let mut rng = Pcg32::new(31);
        let mut fits = 0;
        for case in 0..20_000u32 {
            // Walls at any distance and slant, some rays dropped or noisy.
            let d = 0.1 + rng.next_real() * 1.5;
            let mut scan = wall_scan(d, (rng.next_real() - 0.5) * 1.2);
            for r in scan.rays.iter_mut() {
                match rng.below(8) {
                    0 => *r = Range::OutOfRange,
                    1 => *r = Range::Hit(rng.next_real() * MAX_RANGE),
                    _ => {}
                }
            }
            let seed = u64::from(case);
            let Some(fit) = fit_wall(&scan, &mut Pcg32::new(seed)) else {
                continue;
            };
            fits += 1;
            let exact = fit.distance();
            // The limit at the distance itself and its neighbours, and anywhere.
            for limit in [
                exact,
                Real::from_bits(exact.to_bits() + 1),
                Real::from_bits(exact.to_bits() - 1),
                exact + NEAR_LIMIT / 2.0,
                exact - NEAR_LIMIT / 2.0,
                rng.next_real() * 2.0,
            ] {
                assert_eq!(fit.nearer_than(limit), exact < limit, "{exact} {limit}");
            }
        }
        assert!(fits > 10_000, "{fits}");
    }

    #[test]
    fn the_small_sort_sorts_valleys_and_everything_else() {
        let mut rng = Pcg32::new(41);
        for case in 0..200_000u32 {
            let n = case as usize % (WEDGE_LEN + 1);
            let mut v = [0.0; WEDGE_LEN];
            match case % 3 {
                // A wall's valley, with ties and plateaus.
                0 => {
                    let bottom = rng.below(n as u32 + 1) as usize;
                    let (d, phi) = (0.1 + rng.next_real(), (rng.next_real() - 0.5) * 0.8);
                    for (k, y) in v[..n].iter_mut().enumerate() {
                        let off = (k as Real - bottom as Real) * 0.05 - phi;
                        *y = d / crate::real::cos(off);
                        if rng.below(5) == 0 {
                            *y = crate::real::round(*y * 8.0) / 8.0;
                        }
                    }
                }
                // Anything: spread values, repeats and steps.
                _ => {
                    for y in v[..n].iter_mut() {
                        *y = match rng.below(3) {
                            0 => rng.below(4) as Real * 0.5,
                            _ => rng.next_real() * 2.0,
                        };
                    }
                }
            }
            let mut want = v;
            want[..n].sort_unstable_by(|a, b| a.partial_cmp(b).unwrap());
            let mut got = v;
            sort_small(&mut got[..n]);
            for (g, w) in got[..n].iter().zip(&want[..n]) {
                assert_eq!(g.to_bits(), w.to_bits(), "{:?}", &v[..n]);
            }
        }
    }

    #[test]
    fn the_folded_trial_bounds_are_dynamic_max_trials() {
        for n in 2..=WEDGE_LEN {
            for count in 1..=n {
                let want = dynamic_max_trials(count, n);
                assert_eq!(Real::from(TRIAL_BOUNDS[n][count]), want, "{count} of {n}");
            }
        }
    }

    #[test]
    fn the_merged_median_deviation_is_the_sorted_one() {
        let mut rng = Pcg32::new(23);
        for case in 0..100_000 {
            let n = 1 + case % WEDGE_LEN;
            let mut ys = [0.0; WEDGE_LEN];
            for y in ys[..n].iter_mut() {
                // Ties and repeats as well as spread values.
                *y = match rng.below(4) {
                    0 => (rng.below(4) as Real) * 0.5,
                    _ => rng.next_real() * 2.0,
                };
            }
            let mut sorted = ys;
            let med = median(&mut sorted[..n]);
            let mut dev = [0.0; WEDGE_LEN];
            for i in 0..n {
                dev[i] = crate::real::fabs(ys[i] - med);
            }
            let want = median(&mut dev[..n]);
            let got = median_deviation(&sorted[..n], med);
            assert_eq!(got.to_bits(), want.to_bits(), "{:?}", &ys[..n]);
        }
    }

    #[test]
    fn a_trial_s_line_is_the_least_squares_line_through_its_two_points() {
        let mut rng = Pcg32::new(8);
        for _ in 0..10_000 {
            let xs: [Real; 4] = core::array::from_fn(|_| rng.next_real() * 2.0 - 1.0);
            let mut ys: [Real; 4] = core::array::from_fn(|_| rng.next_real() * 2.0);
            let mut xs = xs;
            if rng.below(4) == 0 {
                // Signed zeros, and points one above the other.
                (xs[0], ys[1], xs[2]) = (-0.0, -0.0, xs[3]);
            }
            // Two distinct points, as a trial draws them.
            let i = rng.below(4) as usize;
            let j = (i + 1 + rng.below(3) as usize) % 4;
            let want = least_squares(&xs, &ys, |k| k == i || k == j);
            let got = line_through(&xs, &ys, i, j);
            assert_eq!(
                (got.0.to_bits(), got.1.to_bits()),
                (want.0.to_bits(), want.1.to_bits())
            );
        }
    }

    #[test]
    fn square_wall_gives_its_distance() {
        // On (r sin theta, r) a square wall is the hyperbola y = sqrt(d^2 + x^2), not a
        // line, so the fitted angle is only roughly 0; the distance is what the hit test uses.
        for d in [0.3, 0.5, 0.8, 1.2] {
            let est = estimate_wall(&wall_scan(d, 0.0), &mut Pcg32::new(3)).unwrap();
            assert!((est.distance - d).abs() < 0.02 * d, "d {d}: {est:?}");
            assert!(est.angle.abs() < 0.2, "d {d}: {est:?}");
        }
    }

    #[test]
    fn slanted_wall_distance_is_close_for_small_angles() {
        // The authors' (r sin theta, r) fit is not exact for slanted walls; it stays within
        // a few centimetres of the true distance for small slants, which is what the hit
        // test needs.
        for phi in [-0.2, -0.1, 0.1, 0.2] {
            let est = estimate_wall(&wall_scan(0.5, phi), &mut Pcg32::new(5)).unwrap();
            assert!((est.distance - 0.5).abs() < 0.06, "phi {phi}: {est:?}");
        }
    }

    #[test]
    fn needs_six_rays_and_is_reproducible_from_its_seed() {
        let mut scan = Scan::open();
        for i in WEDGE_START..WEDGE_START + 5 {
            scan.rays[i] = Range::Hit(1.0);
        }
        assert_eq!(estimate_wall(&scan, &mut Pcg32::new(1)), None);
        // A noisy-looking wall: same seed, same estimate; the stream advances.
        let mut s = wall_scan(0.6, 0.15);
        s.rays[10] = Range::Hit(0.3);
        s.rays[15] = Range::Hit(1.7);
        let a = estimate_wall(&s, &mut Pcg32::new(11));
        assert_eq!(a, estimate_wall(&s, &mut Pcg32::new(11)));
        assert!(a.is_some());
    }
}
