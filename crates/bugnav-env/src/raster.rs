//! Maps to occupancy rasters and back.
//!
//! - [`rasterize`]: a cell is blocked when a wall overlaps the cell's interior (exact
//!   separating-axis tests, so a wall that only touches a cell's edge leaves it free),
//!   and cells reaching outside the arena are blocked.
//! - [`walls_from_grid`]: blocked cells become boxes, one per maximal rectangle of a
//!   greedy decomposition (runs along x, merged along y while they line up), optionally
//!   thickened to a minimum wall thickness (the authors' 0.1 m lines became 0.2-0.4 m
//!   boxes in ARGoS; docs/as-run.md section 6.1).
//!
//! Without thickening the two are inverse: rasterizing the walls of a grid at its own
//! resolution and origin gives the grid back, cell for cell (the round-trip tests rely
//! on it).

use bugnav_core::geometry::double::Vec2;
use bugnav_mapio::error::compact;
use bugnav_mapio::grid::{GridTooLarge, check_size};
use bugnav_mapio::{Cell, Endpoints, Grid};
use bugnav_sim::map::{Arena, MAX_COORDINATE, MAX_WALLS, Map, MapError, Start, Target, Wall};

/// Tolerance of the overlap tests, m: shapes must overlap a cell by more than this.
const EPS: f64 = 1e-9;

/// Projection interval of points on an axis.
fn project(points: &[Vec2], axis: Vec2) -> (f64, f64) {
    points
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), p| {
            let d = p.dot(axis);
            (lo.min(d), hi.max(d))
        })
}

/// A wall's convex polygon (or segment) ready for [`WallShape::overlaps_cell`]: its
/// separating axes against a grid cell (the grid's two, then each edge's unit normal) and
/// its projection on each, worked out once per wall rather than once per cell.
struct WallShape {
    /// A segment, which has no interior.
    thin: bool,
    /// Each axis with the shape's projection interval on it.
    axes: Vec<(Vec2, (f64, f64))>,
}

impl WallShape {
    fn new(shape: &[Vec2]) -> Self {
        let mut axes = vec![Vec2::new(1.0, 0.0), Vec2::new(0.0, 1.0)];
        for k in 0..shape.len() {
            let e = shape[(k + 1) % shape.len()] - shape[k];
            if e.norm2() > 0.0 {
                axes.push(e.perp() * (1.0 / e.norm()));
            }
        }
        WallShape {
            thin: shape.len() == 2,
            axes: axes.into_iter().map(|a| (a, project(shape, a))).collect(),
        }
    }

    /// Separating-axis test against the axis-aligned square `[lo, hi]`. A polygon must
    /// overlap the square's interior by more than [`EPS`]; a segment blocks every cell it
    /// touches, so that a thin wall on a cell boundary blocks both sides.
    fn overlaps_cell(&self, lo: Vec2, hi: Vec2) -> bool {
        let square = [lo, Vec2::new(hi.x, lo.y), hi, Vec2::new(lo.x, hi.y)];
        self.axes.iter().all(|&(a, (s0, s1))| {
            let (c0, c1) = project(&square, a);
            if self.thin {
                s1 >= c0 - EPS && c1 >= s0 - EPS
            } else {
                s1 > c0 + EPS && c1 > s0 + EPS
            }
        })
    }
}

fn wall_outline(w: &Wall) -> Vec<Vec2> {
    match w {
        Wall::Segment { from, to } => vec![Vec2::new(from[0], from[1]), Vec2::new(to[0], to[1])],
        Wall::Box { .. } => w.segments().iter().map(|s| s.a).collect(),
    }
}

/// The size in cells (x, y) of the raster [`rasterize`] makes, as floats: it may be far
/// beyond what can be allocated (a resolution of 1e-5 m, say), which is for the caller
/// to check (see [`bugnav_mapio::grid::check_size`]) before anything is allocated.
pub fn raster_size(map: &Map, resolution: f64) -> (f64, f64) {
    let (min, max) = (map.arena.min, map.arena.max);
    let cells = |extent: f64| ((extent / resolution) - 1e-9).ceil().max(1.0);
    (cells(max[0] - min[0]), cells(max[1] - min[1]))
}

/// The occupancy raster of `map` at `resolution`, covering its arena from `arena.min`.
/// Refused, before anything is allocated, when it would have more than
/// [`bugnav_mapio::grid::MAX_GRID_CELLS`] cells.
///
/// ```
/// let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../examples/maps/room_box.toml");
/// let map = bugnav_sim::Map::load(path).unwrap();
/// let grid = bugnav_env::raster::rasterize(&map, 0.1).unwrap();
/// assert_eq!((grid.width, grid.height), (100, 100));
/// assert!(grid.blocked_count() > 500); // the 3 x 2 m box
/// assert!(bugnav_env::raster::rasterize(&map, 1e-5).is_err()); // 10^12 cells
/// ```
pub fn rasterize(map: &Map, resolution: f64) -> Result<Grid, GridTooLarge> {
    let (min, max) = (map.arena.min, map.arena.max);
    let (w, h) = raster_size(map, resolution);
    let (w, h) = check_size(w, h)?;
    let mut grid = Grid::new(w, h, resolution, min);
    // Cells reaching past the arena's edge.
    for j in 0..grid.height {
        for i in 0..grid.width {
            let c = grid.center(i, j);
            if c.x + resolution / 2.0 > max[0] + EPS || c.y + resolution / 2.0 > max[1] + EPS {
                grid.set(i, j, Cell::Occupied);
            }
        }
    }
    for w in &map.walls {
        let shape = wall_outline(w);
        let wall = WallShape::new(&shape);
        let (x0, x1) = (
            shape.iter().map(|p| p.x).fold(f64::INFINITY, f64::min),
            shape.iter().map(|p| p.x).fold(f64::NEG_INFINITY, f64::max),
        );
        let (y0, y1) = (
            shape.iter().map(|p| p.y).fold(f64::INFINITY, f64::min),
            shape.iter().map(|p| p.y).fold(f64::NEG_INFINITY, f64::max),
        );
        let index = |v: f64, o: f64, n: usize| {
            (((v - o) / resolution).floor().max(0.0) as usize).min(n - 1)
        };
        for j in index(y0, min[1], grid.height)..=index(y1, min[1], grid.height) {
            for i in index(x0, min[0], grid.width)..=index(x1, min[0], grid.width) {
                let lo = Vec2::new(
                    min[0] + i as f64 * resolution,
                    min[1] + j as f64 * resolution,
                );
                let hi = lo + Vec2::new(resolution, resolution);
                if wall.overlaps_cell(lo, hi) {
                    grid.set(i, j, Cell::Occupied);
                }
            }
        }
    }
    Ok(grid)
}

/// The blocked cells of `grid` as boxes: maximal runs along x, merged along y.
/// With `thickness`, a box thinner than that in a direction is widened about its centre.
///
/// ```
/// use bugnav_mapio::{Cell, Grid};
/// let mut g = Grid::new(5, 5, 0.1, [0.0, 0.0]);
/// for j in 0..5 { g.set(2, j, Cell::Occupied); } // one vertical line
/// let walls = bugnav_env::raster::walls_from_grid(&g, None);
/// assert_eq!(walls.len(), 1);
/// ```
pub fn walls_from_grid(grid: &Grid, thickness: Option<f64>) -> Vec<Wall> {
    let rects = rectangles(grid, usize::MAX).unwrap_or_default();
    boxes_of(grid, rects, thickness)
}

/// The rectangles (i0, i1, j0, j1), ends exclusive, of [`walls_from_grid`], sorted by
/// (j0, i0); `None` as soon as there are more than `max`. Linear in the cells: the runs of
/// a row and the open rectangles are both sorted by column, so matching them is a merge.
fn rectangles(grid: &Grid, max: usize) -> Option<Vec<(usize, usize, usize, usize)>> {
    // Runs of blocked cells per row: (i0, i1 exclusive), by column.
    let runs_of = |j: usize| {
        let mut runs = Vec::new();
        let mut i = 0;
        while i < grid.width {
            if grid.get(i, j).blocked() {
                let start = i;
                while i < grid.width && grid.get(i, j).blocked() {
                    i += 1;
                }
                runs.push((start, i));
            } else {
                i += 1;
            }
        }
        runs
    };
    // Open rectangles (i0, i1, j0), by column: continued while a row has exactly their
    // run, closed when it does not.
    let mut open: Vec<(usize, usize, usize)> = Vec::new();
    let mut rects = Vec::new();
    for j in 0..=grid.height {
        let runs = if j < grid.height {
            runs_of(j)
        } else {
            Vec::new()
        };
        let mut next = Vec::with_capacity(runs.len());
        let mut k = 0;
        for &(i0, i1) in &runs {
            while k < open.len() && open[k].0 < i0 {
                let (a, b, j0) = open[k];
                rects.push((a, b, j0, j));
                k += 1;
            }
            if k < open.len() && (open[k].0, open[k].1) == (i0, i1) {
                next.push(open[k]);
                k += 1;
            } else {
                next.push((i0, i1, j));
            }
        }
        for &(a, b, j0) in &open[k..] {
            rects.push((a, b, j0, j));
        }
        if rects.len() > max {
            return None;
        }
        open = next;
    }
    rects.sort_by_key(|&(i0, _, j0, _)| (j0, i0));
    Some(rects)
}

fn boxes_of(
    grid: &Grid,
    rects: Vec<(usize, usize, usize, usize)>,
    thickness: Option<f64>,
) -> Vec<Wall> {
    let r = grid.resolution;
    rects
        .into_iter()
        .map(|(i0, i1, j0, j1)| {
            let (w, h) = ((i1 - i0) as f64 * r, (j1 - j0) as f64 * r);
            let center = [
                grid.origin[0] + (i0 as f64) * r + w / 2.0,
                grid.origin[1] + (j0 as f64) * r + h / 2.0,
            ];
            let t = thickness.unwrap_or(0.0);
            Wall::Box {
                center,
                size: [w.max(t), h.max(t)],
                angle: 0.0,
            }
        })
        .collect()
}

/// A native map from a raster: the arena is the raster's extent, the walls its blocked
/// cells (see [`walls_from_grid`]), start and target from `endpoints`. Fails (naming
/// `origin`) when start or target is missing or not clear of the walls.
pub fn map_from_grid(
    grid: &Grid,
    endpoints: &Endpoints,
    thickness: Option<f64>,
    name: &str,
    origin: &str,
) -> Result<Map, MapError> {
    let missing = |what: &str| MapError {
        origin: origin.to_string(),
        message: format!("no {what} position: the file does not give one; pass --{what} X,Y"),
    };
    let (start, heading) = endpoints.start.ok_or_else(|| missing("start"))?;
    let target = endpoints.target.ok_or_else(|| missing("target"))?;
    let fail = |message: String| MapError {
        origin: origin.to_string(),
        message,
    };
    // The map's limits, checked on the raster before its walls are made.
    let max = [
        grid.origin[0] + grid.width as f64 * grid.resolution,
        grid.origin[1] + grid.height as f64 * grid.resolution,
    ];
    if grid
        .origin
        .iter()
        .chain(&max)
        .any(|x| x.is_nan() || x.abs() > MAX_COORDINATE)
    {
        return Err(fail(format!(
            "the raster (origin [{}, {}], resolution {} m, {} x {} cells) reaches beyond the \
             limit of +-{MAX_COORDINATE} m for map coordinates",
            compact(grid.origin[0]),
            compact(grid.origin[1]),
            compact(grid.resolution),
            grid.width,
            grid.height
        )));
    }
    let Some(rects) = rectangles(grid, MAX_WALLS) else {
        return Err(fail(format!(
            "walls: the raster's wall cells make more than the limit of {MAX_WALLS} boxes"
        )));
    };
    let map = Map {
        name: name.to_string(),
        description: format!("converted from {origin}"),
        arena: Arena {
            min: grid.origin,
            max,
        },
        start: Start {
            position: start,
            heading,
        },
        target: Target {
            position: target,
            radius: bugnav_sim::map::FOOTBOT_RADIUS,
        },
        walls: boxes_of(grid, rects, thickness),
    };
    map.validate(origin)?;
    Ok(map)
}

/// `grid` with every cell within `radius` (centre to centre) of a blocked cell blocked:
/// the "padded walls" the paper's footnote describes for A*. Free cells become occupied;
/// unknown cells stay unknown.
///
/// Linear in the cells whatever the radius (an exact Euclidean distance transform in
/// integers, Meijster et al. 2000), so that `--inflate 1e300` costs what `--inflate 0.3` does: it
/// blocks everything, as any radius beyond the raster's diagonal does.
pub fn inflate(grid: &Grid, radius: f64) -> Grid {
    let q = radius / grid.resolution;
    // NaN, negative and sub-cell radii reach no other cell centre.
    if q.is_nan() || q.floor() < 1.0 || grid.blocked_count() == 0 {
        return grid.clone();
    }
    let r2 = q * q;
    let mut out = grid.clone();
    for (j, row) in squared_distances(grid).into_iter().enumerate() {
        for (i, d2) in row.into_iter().enumerate() {
            let c = &mut out.cells[j * grid.width + i];
            if *c == Cell::Free && d2 as f64 <= r2 {
                *c = Cell::Occupied;
            }
        }
    }
    out
}

/// For every cell, the squared distance in cells (`di^2 + dj^2`, exact integers) to the
/// nearest blocked cell, row by row from j = 0. The grid must have a blocked cell.
///
/// The exact Euclidean distance transform of Meijster, Roerdink and Hesselink (2000):
/// per column the distance to the nearest blocked cell, then per row the lower envelope
/// of the parabolas `(i - u)^2 + g(u)^2`, in integer arithmetic. O(width x height).
fn squared_distances(grid: &Grid) -> Vec<Vec<u64>> {
    let (w, h) = (grid.width, grid.height);
    // Farther than any cell: stands for "no blocked cell in this column".
    let inf = (w + h) as u64;
    let mut g = vec![inf; w * h];
    for i in 0..w {
        let blocked = |j: usize| grid.get(i, j).blocked();
        let mut d = inf;
        for j in 0..h {
            d = if blocked(j) { 0 } else { (d + 1).min(inf) };
            g[j * w + i] = d;
        }
        let mut d = inf;
        for j in (0..h).rev() {
            d = if blocked(j) { 0 } else { (d + 1).min(inf) };
            g[j * w + i] = g[j * w + i].min(d);
        }
    }
    let mut rows = Vec::with_capacity(h);
    let (mut s, mut t) = (vec![0usize; w], vec![0usize; w]);
    for j in 0..h {
        let gr = &g[j * w..(j + 1) * w];
        let f = |x: usize, u: usize| {
            let dx = x.abs_diff(u) as u64;
            dx * dx + gr[u] * gr[u]
        };
        // The first column x from which parabola u is below parabola v (v < u).
        let sep = |v: usize, u: usize| -> usize {
            let num = (u * u) as i128 - (v * v) as i128 + (gr[u] * gr[u]) as i128
                - (gr[v] * gr[v]) as i128;
            let den = 2 * (u - v) as i128;
            // Floor division, then the next column.
            (num.div_euclid(den) + 1).clamp(0, w as i128) as usize
        };
        let mut q = 0usize;
        s[0] = 0;
        t[0] = 0;
        for u in 1..w {
            let mut gone = false;
            while f(t[q], s[q]) > f(t[q], u) {
                if q == 0 {
                    gone = true;
                    break;
                }
                q -= 1;
            }
            if gone {
                s[0] = u;
                t[0] = 0;
            } else {
                let x = sep(s[q], u);
                if x < w {
                    q += 1;
                    s[q] = u;
                    t[q] = x;
                }
            }
        }
        let mut row = vec![0u64; w];
        for x in (0..w).rev() {
            row[x] = f(x, s[q]);
            if x == t[q] && q > 0 {
                q -= 1;
            }
        }
        rows.push(row);
    }
    rows
}

/// The reference for [`inflate`]: every blocked cell stamps its disc (as the authors'
/// `imdilate` did). Quadratic in the radius; for tests.
pub fn inflate_brute(grid: &Grid, radius: f64) -> Grid {
    let k = (radius / grid.resolution).floor() as isize;
    if k <= 0 {
        return grid.clone();
    }
    let r = radius / grid.resolution;
    let r2 = r * r;
    let mut out = grid.clone();
    for j in 0..grid.height {
        for i in 0..grid.width {
            if !grid.get(i, j).blocked() {
                continue;
            }
            for dj in -k..=k {
                for di in -k..=k {
                    let (ni, nj) = (i as isize + di, j as isize + dj);
                    if (di * di + dj * dj) as f64 <= r2
                        && ni >= 0
                        && nj >= 0
                        && (ni as usize) < grid.width
                        && (nj as usize) < grid.height
                        && out.get(ni as usize, nj as usize) == Cell::Free
                    {
                        out.set(ni as usize, nj as usize, Cell::Occupied);
                    }
                }
            }
        }
    }
    out
}
