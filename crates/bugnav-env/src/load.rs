//! Maps in and out, in any supported format, chosen by the file's extension.
//!
//! | extension | in | out |
//! |---|---|---|
//! | `.toml` | bugnav's native format | yes |
//! | `.yaml`, `.yml` | ROS map_server (YAML naming a PGM/PNG) | YAML + PGM beside it |
//! | `.png`, `.pgm` | a plain occupancy image (resolution, origin, axes from options or bugnav's PNG metadata) | yes |
//! | `.argos` | — | an ARGoS experiment |
//! | `.svg` | — | a picture (written by the CLI with `bugnav-viz`) |
//!
//! Rasters become native maps through [`crate::raster::map_from_grid`]: blocked and
//! unknown cells are walls. Start and target come from the options if given, else from
//! the file.

use std::path::{Path, PathBuf};

use bugnav_mapio::fileio::{MAX_YAML_FILE_BYTES, read_regular_file, same_file};
use bugnav_mapio::{Endpoints, EnvError, ImageOptions, image, mapserver};
use bugnav_sim::Map;

use crate::argos::{ArgosOptions, to_argos};
use crate::raster::{map_from_grid, rasterize};

/// A map file format.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Format {
    /// bugnav's TOML.
    Native,
    /// ROS map_server YAML.
    MapServer,
    /// PNG image.
    Png,
    /// PGM image.
    Pgm,
    /// ARGoS experiment (write only).
    Argos,
    /// SVG picture (write only).
    Svg,
}

/// The format of `path`, from its extension.
///
/// ```
/// use bugnav_env::load::{format_of, Format};
/// assert_eq!(format_of("maps/lab.yaml".as_ref()).unwrap(), Format::MapServer);
/// assert!(format_of("maps/lab.docx".as_ref()).is_err());
/// ```
pub fn format_of(path: &Path) -> Result<Format, EnvError> {
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .unwrap_or("")
        .to_ascii_lowercase();
    Ok(match ext.as_str() {
        "toml" => Format::Native,
        "yaml" | "yml" => Format::MapServer,
        "png" => Format::Png,
        "pgm" => Format::Pgm,
        "argos" => Format::Argos,
        "svg" => Format::Svg,
        _ => {
            return Err(EnvError::new(
                path.display(),
                format!(
                    "unknown map format '.{ext}': use .toml, .yaml (map_server), .png, .pgm, .argos or .svg"
                ),
            ));
        }
    })
}

/// How to read a map.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ImportOptions {
    /// How to read plain images.
    pub image: ImageOptions,
    /// Start and target, overriding the file's.
    pub endpoints: Endpoints,
    /// Walls of a raster become boxes at least this thick (m); `None`: exactly the cells.
    pub wall_thickness: Option<f64>,
}

fn to_env(e: bugnav_sim::MapError) -> EnvError {
    EnvError {
        origin: e.origin,
        message: e.message,
    }
}

/// Reads a map in any supported format.
///
/// ```
/// use bugnav_env::load::{load_map, ImportOptions};
/// let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../examples/maps/room_box.toml");
/// let map = load_map(path.as_ref(), &ImportOptions::default()).unwrap();
/// assert_eq!(map.walls.len(), 1);
/// ```
pub fn load_map(path: &Path, opts: &ImportOptions) -> Result<Map, EnvError> {
    let origin = path.display().to_string();
    let merge = |file: Endpoints| Endpoints {
        start: opts.endpoints.start.or(file.start),
        target: opts.endpoints.target.or(file.target),
    };
    let name = path
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    let from_raster = |(grid, file): (bugnav_mapio::Grid, Endpoints)| {
        map_from_grid(&grid, &merge(file), opts.wall_thickness, &name, &origin).map_err(to_env)
    };
    match format_of(path)? {
        Format::Native => {
            let mut map = Map::load(path).map_err(to_env)?;
            if let Some((p, heading)) = opts.endpoints.start {
                map.start.position = p;
                map.start.heading = heading;
            }
            if let Some(t) = opts.endpoints.target {
                map.target.position = t;
            }
            map.validate(&origin).map_err(to_env)?;
            Ok(map)
        }
        Format::MapServer => from_raster(mapserver::read_map_server(path)?),
        Format::Png | Format::Pgm => from_raster(image::read_image(path, &opts.image)?),
        Format::Argos | Format::Svg => Err(EnvError::new(
            &origin,
            "bugnav writes this format but cannot read it: use .toml, .yaml, .png or .pgm",
        )),
    }
}

/// The files reading the map at `path` reads: the file itself, and for a map_server YAML
/// also its image. A converter must never write over any of them (see [`save_map_to`]).
///
/// ```
/// use bugnav_env::load::input_files;
/// let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../examples/maps/room_box.toml");
/// assert_eq!(input_files(path.as_ref()).unwrap(), vec![std::path::PathBuf::from(path)]);
/// ```
pub fn input_files(path: &Path) -> Result<Vec<PathBuf>, EnvError> {
    let mut files = vec![path.to_path_buf()];
    if format_of(path)? == Format::MapServer {
        let bytes = read_regular_file(path, MAX_YAML_FILE_BYTES, "map_server YAML file")?;
        let text = String::from_utf8_lossy(&bytes);
        let yaml = mapserver::parse_map_server_yaml(&text, &path.display().to_string())?;
        files.push(path.parent().unwrap_or(Path::new("")).join(yaml.image));
    }
    Ok(files)
}

/// How to write a map.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ExportOptions {
    /// Raster resolution for image and map_server output, m.
    pub resolution: f64,
    /// ARGoS settings.
    pub argos: ArgosOptions,
}

impl Default for ExportOptions {
    fn default() -> Self {
        ExportOptions {
            resolution: 0.1,
            argos: ArgosOptions::default(),
        }
    }
}

/// The map's own start and target.
pub fn endpoints_of(map: &Map) -> Endpoints {
    Endpoints {
        start: Some((map.start.position, map.start.heading)),
        target: Some(map.target.position),
    }
}

/// Writes `map` in the format of `path`'s extension (not SVG: see `bugnav-viz`); see
/// [`save_map_to`].
pub fn save_map(path: &Path, map: &Map, opts: &ExportOptions) -> Result<(), EnvError> {
    save_map_to(path, map, opts, &[]).map(|_| ())
}

/// Writes `map` in the format of `path`'s extension (not SVG: see `bugnav-viz`) and
/// returns the files written (for map_server, the YAML and its image).
///
/// Never writes over a file of `protected` (a conversion's [`input_files`]: refused with
/// one line), compared as files, not as spellings. A map_server map never replaces an
/// unrelated image either: see [`mapserver::write_map_server_safely`] for how the image's
/// name is chosen. A raster above [`bugnav_mapio::grid::MAX_GRID_CELLS`] cells is refused
/// before anything is allocated or written.
pub fn save_map_to(
    path: &Path,
    map: &Map,
    opts: &ExportOptions,
    protected: &[&Path],
) -> Result<Vec<PathBuf>, EnvError> {
    let origin = path.display().to_string();
    if !(opts.resolution.is_finite() && opts.resolution > 0.0) {
        return Err(EnvError::new(
            &origin,
            format!("resolution must be positive, found {}", opts.resolution),
        ));
    }
    if let Some(p) = protected.iter().find(|p| same_file(path, p)) {
        return Err(EnvError::new(
            &origin,
            format!(
                "cannot write the map: it is the input {}, which is never overwritten",
                p.display()
            ),
        ));
    }
    let grid = || {
        rasterize(map, opts.resolution).map_err(|e| {
            EnvError::new(
                &origin,
                format!(
                    "cannot write the map at resolution {} m: {e}",
                    bugnav_mapio::error::compact(opts.resolution)
                ),
            )
        })
    };
    let one = vec![path.to_path_buf()];
    match format_of(path)? {
        Format::Native => bugnav_mapio::write_atomic(path, map.to_toml().as_bytes()).map(|_| one),
        Format::MapServer => {
            let image =
                mapserver::write_map_server_safely(path, &grid()?, &endpoints_of(map), protected)?;
            Ok(vec![path.to_path_buf(), image])
        }
        Format::Png => image::write_png(path, &grid()?, &endpoints_of(map)).map(|_| one),
        Format::Pgm => image::write_pgm(path, &grid()?).map(|_| one),
        Format::Argos => {
            bugnav_mapio::write_atomic(path, to_argos(map, &opts.argos).as_bytes()).map(|_| one)
        }
        Format::Svg => Err(EnvError::new(
            &origin,
            "SVG pictures are drawn by bugnav-viz (bugnav env convert)",
        )),
    }
}
