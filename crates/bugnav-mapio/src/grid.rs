//! Occupancy rasters: the common currency of map import and export, the generator and A*.
//!
//! Convention (the world frame, as ROS map_server uses it once loaded): cell `(i, j)`
//! covers `[origin.x + i * res, origin.x + (i + 1) * res) x [origin.y + j * res,
//! origin.y + (j + 1) * res)`; `i` grows along +x, `j` along +y. Image files store rows
//! top-down; the readers and writers in [`crate::image` and `crate::mapserver`] do that flip.

use bugnav_core::Vec2;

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
/// assert_eq!(g.cell_of(bugnav_core::Vec2::new(0.1, -0.4)), Some((2, 1)));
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
