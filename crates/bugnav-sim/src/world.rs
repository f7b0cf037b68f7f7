//! The compiled world: every wall as segments, the target tower as a disc, and a uniform
//! grid over them so that the sensor and collision queries only look at nearby walls.
//!
//! Why a uniform grid: the robot's queries are all local (2 m sensor range, one tick of
//! motion), indoor maps have roughly uniform wall density, and a grid is exact, simple
//! and allocation-free per query. The cost of a scan then depends on how many walls are
//! within 2 m, not on the size of the map. Tests check every query against a brute-force
//! loop over all walls.

use crate::geometry::{Circle, Ray, Segment, Vec2, ray_circle, ray_segment};
use crate::map::{Map, Wall};

/// Side of a grid cell, m, in every world that fits [`MAX_GRID_CELLS`] and
/// [`MAX_GRID_ITEMS`] with it (every indoor map: up to about 1 km across).
pub const CELL_SIZE: f64 = 1.0;

/// Most cells the grid may have (2^20, 4 MB of cell index). A larger world gets cells of
/// twice, four times, ... [`CELL_SIZE`] until it fits, so that the grid's memory is bounded
/// whatever the coordinates. Queries stay exact (the grid only narrows the candidates);
/// they merely look at more walls per cell in such a world.
pub const MAX_GRID_CELLS: usize = 1 << 20;

/// Most (cell, wall segment) entries the grid may hold, as estimated from the total
/// length of the walls (2^24, 64 MB); cells grow as for [`MAX_GRID_CELLS`] beyond it.
pub const MAX_GRID_ITEMS: usize = 1 << 24;

/// A segment is listed in a cell when the cell's centre is within this many cell sides
/// of it (just over half the cell's diagonal).
const NEAR: f64 = 0.7072;

/// The grid's cell side, origin and size for walls spanning `lo`..`hi` with segments of
/// total length `total_len`, or `None` for a world too large for distances between cell
/// centres and walls to be computed without overflow (beyond 1e150 m: only a map that
/// skipped validation): it gets one cell holding everything.
fn grid_shape(lo: Vec2, hi: Vec2, total_len: f64) -> Option<(f64, Vec2, usize, usize)> {
    let mut cell = CELL_SIZE;
    while cell <= 1e150 {
        let origin = lo - Vec2::new(cell, cell);
        let cols = ((hi.x - origin.x) / cell).ceil() + 2.0;
        let rows = ((hi.y - origin.y) / cell).ceil() + 2.0;
        // A segment is listed in at most the 3 x 3 neighbourhoods of the cells it
        // crosses: 9 (1.42 len / cell + 2) entries, 13 len / cell plus a constant.
        let items = 13.0 * total_len / cell;
        if cols * rows <= MAX_GRID_CELLS as f64 && items <= MAX_GRID_ITEMS as f64 {
            return Some((cell, origin, (cols as usize).max(1), (rows as usize).max(1)));
        }
        cell *= 2.0;
    }
    None
}

/// The x-range of the part of `s` whose y lies in `[y0, y1]`, if any.
fn x_range_in_band(s: &Segment, y0: f64, y1: f64) -> Option<(f64, f64)> {
    let e = s.b - s.a;
    let (t0, t1) = if e.y == 0.0 {
        if s.a.y < y0 || s.a.y > y1 {
            return None;
        }
        (0.0, 1.0)
    } else {
        let (u0, u1) = ((y0 - s.a.y) / e.y, (y1 - s.a.y) / e.y);
        let (u0, u1) = (u0.min(u1), u0.max(u1));
        if u0 > 1.0 || u1 < 0.0 {
            return None;
        }
        (u0.max(0.0), u1.min(1.0))
    };
    let (xa, xb) = (s.a.x + e.x * t0, s.a.x + e.x * t1);
    Some((xa.min(xb), xa.max(xb)))
}

/// The solid side of a wall segment, seen from its first end towards its second.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Solid {
    /// Solid on the left (an anticlockwise box edge).
    Left,
    /// Solid on the right (the arena's edges, a clockwise box edge).
    Right,
    /// A thin wall: both sides are its faces.
    Both,
}

impl Solid {
    /// True if a point `p` off the line sees the segment's back: `p` is on its solid
    /// side, so that a ray from `p` can reach the segment only through the solid.
    pub fn faces_away(self, seg: &Segment, p: Vec2) -> bool {
        let side = (seg.b - seg.a).cross(p - seg.a);
        match self {
            Solid::Left => side > 0.0,
            Solid::Right => side < 0.0,
            Solid::Both => false,
        }
    }
}

/// A map prepared for simulation.
#[derive(Clone, Debug)]
pub struct World {
    /// Tells worlds apart for [`QueryScratch`]'s cache (a clone keeps it: same walls).
    id: u64,
    segments: Vec<Segment>,
    /// Each segment's `1 / |b - a|^2` (0 for a point), for culling by distance.
    inv_len2: Vec<f64>,
    /// Which side of each segment (from `a` to `b`) is solid.
    solid: Vec<Solid>,
    circles: Vec<Circle>,
    origin: Vec2,
    cell: f64,
    /// `1 / cell`: cells are powers of two, so multiplying by it is exactly dividing.
    inv_cell: f64,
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
    /// What [`World::query_near_cached`] holds: the world's id, the centre, the reach and
    /// the slack it was made for.
    cached_for: Option<(u64, Vec2, f64, f64)>,
    cached: Vec<u32>,
    /// The heading's sine and cosine, shared by a tick's scan, frame and motion
    /// ([`crate::trig`]).
    pub trig: crate::trig::TrigMemo,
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
        let mut segments: Vec<Segment> = Vec::new();
        let mut solid = Vec::new();
        for w in &map.walls {
            let outline = w.segments();
            // A box is solid inside: on the left of its edges if they run anticlockwise.
            let side = match w {
                Wall::Segment { .. } => Solid::Both,
                Wall::Box { .. } => {
                    let area: f64 = outline.iter().map(|s| s.a.cross(s.b)).sum();
                    if area > 0.0 {
                        Solid::Left
                    } else {
                        Solid::Right
                    }
                }
            };
            solid.extend(outline.iter().map(|_| side));
            segments.extend(outline);
        }
        // The arena's edges run anticlockwise; outside them is solid.
        let corners = [min, Vec2::new(max.x, min.y), max, Vec2::new(min.x, max.y)];
        for i in 0..4 {
            segments.push(Segment::new(corners[i], corners[(i + 1) % 4]));
            solid.push(Solid::Right);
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
        let total_len: f64 = segments.iter().map(|s| (s.b - s.a).norm()).sum();
        let shape = grid_shape(lo, hi, total_len);
        let (cell, origin, cols, rows) = shape.unwrap_or((f64::INFINITY, Vec2::ZERO, 1, 1));
        static NEXT_ID: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(0);
        let inv_len2 = segments
            .iter()
            .map(|s| {
                let l2 = (s.b - s.a).norm2();
                if l2 > 0.0 { 1.0 / l2 } else { 0.0 }
            })
            .collect();
        let mut w = World {
            id: NEXT_ID.fetch_add(1, std::sync::atomic::Ordering::Relaxed),
            segments,
            inv_len2,
            solid,
            circles,
            origin,
            cell,
            inv_cell: 1.0 / cell,
            cols,
            rows,
            cell_start: Vec::new(),
            items: Vec::new(),
            map,
        };
        let mut buckets: Vec<Vec<u32>> = vec![Vec::new(); cols * rows];
        if shape.is_none() {
            buckets[0] = (0..w.segments.len() as u32).collect();
        }
        for (i, s) in w.segments.iter().enumerate().filter(|_| shape.is_some()) {
            let (c0, r0) = w.cell_of(Vec2::new(s.a.x.min(s.b.x), s.a.y.min(s.b.y)));
            let (c1, r1) = w.cell_of(Vec2::new(s.a.x.max(s.b.x), s.a.y.max(s.b.y)));
            let near = cell * NEAR;
            for r in r0..=r1 {
                // Keep only cells the segment really passes near (exact for
                // axis-aligned walls, conservative for the rest). Only the columns near
                // the part of the segment level with this row can pass the test, so
                // only those are tested (with a margin of a cell, against rounding):
                // the work is proportional to the cells listed, not to the bounding box.
                let yc = w.origin.y + (r as f64 + 0.5) * cell;
                let Some((xa, xb)) =
                    x_range_in_band(s, yc - near - 0.5 * cell, yc + near + 0.5 * cell)
                else {
                    continue;
                };
                let (ca, _) = w.cell_of(Vec2::new(xa - near, yc));
                let (cb, _) = w.cell_of(Vec2::new(xb + near, yc));
                for c in ca.saturating_sub(1).max(c0)..=(cb + 1).min(c1) {
                    let centre =
                        w.origin + Vec2::new((c as f64 + 0.5) * cell, (r as f64 + 0.5) * cell);
                    if s.distance(centre) <= near {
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

    /// Side of the grid's cells, m: [`CELL_SIZE`] unless the world is too large for it
    /// (see [`MAX_GRID_CELLS`]); infinite (one cell) for a world of non-finite extent.
    pub fn cell_size(&self) -> f64 {
        self.cell
    }

    /// Columns and rows of the grid.
    pub fn grid_size(&self) -> (usize, usize) {
        (self.cols, self.rows)
    }

    /// Every wall segment (the map's walls, then the arena's four edges).
    pub fn segments(&self) -> &[Segment] {
        &self.segments
    }

    /// The squared distance from `p` to segment `i`, for culling: [`Segment::distance`]
    /// squared to within rounding, without its division and square root.
    pub fn distance2(&self, i: usize, p: Vec2) -> f64 {
        let s = &self.segments[i];
        let e = s.b - s.a;
        // `max` then `min` rather than `clamp`, which keeps a NaN and costs more in the
        // scan's inner loop (bench/instructions.sh); a NaN here only culls less.
        #[allow(clippy::manual_clamp)]
        let u = ((p - s.a).dot(e) * self.inv_len2[i]).max(0.0).min(1.0);
        (p - (s.a + e * u)).norm2()
    }

    /// Which side of segment `i` (seen from its `a` towards its `b`) is solid: a box's
    /// inside, the arena's outside, both for a thin wall.
    pub fn solid_side(&self, i: usize) -> Solid {
        self.solid[i]
    }

    /// The disc obstacles (the target tower, if it has a radius).
    pub fn circles(&self) -> &[Circle] {
        &self.circles
    }

    fn cell_of(&self, p: Vec2) -> (usize, usize) {
        let c = (p.x - self.origin.x) * self.inv_cell;
        let r = (p.y - self.origin.y) * self.inv_cell;
        // The cell's floor: truncation is the floor from 0 up, and below 0 (or NaN) the
        // first cell; `f64::floor` would be a library call on baseline x86-64.
        let clamp = |x: f64, n: usize| {
            if x >= 0.0 { (x as usize).min(n - 1) } else { 0 }
        };
        (clamp(c, self.cols), clamp(r, self.rows))
    }

    /// Collects into `scratch.candidates` every segment that may lie within `radius` of
    /// `center` (a superset; each segment once).
    pub fn query_near(&self, center: Vec2, radius: f64, scratch: &mut QueryScratch) {
        let r = Vec2::new(radius, radius);
        self.query_box(center - r, center + r, scratch);
    }

    /// Every segment that may lie within `reach` of `p` (a superset; each segment once),
    /// from the segments within `reach + slack` of a centre, kept in `scratch` and served
    /// again while `p` stays within `slack` of that centre (a robot moves a few cm a
    /// tick): everything within `reach` of `p` is then within `reach + slack` of it.
    pub fn query_near_cached<'s>(
        &self,
        p: Vec2,
        reach: f64,
        slack: f64,
        scratch: &'s mut QueryScratch,
    ) -> &'s [u32] {
        let fresh = scratch.cached_for.is_some_and(|(id, c, r, s)| {
            id == self.id && r == reach && s == slack && (p - c).norm() <= slack * (1.0 - 1e-9)
        });
        if !fresh {
            // The grid's cells give a box; only the walls within the disc are kept (with
            // room for rounding), so each tick tests fewer.
            let far = (reach + slack) * (1.0 + 1e-9) + 1e-9;
            self.query_near(p, reach + slack, scratch);
            scratch.cached.clear();
            let segments = &self.segments;
            scratch.cached.extend(
                scratch
                    .candidates
                    .iter()
                    .filter(|&&i| segments[i as usize].distance(p) <= far),
            );
            scratch.cached_for = Some((self.id, p, reach, slack));
        }
        &scratch.cached
    }

    /// Collects into `scratch.candidates` every segment that may cross the box `lo..hi`:
    /// those listed in the cells it overlaps (a superset; each segment once). A segment
    /// crossing a cell is listed in it, so no other can meet the box.
    pub fn query_box(&self, lo: Vec2, hi: Vec2, scratch: &mut QueryScratch) {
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
        let (c0, r0) = self.cell_of(lo);
        let (c1, r1) = self.cell_of(hi);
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::map::{Arena, Start, Target, Wall};

    /// The grid's lists as the bounding-box scan (every cell of each segment's bounding
    /// box tested) makes them: the reference the row-wise scan must equal exactly.
    fn bbox_lists(w: &World) -> Vec<Vec<u32>> {
        let mut buckets = vec![Vec::new(); w.cols * w.rows];
        for (i, s) in w.segments.iter().enumerate() {
            let (c0, r0) = w.cell_of(Vec2::new(s.a.x.min(s.b.x), s.a.y.min(s.b.y)));
            let (c1, r1) = w.cell_of(Vec2::new(s.a.x.max(s.b.x), s.a.y.max(s.b.y)));
            for r in r0..=r1 {
                for c in c0..=c1 {
                    let centre =
                        w.origin + Vec2::new((c as f64 + 0.5) * w.cell, (r as f64 + 0.5) * w.cell);
                    if s.distance(centre) <= w.cell * NEAR {
                        buckets[r * w.cols + c].push(i as u32);
                    }
                }
            }
        }
        buckets
    }

    fn lists(w: &World) -> Vec<Vec<u32>> {
        (0..w.cols * w.rows)
            .map(|c| w.items[w.cell_start[c] as usize..w.cell_start[c + 1] as usize].to_vec())
            .collect()
    }

    fn map_with(walls: Vec<Wall>, half: f64) -> Map {
        Map {
            name: String::new(),
            description: String::new(),
            arena: Arena {
                min: [-half, -half],
                max: [half, half],
            },
            start: Start {
                position: [-half + 1.0, -half + 1.0],
                heading: 0.0,
            },
            target: Target {
                position: [half - 1.0, half - 1.0],
                radius: 0.085,
            },
            walls,
        }
    }

    #[test]
    fn row_scan_lists_exactly_what_the_bounding_box_scan_lists() {
        let mut rng = bugnav_core::rng::Pcg32::new(7);
        // Fewer of the large worlds: the reference scans whole bounding boxes.
        for (half, maps) in [(3.0, 20), (10.0, 20), (40.0, 20), (5e3, 2), (1e5, 2)] {
            for _ in 0..maps {
                let mut walls = Vec::new();
                for _ in 0..30 {
                    let mut p = || {
                        [
                            (rng.next_f64() * 2.0 - 1.0) * half,
                            (rng.next_f64() * 2.0 - 1.0) * half,
                        ]
                    };
                    let (from, to) = (p(), p());
                    walls.push(Wall::Segment { from, to });
                    // Axis-aligned and nearly axis-aligned ones too.
                    walls.push(Wall::Segment {
                        from,
                        to: [to[0], from[1]],
                    });
                    walls.push(Wall::Segment {
                        from,
                        to: [from[0] + 1e-9, to[1]],
                    });
                    walls.push(Wall::Box {
                        center: p(),
                        size: [rng.next_f64() * half, rng.next_f64() * 3.0 + 0.01],
                        angle: rng.next_f64() * 7.0,
                    });
                }
                let w = World::new(map_with(walls, half));
                assert_eq!(lists(&w), bbox_lists(&w), "half-width {half}");
            }
        }
        for name in ["mirrored_g", "room_box", "one_wall", "com_trap", "reversal"] {
            let path = format!(
                "{}/../../examples/maps/{name}.toml",
                env!("CARGO_MANIFEST_DIR")
            );
            let w = World::new(Map::load(path).unwrap());
            assert_eq!(w.cell_size(), CELL_SIZE, "{name}");
            assert_eq!(lists(&w), bbox_lists(&w), "{name}");
        }
    }

    #[test]
    fn the_grid_stays_small_whatever_the_coordinates() {
        let mut scratch = QueryScratch::default();
        for (half, x) in [
            (10.0, 1e300),
            (10.0, 4294967288.0),
            (10.0, 1e9),
            (1e4, 0.0),
            (1e5, 1e5),
            (10.0, f64::MAX),
        ] {
            let walls = vec![
                Wall::Segment {
                    from: [x, 0.0],
                    to: [x, 1.0],
                },
                Wall::Box {
                    center: [0.0, 0.0],
                    size: [1.0, 1.0],
                    angle: 0.3,
                },
            ];
            let w = World::new(map_with(walls, half));
            let (cols, rows) = w.grid_size();
            assert!(cols * rows <= MAX_GRID_CELLS, "{half} {x}: {cols} x {rows}");
            // The box in the middle is still seen by rays and found by queries.
            let ray = Ray {
                origin: Vec2::new(-3.0, 0.0),
                dir: Vec2::new(1.0, 0.0),
            };
            let d = w.cast_ray(&ray, 5.0, &mut scratch);
            assert_eq!(d, w.cast_ray_brute(&ray, 5.0), "{half} {x}");
            assert!((d - 2.5).abs() < 0.2, "{half} {x}: {d}");
        }
        // An infinite coordinate (a map that skipped validation): one cell, still exact.
        let walls = vec![Wall::Segment {
            from: [f64::INFINITY, 0.0],
            to: [0.0, 0.5],
        }];
        let w = World::new(map_with(walls, 10.0));
        assert_eq!(w.grid_size(), (1, 1));
        let ray = Ray {
            origin: Vec2::new(-3.0, -5.0),
            dir: Vec2::new(0.0, 1.0),
        };
        assert_eq!(
            w.cast_ray(&ray, 20.0, &mut scratch),
            w.cast_ray_brute(&ray, 20.0)
        );
    }
}
