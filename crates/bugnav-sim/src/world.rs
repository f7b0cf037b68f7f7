//! The compiled world: every wall as segments, the target tower as a disc, and a uniform
//! grid over them so that the sensor and collision queries only look at nearby walls.
//!
//! Why a uniform grid: the robot's queries are all local (2 m sensor range, one tick of
//! motion), indoor maps have roughly uniform wall density, and a grid is exact, simple
//! and allocation-free per query. The cost of a scan then depends on how many walls are
//! within 2 m, not on the size of the map. Tests check every query against a brute-force
//! loop over all walls.

use crate::geometry::{Circle, Ray, Segment, Vec2, ray_circle, ray_segment};
use crate::map::Map;

/// Side of a grid cell, m.
pub const CELL_SIZE: f64 = 1.0;

/// A map prepared for simulation.
#[derive(Clone, Debug)]
pub struct World {
    segments: Vec<Segment>,
    circles: Vec<Circle>,
    origin: Vec2,
    cols: usize,
    rows: usize,
    /// Cell `c` holds `items[cell_start[c]..cell_start[c + 1]]`.
    cell_start: Vec<u32>,
    items: Vec<u32>,
    /// The map it was built from.
    pub map: Map,
}

/// Reusable scratch memory for queries (one per thread or episode), so that queries
/// allocate nothing.
#[derive(Clone, Debug, Default)]
pub struct QueryScratch {
    stamps: Vec<u32>,
    epoch: u32,
    /// Candidate segment indices of the last query.
    pub candidates: Vec<u32>,
}

impl World {
    /// Compiles a (validated) map: walls, the arena's four edges, and the target disc.
    ///
    /// ```
    /// let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../examples/maps/room_box.toml");
    /// let world = bugnav_sim::World::new(bugnav_sim::Map::load(path).unwrap());
    /// assert!(world.segments().len() >= 8); // 4 arena edges + a box
    /// ```
    pub fn new(map: Map) -> World {
        let (min, max) = (
            Vec2::new(map.arena.min[0], map.arena.min[1]),
            Vec2::new(map.arena.max[0], map.arena.max[1]),
        );
        let mut segments: Vec<Segment> = map.walls.iter().flat_map(|w| w.segments()).collect();
        let corners = [min, Vec2::new(max.x, min.y), max, Vec2::new(min.x, max.y)];
        for i in 0..4 {
            segments.push(Segment::new(corners[i], corners[(i + 1) % 4]));
        }
        let mut circles = Vec::new();
        if map.target.radius > 0.0 {
            circles.push(Circle {
                center: map.target_position(),
                radius: map.target.radius,
            });
        }
        // Grid bounds: the arena and every wall, with a margin.
        let (mut lo, mut hi) = (min, max);
        for s in &segments {
            for p in [s.a, s.b] {
                lo = Vec2::new(lo.x.min(p.x), lo.y.min(p.y));
                hi = Vec2::new(hi.x.max(p.x), hi.y.max(p.y));
            }
        }
        let origin = lo - Vec2::new(CELL_SIZE, CELL_SIZE);
        let cols = (((hi.x - origin.x) / CELL_SIZE).ceil() as usize + 2).max(1);
        let rows = (((hi.y - origin.y) / CELL_SIZE).ceil() as usize + 2).max(1);
        let mut w = World {
            segments,
            circles,
            origin,
            cols,
            rows,
            cell_start: Vec::new(),
            items: Vec::new(),
            map,
        };
        let mut buckets: Vec<Vec<u32>> = vec![Vec::new(); cols * rows];
        for (i, s) in w.segments.iter().enumerate() {
            let (c0, r0) = w.cell_of(Vec2::new(s.a.x.min(s.b.x), s.a.y.min(s.b.y)));
            let (c1, r1) = w.cell_of(Vec2::new(s.a.x.max(s.b.x), s.a.y.max(s.b.y)));
            for r in r0..=r1 {
                for c in c0..=c1 {
                    // Keep only cells the segment really passes near (exact for
                    // axis-aligned walls, conservative for the rest).
                    let centre = w.origin
                        + Vec2::new((c as f64 + 0.5) * CELL_SIZE, (r as f64 + 0.5) * CELL_SIZE);
                    if s.distance(centre) <= CELL_SIZE * 0.7072 {
                        buckets[r * cols + c].push(i as u32);
                    }
                }
            }
        }
        w.cell_start.push(0);
        for b in &buckets {
            w.items.extend_from_slice(b);
            w.cell_start.push(w.items.len() as u32);
        }
        w
    }

    /// Every wall segment (the map's walls, then the arena's four edges).
    pub fn segments(&self) -> &[Segment] {
        &self.segments
    }

    /// The disc obstacles (the target tower, if it has a radius).
    pub fn circles(&self) -> &[Circle] {
        &self.circles
    }

    fn cell_of(&self, p: Vec2) -> (usize, usize) {
        let c = ((p.x - self.origin.x) / CELL_SIZE).floor();
        let r = ((p.y - self.origin.y) / CELL_SIZE).floor();
        let clamp = |x: f64, n: usize| {
            if x.is_nan() || x < 0.0 {
                0
            } else {
                (x as usize).min(n - 1)
            }
        };
        (clamp(c, self.cols), clamp(r, self.rows))
    }

    /// Collects into `scratch.candidates` every segment that may lie within `radius` of
    /// `center` (a superset; each segment once).
    pub fn query_near(&self, center: Vec2, radius: f64, scratch: &mut QueryScratch) {
        if scratch.stamps.len() != self.segments.len() {
            scratch.stamps = vec![0; self.segments.len()];
            scratch.epoch = 0;
        }
        scratch.epoch = scratch.epoch.wrapping_add(1);
        if scratch.epoch == 0 {
            scratch.stamps.iter_mut().for_each(|s| *s = 0);
            scratch.epoch = 1;
        }
        scratch.candidates.clear();
        let (c0, r0) = self.cell_of(center - Vec2::new(radius, radius));
        let (c1, r1) = self.cell_of(center + Vec2::new(radius, radius));
        for r in r0..=r1 {
            let row = r * self.cols;
            for c in c0..=c1 {
                let cell = row + c;
                let (a, b) = (
                    self.cell_start[cell] as usize,
                    self.cell_start[cell + 1] as usize,
                );
                for &i in &self.items[a..b] {
                    let stamp = &mut scratch.stamps[i as usize];
                    if *stamp != scratch.epoch {
                        *stamp = scratch.epoch;
                        scratch.candidates.push(i);
                    }
                }
            }
        }
    }

    /// Distance along `ray` to the nearest wall or disc among `candidates`, or infinity.
    pub fn cast_among(&self, ray: &Ray, candidates: &[u32]) -> f64 {
        let mut best = f64::INFINITY;
        for &i in candidates {
            if let Some(t) = ray_segment(ray, &self.segments[i as usize]) {
                best = best.min(t);
            }
        }
        for c in &self.circles {
            if let Some(t) = ray_circle(ray, c) {
                best = best.min(t);
            }
        }
        best
    }

    /// Distance along `ray` to the nearest obstacle, up to `max` (infinity beyond).
    ///
    /// ```
    /// use bugnav_sim::{geometry::{Ray, Vec2}, world::QueryScratch};
    /// let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../examples/maps/room_box.toml");
    /// let world = bugnav_sim::World::new(bugnav_sim::Map::load(path).unwrap());
    /// let ray = Ray { origin: Vec2::new(0.0, -3.0), dir: Vec2::new(0.0, 1.0) };
    /// let d = world.cast_ray(&ray, 10.0, &mut QueryScratch::default());
    /// assert_eq!(d, world.cast_ray_brute(&ray, 10.0));
    /// ```
    pub fn cast_ray(&self, ray: &Ray, max: f64, scratch: &mut QueryScratch) -> f64 {
        // Query the disc that contains the whole ray: centre at its midpoint.
        let mid = ray.origin + ray.dir * (max * 0.5);
        self.query_near(mid, max * 0.5, scratch);
        let t = self.cast_among(ray, &scratch.candidates);
        if t <= max { t } else { f64::INFINITY }
    }

    /// The reference for [`World::cast_ray`]: every segment and disc, no grid.
    pub fn cast_ray_brute(&self, ray: &Ray, max: f64) -> f64 {
        let mut best = f64::INFINITY;
        for s in &self.segments {
            if let Some(t) = ray_segment(ray, s) {
                best = best.min(t);
            }
        }
        for c in &self.circles {
            if let Some(t) = ray_circle(ray, c) {
                best = best.min(t);
            }
        }
        if best <= max { best } else { f64::INFINITY }
    }

    /// Smallest distance from `p` to any wall segment or disc boundary (discs count as
    /// solid: inside one the distance is negative).
    pub fn clearance(&self, p: Vec2) -> f64 {
        let d = self
            .segments
            .iter()
            .map(|s| s.distance(p))
            .fold(f64::INFINITY, f64::min);
        self.circles
            .iter()
            .map(|c| (p - c.center).norm() - c.radius)
            .fold(d, f64::min)
    }

    /// [`World::clearance`] over the walls only (no discs).
    pub fn wall_clearance(&self, p: Vec2) -> f64 {
        self.segments
            .iter()
            .map(|s| s.distance(p))
            .fold(f64::INFINITY, f64::min)
    }

    /// True if `p` is inside a closed wall (a box) of the map.
    pub fn inside_wall(&self, p: Vec2) -> bool {
        self.map.walls.iter().any(|w| w.contains(p))
    }
}
