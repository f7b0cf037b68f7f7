//! The A* optimum that trajectory lengths are normalised by (paper section 5.1;
//! docs/as-run.md section 8).
//!
//! As the authors ran it: 8-connected on the occupancy raster, step cost 1 or sqrt(2)
//! cells, a Euclidean heuristic (admissible, so lengths are optimal), corner cutting
//! between two diagonal obstacle cells allowed, and **no padding** of the walls. The
//! paper's footnote says the A* grid had padded walls; that variant is
//! [`AStarOptions::PAPER`] (walls inflated by [`PADDED_INFLATION`], the 3-pixel ball of
//! the authors' commented-out `imdilate`). Endpoints are the map's true start and target
//! (the authors used the fixed cells of (-5.1, -5.1) and (3.9, 3.9)).

use std::cmp::Reverse;
use std::collections::BinaryHeap;

use bugnav_core::geometry::double::Vec2;
use bugnav_mapio::Grid;
use bugnav_mapio::error::compact;
use bugnav_sim::Map;
use thiserror::Error;

use crate::raster::{inflate, raster_size, rasterize};

/// The paper's padding: a 0.3 m (3-pixel) ball.
pub const PADDED_INFLATION: f64 = 0.3;

/// How to compute the optimum.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AStarOptions {
    /// Raster resolution, m per cell.
    pub resolution: f64,
    /// Walls are grown by this much before planning, m.
    pub inflation: f64,
    /// Allow diagonal steps between two diagonally adjacent blocked cells.
    pub corner_cutting: bool,
}

impl AStarOptions {
    /// As the authors ran it: 0.1 m cells, no padding, corners may be cut.
    pub const AS_RUN: AStarOptions = AStarOptions {
        resolution: 0.1,
        inflation: 0.0,
        corner_cutting: true,
    };
    /// The paper's text: padded walls.
    pub const PAPER: AStarOptions = AStarOptions {
        inflation: PADDED_INFLATION,
        ..Self::AS_RUN
    };
}

impl Default for AStarOptions {
    fn default() -> Self {
        Self::AS_RUN
    }
}

/// Most cells of an A* raster: 2^22 (e.g. 2048 x 2048; a 14 m map at 7 mm). A* keeps
/// about 30 bytes per cell (the raster and its inflated copy, path costs, the closed set
/// and the open queue), so this bounds it to about 130 MB; the paper's 0.1 m rasters of
/// 14 m maps have 19 600 cells.
pub const MAX_ASTAR_CELLS: u64 = 1 << 22;

/// Why there is no optimum.
#[derive(Clone, Debug, Error, PartialEq)]
pub enum AStarError {
    /// The raster would be too large to plan on: refused before anything is allocated.
    /// Unlike [`AStarError::Blocked`] and [`AStarError::NoPath`] this says nothing about
    /// the map, only about the resolution asked for.
    #[error(
        "an A* raster at {} m would have {} cells, more than the limit of {limit}",
        compact(*.resolution),
        compact(*.cells)
    )]
    TooLarge {
        /// The resolution asked for, m.
        resolution: f64,
        /// Cells the raster would have (may be far beyond any integer type).
        cells: f64,
        /// [`MAX_ASTAR_CELLS`].
        limit: u64,
    },
    /// An endpoint lies in a blocked cell (or outside the raster).
    #[error(
        "the {0} lies in a wall cell of the {res} m raster (inflation {inf} m)",
        res = compact(*.1),
        inf = compact(*.2)
    )]
    Blocked(&'static str, f64, f64),
    /// Start and target are not connected.
    #[error(
        "no path from start to target on the {res} m raster (inflation {inf} m)",
        res = compact(*.0),
        inf = compact(*.1)
    )]
    NoPath(f64, f64),
}

const NEIGHBOURS: [(isize, isize, f64); 8] = [
    (1, 0, 1.0),
    (-1, 0, 1.0),
    (0, 1, 1.0),
    (0, -1, 1.0),
    (1, 1, std::f64::consts::SQRT_2),
    (1, -1, std::f64::consts::SQRT_2),
    (-1, 1, std::f64::consts::SQRT_2),
    (-1, -1, std::f64::consts::SQRT_2),
];

/// The free 8-neighbours of cell `n` with their step costs (cells).
pub fn neighbours(
    grid: &Grid,
    n: usize,
    corner_cutting: bool,
) -> impl Iterator<Item = (usize, f64)> + '_ {
    let (i, j) = ((n % grid.width) as isize, (n / grid.width) as isize);
    let free = move |a: isize, b: isize| {
        a >= 0
            && b >= 0
            && (a as usize) < grid.width
            && (b as usize) < grid.height
            && !grid.get(a as usize, b as usize).blocked()
    };
    NEIGHBOURS.iter().filter_map(move |&(di, dj, cost)| {
        let (a, b) = (i + di, j + dj);
        let diagonal = di != 0 && dj != 0;
        let squeezes = diagonal && !free(i + di, j) && !free(i, j + dj);
        (free(a, b) && (corner_cutting || !squeezes))
            .then(|| (b as usize * grid.width + a as usize, cost))
    })
}

/// Length of the shortest 8-connected path between two cells, in cells, or `None`.
///
/// ```
/// use bugnav_mapio::Grid;
/// let g = Grid::new(10, 10, 0.1, [0.0, 0.0]);
/// let d = bugnav_env::astar::grid_path_length(&g, (0, 0), (3, 4), true).unwrap();
/// assert!((d - (3.0 * 2f64.sqrt() + 1.0)).abs() < 1e-12);
/// ```
pub fn grid_path_length(
    grid: &Grid,
    from: (usize, usize),
    to: (usize, usize),
    corner_cutting: bool,
) -> Option<f64> {
    let idx = |(i, j): (usize, usize)| j * grid.width + i;
    let (start, goal) = (idx(from), idx(to));
    if grid.cells[start].blocked() || grid.cells[goal].blocked() {
        return None;
    }
    let h = |n: usize| {
        let (di, dj) = (
            (n % grid.width) as f64 - to.0 as f64,
            (n / grid.width) as f64 - to.1 as f64,
        );
        (di * di + dj * dj).sqrt()
    };
    let mut g = vec![f64::INFINITY; grid.cells.len()];
    let mut closed = vec![false; grid.cells.len()];
    // Non-negative f64s order like their bit patterns; ties go to the lower index.
    let mut open = BinaryHeap::new();
    g[start] = 0.0;
    open.push(Reverse((h(start).to_bits(), start)));
    while let Some(Reverse((_, n))) = open.pop() {
        if n == goal {
            return Some(g[n]);
        }
        if std::mem::replace(&mut closed[n], true) {
            continue;
        }
        for (m, cost) in neighbours(grid, n, corner_cutting) {
            let cand = g[n] + cost;
            if cand < g[m] {
                g[m] = cand;
                open.push(Reverse(((cand + h(m)).to_bits(), m)));
            }
        }
    }
    None
}

/// The optimal path length from the map's start to its target, m.
///
/// ```
/// use bugnav_env::astar::{shortest_path, AStarOptions};
/// let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../examples/maps/one_wall.toml");
/// let map = bugnav_sim::Map::load(path).unwrap();
/// let len = shortest_path(&map, &AStarOptions::AS_RUN).unwrap();
/// let straight = (map.target_position() - map.start_position()).norm();
/// assert!(len > straight);
/// ```
///
/// A resolution that would need more than [`MAX_ASTAR_CELLS`] cells is refused with
/// [`AStarError::TooLarge`] before anything is allocated.
///
/// ```
/// use bugnav_env::astar::{shortest_path, AStarError, AStarOptions};
/// let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../examples/maps/one_wall.toml");
/// let map = bugnav_sim::Map::load(path).unwrap();
/// let opts = AStarOptions { resolution: 5e-324, ..AStarOptions::AS_RUN };
/// assert!(matches!(shortest_path(&map, &opts), Err(AStarError::TooLarge { .. })));
/// ```
pub fn shortest_path(map: &Map, opts: &AStarOptions) -> Result<f64, AStarError> {
    let (w, h) = raster_size(map, opts.resolution);
    let cells = w * h;
    if cells.is_nan() || cells > MAX_ASTAR_CELLS as f64 {
        return Err(AStarError::TooLarge {
            resolution: opts.resolution,
            cells,
            limit: MAX_ASTAR_CELLS,
        });
    }
    let raster = rasterize(map, opts.resolution).map_err(|_| AStarError::TooLarge {
        resolution: opts.resolution,
        cells,
        limit: MAX_ASTAR_CELLS,
    })?;
    let grid = inflate(&raster, opts.inflation);
    path_between(&grid, map.start_position(), map.target_position(), opts)
}

/// The optimal path length between two world points on a prepared raster, m.
pub fn path_between(
    grid: &Grid,
    from: Vec2,
    to: Vec2,
    opts: &AStarOptions,
) -> Result<f64, AStarError> {
    let cell = |p: Vec2, what: &'static str| {
        grid.cell_of(p)
            .filter(|&(i, j)| !grid.get(i, j).blocked())
            .ok_or(AStarError::Blocked(what, opts.resolution, opts.inflation))
    };
    let (a, b) = (cell(from, "start")?, cell(to, "target")?);
    grid_path_length(grid, a, b, opts.corner_cutting)
        .map(|cells| cells * grid.resolution)
        .ok_or(AStarError::NoPath(opts.resolution, opts.inflation))
}
