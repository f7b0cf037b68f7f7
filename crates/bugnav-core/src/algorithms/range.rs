//! The range bugs' building blocks (docs/survey.md, "Range primitives"): a ring of
//! readings around a point, its endpoints and discontinuities with field-of-view-edge
//! pseudo-endpoints (P9), the free range towards a bearing for a robot-wide corridor
//! (P4 on a ring), the look-around that turns the wedge robot's readings into a ring
//! (P10), and TangentBug's choice of node (`h = d(x, O) + d(O, T)`).
//!
//! A ring is read in the world frame: ray `j` has a world angle and a reading that is a
//! wall at a range (from the body's surface), open space to the sensor's range, or, for
//! a look-around still in progress, not seen yet. The omnidirectional robot's ring is
//! [`LiveRing`], read afresh every tick; the wedge robot builds a [`DecisionScan`] by
//! turning in place. Heap-free and `no_std`.

use crate::controller::{Observation, Twist};
use crate::geometry::{Vec2, wrap_angle};
use crate::real::Real;
use crate::sensors::{
    BODY_RADIUS, MAX_RANGE, RAY_ANGLES, Range, Scan, Side, WEDGE_HALF_ANGLE, WEDGE_LEN,
    WEDGE_START, ring_angle,
};
use crate::wall_follower::WallFollowerParams;

use super::primitives::CORRIDOR_HALF_WIDTH;

/// Two neighbouring rays whose ranges differ by more than this are a discontinuity, m
/// (P9's delta_d: more than a robot's diameter).
pub const DISCONTINUITY: Real = 0.5;

/// What one ray of a ring shows.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Reading {
    /// Not seen (outside the part of a look-around done so far).
    Unseen,
    /// Nothing within the sensor's range.
    Open,
    /// A wall at this range from the body's surface, m.
    Hit(Real),
}

impl Reading {
    /// The reading of a [`Range`].
    pub fn of(r: Range) -> Reading {
        match r {
            Range::Hit(d) => Reading::Hit(d),
            Range::OutOfRange => Reading::Open,
        }
    }
}

/// Readings around one point, evenly spaced over 360 degrees, in the world frame.
pub trait Ring {
    /// Number of rays.
    fn len(&self) -> usize;
    /// True if it has no rays.
    fn is_empty(&self) -> bool {
        self.len() == 0
    }
    /// The reading of ray `j`.
    fn reading(&self, j: usize) -> Reading;
    /// World angle of ray `j`, rad.
    fn angle(&self, j: usize) -> Real;
    /// Where the rays start from (the robot's centre), world frame.
    fn origin(&self) -> Vec2;
    /// The world point seen by ray `j` at range `r` (from the body's surface).
    fn point(&self, j: usize, r: Real) -> Vec2 {
        self.origin() + Vec2::from_angle(self.angle(j)) * (BODY_RADIUS + r)
    }
    /// `Some(b)` if ray `j`'s angle is `b + ring_angle(j, len)` (evenly spaced rays, ray
    /// 0 at `b`): a search about a bearing can then visit only the rays near it.
    fn base_angle(&self) -> Option<Real> {
        None
    }
}

/// The omnidirectional robot's ring of this tick, placed at the estimated position.
#[derive(Clone, Copy, Debug)]
pub struct LiveRing<'a> {
    ranges: &'a [Range],
    heading: Real,
    origin: Vec2,
}

impl<'a> LiveRing<'a> {
    /// The ring of `obs` (empty on the paper's robot).
    ///
    /// ```
    /// use bugnav_core::{Observation, algorithms::range::{LiveRing, Ring}};
    /// assert!(LiveRing::of(&Observation::empty()).is_empty());
    /// ```
    pub fn of(obs: &Observation<'a>) -> Self {
        LiveRing {
            ranges: obs.ring,
            heading: obs.heading,
            origin: obs.position,
        }
    }
}

impl Ring for LiveRing<'_> {
    fn len(&self) -> usize {
        self.ranges.len()
    }
    fn reading(&self, j: usize) -> Reading {
        Reading::of(self.ranges[j])
    }
    fn angle(&self, j: usize) -> Real {
        self.heading + ring_angle(j, self.ranges.len())
    }
    fn origin(&self) -> Vec2 {
        self.origin
    }
    fn base_angle(&self) -> Option<Real> {
        Some(self.heading)
    }
}

/// What kind of endpoint (P9).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum EndpointKind {
    /// A true discontinuity of the range function: a jump of more than
    /// [`DISCONTINUITY`], or a wall next to open space.
    Discontinuity,
    /// A wall at the edge of what has been seen: it may go on out of view (the case
    /// WedgeBug turns to look at).
    FovEdge,
}

/// One endpoint `O_i` of a continuity interval of the range function (P9).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Endpoint {
    /// The ray it was seen by.
    pub ray: usize,
    /// The wall point, world frame.
    pub point: Vec2,
    /// Discontinuity or field-of-view edge.
    pub kind: EndpointKind,
    /// Which way round the free side lies: `Left` if it is the anticlockwise
    /// neighbour (the robot then passes the wall keeping it on its right).
    pub free_side: Side,
}

impl Endpoint {
    /// The point `d` metres from the endpoint, square to its ray, on the free side: where
    /// to aim so as to pass the wall's end with clearance (TangentBug's clearance point,
    /// InsertBug's inserted waypoint).
    pub fn beside(&self, ring: &impl Ring, d: Real) -> Vec2 {
        let across = Vec2::from_angle(ring.angle(self.ray)).perp();
        self.point + across * (d * self.free_side.sign())
    }

    /// The side of the robot the wall is on when it goes round this endpoint.
    pub fn wall_side(&self) -> Side {
        self.free_side.flipped()
    }
}

/// Calls `f` with every endpoint of `ring` (P9), in ray order. Between neighbours `j`
/// and `j + 1` (the last and the first are neighbours): two walls more than
/// [`DISCONTINUITY`] apart give the nearer as a discontinuity; a wall beside open space
/// gives the wall; a wall beside an unseen ray gives the wall as a field-of-view edge.
///
/// ```
/// use bugnav_core::{Vec2, algorithms::range::{Ring, Reading, EndpointKind, for_each_endpoint}};
/// use bugnav_core::real::Real;
/// struct Four([Reading; 4]);
/// impl Ring for Four {
///     fn len(&self) -> usize { 4 }
///     fn reading(&self, j: usize) -> Reading { self.0[j] }
///     fn angle(&self, j: usize) -> Real { j as Real * bugnav_core::real::consts::FRAC_PI_2 }
///     fn origin(&self) -> Vec2 { Vec2::ZERO }
/// }
/// let ring = Four([Reading::Hit(1.0), Reading::Open, Reading::Hit(1.2), Reading::Hit(1.3)]);
/// let mut kinds = Vec::new();
/// for_each_endpoint(&ring, |e| kinds.push((e.ray, e.kind)));
/// assert_eq!(kinds, [(0, EndpointKind::Discontinuity), (2, EndpointKind::Discontinuity)]);
/// ```
pub fn for_each_endpoint(ring: &impl Ring, mut f: impl FnMut(Endpoint)) {
    let n = ring.len();
    if n < 2 {
        return;
    }
    let mut emit = |j: usize, r: Real, kind, free_side| {
        f(Endpoint {
            ray: j,
            point: ring.point(j, r),
            kind,
            free_side,
        })
    };
    for j in 0..n {
        let k = (j + 1) % n;
        match (ring.reading(j), ring.reading(k)) {
            (Reading::Hit(a), Reading::Hit(b)) if crate::real::fabs(a - b) > DISCONTINUITY => {
                if a < b {
                    emit(j, a, EndpointKind::Discontinuity, Side::Left);
                } else {
                    emit(k, b, EndpointKind::Discontinuity, Side::Right);
                }
            }
            (Reading::Hit(a), Reading::Open) => emit(j, a, EndpointKind::Discontinuity, Side::Left),
            (Reading::Open, Reading::Hit(b)) => {
                emit(k, b, EndpointKind::Discontinuity, Side::Right)
            }
            (Reading::Hit(a), Reading::Unseen) => emit(j, a, EndpointKind::FovEdge, Side::Left),
            (Reading::Unseen, Reading::Hit(b)) => emit(k, b, EndpointKind::FovEdge, Side::Right),
            _ => {}
        }
    }
}

/// The free distance from the body's surface towards the world bearing `bearing` for a
/// corridor as wide as the robot (P4 on a ring): the smallest reading among the rays
/// that a wall at their range would put inside the corridor, open rays counting as the
/// sensor's range. `None` if a ray near the bearing has not been seen.
///
/// ```
/// use bugnav_core::{Observation, sensors::Range, algorithms::range::{LiveRing, ring_free_range}};
/// let mut ring = [Range::OutOfRange; 120];
/// let obs = Observation { ring: &ring, ..Observation::empty() };
/// assert_eq!(ring_free_range(&LiveRing::of(&obs), 0.0), Some(2.0));
/// ring[1] = Range::Hit(0.6); // 3 degrees to the left: inside the corridor at 0.6 m
/// let obs = Observation { ring: &ring, ..Observation::empty() };
/// assert_eq!(ring_free_range(&LiveRing::of(&obs), 0.0), Some(0.6));
/// ```
pub fn ring_free_range(ring: &impl Ring, bearing: Real) -> Option<Real> {
    let n = ring.len();
    if n == 0 {
        return None;
    }
    let step = crate::real::consts::TAU / n as Real;
    let unseen_within = CORRIDOR_AT_MAX_RANGE + step;
    let mut free = MAX_RANGE;
    // Only rays within a quarter turn of the bearing count. On evenly spaced rays those
    // are the quarter ring either side of the ray nearest the bearing (n/4 rays), and
    // three more each side cover the estimate's rounding; the others would be skipped
    // below anyway, and the answer (a minimum, or None if any unseen ray is near) does
    // not depend on the order the rays are visited in.
    // The rays are visited in ascending order all the same (a window across ray 0 as
    // its two ends, the lower first), so that of equal readings the same one counts.
    // A bearing far from the rays' base (over a thousand radians, where the angles lose
    // their fractions) gets the whole ring.
    let window = n / 4 + 3;
    let (lower, upper) = match ring.base_angle() {
        Some(base) if 2 * window + 1 < n && crate::real::fabs(bearing - base) < 1e3 => {
            let nearest = (wrap_angle(bearing - base) / step) as i64;
            let first = (nearest - window as i64).rem_euclid(n as i64) as usize;
            let end = first + 2 * window + 1;
            if end <= n {
                (first..end, 0..0)
            } else {
                (0..end - n, first..n)
            }
        }
        _ => (0..n, 0..0),
    };
    let mut visit = |j: usize| -> Option<()> {
        if let Some(r) = corridor_ray(ring, j, bearing, unseen_within, free)? {
            free = r;
        }
        Some(())
    };
    for j in lower {
        visit(j)?;
    }
    for j in upper {
        visit(j)?;
    }
    Some(free)
}

/// What ray `j` says of the corridor towards `bearing`: `None` if it is unseen within
/// `unseen_within` of the bearing (the corridor is then unknown), `Some(Some(r))` if it
/// meets the corridor at `r`, nearer than `below`, and `Some(None)` otherwise (outside the
/// corridor, beyond a quarter turn, or not nearer).
fn corridor_ray(
    ring: &impl Ring,
    j: usize,
    bearing: Real,
    unseen_within: Real,
    below: Real,
) -> Option<Option<Real>> {
    // The reading first: a ray not nearer than `below` (an open one, once any wall is
    // nearer than the sensor's range) says nothing, whatever its angle, and so costs no
    // angle (a division on the ring) or wrap. The same answers as testing the angle
    // first.
    let off = || crate::real::fabs(wrap_angle(ring.angle(j) - bearing));
    let r = match ring.reading(j) {
        Reading::Hit(r) => r,
        Reading::Open => MAX_RANGE,
        Reading::Unseen => {
            let off = off();
            let near = off <= crate::real::consts::FRAC_PI_2 && off <= unseen_within;
            return if near { None } else { Some(None) };
        }
    };
    if r.partial_cmp(&below) != Some(core::cmp::Ordering::Less) {
        return Some(None);
    }
    let off = off();
    if off > crate::real::consts::FRAC_PI_2 {
        return Some(None);
    }
    Some(within_asin(off, (CORRIDOR_HALF_WIDTH / r.max(1e-9)).min(1.0)).then_some(r))
}

/// Whether the corridor towards `bearing` is seen free for `need` metres from the
/// robot's centre: `ring_free_range(ring, bearing).unwrap_or(0.0) + BODY_RADIUS >= need`,
/// the same answer bit for bit, with the whole search skipped where
/// [`ring_free_bound`] already falls short (rounding keeps `free <= bound` through the
/// sum). VisBug-21's shortcuts and RandomBug's samples ask it of many points a tick.
///
/// ```
/// use bugnav_core::{Observation, sensors::Range};
/// use bugnav_core::algorithms::range::{LiveRing, corridor_reaches};
/// let mut ring = [Range::OutOfRange; 120];
/// ring[0] = Range::Hit(0.7);
/// let obs = Observation { ring: &ring, ..Observation::empty() };
/// assert!(corridor_reaches(&LiveRing::of(&obs), 0.0, 0.7));
/// assert!(!corridor_reaches(&LiveRing::of(&obs), 0.0, 1.0));
/// ```
pub fn corridor_reaches(ring: &impl Ring, bearing: Real, need: Real) -> bool {
    if ring_free_bound(ring, bearing) + BODY_RADIUS < need {
        return false;
    }
    ring_free_range(ring, bearing).unwrap_or(0.0) + BODY_RADIUS >= need
}

/// An upper bound of `ring_free_range(ring, bearing).unwrap_or(0.0)` from the two rays
/// either side of the bearing alone, bit for bit: the free range is the least reading
/// among the rays in the corridor, so any one of them bounds it, and an unseen one this
/// near makes it unknown (0). A search that wants a free range of at least some length
/// can skip the whole ring where this bound already falls short (VisBug-21's shortcut
/// tests every M-line point in view).
///
/// ```
/// use bugnav_core::{Observation, sensors::Range};
/// use bugnav_core::algorithms::range::{LiveRing, ring_free_bound, ring_free_range};
/// let mut ring = [Range::OutOfRange; 120];
/// ring[0] = Range::Hit(0.7);
/// let obs = Observation { ring: &ring, ..Observation::empty() };
/// let live = LiveRing::of(&obs);
/// assert_eq!(ring_free_bound(&live, 0.0), 0.7);
/// assert!(ring_free_range(&live, 0.0).unwrap() <= ring_free_bound(&live, 0.0));
/// assert_eq!(ring_free_bound(&live, 1.0), 2.0); // nothing near that bearing
/// ```
pub fn ring_free_bound(ring: &impl Ring, bearing: Real) -> Real {
    let n = ring.len();
    let Some(base) = ring.base_angle() else {
        return MAX_RANGE;
    };
    // Far from the base (or NaN), the rays' angles lose their fractions: no bound.
    let near_base = crate::real::fabs(bearing - base) < 1e3;
    if n == 0 || !near_base {
        return MAX_RANGE;
    }
    let step = crate::real::consts::TAU / n as Real;
    let unseen_within = CORRIDOR_AT_MAX_RANGE + step;
    // The rays either side of the bearing (the window below covers them either way).
    let nearest = crate::real::floor(wrap_angle(bearing - base) / step) as i64;
    let mut bound = MAX_RANGE;
    for k in [nearest, nearest + 1] {
        match corridor_ray(
            ring,
            k.rem_euclid(n as i64) as usize,
            bearing,
            unseen_within,
            bound,
        ) {
            None => return 0.0,
            Some(Some(r)) => bound = r,
            Some(None) => {}
        }
    }
    bound
}

/// `real::asin(CORRIDOR_HALF_WIDTH / MAX_RANGE)`, folded (a test checks the bits): the
/// half angle of the corridor at the rays' reach.
// The folded `f64` value; under the feature `f32`, rounded to the nearest `f32`.
#[cfg_attr(feature = "f32", allow(clippy::excessive_precision))]
const CORRIDOR_AT_MAX_RANGE: Real = 0.06755136319294247;

/// The relative margin of [`within_asin`]'s upper bound: far beyond the rounding of
/// `x pi/2` and of the arc sine (a few ulps), in either precision (`1 + 1e-12` is 1 in
/// `f32`).
const ASIN_MARGIN: Real = if crate::real::IS_F32 { 1e-5 } else { 1e-12 };

/// `angle <= real::asin(x)` for `x` in [0, 1], mostly without the arc sine: `asin x` is
/// at least `x` there and, being convex with `asin 1 = pi/2`, at most `x pi/2` (`libm`'s
/// within an ulp of it, far inside the margin), so only an angle between the two needs
/// it. The same answer, bit for bit (a test compares the two on a million pairs).
#[inline]
fn within_asin(angle: Real, x: Real) -> bool {
    if angle <= x {
        true
    } else if angle > x * crate::real::consts::FRAC_PI_2 * (1.0 + ASIN_MARGIN) {
        false
    } else {
        angle <= crate::real::asin(x)
    }
}

#[cfg(test)]
mod window_tests {
    use super::*;

    /// Evenly spaced rays (ray 0 at `base`), saying so or not.
    struct Even<const N: usize> {
        readings: [Reading; N],
        base: Real,
        says_even: bool,
    }

    impl<const N: usize> Ring for Even<N> {
        fn len(&self) -> usize {
            N
        }
        fn reading(&self, j: usize) -> Reading {
            self.readings[j]
        }
        fn angle(&self, j: usize) -> Real {
            self.base + ring_angle(j, N)
        }
        fn origin(&self) -> Vec2 {
            Vec2::ZERO
        }
        fn base_angle(&self) -> Option<Real> {
            self.says_even.then_some(self.base)
        }
    }

    fn check<const N: usize>(rng: &mut crate::rng::Pcg32) {
        let mut ring = Even::<N> {
            readings: [Reading::Open; N],
            base: (rng.next_real() - 0.5) * 40.0,
            says_even: true,
        };
        for r in ring.readings.iter_mut() {
            *r = match rng.below(12) {
                0 => Reading::Unseen,
                1..=3 => Reading::Open,
                // Ties, and zeros of both signs: which of equal readings counts.
                4 => Reading::Hit(0.0),
                5 => Reading::Hit(-0.0),
                6 => Reading::Hit(0.5),
                _ => Reading::Hit(rng.next_real() * MAX_RANGE),
            };
        }
        let bearing = match rng.below(4) {
            // On a ray, and a quarter turn from one: where the window's edges are.
            0 => ring.base + crate::real::consts::TAU * (rng.below(N as u32) as Real) / N as Real,
            1 => ring.angle(rng.below(N as u32) as usize) + crate::real::consts::FRAC_PI_2,
            // Far from the base, where the whole ring is searched.
            2 => (rng.next_real() - 0.5) * 1e16,
            _ => (rng.next_real() - 0.5) * 40.0,
        };
        let windowed = ring_free_range(&ring, bearing);
        // The two rays beside the bearing bound it from above.
        let bound = ring_free_bound(&ring, bearing);
        assert!(
            windowed.unwrap_or(0.0) <= bound,
            "{bearing}: {windowed:?} > {bound}"
        );
        ring.says_even = false;
        let whole = ring_free_range(&ring, bearing);
        assert_eq!(
            windowed.map(Real::to_bits),
            whole.map(Real::to_bits),
            "{bearing}"
        );
    }

    #[test]
    fn the_windowed_search_is_the_whole_ring_s() {
        let mut rng = crate::rng::Pcg32::new(19);
        for _ in 0..20_000 {
            check::<120>(&mut rng);
            check::<36>(&mut rng);
            check::<17>(&mut rng);
            check::<6>(&mut rng);
        }
    }
}

#[cfg(test)]
mod folded_tests {
    use crate::real::Real;

    // The folded constants are `f64` literals, pinned to `libm`'s double bits; under the
    // feature `f32` they are those doubles rounded, and this check does not apply.
    #[cfg(not(feature = "f32"))]
    #[test]
    fn the_corridor_s_folded_arc_sine_is_libm_s() {
        assert_eq!(
            super::CORRIDOR_AT_MAX_RANGE.to_bits(),
            crate::real::asin(super::CORRIDOR_HALF_WIDTH / super::MAX_RANGE).to_bits()
        );
    }

    #[test]
    fn within_asin_is_the_comparison_with_the_arc_sine() {
        let mut rng = crate::rng::Pcg32::new(77);
        for k in 0..1_000_000 {
            let x = match k % 4 {
                0 => 1.0,
                1 => rng.next_real() * 0.01,
                _ => rng.next_real(),
            };
            // Angles on each bound and beside the arc sine itself, and anywhere.
            #[allow(clippy::useless_conversion)] // to u64's bits, or u32's under `f32`
            let near_asin = crate::real::asin(x)
                .to_bits()
                .wrapping_add(rng.below(3).into());
            let angle = match k % 5 {
                0 => x,
                1 => x * crate::real::consts::FRAC_PI_2,
                2 => Real::from_bits(near_asin.wrapping_sub(1)),
                _ => rng.next_real() * crate::real::consts::FRAC_PI_2,
            };
            assert_eq!(
                super::within_asin(angle, x),
                angle <= crate::real::asin(x),
                "{angle:e} {x:e}"
            );
        }
    }
}

/// TangentBug's motion-to-goal decision on one ring (docs/survey.md, "TangentBug").
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Decision {
    /// The way to the target is free up to `min(R, d(x, T))`: go straight at it.
    Goal,
    /// Head for this node of the local tangent graph.
    Node {
        /// Where to steer: the endpoint's clearance point (or inserted waypoint).
        aim: Vec2,
        /// Its heuristic distance `d(x, O) + d(O, T)`, m.
        h: Real,
        /// The side the wall will be on when the robot goes round it.
        wall_side: Side,
        /// The endpoint is a field-of-view edge (the wall may go on out of view).
        fov_edge: bool,
    },
    /// No endpoint and no free way: the ring is a wall all round.
    Blocked,
}

/// How TangentBug and its relatives place the point they steer to beside an endpoint.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Waypoints {
    /// TangentBug: `h` is taken at the endpoint itself; the robot steers to a point
    /// `clearance` metres beside it, square to the ray, on the free side [ADAPT].
    Tangent {
        /// Metres beside the endpoint.
        clearance: Real,
    },
    /// InsertBug: the node is replaced by a waypoint `margin` metres beside the
    /// endpoint; `h` is taken at the waypoint and the robot steers to it [R].
    Inserted {
        /// The safety margin `d_s`, m.
        margin: Real,
    },
}

/// The decision from `ring` for the target at `target` (world frame): [`Decision::Goal`]
/// if the corridor towards the target is free up to `min(R, d)`, else the node of least
/// `h = d(x, O) + d(O, T)` over the ring's endpoints.
///
/// ```
/// use bugnav_core::{Observation, Vec2, sensors::Range};
/// use bugnav_core::algorithms::range::{LiveRing, Decision, Waypoints, decide};
/// let mut ring = [Range::OutOfRange; 120];
/// let obs = Observation { ring: &ring, ..Observation::empty() };
/// let tangent = Waypoints::Tangent { clearance: 0.5 };
/// assert_eq!(decide(&LiveRing::of(&obs), Vec2::new(10.0, 0.0), tangent), Decision::Goal);
/// for j in (0..8).chain(113..120) { ring[j] = Range::Hit(1.0); } // a wall ahead
/// let obs = Observation { ring: &ring, ..Observation::empty() };
/// assert!(matches!(decide(&LiveRing::of(&obs), Vec2::new(10.0, 0.0), tangent), Decision::Node { .. }));
/// ```
pub fn decide(ring: &impl Ring, target: Vec2, waypoints: Waypoints) -> Decision {
    let x = ring.origin();
    let to_target = target - x;
    let d = to_target.norm();
    let bearing = crate::real::atan2(to_target.y, to_target.x);
    if let Some(free) = ring_free_range(ring, bearing)
        && free >= MAX_RANGE.min(d)
    {
        return Decision::Goal;
    }
    let mut best = Decision::Blocked;
    let mut best_h = Real::INFINITY;
    for_each_endpoint(ring, |e| {
        let (node, aim) = match waypoints {
            Waypoints::Tangent { clearance } => (e.point, e.beside(ring, clearance)),
            Waypoints::Inserted { margin } => {
                let w = e.beside(ring, margin);
                (w, w)
            }
        };
        let h = (node - x).norm() + (target - node).norm();
        if h < best_h {
            best_h = h;
            best = Decision::Node {
                aim,
                h,
                wall_side: e.wall_side(),
                fov_edge: e.kind == EndpointKind::FovEdge,
            };
        }
    });
    best
}

/// Every wall point the robot senses this tick within `within` metres of its surface
/// (the ring's on the omnidirectional robot, the layout's 24 rays on the paper's),
/// world frame, from the estimated pose: for TangentBug's `d_followed`.
pub fn for_each_sensed_point(obs: &Observation, within: Real, mut f: impl FnMut(Vec2)) {
    for_each_sensed_reading(obs, within, |ray, d| {
        f(sensed_point(obs, ray.angle(), d));
    });
}

/// The wall point seen at range `d` along the ray at `angle` from the heading: that of
/// [`for_each_sensed_point`].
pub fn sensed_point(obs: &Observation, angle: Real, d: Real) -> Vec2 {
    obs.position + Vec2::from_angle(obs.heading + angle) * (BODY_RADIUS + d)
}

/// A ray of this tick's readings ([`for_each_sensed_reading`]), whose angle is worked
/// out only if asked for: on the ring that is a division, which a caller that rules a
/// point out from its range alone never needs.
#[derive(Clone, Copy, Debug)]
pub struct SensedRay {
    index: usize,
    /// The ring's rays, or 0 for the paper's layout.
    ring: usize,
}

impl SensedRay {
    /// The ray's angle from the heading, rad.
    pub fn angle(self) -> Real {
        if self.ring == 0 {
            RAY_ANGLES[self.index]
        } else {
            ring_angle(self.index, self.ring)
        }
    }
}

/// [`for_each_sensed_point`] before the point is worked out: each reading's ray and
/// range, in order, for a caller that can rule a point out from its range alone (and so
/// skip the ray's angle, sine and cosine). The scan is walked by reference (by value it
/// would be copied, 384 bytes on the Cortex-M4F, into the caller's frame).
///
/// ```
/// use bugnav_core::{Observation, sensors::Range, algorithms::range::for_each_sensed_reading};
/// let mut ring = [Range::OutOfRange; 120];
/// ring[30] = Range::Hit(0.4);
/// let obs = Observation { ring: &ring, ..Observation::empty() };
/// let mut seen = Vec::new();
/// for_each_sensed_reading(&obs, 1.0, |ray, d| seen.push((ray.angle(), d)));
/// assert_eq!(seen, [(bugnav_core::sensors::ring_angle(30, 120), 0.4)]);
/// ```
pub fn for_each_sensed_reading(
    obs: &Observation,
    within: Real,
    mut f: impl FnMut(SensedRay, Real),
) {
    let ring = obs.ring.len();
    let readings = if ring == 0 {
        &obs.scan.rays[..]
    } else {
        obs.ring
    };
    for (index, r) in readings.iter().enumerate() {
        if let Range::Hit(d) = *r
            && d <= within
        {
            f(SensedRay { index, ring }, d);
        }
    }
}

/// The free range towards the target from what the robot sees this tick: the ring's on
/// the omnidirectional robot; on the paper's robot the wedge's or a side ray's
/// ([`super::primitives::free_range`]), `None` where it cannot see.
pub fn free_towards_target(obs: &Observation) -> Option<Real> {
    if obs.ring.is_empty() {
        super::primitives::free_range(&obs.scan, obs.target.bearing)
    } else {
        ring_free_range(&LiveRing::of(obs), obs.heading + obs.target.bearing)
    }
}

/// Bins of a [`DecisionScan`]: 120, a 3 degree step, like the default ring.
pub const LOOK_BINS: usize = 120;
/// Bits of one bin: a range in steps of 2 mm ([`BIN_STEPS_PER_METRE`]) up to 2.042 m,
/// or one of the two marks below.
const BIN_BITS: usize = 10;
/// The bits of one bin.
const BIN_MASK: u16 = (1 << BIN_BITS) - 1;
/// Range steps of a bin per metre: steps of 2 mm, still far finer than the sensor's
/// noise.
pub const BIN_STEPS_PER_METRE: Real = 500.0;
/// A bin not seen yet: every bit set.
const UNSEEN: u16 = BIN_MASK;
/// A bin seen open.
const OPEN: u16 = UNSEEN - 1;

/// The wedge robot's ring, built by turning in place (P10): bin `k` looks along the world
/// angle `2 pi k / 120` from where the turn began; each tick's wedge fills the bins it
/// spans, read from its rays by angle. Ranges are kept in steps of 2 mm, 10 bits a bin
/// (150 bytes for the whole ring): in millimetres (11 bits) the scan would not fit the
/// state budget beside what WedgeBug keeps.
///
/// ```
/// use bugnav_core::{Observation, sensors::{Range, Scan}};
/// use bugnav_core::algorithms::range::{DecisionScan, Ring, Reading};
/// let mut look = DecisionScan::new(bugnav_core::Vec2::ZERO);
/// assert_eq!(look.reading(0), Reading::Unseen);
/// let mut scan = Scan::open();
/// for r in &mut scan.rays[4..24] { *r = Range::Hit(1.5); }
/// look.add(&Observation { scan, ..Observation::empty() });
/// assert_eq!(look.reading(0), Reading::Hit(1.5));
/// assert_eq!(look.reading(60), Reading::Unseen); // behind: not seen
/// assert!(!look.complete());
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DecisionScan {
    origin: Vec2,
    bins: PackedBins,
}

impl DecisionScan {
    /// An empty scan from `origin`.
    pub fn new(origin: Vec2) -> Self {
        DecisionScan {
            origin,
            bins: PackedBins::UNSEEN,
        }
    }

    /// Merges this tick's wedge, seen at the observation's heading.
    pub fn add(&mut self, obs: &Observation) {
        let step = crate::real::consts::TAU / LOOK_BINS as Real;
        for k in 0..LOOK_BINS {
            let rel = wrap_angle(k as Real * step - obs.heading);
            if let Some(r) = wedge_reading_at(&obs.scan, rel) {
                self.bins.set(
                    k,
                    match r {
                        Range::Hit(d) => crate::real::round(d * BIN_STEPS_PER_METRE)
                            .clamp(0.0, (OPEN - 1) as Real)
                            as u16,
                        Range::OutOfRange => OPEN,
                    },
                );
            }
        }
    }

    /// True once every bin has been seen.
    pub fn complete(&self) -> bool {
        (0..LOOK_BINS).all(|k| self.bins.get(k) != UNSEEN)
    }
}

/// The [`LOOK_BINS`] bins of a [`DecisionScan`], [`BIN_BITS`] bits each, end to end
/// (bin `k` in bits `10 k ..` of the bytes, low bits first).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
struct PackedBins([u8; LOOK_BINS * BIN_BITS / 8]);

impl PackedBins {
    /// Every bin unseen: every bit set.
    const UNSEEN: PackedBins = PackedBins([u8::MAX; LOOK_BINS * BIN_BITS / 8]);

    /// Bin `k`: a 10-bit field starting at an even bit, so always within two bytes.
    fn get(&self, k: usize) -> u16 {
        let (byte, shift) = (k * BIN_BITS / 8, k * BIN_BITS % 8);
        let word = u16::from_le_bytes([self.0[byte], self.0[byte + 1]]);
        (word >> shift) & BIN_MASK
    }

    /// Sets bin `k` to `value` (at most [`BIN_MASK`]).
    fn set(&mut self, k: usize, value: u16) {
        let (byte, shift) = (k * BIN_BITS / 8, k * BIN_BITS % 8);
        let word = u16::from_le_bytes([self.0[byte], self.0[byte + 1]]);
        let word = (word & !(BIN_MASK << shift)) | (value << shift);
        [self.0[byte], self.0[byte + 1]] = word.to_le_bytes();
    }
}

#[cfg(test)]
mod packed_bins_tests {
    use super::*;

    /// A different value in every bin and round, over the whole range of 10 bits.
    fn pattern(k: usize, round: usize) -> u16 {
        ((k * 37 + round * 101) % (BIN_MASK as usize + 1)) as u16
    }

    #[test]
    fn every_bin_keeps_its_own_ten_bits() {
        let mut bins = PackedBins::UNSEEN;
        assert!((0..LOOK_BINS).all(|k| bins.get(k) == UNSEEN));
        for round in 0..3 {
            for k in 0..LOOK_BINS {
                bins.set(k, pattern(k, round));
            }
            for k in 0..LOOK_BINS {
                assert_eq!(bins.get(k), pattern(k, round), "bin {k}, round {round}");
            }
        }
        for value in [0, 1, 999, OPEN - 1, OPEN, UNSEEN] {
            bins.set(57, value);
            assert_eq!(bins.get(57), value);
            assert_eq!(
                (bins.get(56), bins.get(58)),
                (pattern(56, 2), pattern(58, 2))
            );
        }
    }
}

impl Ring for DecisionScan {
    fn len(&self) -> usize {
        LOOK_BINS
    }
    fn reading(&self, j: usize) -> Reading {
        match self.bins.get(j) {
            UNSEEN => Reading::Unseen,
            OPEN => Reading::Open,
            steps => Reading::Hit(Real::from(steps) / BIN_STEPS_PER_METRE),
        }
    }
    fn angle(&self, j: usize) -> Real {
        ring_angle(j, LOOK_BINS)
    }
    fn origin(&self) -> Vec2 {
        self.origin
    }
    fn base_angle(&self) -> Option<Real> {
        Some(0.0)
    }
}

/// The wedge's reading at `rel` rad from the heading, if the wedge spans it: the two
/// neighbouring wedge rays interpolated by angle when both see a wall, else the nearer.
fn wedge_reading_at(scan: &Scan, rel: Real) -> Option<Range> {
    if crate::real::fabs(rel) > WEDGE_HALF_ANGLE {
        return None;
    }
    let spacing = 2.0 * WEDGE_HALF_ANGLE / (WEDGE_LEN as Real - 1.0);
    let u = ((rel + WEDGE_HALF_ANGLE) / spacing).clamp(0.0, (WEDGE_LEN - 1) as Real);
    let k0 = (crate::real::floor(u) as usize).min(WEDGE_LEN - 2);
    let f = u - k0 as Real;
    let (a, b) = (scan.rays[WEDGE_START + k0], scan.rays[WEDGE_START + k0 + 1]);
    Some(match (a, b) {
        (Range::Hit(ra), Range::Hit(rb)) => Range::Hit(ra + f * (rb - ra)),
        _ if f < 0.5 => a,
        _ => b,
    })
}

/// [`steer`] turns in place while the bearing is more than this off, rad.
pub const TURN_IN_PLACE: Real = 0.35;

/// True if [`steer`] drives (rather than turns in place) towards `bearing`: the range
/// bugs apply their hit test only then, so that a robot turning away from the wall it
/// has just left does not "hit" it again.
pub fn driving(bearing: Real) -> bool {
    crate::real::fabs(bearing) <= TURN_IN_PLACE
}

/// Steering to a world bearing, `bearing` relative to the heading: turn in place while
/// it is more than [`TURN_IN_PLACE`] off, else drive at full speed turning towards it.
///
/// ```
/// use bugnav_core::{algorithms::range::steer, wall_follower::WallFollowerParams};
/// let p = WallFollowerParams::BUGS;
/// assert_eq!(steer(&p, 0.0).w, 0.0);
/// assert_eq!(steer(&p, 1.0).v, 0.0);
/// ```
pub fn steer(p: &WallFollowerParams, bearing: Real) -> Twist {
    if !driving(bearing) {
        Twist::new(0.0, p.turn_rate * crate::real::copysign(1.0, bearing))
    } else {
        Twist::new(
            p.forward_speed,
            (2.0 * bearing).clamp(-p.turn_rate, p.turn_rate),
        )
    }
}

/// The bearing of world point `p` relative to the robot's estimated pose, rad.
pub fn bearing_to(obs: &Observation, p: Vec2) -> Real {
    let rel = p - obs.position;
    wrap_angle(crate::real::atan2(rel.y, rel.x) - obs.heading)
}
