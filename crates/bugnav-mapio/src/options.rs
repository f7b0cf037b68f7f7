//! Options and metadata shared by the readers and writers.

/// Where the start and target are, when a file says so.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Endpoints {
    /// Start position and heading (rad).
    pub start: Option<([f64; 2], f64)>,
    /// Target position.
    pub target: Option<[f64; 2]>,
}

/// How image rows and columns map to the world.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Axes {
    /// ROS map_server's convention (and bugnav's PNG export): columns run along +x, rows
    /// run top-down along -y, so the last row is the bottom (y = origin.y).
    #[default]
    Ros,
    /// The authors' maps (docs/as-run.md section 7): image rows map to world X and columns to
    /// world Y; row r, column c is cell (i, j) = (r, c).
    RowsAreX,
}

/// Which pixel values are walls in a plain image.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum WallColor {
    /// Dark pixels are walls (floor plans, ROS maps, bugnav's PNG export).
    #[default]
    Black,
    /// Bright pixels are walls (the authors' maps: 255 = wall, 0 = free).
    White,
}

/// How to read a plain occupancy image.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ImageOptions {
    /// Metres per pixel. `None`: from the file's bugnav metadata, else 0.1.
    pub resolution: Option<f64>,
    /// World position of the lower-left corner of cell (0, 0). `None`: from the file's
    /// bugnav metadata, else the image is centred on (0, 0).
    pub origin: Option<[f64; 2]>,
    /// Row/column convention.
    pub axes: Axes,
    /// Which pixels are walls.
    pub walls: WallColor,
}

impl Default for ImageOptions {
    fn default() -> Self {
        ImageOptions {
            resolution: None,
            origin: None,
            axes: Axes::Ros,
            walls: WallColor::Black,
        }
    }
}

impl ImageOptions {
    /// The authors' maps as they stored them: 0.1 m per pixel, centred (origin -7, -7 for
    /// 140 x 140 px), rows are X, 255 = wall.
    pub const AUTHORS: ImageOptions = ImageOptions {
        resolution: Some(0.1),
        origin: None,
        axes: Axes::RowsAreX,
        walls: WallColor::White,
    };
}
