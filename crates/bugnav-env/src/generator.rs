//! The procedural indoor environment generator of the paper (section 4.2, Fig. 9), as
//! the authors' ARGoS loop function ran it for the published maps (reference section
//! 6.1), but seeded and fully automatic: the same seed gives the same map on any machine.
//!
//! 1. **Agents.** Two corridor agents start on the coarse-grid cells of the start and
//!    the target, each with the direction list (N, E, S, W) rotated by a random quarter
//!    turn (the rotations compound from one agent to the next, as in the code).
//! 2. **Random walk.** Each step every agent goes straight with probability `p_straight`,
//!    else turns left or right (equally likely), marks the cell it leaves as corridor
//!    and moves on, wrapping around the grid's edges; until the corridor cells exceed
//!    `corridor_density` of the grid or `max_steps` steps.
//! 3. **Connectivity.** If the start and target cells are not in one 4-connected
//!    corridor component, everything is redrawn (the stream continues).
//! 4. **Corridor walls.** The corridor mask is scaled up to pixels, dilated, joined with
//!    the clearance squares around start and target, and its outermost pixel ring
//!    becomes wall.
//! 5. **Rooms.** Each region outside the corridors whose bounding box is at least
//!    `room_split` of the image wide (high) gets divider lines at its edge and middle.
//! 6. **Doors.** Each corridor-wall pixel opens, with probability `door_probability`, a
//!    square door of `door_px` pixels (it may also cut room dividers).
//! 7. **Border.** A solid border of `border_px` pixels.
//!
//! The result is a wall raster (0.1 m pixels by default), turned into a native map of
//! boxes from maximal wall runs, thickened to `wall_thickness`.
//!
//! Deliberate differences from the code, each a plain bug fixed: the code indexed the
//! grid as `[y][x]` in one place and `[x][y]` elsewhere (it only mattered off the diagonal);
//! its door loop meant to skip the image border but tested x twice and so only skipped
//! column 0 (here the border is skipped); its seeds came from the clock. Two
//! simplifications: agents move in the order they were created rather than in the
//! order of a scan over the grid, and room dividers are drawn for the regions' outer
//! bounding boxes only (the code's contour list also held the holes of regions, i.e.
//! corridor islands inside a room, which rarely reach the split size).

use bugnav_core::rng::Pcg32;
use bugnav_mapio::{Cell, Endpoints, Grid};
use bugnav_sim::Map;
use bugnav_sim::seeds::{Purpose, derive};
use thiserror::Error;

use crate::raster::map_from_grid;

/// The generator's parameters. [`Default`] gives the values that produced the paper's
/// maps (docs/as-run.md section 6.1, code of 17 Jan 2018 onwards).
#[derive(Clone, Debug, PartialEq)]
pub struct GeneratorParams {
    /// Side of the square arena, m (the paper: 14).
    pub arena_size: f64,
    /// Pixel size of the raster, m.
    pub resolution: f64,
    /// Side of a coarse-grid cell, m (2).
    pub cell_size: f64,
    /// Probability that an agent goes straight (0.7; the paper's p_str).
    pub p_straight: f64,
    /// Corridor cells / all cells above which the walk stops (0.4; the paper's t_cor).
    pub corridor_density: f64,
    /// Walk steps at most (100).
    pub max_steps: u32,
    /// Extra pixels of corridor on each side (4: two 3x3 dilations of 2 iterations).
    pub dilation_px: usize,
    /// Side of the clear square around start and target, pixels (41).
    pub clearance_px: usize,
    /// Rooms whose bounding box side is at least this fraction of the image get
    /// dividers (0.4, i.e. 56 px for 140 px).
    pub room_split: f64,
    /// Probability that a corridor-wall pixel opens a door (10/999).
    pub door_probability: f64,
    /// Side of a door, pixels (27).
    pub door_px: usize,
    /// Solid border, pixels (3).
    pub border_px: usize,
    /// Thickness of the walls of the resulting map, m (0.2, as the authors' later ARGoS
    /// worlds; 0.4 for the odometry-drift runs).
    pub wall_thickness: f64,
    /// Start position and heading (the protocol: (-5.5, -5.5), facing +x).
    pub start: ([f64; 2], f64),
    /// Target position (the protocol: (4, 4)).
    pub target: [f64; 2],
    /// Redraws allowed before giving up on a connected layout.
    pub max_attempts: u32,
}

impl Default for GeneratorParams {
    fn default() -> Self {
        GeneratorParams {
            arena_size: 14.0,
            resolution: 0.1,
            cell_size: 2.0,
            p_straight: 0.7,
            corridor_density: 0.4,
            max_steps: 100,
            dilation_px: 4,
            clearance_px: 41,
            room_split: 0.4,
            door_probability: 10.0 / 999.0,
            door_px: 27,
            border_px: 3,
            wall_thickness: 0.2,
            start: ([-5.5, -5.5], 0.0),
            target: [4.0, 4.0],
            max_attempts: 10_000,
        }
    }
}

/// Why no map came out.
#[derive(Clone, Debug, Error, PartialEq)]
pub enum GeneratorError {
    /// A parameter is out of its range.
    #[error("generator parameter {0}: {1}")]
    Parameter(&'static str, String),
    /// No connected layout within the allowed attempts.
    #[error("no connected layout in {0} attempts (corridor density or p_straight too low?)")]
    NotConnected(u32),
    /// The raster did not make a valid map (e.g. start inside a wall).
    #[error("{0}")]
    Map(String),
}

impl GeneratorParams {
    /// Checks every parameter's range.
    pub fn validate(&self) -> Result<(), GeneratorError> {
        let bad = |k: &'static str, m: String| Err(GeneratorError::Parameter(k, m));
        let pos = |x: f64| x.is_finite() && x > 0.0;
        let prob = |x: f64| (0.0..=1.0).contains(&x);
        if !pos(self.arena_size) {
            return bad(
                "arena_size",
                format!("must be positive, found {}", self.arena_size),
            );
        }
        if !pos(self.resolution) || self.resolution > self.cell_size {
            return bad(
                "resolution",
                format!(
                    "must be positive and at most cell_size, found {}",
                    self.resolution
                ),
            );
        }
        if !pos(self.cell_size) || self.cell_size > self.arena_size {
            return bad(
                "cell_size",
                format!(
                    "must be positive and at most arena_size, found {}",
                    self.cell_size
                ),
            );
        }
        if self.arena_size / self.resolution > 4000.0 {
            return bad(
                "resolution",
                format!("{} m gives more than 4000 pixels a side", self.resolution),
            );
        }
        for (k, p) in [
            ("p_straight", self.p_straight),
            ("door_probability", self.door_probability),
        ] {
            if !prob(p) {
                return bad(k, format!("must be a probability in [0, 1], found {p}"));
            }
        }
        if !(self.corridor_density > 0.0 && self.corridor_density < 1.0) {
            return bad(
                "corridor_density",
                format!("must be in (0, 1), found {}", self.corridor_density),
            );
        }
        if self.room_split.is_nan() || self.room_split <= 0.0 {
            return bad(
                "room_split",
                format!("must be positive, found {}", self.room_split),
            );
        }
        if !(self.wall_thickness.is_finite() && self.wall_thickness >= 0.0) {
            return bad(
                "wall_thickness",
                format!("must be >= 0, found {}", self.wall_thickness),
            );
        }
        let half = self.arena_size / 2.0;
        for (k, p) in [("start", self.start.0), ("target", self.target)] {
            if !(p[0].abs() < half && p[1].abs() < half) {
                return bad(
                    k,
                    format!("{p:?} is outside the {0} x {0} m arena", self.arena_size),
                );
            }
        }
        Ok(())
    }

    fn pixels(&self) -> usize {
        (self.arena_size / self.resolution).round() as usize
    }
    fn cells(&self) -> usize {
        (self.arena_size / self.cell_size) as usize
    }
    fn cell_px(&self) -> usize {
        (self.cell_size / self.resolution).round() as usize
    }
    /// The coarse cell of a world coordinate: `int(pos / cell + cells / 2)`, truncating
    /// as C does (as-run 6.1, step 1), clamped into the grid.
    fn cell_of(&self, v: f64) -> usize {
        let c = (v / self.cell_size + (self.cells() / 2) as f64).trunc();
        (c.max(0.0) as usize).min(self.cells() - 1)
    }
}

/// Directions of the corridor agents, in the code's order: +y, +x, -y, -x.
const DIRECTIONS: [(isize, isize); 4] = [(0, 1), (1, 0), (0, -1), (-1, 0)];

struct Agent {
    cell: (usize, usize),
    /// Index into DIRECTIONS of the list's first entry (the list is a rotation).
    heading: usize,
}

/// Steps 1-3: the corridor cells of a connected layout.
fn corridors(
    p: &GeneratorParams,
    robots: &[(usize, usize)],
    rng: &mut Pcg32,
) -> Result<Vec<bool>, GeneratorError> {
    let n = p.cells();
    for _ in 0..p.max_attempts {
        let mut corridor = vec![false; n * n];
        let mut rotation = 0;
        let mut agents: Vec<Agent> = robots
            .iter()
            .map(|&cell| {
                rotation = (rotation + rng.below(4) as usize) % 4;
                Agent {
                    cell,
                    heading: rotation,
                }
            })
            .collect();
        let mut count = 0usize;
        'walk: for _ in 0..p.max_steps {
            for a in agents.iter_mut() {
                let u = rng.next_f64();
                if u <= p.p_straight {
                } else if u <= p.p_straight + (1.0 - p.p_straight) / 2.0 {
                    a.heading = (a.heading + 1) % 4; // list rotated left: the next direction
                } else {
                    a.heading = (a.heading + 3) % 4;
                }
                let idx = a.cell.1 * n + a.cell.0;
                if !corridor[idx] {
                    corridor[idx] = true;
                    count += 1;
                }
                let (dx, dy) = DIRECTIONS[a.heading];
                a.cell = (
                    (a.cell.0 as isize + dx).rem_euclid(n as isize) as usize,
                    (a.cell.1 as isize + dy).rem_euclid(n as isize) as usize,
                );
                if count as f64 / (n * n) as f64 > p.corridor_density {
                    break 'walk;
                }
            }
            // Agents that meet merge into one.
            let mut seen = Vec::new();
            agents.retain(|a| {
                let fresh = !seen.contains(&a.cell);
                seen.push(a.cell);
                fresh
            });
        }
        if connected(&corridor, n, robots) {
            return Ok(corridor);
        }
    }
    Err(GeneratorError::NotConnected(p.max_attempts))
}

/// True if all robot cells are corridor and in one 4-connected component.
fn connected(corridor: &[bool], n: usize, robots: &[(usize, usize)]) -> bool {
    let first = robots[0].1 * n + robots[0].0;
    if !corridor[first] {
        return false;
    }
    let mut seen = vec![false; n * n];
    let mut stack = vec![first];
    seen[first] = true;
    while let Some(c) = stack.pop() {
        let (x, y) = (c % n, c / n);
        for (dx, dy) in DIRECTIONS {
            let (nx, ny) = (x as isize + dx, y as isize + dy);
            if nx >= 0 && ny >= 0 && (nx as usize) < n && (ny as usize) < n {
                let m = ny as usize * n + nx as usize;
                if corridor[m] && !seen[m] {
                    seen[m] = true;
                    stack.push(m);
                }
            }
        }
    }
    robots.iter().all(|&(x, y)| seen[y * n + x])
}

/// A square raster of booleans, `size` x `size`, index `y * size + x`.
struct Bitmap {
    size: usize,
    bits: Vec<bool>,
}

impl Bitmap {
    fn new(size: usize) -> Self {
        Bitmap {
            size,
            bits: vec![false; size * size],
        }
    }
    fn get(&self, x: isize, y: isize) -> bool {
        x >= 0
            && y >= 0
            && (x as usize) < self.size
            && (y as usize) < self.size
            && self.bits[y as usize * self.size + x as usize]
    }
    fn set(&mut self, x: isize, y: isize, v: bool) {
        if x >= 0 && y >= 0 && (x as usize) < self.size && (y as usize) < self.size {
            self.bits[y as usize * self.size + x as usize] = v;
        }
    }
    /// Sets the square of side `side` centred on (cx, cy) (clipped to the raster).
    fn square(&mut self, cx: isize, cy: isize, side: usize, v: bool) {
        let h = (side / 2) as isize;
        for y in cy - h..cy - h + side as isize {
            for x in cx - h..cx - h + side as isize {
                self.set(x, y, v);
            }
        }
    }
}

/// The stages of one generated layout, for pictures and tests (paper Fig. 9).
#[derive(Clone, Debug, PartialEq)]
pub struct Layout {
    /// Step 3: the coarse corridor cells, `cells x cells`, index `y * cells + x`.
    pub corridor_cells: Vec<bool>,
    /// Step 4: the corridor walls alone (the outermost ring of the corridor mask).
    pub corridor_walls: Grid,
    /// Steps 5-7: the final walls (rooms, doors, border).
    pub walls: Grid,
}

/// The layout of seed `seed` (steps 1-7). Pixel (x, y) is grid cell (i, j) = (x, y),
/// at world (-arena/2 + (x + 0.5) res, -arena/2 + (y + 0.5) res).
pub fn layout(p: &GeneratorParams, seed: u64) -> Result<Layout, GeneratorError> {
    p.validate()?;
    let (npx, ncell, cpx) = (p.pixels(), p.cells(), p.cell_px());
    let robots = [
        (p.cell_of(p.start.0[0]), p.cell_of(p.start.0[1])),
        (p.cell_of(p.target[0]), p.cell_of(p.target[1])),
    ];
    let mut walk_rng = Pcg32::new(derive(seed, Purpose::Environment, &[1]));
    let mut door_rng = Pcg32::new(derive(seed, Purpose::Environment, &[2]));
    let corridor = corridors(p, &robots, &mut walk_rng)?;

    // Step 4: corridor mask in pixels, dilated, plus the clearance squares.
    let mut mask = Bitmap::new(npx);
    let d = p.dilation_px as isize;
    for cy in 0..ncell {
        for cx in 0..ncell {
            if corridor[cy * ncell + cx] {
                let (x0, y0) = ((cx * cpx) as isize - d, (cy * cpx) as isize - d);
                for y in y0..y0 + cpx as isize + 2 * d {
                    for x in x0..x0 + cpx as isize + 2 * d {
                        mask.set(x, y, true);
                    }
                }
            }
        }
    }
    for &(cx, cy) in &robots {
        mask.square(
            (cx * cpx + cpx / 2) as isize,
            (cy * cpx + cpx / 2) as isize,
            p.clearance_px,
            true,
        );
    }
    let mut walls = Bitmap::new(npx);
    for y in 0..npx as isize {
        for x in 0..npx as isize {
            if mask.get(x, y) && (-1..=1).any(|dy| (-1..=1).any(|dx| !mask.get(x + dx, y + dy))) {
                walls.set(x, y, true);
            }
        }
    }
    let corridor_walls = walls.bits.clone();

    // Step 5: divide large rooms (8-connected regions outside the mask).
    let split = (p.room_split * npx as f64).ceil() as usize;
    let mut region = vec![false; npx * npx];
    for start in 0..npx * npx {
        if mask.bits[start] || region[start] {
            continue;
        }
        let (mut x0, mut y0, mut x1, mut y1) = (usize::MAX, usize::MAX, 0, 0);
        let mut stack = vec![start];
        region[start] = true;
        while let Some(c) = stack.pop() {
            let (x, y) = (c % npx, c / npx);
            (x0, y0, x1, y1) = (x0.min(x), y0.min(y), x1.max(x), y1.max(y));
            for dy in -1..=1isize {
                for dx in -1..=1isize {
                    let (nx, ny) = (x as isize + dx, y as isize + dy);
                    if nx >= 0 && ny >= 0 && (nx as usize) < npx && (ny as usize) < npx {
                        let m = ny as usize * npx + nx as usize;
                        if !mask.bits[m] && !region[m] {
                            region[m] = true;
                            stack.push(m);
                        }
                    }
                }
            }
        }
        let (w, h) = (x1 - x0 + 1, y1 - y0 + 1);
        for y in y0..=y1 {
            for x in x0..=x1 {
                let divider = (w >= split && (x - x0) % (w / 2) == 0)
                    || (h >= split && (y - y0) % (h / 2) == 0);
                if divider && !mask.bits[y * npx + x] {
                    walls.bits[y * npx + x] = true;
                }
            }
        }
    }

    // Step 6: doors along the corridor walls (drawn before the rooms' dividers).
    let door_threshold = p.door_probability;
    for y in 1..npx - 1 {
        for x in 1..npx - 1 {
            if corridor_walls[y * npx + x] && door_rng.next_f64() < door_threshold {
                walls.square(x as isize, y as isize, p.door_px, false);
            }
        }
    }

    // Step 7: the border.
    let b = p.border_px;
    for y in 0..npx {
        for x in 0..npx {
            if x < b || y < b || x >= npx - b || y >= npx - b {
                walls.bits[y * npx + x] = true;
            }
        }
    }

    let half = p.arena_size / 2.0;
    let to_grid = |bits: &[bool]| {
        let mut grid = Grid::new(npx, npx, p.resolution, [-half, -half]);
        for (k, &w) in bits.iter().enumerate() {
            if w {
                grid.cells[k] = Cell::Occupied;
            }
        }
        grid
    };
    Ok(Layout {
        corridor_cells: corridor,
        corridor_walls: to_grid(&corridor_walls),
        walls: to_grid(&walls.bits),
    })
}

/// A generated environment as a native map: walls from the raster's maximal runs,
/// thickened to `wall_thickness`; start and target as in the parameters.
///
/// ```
/// use bugnav_env::generator::{generate, GeneratorParams};
/// let a = generate(&GeneratorParams::default(), 7).unwrap();
/// assert_eq!(a, generate(&GeneratorParams::default(), 7).unwrap()); // same seed, same map
/// assert!(a.walls.len() > 10);
/// ```
pub fn generate(p: &GeneratorParams, seed: u64) -> Result<Map, GeneratorError> {
    let grid = layout(p, seed)?.walls;
    let endpoints = Endpoints {
        start: Some(p.start),
        target: Some(p.target),
    };
    let thickness = (p.wall_thickness > 0.0).then_some(p.wall_thickness);
    let mut map = map_from_grid(
        &grid,
        &endpoints,
        thickness,
        &format!("generated environment, seed {seed}"),
        "generator",
    )
    .map_err(|e| GeneratorError::Map(e.to_string()))?;
    map.description = format!(
        "bugnav generator (paper Fig. 9, as run): seed {seed}, p_straight {}, corridor density {}, walls {} m",
        p.p_straight, p.corridor_density, p.wall_thickness
    );
    Ok(map)
}
