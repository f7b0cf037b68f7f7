//! Occupancy rasters: the common currency of map import and export, the generator and A*.
//!
//! Convention (the world frame, as ROS map_server uses it once loaded): cell `(i, j)`
//! covers `[origin.x + i * res, origin.x + (i + 1) * res) x [origin.y + j * res,
//! origin.y + (j + 1) * res)`; `i` grows along +x, `j` along +y. Image files store rows
//! top-down; the readers and writers in [`crate::image` and `crate::mapserver`] do that flip.

use bugnav_core::geometry::double::Vec2;
use thiserror::Error;

use crate::error::compact;

/// Most cells a raster may have: 2^26 (e.g. 8192 x 8192; 64 MB at one byte per cell),
/// the same as the largest image ([`crate::image::MAX_PIXELS`]), so that every image can
/// become a raster and every raster an image. Rasters computed from a map (for A* or an
/// image export) are checked against it before anything is allocated: a tiny resolution
/// such as 1e-5 m would otherwise ask for terabytes.
pub const MAX_GRID_CELLS: u64 = 1 << 26;

/// A raster larger than [`MAX_GRID_CELLS`] (or of a non-finite size) was asked for.
#[derive(Clone, Copy, Debug, Error, PartialEq)]
#[error(
    "a {} x {} raster has {} cells, more than the limit of {MAX_GRID_CELLS}",
    compact(*.width),
    compact(*.height),
    compact(*.width * *.height)
)]
pub struct GridTooLarge {
    /// Cells along x asked for.
    pub width: f64,
    /// Cells along y asked for.
    pub height: f64,
}

/// Checks a raster size given as (possibly huge or non-finite) floats and returns it as
/// integers: the gate every computed raster passes before it is allocated.
///
/// ```
/// use bugnav_mapio::grid::{check_size, MAX_GRID_CELLS};
/// assert_eq!(check_size(140.0, 140.0), Ok((140, 140)));
/// let e = check_size(1.4e6, 1.4e6).unwrap_err();
/// assert_eq!(e.to_string(), format!("a 1400000 x 1400000 raster has 1960000000000 cells, more than the limit of {MAX_GRID_CELLS}"));
/// assert!(check_size(f64::INFINITY, 1.0).is_err());
/// ```
pub fn check_size(width: f64, height: f64) -> Result<(usize, usize), GridTooLarge> {
    let ok = width.is_finite()
        && height.is_finite()
        && width >= 0.0
        && height >= 0.0
        && width * height <= MAX_GRID_CELLS as f64;
    if ok {
        Ok((width as usize, height as usize))
    } else {
        Err(GridTooLarge { width, height })
    }
}

/// What a cell holds.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Cell {
    /// Free space.
    Free,
    /// A wall.
    Occupied,
    /// Not known (ROS map_server's grey). Treated as a wall by A* and by map conversion.
    Unknown,
}

impl Cell {
    /// True for cells the robot may not enter (occupied or unknown).
    pub const fn blocked(self) -> bool {
        !matches!(self, Cell::Free)
    }
}

/// An occupancy raster.
///
/// ```
/// use bugnav_mapio::grid::{Cell, Grid};
/// let mut g = Grid::new(4, 3, 0.5, [-1.0, -1.0]);
/// g.set(2, 1, Cell::Occupied);
/// assert_eq!(g.get(2, 1), Cell::Occupied);
/// assert_eq!(g.cell_of(bugnav_core::geometry::double::Vec2::new(0.1, -0.4)), Some((2, 1)));
/// ```
#[derive(Clone, Debug, PartialEq)]
pub struct Grid {
    /// Cells along x.
    pub width: usize,
    /// Cells along y.
    pub height: usize,
    /// Side of a cell, m.
    pub resolution: f64,
    /// World position of the lower-left corner of cell (0, 0).
    pub origin: [f64; 2],
    /// Cells, row by row from j = 0 (bottom): index `j * width + i`.
    pub cells: Vec<Cell>,
}

impl Grid {
    /// An all-free grid.
    pub fn new(width: usize, height: usize, resolution: f64, origin: [f64; 2]) -> Grid {
        Grid {
            width,
            height,
            resolution,
            origin,
            cells: vec![Cell::Free; width * height],
        }
    }

    /// [`Grid::new`], refused above [`MAX_GRID_CELLS`] before anything is allocated.
    pub fn try_new(
        width: usize,
        height: usize,
        resolution: f64,
        origin: [f64; 2],
    ) -> Result<Grid, GridTooLarge> {
        let (width, height) = check_size(width as f64, height as f64)?;
        Ok(Grid::new(width, height, resolution, origin))
    }

    /// The cell at (i, j). Panics out of bounds.
    pub fn get(&self, i: usize, j: usize) -> Cell {
        self.cells[j * self.width + i]
    }

    /// Sets the cell at (i, j). Panics out of bounds.
    pub fn set(&mut self, i: usize, j: usize, c: Cell) {
        self.cells[j * self.width + i] = c;
    }

    /// The cell containing world point `p`, if inside the grid.
    pub fn cell_of(&self, p: Vec2) -> Option<(usize, usize)> {
        let fi = ((p.x - self.origin[0]) / self.resolution).floor();
        let fj = ((p.y - self.origin[1]) / self.resolution).floor();
        (fi >= 0.0 && fj >= 0.0 && (fi as usize) < self.width && (fj as usize) < self.height)
            .then_some((fi as usize, fj as usize))
    }

    /// World position of the centre of cell (i, j).
    pub fn center(&self, i: usize, j: usize) -> Vec2 {
        Vec2::new(
            self.origin[0] + (i as f64 + 0.5) * self.resolution,
            self.origin[1] + (j as f64 + 0.5) * self.resolution,
        )
    }

    /// Number of cells that are not free.
    pub fn blocked_count(&self) -> usize {
        self.cells.iter().filter(|c| c.blocked()).count()
    }
}
