//! The flags that say how to read a map file of any format (shared by `run` and `env`).

use std::path::Path;

use anyhow::Result;
use clap::{Args, ValueEnum};

use bugnav_env::load::{ImportOptions, load_map};
use bugnav_mapio::{Axes, Endpoints, ImageOptions, WallColor};
use bugnav_sim::Map;

/// Image row/column conventions.
#[derive(Clone, Copy, Debug, ValueEnum)]
pub enum AxesArg {
    /// ROS map_server: columns along +x, the top row at the largest y.
    Ros,
    /// The authors' maps: image rows along world X, columns along world Y.
    RowsAreX,
}

/// Which pixels are walls.
#[derive(Clone, Copy, Debug, ValueEnum)]
pub enum WallsArg {
    /// Dark pixels (floor plans, ROS maps).
    Black,
    /// Bright pixels (the authors' maps: 255 = wall).
    White,
}

/// How to read a map file (native TOML, map_server YAML, PNG or PGM).
#[derive(Debug, Args)]
pub struct MapArgs {
    /// Images: metres per pixel [default: from bugnav's PNG metadata, else 0.1].
    #[arg(long, value_name = "M", value_parser = crate::parse::positive, help_heading = "Reading maps")]
    pub resolution: Option<f64>,
    /// Images: world position of the lower-left corner, X,Y [default: metadata, else centred on 0,0].
    #[arg(long, value_name = "X,Y", value_parser = crate::parse::pair, allow_hyphen_values = true, help_heading = "Reading maps")]
    pub origin: Option<[f64; 2]>,
    /// Images: row/column convention [default: ros].
    #[arg(long, value_enum, help_heading = "Reading maps")]
    pub axes: Option<AxesArg>,
    /// Images: which pixels are walls [default: black].
    #[arg(long, value_enum, help_heading = "Reading maps")]
    pub walls: Option<WallsArg>,
    /// The authors' map PNGs (docs/as-run.md section 7): 0.1 m/px, centred, rows are X, white walls,
    /// start -5.5,-5.5 facing +x, target 4,4. Other flags still override.
    #[arg(long, help_heading = "Reading maps")]
    pub authors: bool,
    /// Start position (and heading, rad), overriding the file's: `X,Y[,HEADING]`.
    #[arg(long, value_name = "X,Y[,H]", value_parser = crate::parse::pose, allow_hyphen_values = true, help_heading = "Reading maps")]
    pub start: Option<([f64; 2], f64)>,
    /// Target position, overriding the file's: X,Y.
    #[arg(long, value_name = "X,Y", value_parser = crate::parse::pair, allow_hyphen_values = true, help_heading = "Reading maps")]
    pub target: Option<[f64; 2]>,
    /// Rasters: walls become boxes at least this thick, m [default: exactly the pixels].
    #[arg(long, value_name = "M", value_parser = crate::parse::positive, help_heading = "Reading maps")]
    pub wall_thickness: Option<f64>,
}

impl MapArgs {
    /// The import options these flags describe.
    pub fn import_options(&self) -> ImportOptions {
        let mut image = if self.authors {
            ImageOptions::AUTHORS
        } else {
            ImageOptions::default()
        };
        if let Some(axes) = self.axes {
            image.axes = match axes {
                AxesArg::Ros => Axes::Ros,
                AxesArg::RowsAreX => Axes::RowsAreX,
            };
        }
        if let Some(walls) = self.walls {
            image.walls = match walls {
                WallsArg::Black => WallColor::Black,
                WallsArg::White => WallColor::White,
            };
        }
        image.resolution = self.resolution.or(image.resolution);
        image.origin = self.origin.or(image.origin);
        let mut endpoints = if self.authors {
            Endpoints {
                start: Some(([-5.5, -5.5], 0.0)),
                target: Some([4.0, 4.0]),
            }
        } else {
            Endpoints::default()
        };
        if let Some(s) = self.start {
            endpoints.start = Some(s);
        }
        if let Some(t) = self.target {
            endpoints.target = Some(t);
        }
        ImportOptions {
            image,
            endpoints,
            wall_thickness: self.wall_thickness,
        }
    }

    /// Reads the map at `path`.
    pub fn load(&self, path: &Path) -> Result<Map> {
        Ok(load_map(path, &self.import_options())?)
    }
}

/// The map-reading flags alone, for [`load_with_flags`].
#[derive(Debug, clap::Parser)]
#[command(name = "load_map", no_binary_name = true)]
struct MapOnly {
    #[command(flatten)]
    args: MapArgs,
}

/// The map at `path` read as `bugnav run --map` reads it with `flags` (`--resolution
/// 0.05 --walls white`, say): the Python package's `load_map`, with the command's checks
/// and messages.
pub fn load_with_flags(path: &Path, flags: &[String]) -> Result<Map> {
    let m = <MapOnly as clap::Parser>::try_parse_from(flags)
        .map_err(|e| anyhow::anyhow!("{}", crate::first_line(&e.to_string())))?;
    m.args.load(path)
}
