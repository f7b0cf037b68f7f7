//! The range sensors, cast exactly against the world: the paper's 24 single-beam rays of
//! 2 m from the body surface (docs/as-run.md section 1.2), or an omnidirectional ring of N
//! (docs/survey.md, "The two sensors").

use bugnav_core::real::from_f64;
use bugnav_core::sensors::double::{MAX_RANGE, RAY_ANGLES, WEDGE_HALF_ANGLE, ring_angle};
use bugnav_core::sensors::{
    NUM_RAYS, OMNI_DEFAULT_RAYS, OMNI_MAX_RAYS, OMNI_MIN_RAYS, WEDGE_LEN, WEDGE_START,
};
use bugnav_core::{Range, Scan};

#[cfg(target_arch = "x86_64")]
use crate::batch::AvxCasts;
use crate::batch::{Casts, Kernel, PortableCasts};
use crate::geometry::{Ray, RayLanes, Vec2, norm, ray_circle};
use crate::robot::Pose;
use crate::world::{QueryScratch, World};

/// The range-sensor ring.
#[derive(Clone, Debug)]
pub struct RangeSensors {
    /// Body radius: rays start on the body's surface, pointing radially, m.
    pub radius: f64,
    /// Maximum range, m.
    pub max_range: f64,
    /// Unit ray directions in the body frame, as lanes: x and y.
    dirs_x: [f64; NUM_RAYS],
    dirs_y: [f64; NUM_RAYS],
    /// The code that casts the rays ([`crate::batch`]): only x86-64 has a choice.
    #[cfg_attr(not(target_arch = "x86_64"), allow(dead_code))]
    kernel: Kernel,
}

impl RangeSensors {
    /// The FootBot ring of the paper: the layout of [`bugnav_core::sensors`], 2 m range.
    pub fn footbot(radius: f64) -> Self {
        let dirs = RAY_ANGLES.map(Vec2::from_angle);
        RangeSensors {
            radius,
            max_range: MAX_RANGE,
            dirs_x: dirs.map(|d| d.x),
            dirs_y: dirs.map(|d| d.y),
            kernel: Kernel::detect(),
        }
    }

    /// The same sensors, casting with `kernel` (the same readings, bit for bit; for
    /// tests and benchmarks).
    pub fn with_kernel(self, kernel: Kernel) -> Self {
        RangeSensors { kernel, ..self }
    }

    /// The ray `i` for the robot at `pose`.
    pub fn ray(&self, pose: &Pose, i: usize) -> Ray {
        let dir = Vec2::new(self.dirs_x[i], self.dirs_y[i]).rotated(pose.heading);
        Ray {
            origin: pose.position + dir * self.radius,
            dir,
        }
    }

    /// The 24 rays from `pose`, as lanes: the heading's sine and cosine are taken once
    /// (`sincos` gives `sin`'s and `cos`'s bits), and each direction is
    /// [`Vec2::rotated`]'s arithmetic on them (so [`Self::ray`]'s bits).
    #[inline(always)]
    fn lanes(&self, pose: &Pose, (s, c): (f64, f64)) -> WedgeLanes {
        let mut l = WedgeLanes::default();
        // `rotated_sc` and `position + dir * radius` written out over the lanes (the
        // same operations), so that the loop vectorises.
        let (bx, by) = (&self.dirs_x, &self.dirs_y);
        let (px, py, r) = (pose.position.x, pose.position.y, self.radius);
        for i in 0..NUM_RAYS {
            let (dx, dy) = (c * bx[i] - s * by[i], s * bx[i] + c * by[i]);
            (l.ox[i], l.oy[i], l.dx[i], l.dy[i]) = (px + dx * r, py + dy * r, dx, dy);
        }
        l
    }

    /// One scan from `pose`, the same readings bit for bit as casting every ray against
    /// every wall ([`Self::scan_brute`]), from far fewer casts:
    ///
    /// - the walls near the robot come from the grid once every few ticks: the query
    ///   takes the walls within [`SCAN_CACHE_SLACK`] more than the rays' reach, and
    ///   serves while the robot stays within that slack of where it was made;
    /// - of those, a wall beyond the rays' reach is skipped: it could be hit only beyond
    ///   the range (with [`CULL_MARGIN`] to spare for rounding), where a reading is out
    ///   of range anyway;
    /// - the rays are radial, so a wall can meet only the rays within the angle it covers
    ///   as seen from the robot's centre ([`coarse_atan2`], within its error): only those
    ///   are cast against it, and a wall very near the centre against all 24;
    /// - the casts are the kernel's ([`crate::batch`]), with [`ray_segment`]'s operations
    ///   (so the reference's bits): the portable one casts the chosen rays one by one;
    ///   the AVX one casts the groups of four they fall in (the single rays 0-3, then the
    ///   wedge's five), so it only needs the wedge's rays chosen, and not even those for
    ///   a wall outside a cone about the wedge (`WedgeCone`, no angle computed).
    ///
    /// ```
    /// use bugnav_sim::{Map, World, sensors::RangeSensors, robot::Pose, world::QueryScratch};
    /// let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../examples/maps/room_box.toml");
    /// let world = World::new(Map::load(path).unwrap());
    /// let s = RangeSensors::footbot(0.085);
    /// let pose = Pose { position: world.map.start_position(), heading: 0.0 };
    /// assert_eq!(s.scan(&world, &pose, &mut QueryScratch::default()), s.scan_brute(&world, &pose));
    /// ```
    pub fn scan(&self, world: &World, pose: &Pose, scratch: &mut QueryScratch) -> Scan {
        #[cfg(target_arch = "x86_64")]
        if !self.kernel.is_portable() {
            // SAFETY: a kernel other than the portable one is made only where the CPU
            // has AVX.
            return unsafe { self.scan_avx(world, pose, scratch) };
        }
        // SAFETY: the portable casts need nothing of the CPU.
        unsafe { self.scan_with::<PortableCasts>(world, pose, scratch) }
    }

    /// [`Self::scan`] compiled with AVX, its casts inlined.
    ///
    /// # Safety
    /// The CPU must have AVX.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx")]
    unsafe fn scan_avx(&self, world: &World, pose: &Pose, scratch: &mut QueryScratch) -> Scan {
        // SAFETY: the caller's: the CPU has AVX.
        unsafe { self.scan_with::<AvxCasts>(world, pose, scratch) }
    }

    /// [`Self::scan`] with the casts of `C`.
    ///
    /// # Safety
    /// `C`'s casts must be callable here ([`Casts`]).
    #[inline(always)]
    unsafe fn scan_with<C: Casts>(
        &self,
        world: &World,
        pose: &Pose,
        scratch: &mut QueryScratch,
    ) -> Scan {
        use std::f64::consts::{PI, TAU};
        let l = self.lanes(pose, scratch.trig.sincos(pose.heading));
        // Ray 0 points straight ahead: its direction is the heading's (cos, sin).
        let heading = reference_heading(pose.heading, (l.dy[0], l.dx[0]));
        // Every ray lies within `reach` of the centre.
        let p = pose.position;
        let reach = self.radius + self.max_range + CULL_MARGIN;
        let candidates = world.query_near_cached(p, reach, SCAN_CACHE_SLACK, scratch);
        let mut best = [f64::INFINITY; NUM_RAYS];
        let rays = l.as_lanes();
        let segments = world.segments();
        // The heading's direction and the edges of a cone a little wider than the
        // wedge's, for the kernels that cast in groups (see `WedgeCone`).
        let cone = WedgeCone::new(Vec2::new(l.dx[0], l.dy[0]));
        for &i in candidates {
            let seg = &segments[i as usize];
            let near2 = world.distance2(i as usize, p);
            if near2 > reach * reach {
                continue;
            }
            let rays_to_cast = if near2 <= CAST_ALL_WITHIN * CAST_ALL_WITHIN {
                ALL_RAYS
            } else if C::GROUPS && cone.misses(seg.a - p, seg.b - p) {
                SINGLE_RAYS
            } else {
                // The arc from one end to the other that is under half a turn, on the side
                // the cross product says, relative to the heading, widened by the
                // approximation's error each side.
                let (ea, eb) = (seg.a - p, seg.b - p);
                let (aa, ab) = (coarse_atan2(ea.y, ea.x), coarse_atan2(eb.y, eb.x));
                let (from, to) = if ea.cross(eb) >= 0.0 {
                    (aa, ab)
                } else {
                    (ab, aa)
                };
                let span = if to >= from {
                    to - from
                } else {
                    to - from + TAU
                };
                let rel = from - heading;
                let rel = rel - TAU * floor_i64((rel + PI) / TAU) as f64;
                let first = rel - COARSE_ATAN2_ERROR;
                arc_rays(first, first + span + 2.0 * COARSE_ATAN2_ERROR, C::GROUPS)
            };
            // SAFETY: the caller's ([`Casts`]).
            unsafe { C::set(rays, seg, rays_to_cast, &mut best) };
        }
        for c in world.circles() {
            // As a wall: beyond reach it could be hit only out of range.
            if (c.center - p).norm2() > (reach + c.radius) * (reach + c.radius) {
                continue;
            }
            for (j, b) in best.iter_mut().enumerate() {
                if let Some(t) = ray_circle(&rays.ray(j), c) {
                    *b = b.min(t);
                }
            }
        }
        let mut scan = Scan::open();
        for (r, t) in scan.rays.iter_mut().zip(best) {
            *r = reading(t, self.max_range);
        }
        scan
    }

    /// The reference for [`RangeSensors::scan`]: every ray against every wall.
    pub fn scan_brute(&self, world: &World, pose: &Pose) -> Scan {
        let mut scan = Scan::open();
        for (i, r) in scan.rays.iter_mut().enumerate() {
            *r = reading(
                world.cast_ray_brute(&self.ray(pose, i), f64::INFINITY),
                self.max_range,
            );
        }
        scan
    }
}

/// What the wedge scan's reach is widened by before culling walls with it, m: far more
/// than the rounding of the rays' end points (about 1e-15 m).
const CULL_MARGIN: f64 = 1e-6;

/// Walls nearer the robot's centre than this are cast against all 24 rays, m: a nearer
/// wall can cover nearly half a turn, where the approximate angles of its ends could
/// put the arc on the wrong side.
const CAST_ALL_WITHIN: f64 = 0.25;

/// How much farther than the rays reach the wedge scan's cached walls go, m: the cache
/// serves while the robot is within this of where it was taken (a dozen ticks at the
/// paper's speed).
const SCAN_CACHE_SLACK: f64 = 0.5;

/// Every ray of the paper's layout, as a set of ray indices (bit `j` for ray `j`).
const ALL_RAYS: u32 = (1 << NUM_RAYS) - 1;

/// The rays of the paper's layout that may point into the arc `lo..=hi` of angles
/// relative to the heading, rad (`lo` in about [-pi, pi), `hi - lo` under a turn), as a
/// set of ray indices: the four single rays that lie on it (a turn either way included;
/// all four if `groups`, for a kernel that casts them together anyway), and the wedge's
/// rays ([`WEDGE_START`]..) it overlaps with one more at each end, against rounding.
fn arc_rays(lo: f64, hi: f64, groups: bool) -> u32 {
    use std::f64::consts::TAU;
    if groups {
        // The four single rays are one group of the kernel's: cast it whole, cheaper than
        // choosing among them.
        return SINGLE_RAYS | wedge_arc_rays(lo, hi);
    }
    let mut set = 0;
    for (j, &angle) in RAY_ANGLES[..WEDGE_START].iter().enumerate() {
        // How far round from `lo` the ray points, in [0, 2 pi): on the arc if no farther
        // than its end (`lo` and the angle are each within a turn of 0).
        let mut past = angle - lo;
        if past < 0.0 {
            past += TAU;
        }
        if past >= TAU {
            past -= TAU;
        }
        if past <= hi - lo {
            set |= 1 << j;
        }
    }
    set | wedge_arc_rays(lo, hi)
}

/// A cone about the heading, from the robot's centre, a little wider than the wedge:
/// every wedge ray lies in it (the rays are radial, from the body's surface), so a wall
/// outside it meets none of them. Outside it is decided by half-planes, with no angle
/// computed: a wall with both ends beyond one of its two edges (or both behind the
/// robot) cannot reach it.
struct WedgeCone {
    /// The heading's direction.
    ahead: Vec2,
    /// The directions of the cone's edges, [`WedgeCone::HALF_ANGLE`] either side.
    upper: Vec2,
    lower: Vec2,
}

impl WedgeCone {
    /// The cone's half angle, rad: the wedge's 0.52, and 0.02 more (over a third of the
    /// angle between two wedge rays, and far more than any rounding).
    #[cfg(test)]
    const HALF_ANGLE: f64 = WEDGE_HALF_ANGLE + 0.02;
    /// Its cosine and sine (a test checks them to within 1e-15).
    const COS: f64 = 0.8577086813638242;
    const SIN: f64 = 0.5141359916531132;

    /// The cone about `ahead`, a unit vector.
    fn new(ahead: Vec2) -> Self {
        let (c, s) = (Self::COS, Self::SIN);
        WedgeCone {
            ahead,
            upper: Vec2::new(ahead.x * c - ahead.y * s, ahead.y * c + ahead.x * s),
            lower: Vec2::new(ahead.x * c + ahead.y * s, ahead.y * c - ahead.x * s),
        }
    }

    /// True if the wall from `a` to `b` (relative to the robot's centre) lies wholly
    /// outside the cone.
    fn misses(&self, a: Vec2, b: Vec2) -> bool {
        (self.upper.cross(a) > 0.0 && self.upper.cross(b) > 0.0)
            || (self.lower.cross(a) < 0.0 && self.lower.cross(b) < 0.0)
            || (self.ahead.dot(a) < 0.0 && self.ahead.dot(b) < 0.0)
    }
}

/// The single rays of the paper's layout, as a set of ray indices.
const SINGLE_RAYS: u32 = (1 << WEDGE_START) - 1;

/// The wedge's rays of [`arc_rays`].
fn wedge_arc_rays(lo: f64, hi: f64) -> u32 {
    use std::f64::consts::TAU;
    let mut set = 0;
    // The wedge lies within +-0.52 rad: it can meet the arc as it is, or a turn lower
    // (`lo` is at least -pi, so a turn higher starts beyond it).
    let step = 2.0 * WEDGE_HALF_ANGLE / (WEDGE_LEN as f64 - 1.0);
    for (lo, hi) in [(lo, hi), (lo - TAU, hi - TAU)] {
        if hi < -WEDGE_HALF_ANGLE - step || lo > WEDGE_HALF_ANGLE + step {
            continue;
        }
        let first = floor_i64((lo + WEDGE_HALF_ANGLE) / step).max(0);
        let last = (floor_i64((hi + WEDGE_HALF_ANGLE) / step) + 1).min(WEDGE_LEN as i64 - 1);
        if first <= last {
            let run = ((1u32 << (last - first + 1)) - 1) << (WEDGE_START as i64 + first);
            set |= run;
        }
    }
    set
}

/// The paper's 24 rays from one pose, as lanes.
#[derive(Default)]
struct WedgeLanes {
    ox: [f64; NUM_RAYS],
    oy: [f64; NUM_RAYS],
    dx: [f64; NUM_RAYS],
    dy: [f64; NUM_RAYS],
}

impl WedgeLanes {
    fn as_lanes(&self) -> RayLanes<'_> {
        RayLanes {
            ox: &self.ox,
            oy: &self.oy,
            dx: &self.dx,
            dy: &self.dy,
        }
    }
}

/// Most error of [`coarse_atan2`], rad, with room to spare (the approximation's is
/// under 0.0039; a test checks 0.005 over the circle).
const COARSE_ATAN2_ERROR: f64 = 0.005;

/// `atan2(y, x)` to within [`COARSE_ATAN2_ERROR`], for choosing which rays to cast
/// (never for a reading): `atan z ~ z pi/4 + 0.273 z (1 - |z|)` on the octant, a
/// tenth of the cost of the exact function.
fn coarse_atan2(y: f64, x: f64) -> f64 {
    use std::f64::consts::{FRAC_PI_2, FRAC_PI_4, PI};
    let (ax, ay) = (x.abs(), y.abs());
    if ax == 0.0 && ay == 0.0 {
        return 0.0;
    }
    let atan = |z: f64| z * FRAC_PI_4 + 0.273 * z * (1.0 - z.abs());
    let a = if ax >= ay {
        atan(ay / ax)
    } else {
        FRAC_PI_2 - atan(ax / ay)
    };
    match (x < 0.0, y < 0.0) {
        (false, false) => a,
        (true, false) => PI - a,
        (true, true) => a - PI,
        (false, true) => -a,
    }
}

/// The ring indices `lo..lo + count` (round the ring) as at most two plain runs, `lo..`
/// and then from 0: a slice each rather than a modulo per ray.
fn runs(lo: usize, count: usize, n: usize) -> [std::ops::Range<usize>; 2] {
    let end = (lo + count).min(n);
    [lo..end, 0..lo + count - end]
}

/// The reading of a ray whose nearest hit is at `t` (infinity if none).
fn reading(t: f64, max_range: f64) -> Range {
    if t <= max_range {
        Range::Hit(from_f64(t))
    } else {
        Range::OutOfRange
    }
}

/// `floor(x)` as an integer, without the library call that `f64::floor` is on baseline
/// x86-64 (no SSE4.1): exact for `|x| < 2^53`; beyond the integers' range it saturates
/// (and wraps at the very bottom rather than panic: only choosing rays reads it).
fn floor_i64(x: f64) -> i64 {
    let t = x as i64;
    if (t as f64) > x { t.wrapping_sub(1) } else { t }
}

/// The direction of a heading whose sine and cosine are `s` and `c`, rad in (-pi, pi]:
/// the heading itself when it is already there, else its angle recovered from them (for
/// choosing rays, a heading of, say, 1e15 rad must not lose its fraction to rounding).
fn reference_heading(heading: f64, (s, c): (f64, f64)) -> f64 {
    if heading.abs() <= std::f64::consts::PI {
        heading
    } else {
        libm::atan2(s, c)
    }
}

/// Which range sensor a robot carries (docs/survey.md, "The two sensors").
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum SensorConfig {
    /// The paper's robot: the 24-ray layout of [`bugnav_core::sensors`] (two side rays
    /// and a +/-0.52 rad wedge of 20).
    #[default]
    Wedge,
    /// An omnidirectional ring of `rays` rays evenly over 360 degrees, 2 m from the body's
    /// surface, ray 0 straight ahead.
    Omni {
        /// Number of rays, [`OMNI_MIN_RAYS`] to [`OMNI_MAX_RAYS`].
        rays: u16,
    },
}

/// A sensor name that cannot be read.
#[derive(Debug, thiserror::Error, PartialEq, Eq)]
#[error(
    "unknown sensor '{0}': use wedge (the paper's robot), omni (a ring of {OMNI_DEFAULT_RAYS} rays) or omni:N with N from {OMNI_MIN_RAYS} to {OMNI_MAX_RAYS}"
)]
pub struct BadSensor(pub String);

impl SensorConfig {
    /// The omnidirectional ring of the default 120 rays.
    pub const OMNI: SensorConfig = SensorConfig::Omni {
        rays: OMNI_DEFAULT_RAYS as u16,
    };

    /// Reads `wedge`, `omni` or `omni:N`.
    ///
    /// ```
    /// use bugnav_sim::sensors::SensorConfig;
    /// assert_eq!(SensorConfig::parse("wedge"), Ok(SensorConfig::Wedge));
    /// assert_eq!(SensorConfig::parse("omni"), Ok(SensorConfig::Omni { rays: 120 }));
    /// assert_eq!(SensorConfig::parse("omni:360"), Ok(SensorConfig::Omni { rays: 360 }));
    /// assert!(SensorConfig::parse("omni:2").is_err());
    /// assert_eq!(SensorConfig::Omni { rays: 360 }.to_string(), "omni:360");
    /// ```
    pub fn parse(s: &str) -> Result<SensorConfig, BadSensor> {
        let bad = || BadSensor(s.to_string());
        match s.split_once(':') {
            None if s == "wedge" => Ok(SensorConfig::Wedge),
            None if s == "omni" => Ok(SensorConfig::OMNI),
            Some(("omni", n)) => {
                let rays: usize = n.parse().map_err(|_| bad())?;
                if (OMNI_MIN_RAYS..=OMNI_MAX_RAYS).contains(&rays) {
                    Ok(SensorConfig::Omni { rays: rays as u16 })
                } else {
                    Err(bad())
                }
            }
            _ => Err(bad()),
        }
    }

    /// The directions of the sensor's rays in the robot's frame, rad, in reading order:
    /// the layout of [`bugnav_core::sensors`], or ray `j` of N at [`ring_angle`]`(j, N)`.
    ///
    /// ```
    /// use bugnav_sim::sensors::SensorConfig;
    /// assert_eq!(SensorConfig::Wedge.ray_angles().len(), 24);
    /// assert_eq!(SensorConfig::Omni { rays: 36 }.ray_angles()[0], 0.0);
    /// ```
    pub fn ray_angles(self) -> Vec<f64> {
        match self {
            SensorConfig::Wedge => RAY_ANGLES.to_vec(),
            SensorConfig::Omni { rays } => {
                let n = usize::from(rays);
                (0..n).map(|j| ring_angle(j, n)).collect()
            }
        }
    }

    /// True for the omnidirectional ring.
    pub fn is_omni(self) -> bool {
        matches!(self, SensorConfig::Omni { .. })
    }
}

impl std::fmt::Display for SensorConfig {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            SensorConfig::Wedge => write!(f, "wedge"),
            SensorConfig::Omni { rays } => write!(f, "omni:{rays}"),
        }
    }
}

/// The omnidirectional ring: `n` radial rays from the body's surface, ray `j` at
/// [`ring_angle`]`(j, n)` from the heading.
///
/// A scan casts each ray only against the walls (and discs) within its reach whose
/// angular extent, seen from the robot's centre, covers it (plus one ray each side for
/// rounding): the rays are radial, so no other wall can be hit first. The far sides of
/// boxes (and the arena's edges seen from outside) are cast only with the rays near a
/// corner: a ray reaches a back face only through the box, after its front, except
/// where rounding lets a ray aimed exactly at a corner slip past both faces there. The answer is the same, bit for bit, as casting
/// every ray against every wall ([`RingSensors::scan_brute`]).
#[derive(Clone, Debug)]
pub struct RingSensors {
    /// Body radius: rays start on the body's surface, m.
    pub radius: f64,
    /// Maximum range, m.
    pub max_range: f64,
    dirs: Vec<Vec2>,
    /// The code that casts the rays ([`crate::batch`]): only x86-64 has a choice.
    #[cfg_attr(not(target_arch = "x86_64"), allow(dead_code))]
    kernel: Kernel,
    /// The current scan's rays, as lanes: origins and directions.
    lanes: [Vec<f64>; 4],
    best: Vec<f64>,
    /// Rays near a front face's end, in the current scan.
    corner: Vec<bool>,
    /// The back faces of the current scan: (segment, first ray, rays).
    backs: Vec<(u32, usize, usize)>,
}

impl RingSensors {
    /// A ring of `n` rays of 2 m on a body of `radius`.
    pub fn new(n: usize, radius: f64) -> Self {
        RingSensors {
            radius,
            max_range: MAX_RANGE,
            dirs: (0..n).map(|j| Vec2::from_angle(ring_angle(j, n))).collect(),
            // The portable kernel, whatever the CPU: on the development machine the AVX
            // one casts the ring's runs in fewer instructions but no faster (1.9 us a
            // scan each, `cargo bench -p bugnav-study --bench ring`); `with_kernel`
            // still chooses it, with the same bits.
            kernel: Kernel::portable(),
            lanes: std::array::from_fn(|_| vec![0.0; n]),
            best: vec![f64::INFINITY; n],
            corner: vec![false; n],
            backs: Vec::new(),
        }
    }

    /// The same ring, casting with `kernel` (the same readings, bit for bit; for tests
    /// and benchmarks).
    pub fn with_kernel(self, kernel: Kernel) -> Self {
        RingSensors { kernel, ..self }
    }

    /// Number of rays.
    pub fn len(&self) -> usize {
        self.dirs.len()
    }

    /// True if the ring has no rays.
    pub fn is_empty(&self) -> bool {
        self.dirs.is_empty()
    }

    /// Ray `j` from `pose`, given the heading's cosine and sine.
    fn ray_cs(&self, pose: &Pose, (c, s): (f64, f64), j: usize) -> Ray {
        let d = self.dirs[j];
        let dir = Vec2::new(c * d.x - s * d.y, s * d.x + c * d.y);
        Ray {
            origin: pose.position + dir * self.radius,
            dir,
        }
    }

    /// One scan from `pose` into `out` (resized to the ring's rays).
    ///
    /// ```
    /// use bugnav_sim::{Map, World, sensors::RingSensors, robot::Pose, world::QueryScratch};
    /// let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../examples/maps/room_box.toml");
    /// let world = World::new(Map::load(path).unwrap());
    /// let mut ring = RingSensors::new(120, 0.085);
    /// let pose = Pose { position: world.map.start_position(), heading: 0.3 };
    /// let (mut fast, mut brute) = (Vec::new(), Vec::new());
    /// ring.scan(&world, &pose, &mut QueryScratch::default(), &mut fast);
    /// ring.scan_brute(&world, &pose, &mut brute);
    /// assert_eq!(fast, brute);
    /// ```
    pub fn scan(
        &mut self,
        world: &World,
        pose: &Pose,
        scratch: &mut QueryScratch,
        out: &mut Vec<Range>,
    ) {
        #[cfg(target_arch = "x86_64")]
        if !self.kernel.is_portable() {
            // SAFETY: a kernel other than the portable one is made only where the CPU
            // has AVX.
            return unsafe { self.scan_avx(world, pose, scratch, out) };
        }
        // SAFETY: the portable casts need nothing of the CPU.
        unsafe { self.scan_with::<PortableCasts>(world, pose, scratch, out) }
    }

    /// [`Self::scan`] compiled with AVX, its casts inlined.
    ///
    /// # Safety
    /// The CPU must have AVX.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx")]
    unsafe fn scan_avx(
        &mut self,
        world: &World,
        pose: &Pose,
        scratch: &mut QueryScratch,
        out: &mut Vec<Range>,
    ) {
        // SAFETY: the caller's: the CPU has AVX.
        unsafe { self.scan_with::<AvxCasts>(world, pose, scratch, out) }
    }

    /// [`Self::scan`] with the casts of `C`.
    ///
    /// # Safety
    /// `C`'s casts must be callable here ([`Casts`]).
    #[inline(always)]
    unsafe fn scan_with<C: Casts>(
        &mut self,
        world: &World,
        pose: &Pose,
        scratch: &mut QueryScratch,
        out: &mut Vec<Range>,
    ) {
        let n = self.dirs.len();
        let (s, c) = scratch.trig.sincos(pose.heading);
        let heading = reference_heading(pose.heading, (s, c));
        let reach = self.radius + self.max_range;
        let p = pose.position;
        // The walls within reach, from the cache the wedge scan keeps too: a superset of
        // those in the cells about the reach, and the walls beyond it are skipped below
        // either way (the readings are minima over the walls cast, in any order).
        let candidates = world.query_near_cached(p, reach, SCAN_CACHE_SLACK, scratch);
        let edge = self.edge_rays();
        // The rays of this pose, once, as `ray_cs` builds them; each is then cast against
        // the walls that can cover it, exactly as `scan_brute` casts it against every wall.
        let [ox, oy, dx, dy] = &mut self.lanes;
        let lanes_mut = ox
            .iter_mut()
            .zip(oy.iter_mut())
            .zip(dx.iter_mut().zip(dy.iter_mut()));
        for (((ox, oy), (dx, dy)), d) in lanes_mut.zip(&self.dirs) {
            let dir = Vec2::new(c * d.x - s * d.y, s * d.x + c * d.y);
            let origin = p + dir * self.radius;
            (*ox, *oy, *dx, *dy) = (origin.x, origin.y, dir.x, dir.y);
        }
        let lanes = |r: std::ops::Range<usize>| RayLanes {
            ox: &ox[r.clone()],
            oy: &oy[r.clone()],
            dx: &dx[r.clone()],
            dy: &dy[r],
        };
        let best = &mut self.best;
        best.clear();
        best.resize(n, f64::INFINITY);
        // Front faces first, marking the rays near their ends; then the back faces.
        let (corner, backs) = (&mut self.corner, &mut self.backs);
        corner.clear();
        corner.resize(n, false);
        backs.clear();
        let wrap = |j: usize| if j >= n { j - n } else { j };
        for &i in candidates {
            let seg = &world.segments()[i as usize];
            let near = seg.distance(p);
            if near > reach {
                continue; // in the grid cells, but out of range of every ray
            }
            let (lo, count) = if near <= self.radius * 1.01 {
                (0, n)
            } else {
                let (a, b) = (seg.a - p, seg.b - p);
                let (aa, ab) = (coarse_atan2(a.y, a.x), coarse_atan2(b.y, b.x));
                let span = bugnav_core::geometry::double::wrap_angle(ab - aa);
                Self::arc(n, if span >= 0.0 { aa } else { ab }, span.abs(), heading)
            };
            if count > 2 * edge && world.solid_side(i as usize).faces_away(seg, p) {
                backs.push((i, lo, count));
                continue;
            }
            for r in runs(lo, count, n) {
                // SAFETY: the caller's ([`Casts`]).
                unsafe { C::segment(lanes(r.clone()), seg, &mut best[r]) };
            }
            let ends = edge.min(count);
            for r in runs(lo, ends, n)
                .into_iter()
                .chain(runs(wrap(lo + count - ends), ends, n))
            {
                corner[r].fill(true);
            }
        }
        for &(i, lo, count) in backs.iter() {
            // A back face: a ray from here meets it only through the solid, after its
            // front, unless it slips past a corner (rounding can let a ray aimed exactly
            // at one miss both faces there): so only the rays near its own ends, or near a
            // front face's end, are cast.
            let seg = &world.segments()[i as usize];
            for r in runs(lo, edge, n)
                .into_iter()
                .chain(runs(wrap(lo + count - edge), edge, n))
            {
                // SAFETY: the caller's ([`Casts`]).
                unsafe { C::segment(lanes(r.clone()), seg, &mut best[r]) };
            }
            for r in runs(wrap(lo + edge), count - 2 * edge, n) {
                for j in r.filter(|&j| corner[j]) {
                    // SAFETY: the caller's ([`Casts`]).
                    unsafe { C::segment(lanes(j..j + 1), seg, &mut best[j..j + 1]) };
                }
            }
        }
        for circle in world.circles() {
            let rel = circle.center - p;
            // (`geometry::norm`: libm's square root is SSE2 assembly, which stalls among
            // the AVX instructions of this function's AVX build.)
            let dist = norm(rel);
            if dist - circle.radius > reach {
                continue;
            }
            let (lo, count) = if dist <= circle.radius + self.radius * 1.01 {
                (0, n)
            } else {
                let half = libm::asin(circle.radius / dist);
                Self::arc(n, coarse_atan2(rel.y, rel.x) - half, 2.0 * half, heading)
            };
            for r in runs(lo, count, n) {
                let run = lanes(r.clone());
                for (k, b) in best[r].iter_mut().enumerate() {
                    if let Some(t) = ray_circle(&run.ray(k), circle) {
                        *b = b.min(t);
                    }
                }
            }
        }
        out.clear();
        let max_range = self.max_range;
        out.extend(best.iter().map(|&t| reading(t, max_range)));
    }

    /// Rays at each end of an arc that may pass near the end itself: those within twice
    /// the [`coarse_atan2`] error, and a spare each side.
    fn edge_rays(&self) -> usize {
        let step = std::f64::consts::TAU / self.dirs.len() as f64;
        (2.0 * COARSE_ATAN2_ERROR / step).ceil() as usize + 2
    }

    /// The rays that may meet something spanning `span` rad anticlockwise from the world
    /// angle `from` (both from [`coarse_atan2`]): those within its error of the span, and
    /// so a ray at least past each end: (first ray, how many).
    fn arc(n: usize, from: f64, span: f64, heading: f64) -> (usize, usize) {
        let step = std::f64::consts::TAU / n as f64;
        let lo = from - COARSE_ATAN2_ERROR - heading;
        let first = floor_i64(lo / step);
        let last = floor_i64((lo + span + 2.0 * COARSE_ATAN2_ERROR) / step) + 1;
        let count = ((last - first) as usize + 1).min(n);
        (first.rem_euclid(n as i64) as usize, count)
    }

    /// The reference for [`RingSensors::scan`]: every ray against every wall.
    pub fn scan_brute(&self, world: &World, pose: &Pose, out: &mut Vec<Range>) {
        let (s, c) = bugnav_core::trig::sincos(pose.heading);
        let cs = (c, s);
        out.clear();
        out.extend((0..self.dirs.len()).map(|j| {
            reading(
                world.cast_ray_brute(&self.ray_cs(pose, cs, j), f64::INFINITY),
                self.max_range,
            )
        }));
    }
}

#[cfg(test)]
mod wedge_cone_tests {
    use super::WedgeCone;

    #[test]
    fn the_cone_s_cosine_and_sine_are_its_half_angle_s() {
        let (s, c) = bugnav_core::trig::sincos(WedgeCone::HALF_ANGLE);
        assert!((WedgeCone::COS - c).abs() < 1e-15 && (WedgeCone::SIN - s).abs() < 1e-15);
    }

    #[test]
    fn a_wall_across_the_wedge_is_inside_and_one_beside_or_behind_is_not() {
        let cone = WedgeCone::new(bugnav_core::geometry::double::Vec2::new(0.0, 1.0)); // facing +y
        let v = bugnav_core::geometry::double::Vec2::new;
        assert!(!cone.misses(v(-1.0, 1.0), v(1.0, 1.0))); // across, ahead
        assert!(!cone.misses(v(-0.1, 1.0), v(-0.1, 2.0))); // along the heading, inside
        assert!(!cone.misses(v(-5.0, -0.1), v(5.0, 1.0))); // ends outside, crossing it
        assert!(cone.misses(v(-1.0, 0.5), v(-1.0, 1.0))); // left of the cone
        assert!(cone.misses(v(1.0, 0.5), v(1.0, 1.0))); // right of it
        assert!(cone.misses(v(-1.0, -0.5), v(1.0, -0.5))); // behind
    }
}

#[cfg(test)]
mod coarse_atan2_tests {
    use super::{COARSE_ATAN2_ERROR, coarse_atan2};

    #[test]
    fn coarse_atan2_is_within_its_error_all_round() {
        let mut worst: f64 = 0.0;
        for k in 0..100_000 {
            let a = -std::f64::consts::PI + std::f64::consts::TAU * k as f64 / 100_000.0;
            for r in [1e-3, 1.0, 7.5] {
                let (y, x) = (r * bugnav_core::trig::sin(a), r * bugnav_core::trig::cos(a));
                let d = bugnav_core::geometry::double::wrap_angle(
                    coarse_atan2(y, x) - libm::atan2(y, x),
                );
                worst = worst.max(d.abs());
            }
        }
        assert!(worst < 0.0039, "worst error {worst}");
        assert!(worst < COARSE_ATAN2_ERROR);
    }
}
