//! The range sensors, cast exactly against the world: the paper's 24 single-beam rays of
//! 2 m from the body surface (docs/as-run.md section 1.2), or an omnidirectional ring of N
//! (docs/survey.md, "The two sensors").

use bugnav_core::sensors::{
    MAX_RANGE, NUM_RAYS, OMNI_DEFAULT_RAYS, OMNI_MAX_RAYS, OMNI_MIN_RAYS, RAY_ANGLES, ring_angle,
};
use bugnav_core::{Range, Scan};

use crate::geometry::{Ray, Vec2, ray_circle, ray_segment};
use crate::robot::Pose;
use crate::world::{QueryScratch, World};

/// The range-sensor ring.
#[derive(Clone, Debug)]
pub struct RangeSensors {
    /// Body radius: rays start on the body's surface, pointing radially, m.
    pub radius: f64,
    /// Maximum range, m.
    pub max_range: f64,
    /// Unit ray directions in the body frame.
    dirs: [Vec2; NUM_RAYS],
}

impl RangeSensors {
    /// The FootBot ring of the paper: the layout of [`bugnav_core::sensors`], 2 m range.
    pub fn footbot(radius: f64) -> Self {
        RangeSensors {
            radius,
            max_range: MAX_RANGE,
            dirs: RAY_ANGLES.map(Vec2::from_angle),
        }
    }

    /// The ray `i` for the robot at `pose`.
    pub fn ray(&self, pose: &Pose, i: usize) -> Ray {
        let dir = self.dirs[i].rotated(pose.heading);
        Ray {
            origin: pose.position + dir * self.radius,
            dir,
        }
    }

    fn reading(&self, t: f64) -> Range {
        if t <= self.max_range {
            Range::Hit(t)
        } else {
            Range::OutOfRange
        }
    }

    /// One scan from `pose`: every wall within range of the ring is gathered once from
    /// the grid, then the 24 rays are cast against those.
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
        world.query_near(pose.position, self.radius + self.max_range, scratch);
        let mut scan = Scan::open();
        for (i, r) in scan.rays.iter_mut().enumerate() {
            *r = self.reading(world.cast_among(&self.ray(pose, i), &scratch.candidates));
        }
        scan
    }

    /// The reference for [`RangeSensors::scan`]: every ray against every wall.
    pub fn scan_brute(&self, world: &World, pose: &Pose) -> Scan {
        let mut scan = Scan::open();
        for (i, r) in scan.rays.iter_mut().enumerate() {
            *r = self.reading(world.cast_ray_brute(&self.ray(pose, i), f64::INFINITY));
        }
        scan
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
/// A scan casts each ray only against the walls whose angular extent, seen from the
/// robot's centre, covers it (plus one ray each side for rounding): the rays are radial,
/// so no other wall can be hit first. The answer is the same, bit for bit, as casting
/// every ray against every wall ([`RingSensors::scan_brute`]).
#[derive(Clone, Debug)]
pub struct RingSensors {
    /// Body radius: rays start on the body's surface, m.
    pub radius: f64,
    /// Maximum range, m.
    pub max_range: f64,
    dirs: Vec<Vec2>,
    best: Vec<f64>,
}

impl RingSensors {
    /// A ring of `n` rays of 2 m on a body of `radius`.
    pub fn new(n: usize, radius: f64) -> Self {
        RingSensors {
            radius,
            max_range: MAX_RANGE,
            dirs: (0..n).map(|j| Vec2::from_angle(ring_angle(j, n))).collect(),
            best: vec![f64::INFINITY; n],
        }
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

    fn reading(&self, t: f64) -> Range {
        if t <= self.max_range {
            Range::Hit(t)
        } else {
            Range::OutOfRange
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
        let n = self.dirs.len();
        let cs = (pose.heading.cos(), pose.heading.sin());
        world.query_near(pose.position, self.radius + self.max_range, scratch);
        let mut best = std::mem::take(&mut self.best);
        best.clear();
        best.resize(n, f64::INFINITY);
        let step = std::f64::consts::TAU / n as f64;
        let p = pose.position;
        for &i in &scratch.candidates {
            let seg = &world.segments()[i as usize];
            let (a, b) = (seg.a - p, seg.b - p);
            let (lo, count) = if seg.distance(p) <= self.radius * 1.01 {
                (0, n)
            } else {
                let (aa, ab) = (a.y.atan2(a.x), b.y.atan2(b.x));
                let span = bugnav_core::geometry::wrap_angle(ab - aa);
                let start = if span >= 0.0 { aa } else { ab } - pose.heading;
                let first = (start / step).floor() as i64 - 1;
                let count = ((span.abs() / step).ceil() as usize + 3).min(n);
                (first.rem_euclid(n as i64) as usize, count)
            };
            for k in 0..count {
                let j = (lo + k) % n;
                if let Some(t) = ray_segment(&self.ray_cs(pose, cs, j), seg) {
                    best[j] = best[j].min(t);
                }
            }
        }
        for c in world.circles() {
            for (j, b) in best.iter_mut().enumerate() {
                if let Some(t) = ray_circle(&self.ray_cs(pose, cs, j), c) {
                    *b = b.min(t);
                }
            }
        }
        out.clear();
        out.extend(best.iter().map(|&t| self.reading(t)));
        self.best = best;
    }

    /// The reference for [`RingSensors::scan`]: every ray against every wall.
    pub fn scan_brute(&self, world: &World, pose: &Pose, out: &mut Vec<Range>) {
        let cs = (pose.heading.cos(), pose.heading.sin());
        out.clear();
        out.extend(
            (0..self.dirs.len()).map(|j| {
                self.reading(world.cast_ray_brute(&self.ray_cs(pose, cs, j), f64::INFINITY))
            }),
        );
    }
}
