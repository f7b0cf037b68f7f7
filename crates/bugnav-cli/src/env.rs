//! `bugnav env`: generate, convert and measure environments.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};
use clap::{Args, Subcommand};

use bugnav_env::astar::{AStarError, AStarOptions, PADDED_INFLATION, shortest_path};
use bugnav_env::generator::{GeneratorParams, generate};
use bugnav_env::load::{ExportOptions, Format, format_of, input_files, save_map_to};
use bugnav_env::raster::raster_size;
use bugnav_mapio::error::compact;
use bugnav_mapio::fileio::same_file;
use bugnav_mapio::grid::check_size;
use bugnav_sim::Map;
use bugnav_viz::Picture;

use crate::maps::MapArgs;
use bugnav_mapio::write_atomic;

/// Environment commands.
#[derive(Debug, Subcommand)]
pub enum EnvCommand {
    /// Generate an indoor environment with the paper's procedural generator (Fig. 9).
    Generate(GenerateArgs),
    /// Convert a map between formats, chosen by extension (.toml, .yaml, .png, .pgm, .svg, .argos).
    Convert(ConvertArgs),
    /// Print the A* optimal path length from start to target, in metres.
    Astar(AstarArgs),
}

/// Flags of `bugnav env generate`. Defaults are the values that produced the paper's maps.
#[derive(Debug, Args)]
pub struct GenerateArgs {
    /// Seed: the same seed gives the same map on any machine.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Write the map here (any writable format: .toml, .yaml, .png, .pgm, .svg, .argos).
    #[arg(long, value_name = "FILE")]
    out: Option<PathBuf>,
    /// Also write a PNG of the occupancy raster.
    #[arg(long, value_name = "FILE")]
    png: Option<PathBuf>,
    /// Also write an SVG picture.
    #[arg(long, value_name = "FILE")]
    svg: Option<PathBuf>,
    /// Probability that a corridor agent goes straight (p_str).
    #[arg(long, default_value_t = 0.7, value_parser = crate::parse::probability)]
    p_straight: f64,
    /// Corridor density threshold t_cor: corridor cells / all cells.
    #[arg(long, default_value_t = 0.4, value_parser = crate::parse::probability)]
    corridor_density: f64,
    /// Probability that a corridor-wall pixel opens a door.
    #[arg(long, default_value_t = 10.0 / 999.0, value_parser = crate::parse::probability)]
    door_probability: f64,
    /// Rooms whose bounding box is at least this fraction of the arena get dividers.
    #[arg(long, default_value_t = 0.4, value_parser = crate::parse::probability)]
    room_split: f64,
    /// Wall thickness of the map, m (0.2; 0.4 as in the odometry-drift runs).
    #[arg(long, default_value_t = 0.2, value_parser = crate::parse::non_negative)]
    wall_thickness: f64,
}

/// Flags of `bugnav env convert`.
#[derive(Debug, Args)]
pub struct ConvertArgs {
    /// Input map (.toml, .yaml, .png, .pgm).
    input: PathBuf,
    /// Output map (.toml, .yaml + .pgm, .png, .pgm, .svg, .argos).
    output: PathBuf,
    /// Raster resolution of image and map_server output, m per pixel.
    #[arg(long = "out-resolution", value_name = "M", default_value_t = 0.1, value_parser = crate::parse::positive)]
    out_resolution: f64,
    #[command(flatten)]
    map: MapArgs,
}

/// Flags of `bugnav env astar`.
#[derive(Debug, Args)]
pub struct AstarArgs {
    /// Map file.
    file: PathBuf,
    /// Raster resolution for planning, m per cell.
    #[arg(long = "grid", value_name = "M", default_value_t = 0.1, value_parser = crate::parse::positive)]
    grid: f64,
    /// Grow the walls by this much before planning, m (as run: 0).
    #[arg(long, value_name = "M", default_value_t = 0.0, value_parser = crate::parse::non_negative)]
    inflate: f64,
    /// The paper's variant: padded walls (inflation 0.3 m, the authors' commented-out 3-pixel ball).
    #[arg(long, conflicts_with = "inflate")]
    padded: bool,
    /// Forbid diagonal steps between two diagonally touching wall cells (as run: allowed).
    #[arg(long)]
    no_corner_cutting: bool,
    #[command(flatten)]
    map: MapArgs,
}

/// Writes `map` to `path` in the format of its extension, never over a file of
/// `protected` (the inputs), and returns the files written (a map_server map is two).
pub fn write_map(
    path: &Path,
    map: &Map,
    resolution: f64,
    protected: &[&Path],
) -> Result<Vec<PathBuf>> {
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
    }
    if format_of(path)? == Format::Svg {
        if let Some(p) = protected.iter().find(|p| same_file(path, p)) {
            bail!(
                "{}: cannot write the picture: it is the input {}, which is never overwritten",
                path.display(),
                p.display()
            );
        }
        let svg = Picture::new(map, &map.name).render();
        write_atomic(path, svg.as_bytes())?;
        return Ok(vec![path.to_path_buf()]);
    }
    Ok(save_map_to(
        path,
        map,
        &ExportOptions {
            resolution,
            ..ExportOptions::default()
        },
        protected,
    )?)
}

impl GenerateArgs {
    /// The generator's parameters these flags set.
    fn params(&self) -> GeneratorParams {
        GeneratorParams {
            p_straight: self.p_straight,
            corridor_density: self.corridor_density,
            door_probability: self.door_probability,
            room_split: self.room_split,
            wall_thickness: self.wall_thickness,
            ..GeneratorParams::default()
        }
    }
}

/// The generator's flags alone, for [`generate_with_flags`].
#[derive(Debug, clap::Parser)]
#[command(name = "generate_map", no_binary_name = true)]
struct GenerateOnly {
    #[command(flatten)]
    args: GenerateArgs,
}

/// The map `bugnav env generate` makes with `flags` (`--seed 3 --p-straight 0.6`, say):
/// the Python package's `generate_map`, with the command's checks and messages.
pub fn generate_with_flags(flags: &[String]) -> Result<bugnav_sim::Map> {
    let g = <GenerateOnly as clap::Parser>::try_parse_from(flags)
        .map_err(|e| anyhow::anyhow!("{}", crate::first_line(&e.to_string())))?;
    Ok(generate(&g.args.params(), g.args.seed)?)
}

/// Runs `bugnav env ...`.
pub fn run(cmd: &EnvCommand) -> Result<()> {
    match cmd {
        EnvCommand::Generate(a) => {
            let params = a.params();
            let map = generate(&params, a.seed)?;
            let astar = shortest_path(&map, &AStarOptions::AS_RUN);
            for (path, kind) in [(&a.out, "map"), (&a.png, "PNG"), (&a.svg, "SVG")] {
                if let Some(p) = path {
                    if kind == "PNG" && format_of(p)? != Format::Png {
                        bail!("--png {}: the file name must end in .png", p.display());
                    }
                    if kind == "SVG" && format_of(p)? != Format::Svg {
                        bail!("--svg {}: the file name must end in .svg", p.display());
                    }
                    write_map(p, &map, params.resolution, &[])?;
                }
            }
            if a.out.is_none() && a.png.is_none() && a.svg.is_none() {
                print!("{}", map.to_toml());
                return Ok(());
            }
            println!(
                "seed {}: {} walls, A* {}",
                a.seed,
                map.walls.len(),
                astar.map_or_else(|e| e.to_string(), |l| format!("{l:.2} m"))
            );
            Ok(())
        }
        EnvCommand::Convert(a) => {
            let map = a.map.load(&a.input)?;
            // Every file the map was read from is off limits to the writers.
            let inputs = input_files(&a.input)?;
            let protected: Vec<&Path> = inputs.iter().map(PathBuf::as_path).collect();
            if matches!(
                format_of(&a.output)?,
                Format::MapServer | Format::Png | Format::Pgm
            ) {
                let (w, h) = raster_size(&map, a.out_resolution);
                if let Err(e) = check_size(w, h) {
                    bail!(
                        "--out-resolution {}: {}: {e}",
                        compact(a.out_resolution),
                        a.output.display()
                    );
                }
            }
            let written = write_map(&a.output, &map, a.out_resolution, &protected)?;
            // A map_server image that could not take the YAML's stem says where it went.
            let note = match written.get(1) {
                Some(image) if *image != a.output.with_extension("pgm") => {
                    format!(", image {}", image.display())
                }
                _ => String::new(),
            };
            println!(
                "{} -> {} ({} walls{note})",
                a.input.display(),
                a.output.display(),
                map.walls.len()
            );
            Ok(())
        }
        EnvCommand::Astar(a) => {
            let map = a.map.load(&a.file)?;
            let opts = AStarOptions {
                resolution: a.grid,
                inflation: if a.padded {
                    PADDED_INFLATION
                } else {
                    a.inflate
                },
                corner_cutting: !a.no_corner_cutting,
            };
            let len = shortest_path(&map, &opts).map_err(|e| match e {
                AStarError::TooLarge { .. } => {
                    anyhow::anyhow!("{}: --grid {}: {e}", a.file.display(), compact(a.grid))
                }
                e => anyhow::Error::new(e).context(a.file.display().to_string()),
            })?;
            println!("{len}");
            Ok(())
        }
    }
}
